domain: factory
scene: 1083
description: 'GenTest II from factory/5: stick removed'
absent:
- nail
- stick
objects:
  ramp:
    'on': floor
    at:
    - 3.5
    - 8.6
  crate_green:
    'on': upper_floor
    at:
    - 8.9
    - 7.0
  crate_red:
    'on': upper_floor
    at:
    - 9.3
    - 8.8
  crate_peach:
    'on': upper_floor
    at:
    - 8.85
    - 4.5
  trolley:
    'on': floor
    at:
    - 6.5
    - 6.5
  ladder:
    'on': floor
    at:
    - 7.6
    - 8.8
  stool:
    'on': floor
    at:
    - 1.6
    - 6.75
  box:
    'on': floor
    at:
    - 1.6
    - 2.8
  tray:
    'on': table
  toolbox:
    'on': assembly_station
    at:
    - 0.25
    - 0.0
  screw:
    inside: toolbox
  screwdriver:
    'on': table
  hammer:
    'on': long_shelf
    level: 1
  glue:
    'on': table
  tape:
    'on': worktable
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
    'on': table
  spray_paint:
    'on': long_shelf
    level: 1
  brick:
    'on': floor
    at:
    - 0.5
    - 1.0
  wood_cutter:
    'on': long_shelf
    level: 2
  gasoline:
    'on': upper_floor
    at:
    - 10.4
    - 2.0
  coal:
    'on': long_shelf
    level: 0
  wood:
    'on': floor
    at:
    - 5.5
    - 9.5
  board:
    'on': floor
    at:
    - 0.1
    - 2.5
  paper:
    'on': assembly_station
    at:
    - -0.35
    - 0.0
  part_1:
    'on': worktable
    at:
    - -0.25
    - -0.5
  part_2:
    'on': worktable
    at:
    - -0.25
    - -0.3
  part_3:
    'on': worktable
    at:
    - -0.25
    - -0.1
  water:
    'on': floor
    at:
    - 2.5
    - 4.0
  oil:
    'on': floor
    at:
    - 6.0
    - 4.6
