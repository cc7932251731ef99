domain: factory
scene: 1181
description: 'GenTest III from factory/8: box replaced by a basket'
absent:
- box
- gasoline
- tape
objects:
  ramp:
    'on': floor
    at:
    - 3.5
    - 8.6
  crate_peach:
    'on': platform
  crate_red:
    'on': long_shelf
    level: 1
  crate_green:
    'on': floor
    at:
    - 6.5
    - 6.5
  trolley:
    'on': floor
    at:
    - 2.2
    - 2.8
  ladder:
    'on': floor
    at:
    - 7.6
    - 9.2
  stool:
    'on': floor
    at:
    - 1.6
    - 6.75
  stick:
    'on': floor
    at:
    - 5.0
    - 2.2
  tray:
    'on': table
  toolbox:
    'on': upper_floor
    at:
    - 9.3
    - 9.0
  screw:
    inside: toolbox
  nail:
    inside: toolbox
  screwdriver:
    'on': table
  hammer:
    'on': assembly_station
  glue:
    'on': table
  mop:
    'on': floor
    at:
    - 0.3
    - 3.0
  blow_dryer:
    'on': long_shelf
    level: 0
  drill:
    'on': assembly_station
  welder:
    'on': upper_floor
    at:
    - 8.7
    - 6.5
  spray_paint:
    'on': table
  brick:
    'on': floor
    at:
    - 0.5
    - 1.0
  wood_cutter:
    'on': long_shelf
    level: 2
  coal:
    inside: cupboard
    level: 2
  wood:
    'on': floor
    at:
    - 5.5
    - 9.6
  board:
    'on': floor
    at:
    - 0.1
    - 2.2
  paper:
    'on': worktable
  part_1:
    'on': assembly_station
    at:
    - -0.4
    - 0.2
  part_2:
    'on': assembly_station
    at:
    - -0.4
    - 0.0
  part_3:
    'on': assembly_station
    at:
    - -0.4
    - -0.2
  water:
    'on': floor
    at:
    - 2.6
    - 4.8
  oil:
    'on': floor
    at:
    - 6.0
    - 4.5
  basket:
    'on': floor
    at:
    - 7.5
    - 4.2
new_objects:
  basket:
    shape: open_box
    size:
    - 0.5
    - 0.5
    - 0.5
    properties:
    - container
    - movable
    - pushable
    words:
    - basket
    tool: true
