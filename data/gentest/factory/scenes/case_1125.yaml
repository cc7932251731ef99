domain: factory
scene: 1125
description: 'GenTest II from factory/7: mop removed'
absent:
- mop
- nail
- screwdriver
objects:
  ramp:
    'on': floor
    at:
    - 7.2
    - 5.8
  crate_green:
    'on': floor
    at:
    - 2.0
    - 7.2
  crate_red:
    'on': crate_green
  crate_peach:
    'on': crate_red
  trolley:
    'on': floor
    at:
    - 3.5
    - 8.6
  ladder:
    'on': floor
    at:
    - 1.6
    - 2.8
  stool:
    'on': floor
    at:
    - 7.6
    - 9.5
  stick:
    'on': floor
    at:
    - 4.8
    - 2.4
  box:
    'on': floor
    at:
    - 5.5
    - 9.4
  tray:
    'on': long_shelf
    level: 1
  toolbox:
    'on': table
    at:
    - -0.35
    - 0.0
  screw:
    inside: toolbox
  hammer:
    inside: toolbox
  glue:
    'on': assembly_station
  tape:
    'on': long_shelf
    level: 0
  blow_dryer:
    'on': assembly_station
  drill:
    'on': upper_floor
    at:
    - 8.7
    - 5.5
  welder:
    'on': long_shelf
    level: 0
    at:
    - 0.0
    - 0.25
  spray_paint:
    'on': table
    at:
    - 0.5
    - -0.3
  brick:
    'on': worktable
  wood_cutter:
    'on': floor
    at:
    - 6.0
    - 4.3
  gasoline:
    'on': floor
    at:
    - 1.2
    - 9.6
  coal:
    'on': long_shelf
    level: 2
  wood:
    'on': floor
    at:
    - 7.8
    - 0.5
  board:
    'on': floor
    at:
    - 8.45
    - 7.5
  paper:
    'on': table
    at:
    - 0.15
    - 0.0
  part_1:
    'on': table
    at:
    - 0.5
    - 0.3
  part_2:
    'on': table
    at:
    - 0.5
    - 0.1
  part_3:
    'on': assembly_station
    at:
    - -0.4
    - 0.2
  water:
    'on': floor
    at:
    - 3.0
    - 3.2
  oil:
    'on': floor
    at:
    - 5.5
    - 7.0
