domain: factory
scene: 1282
description: 'GenTest IV from factory/9: box replaced by vase'
absent:
- box
- glue
- ramp
objects:
  lift:
    states:
      up: true
  crate_green:
    'on': long_shelf
    level: 2
  crate_red:
    'on': upper_floor
    at:
    - 9.3
    - 8.0
  crate_peach:
    'on': crate_red
  trolley:
    'on': floor
    at:
    - 6.5
    - 6.5
  ladder:
    'on': floor
    at:
    - 1.6
    - 6.6
  stool:
    'on': floor
    at:
    - 7.6
    - 0.6
  stick:
    'on': floor
    at:
    - 4.0
    - 9.2
  tray:
    'on': worktable
  toolbox:
    'on': floor
    at:
    - 4.8
    - 2.3
  screw:
    inside: toolbox
  nail:
    'on': table
  screwdriver:
    'on': table
  hammer:
    inside: toolbox
  tape:
    'on': table
  mop:
    'on': floor
    at:
    - 7.8
    - 9.6
  blow_dryer:
    'on': table
  drill:
    'on': long_shelf
    level: 1
  welder:
    'on': assembly_station
  spray_paint:
    'on': long_shelf
    level: 0
  brick:
    'on': floor
    at:
    - 0.5
    - 1.0
  wood_cutter:
    'on': floor
    at:
    - 1.2
    - 9.6
  gasoline:
    'on': upper_floor
    at:
    - 10.4
    - 1.0
  coal:
    'on': long_shelf
    level: 1
    at:
    - 0.0
    - 0.25
  wood:
    'on': floor
    at:
    - 5.5
    - 9.6
  board:
    'on': floor
    at:
    - 3.0
    - 9.9
    yaw: 90
  paper:
    'on': assembly_station
  part_1:
    'on': table
    at:
    - -0.5
    - 0.2
  part_2:
    'on': table
    at:
    - -0.5
    - 0.0
  part_3:
    'on': table
    at:
    - -0.5
    - -0.2
  water:
    'on': floor
    at:
    - 6.0
    - 4.6
  oil:
    'on': floor
    at:
    - 3.0
    - 7.0
  vase:
    'on': floor
    at:
    - 2.0
    - 2.8
new_objects:
  vase:
    shape: cylinder
    size:
    - 0.15
    - 0.15
    - 0.3
    properties:
    - movable
    tool: true
    words:
    - vase
