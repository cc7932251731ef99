domain: factory
scene: 1252
description: 'GenTest IV from factory/3: trolley replaced by headphones'
absent:
- screwdriver
- trolley
objects:
  lift:
    states:
      up: true
  ramp:
    'on': floor
    at:
    - 7.2
    - 5.8
  crate_green:
    'on': floor
    at:
    - 2.0
    - 7.0
  crate_red:
    'on': crate_green
  crate_peach:
    'on': floor
    at:
    - 3.5
    - 8.5
  ladder:
    'on': floor
    at:
    - 4.8
    - 8.8
  stool:
    'on': floor
    at:
    - 1.5
    - 4.0
  stick:
    'on': floor
    at:
    - 4.5
    - 2.6
  box:
    'on': floor
    at:
    - 0.5
    - 1.0
  tray:
    'on': table
  toolbox:
    'on': floor
    at:
    - 7.5
    - 0.6
  screw:
    inside: toolbox
  nail:
    'on': table
  hammer:
    inside: toolbox
  glue:
    'on': assembly_station
    at:
    - -0.2
    - 0.25
  tape:
    'on': table
  mop:
    'on': floor
    at:
    - 0.3
    - 3.2
  blow_dryer:
    'on': worktable
  drill:
    'on': assembly_station
    at:
    - -0.15
    - -0.25
  welder:
    'on': long_shelf
    level: 1
  spray_paint:
    'on': table
  brick:
    'on': floor
    at:
    - 7.6
    - 9.5
  wood_cutter:
    'on': long_shelf
    level: 0
  gasoline:
    'on': floor
    at:
    - 1.2
    - 9.6
  coal:
    'on': long_shelf
    level: 1
    at:
    - 0.0
    - 0.25
  wood:
    'on': upper_floor
    at:
    - 9.2
    - 9.5
  board:
    'on': floor
    at:
    - 3.0
    - 9.9
    yaw: 90
  paper:
    'on': assembly_station
    at:
    - 0.3
    - 0.0
  part_1:
    'on': assembly_station
    at:
    - -0.45
    - 0.2
  part_2:
    'on': assembly_station
    at:
    - -0.45
    - 0.0
  part_3:
    'on': assembly_station
    at:
    - -0.45
    - -0.2
  water:
    'on': floor
    at:
    - 3.0
    - 3.0
  oil:
    'on': floor
    at:
    - 6.0
    - 8.8
  headphones:
    'on': floor
    at:
    - 2.0
    - 2.8
new_objects:
  headphones:
    shape: box
    size:
    - 0.2
    - 0.18
    - 0.08
    properties:
    - movable
    tool: true
    words:
    - headphones
