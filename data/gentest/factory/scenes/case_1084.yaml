domain: factory
scene: 1084
description: 'GenTest II from factory/1: gasoline removed'
objects:
  ramp:
    'on': floor
    at:
    - 6.2
    - 7.8
  crate_green:
    'on': floor
    at:
    - 2.0
    - 7.0
  crate_red:
    'on': floor
    at:
    - 3.2
    - 7.0
  crate_peach:
    'on': floor
    at:
    - 1.8
    - 2.8
  trolley:
    'on': floor
    at:
    - 5.0
    - 3.3
  ladder:
    'on': floor
    at:
    - 7.5
    - 0.8
  stool:
    'on': floor
    at:
    - 1.5
    - 4.0
  stick:
    'on': floor
    at:
    - 4.0
    - 9.2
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
    - 4.0
  screw:
    inside: toolbox
  nail:
    inside: toolbox
  screwdriver:
    inside: toolbox
  hammer:
    'on': table
  glue:
    'on': long_shelf
    level: 1
  tape:
    'on': long_shelf
    level: 1
  mop:
    'on': floor
    at:
    - 0.3
    - 3.0
  blow_dryer:
    'on': table
  drill:
    'on': table
  welder:
    'on': assembly_station
    at:
    - 0.35
    - -0.2
  spray_paint:
    'on': long_shelf
    level: 0
  brick:
    'on': floor
    at:
    - 1.0
    - 9.5
  wood_cutter:
    'on': worktable
  coal:
    'on': long_shelf
    level: 2
  wood:
    'on': floor
    at:
    - 1.5
    - 9.0
  board:
    'on': floor
    at:
    - 6.0
    - 9.9
    yaw: 90
  paper:
    'on': table
  part_1:
    'on': assembly_station
    at:
    - -0.35
    - 0.1
  part_2:
    'on': assembly_station
    at:
    - -0.1
    - 0.1
  part_3:
    'on': assembly_station
    at:
    - 0.15
    - 0.1
  water:
    'on': floor
    at:
    - 2.8
    - 3.2
  oil:
    'on': floor
    at:
    - 6.0
    - 5.5
absent:
- gasoline
