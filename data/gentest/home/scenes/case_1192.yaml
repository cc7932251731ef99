domain: home
scene: 1192
description: 'GenTest II from home/8: stool removed'
absent:
- chair
- stool
objects:
  milk:
    'on': fridge
    at:
    - 0.2
    - 0.0
  apple:
    'on': couch
    at:
    - 0.1
    - 0.6
  orange:
    'on': couch
    at:
    - 0.1
    - 0.8
  banana:
    'on': couch
    at:
    - -0.1
    - 0.7
  cube_red:
    'on': shelf
    level: 1
    at:
    - 0.0
    - -0.3
  cube_green:
    'on': shelf
    level: 1
    at:
    - 0.0
    - -0.15
  cube_grey:
    'on': shelf
    level: 1
    at:
    - 0.0
    - 0.0
  bottle_blue:
    'on': floor
    at:
    - 6.0
    - 3.0
  bottle_red:
    'on': floor
    at:
    - 6.2
    - 3.1
  bottle_grey:
    'on': floor
    at:
    - 6.1
    - 2.8
  tray:
    'on': table_small
    at:
    - 0.0
    - -0.4
  tray_2:
    'on': table_big
  big_tray:
    'on': table_big
  book:
    'on': couch
  box:
    'on': floor
    at:
    - 4.5
    - 4.5
  stick:
    'on': floor
    at:
    - 3.0
    - 6.0
  glue:
    'on': table_big
  tape:
    'on': table_small
    at:
    - 0.3
    - 0.0
  mop:
    'on': floor
    at:
    - 0.6
    - 2.0
  sponge:
    'on': table_small
    at:
    - -0.3
    - 0.0
  vacuum:
    'on': floor
    at:
    - 5.0
    - 8.0
  paper:
    'on': table_big
  paper_2:
    'on': table_small
    at:
    - 0.0
    - 0.45
  dirt:
    'on': cupboard
