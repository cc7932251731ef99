domain: home
scene: 1305
description: 'GenTest IV from home/10: tray replaced by laptop'
absent:
- mop
- stick
- tray
objects:
  light_switch:
    at:
    - 1.5
    - 9.99
    height: 0.5
  milk:
    'on': table_big
    at:
    - 0.3
    - 0.6
  apple:
    'on': tray_2
  orange:
    'on': floor
    at:
    - 5.0
    - 7.0
  banana:
    'on': table_small
    at:
    - 0.0
    - -0.5
  cube_red:
    'on': table_small
    at:
    - 0.3
    - 0.4
  cube_green:
    'on': table_small
    at:
    - 0.3
    - 0.55
  cube_grey:
    'on': table_small
    at:
    - 0.15
    - 0.55
  bottle_blue:
    'on': floor
    at:
    - 1.5
    - 2.0
  bottle_red:
    'on': floor
    at:
    - 1.7
    - 2.1
  bottle_grey:
    'on': floor
    at:
    - 1.6
    - 1.8
  tray_2:
    'on': table_big
  big_tray:
    'on': floor
    at:
    - 5.5
    - 8.0
  book:
    'on': shelf
  box:
    'on': floor
    at:
    - 5.0
    - 3.0
  chair:
    'on': floor
    at:
    - 2.0
    - 6.0
  stool:
    'on': floor
    at:
    - 4.25
    - 6.5
  glue:
    'on': table_big
  tape:
    'on': shelf
  sponge:
    'on': shelf
  vacuum:
    'on': floor
    at:
    - 6.5
    - 0.6
  paper:
    'on': table_small
  paper_2:
    'on': table_big
  dirt:
    'on': floor
    at:
    - 4.0
    - 4.5
  laptop:
    'on': couch
new_objects:
  laptop:
    shape: box
    size:
    - 0.35
    - 0.25
    - 0.03
    properties:
    - movable
    tool: true
    words:
    - laptop
