domain: factory
scene: 1229
description: 'GenTest III from factory/4: mop replaced by a washcloth'
absent:
- mop
- screw
objects:
  ramp:
    'on': floor
    at:
    - 6.2
    - 7.8
  crate_green:
    'on': long_shelf
    level: 1
  crate_peach:
    'on': long_shelf
    level: 2
  crate_red:
    'on': floor
    at:
    - 3.0
    - 7.5
  trolley:
    'on': floor
    at:
    - 2.2
    - 2.8
  ladder:
    'on': floor
    at:
    - 1.6
    - 6.6
  stool:
    'on': floor
    at:
    - 7.6
    - 9.5
  stick:
    'on': floor
    at:
    - 4.2
    - 9.4
  box:
    'on': upper_floor
    at:
    - 9.0
    - 9.3
  tray:
    'on': worktable
  toolbox:
    'on': floor
    at:
    - 7.5
    - 4.2
  nail:
    inside: toolbox
  screwdriver:
    inside: toolbox
  hammer:
    inside: toolbox
  glue:
    'on': long_shelf
    level: 0
  tape:
    'on': assembly_station
  blow_dryer:
    'on': assembly_station
  drill:
    'on': floor
    at:
    - 4.8
    - 2.4
  welder:
    'on': upper_floor
    at:
    - 9.5
    - 0.6
  spray_paint:
    'on': assembly_station
  brick:
    'on': floor
    at:
    - 0.8
    - 9.6
  wood_cutter:
    'on': table
  gasoline:
    'on': floor
    at:
    - 7.0
    - 0.5
  coal:
    inside: cupboard
    level: 0
  wood:
    'on': table
  board:
    'on': floor
    at:
    - 2.0
    - 9.9
    yaw: 90
  paper:
    'on': worktable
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
    - 6.2
    - 4.8
  oil:
    'on': floor
    at:
    - 2.6
    - 4.6
  washcloth:
    'on': floor
    at:
    - 0.3
    - 2.0
new_objects:
  washcloth:
    shape: stick
    size:
    - 0.06
    - 0.06
    - 1.7
    properties:
    - cleaner
    - movable
    words:
    - washcloth
    tool: true
