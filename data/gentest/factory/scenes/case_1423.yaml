domain: factory
scene: 1423
description: 'GenTest V from factory/10: part_1 replaced by a bracket'
absent:
- hammer
- part_1
- trolley
objects:
  ramp:
    'on': floor
    at:
    - 6.2
    - 7.8
  crate_green:
    'on': lift
  crate_red:
    'on': floor
    at:
    - 2.0
    - 7.0
  crate_peach:
    'on': floor
    at:
    - 3.2
    - 7.0
  ladder:
    'on': floor
    at:
    - 7.5
    - 4.3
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
    - 1.8
    - 2.6
  tray:
    'on': assembly_station
    at:
    - 0.25
    - -0.15
  toolbox:
    'on': long_shelf
    level: 1
  screw:
    inside: toolbox
  nail:
    inside: toolbox
  screwdriver:
    'on': upper_floor
    at:
    - 8.7
    - 5.0
  glue:
    'on': table
  tape:
    'on': table
  mop:
    'on': floor
    at:
    - 0.3
    - 2.5
  blow_dryer:
    'on': worktable
  drill:
    'on': table
  welder:
    'on': table
  spray_paint:
    'on': worktable
  brick:
    'on': floor
    at:
    - 1.0
    - 9.5
  wood_cutter:
    'on': assembly_station
    at:
    - 0.4
    - 0.25
  gasoline:
    'on': floor
    at:
    - 4.8
    - 2.2
  coal:
    inside: cupboard
    level: 1
  wood:
    'on': floor
    at:
    - 7.8
    - 0.5
  board:
    'on': floor
    at:
    - 6.0
    - 9.9
    yaw: 90
  paper:
    'on': long_shelf
    level: 0
  part_2:
    'on': assembly_station
    at:
    - -0.4
    - 0.2
  part_3:
    'on': assembly_station
    at:
    - -0.4
    - 0.0
  water:
    'on': floor
    at:
    - 2.8
    - 3.4
  oil:
    'on': floor
    at:
    - 5.5
    - 4.8
  bracket:
    'on': table
    at:
    - 0.5
    - 0.3
new_objects:
  bracket:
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
    - bracket
    class: part
