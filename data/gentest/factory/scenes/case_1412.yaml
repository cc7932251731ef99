domain: factory
scene: 1412
description: 'GenTest V from factory/2: part_1 replaced by a flange'
absent:
- hammer
- part_1
objects:
  ramp:
    'on': floor
    at:
    - 3.5
    - 8.6
  crate_green:
    'on': upper_floor
    at:
    - 9.3
    - 8.0
  crate_red:
    'on': floor
    at:
    - 6.5
    - 6.5
  crate_peach:
    'on': floor
    at:
    - 2.0
    - 3.0
  trolley:
    'on': floor
    at:
    - 6.0
    - 8.5
  ladder:
    'on': floor
    at:
    - 5.2
    - 6.2
  stool:
    'on': floor
    at:
    - 7.6
    - 0.6
  stick:
    'on': floor
    at:
    - 5.5
    - 9.6
  box:
    'on': floor
    at:
    - 4.8
    - 2.0
  tray:
    'on': assembly_station
  toolbox:
    'on': table
  screw:
    inside: toolbox
  nail:
    inside: toolbox
  screwdriver:
    'on': assembly_station
  glue:
    'on': worktable
  tape:
    'on': long_shelf
    level: 1
  mop:
    'on': floor
    at:
    - 7.8
    - 9.5
  blow_dryer:
    'on': long_shelf
    level: 1
  drill:
    'on': long_shelf
    level: 0
  welder:
    'on': floor
    at:
    - 3.0
    - 2.5
  spray_paint:
    'on': worktable
  brick:
    'on': floor
    at:
    - 0.5
    - 2.0
  wood_cutter:
    'on': assembly_station
  gasoline:
    'on': floor
    at:
    - 7.5
    - 4.5
  coal:
    inside: cupboard
    level: 1
  wood:
    'on': floor
    at:
    - 1.2
    - 9.5
  board:
    'on': floor
    at:
    - 0.1
    - 3.0
  paper:
    'on': long_shelf
    level: 2
  part_2:
    'on': table
    at:
    - 0.5
    - 0.1
  part_3:
    'on': table
    at:
    - 0.5
    - -0.1
  water:
    'on': floor
    at:
    - 6.0
    - 4.8
  oil:
    'on': floor
    at:
    - 2.5
    - 5.0
  flange:
    'on': table
    at:
    - 0.5
    - 0.3
new_objects:
  flange:
    shape: box
    size:
    - 0.1
    - 0.1
    - 0.1
    properties:
    - movable
    - paintable
    - weldable
    words:
    - flange
    class: part
