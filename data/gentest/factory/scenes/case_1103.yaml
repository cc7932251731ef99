domain: factory
scene: 1103
description: 'GenTest II from factory/6: gasoline removed'
absent:
- gasoline
- hammer
- screw
objects:
  lift:
    states:
      up: true
  ramp:
    'on': floor
    at:
    - 6.2
    - 7.8
  crate_green:
    'on': upper_floor
    at:
    - 9.3
    - 7.5
  crate_red:
    'on': crate_green
  crate_peach:
    'on': floor
    at:
    - 2.5
    - 7.5
  trolley:
    'on': floor
    at:
    - 2.0
    - 2.6
  ladder:
    'on': floor
    at:
    - 4.5
    - 8.8
  stool:
    'on': floor
    at:
    - 7.6
    - 4.2
  stick:
    'on': floor
    at:
    - 2.5
    - 9.6
  box:
    'on': floor
    at:
    - 0.5
    - 1.0
  tray:
    'on': assembly_station
  toolbox:
    'on': floor
    at:
    - 7.5
    - 0.6
  nail:
    inside: toolbox
  screwdriver:
    'on': long_shelf
    level: 1
  glue:
    'on': table
  tape:
    'on': table
  mop:
    'on': floor
    at:
    - 0.3
    - 3.0
  blow_dryer:
    'on': upper_floor
    at:
    - 9.0
    - 4.5
  drill:
    'on': table
  welder:
    'on': table
  spray_paint:
    'on': assembly_station
  brick:
    'on': floor
    at:
    - 1.2
    - 9.6
  wood_cutter:
    'on': table
  coal:
    inside: cupboard
    level: 1
  wood:
    'on': long_shelf
    level: 0
  board:
    'on': floor
    at:
    - 5.0
    - 9.9
    yaw: 90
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
    - 6.2
    - 4.6
  oil:
    'on': floor
    at:
    - 2.6
    - 4.8
