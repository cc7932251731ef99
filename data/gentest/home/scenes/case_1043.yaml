domain: home
scene: 1043
description: 'GenTest I from home/4: stool and chair swap places'
absent:
- book
- tray_2
objects:
  milk:
    'on': cupboard
  apple:
    inside: cupboard
    level: 1
    at:
    - 0.0
    - -0.2
  orange:
    inside: cupboard
    level: 1
    at:
    - 0.0
    - 0.0
  banana:
    'on': table_big
    at:
    - -0.3
    - 0.6
  cube_red:
    'on': floor
    at:
    - 5.5
    - 7.8
  cube_green:
    'on': floor
    at:
    - 5.8
    - 8.0
  cube_grey:
    'on': floor
    at:
    - 6.1
    - 7.7
  bottle_blue:
    'on': couch
  bottle_red:
    'on': couch
  bottle_grey:
    'on': couch
  tray:
    'on': table_small
  big_tray:
    'on': floor
    at:
    - 6.3
    - 3.0
  box:
    'on': floor
    at:
    - 2.5
    - 8.0
  chair:
    'on': floor
    at:
    - 1.5
    - 5.5
  stool:
    'on': floor
    at:
    - 5.0
    - 2.0
  stick:
    'on': table_big
  glue:
    'on': table_small
  tape:
    'on': shelf
    at:
    - 0.0
    - -0.4
  mop:
    'on': floor
    at:
    - 0.5
    - 2.5
  sponge:
    'on': table_small
  vacuum:
    'on': floor
    at:
    - 4.0
    - 7.0
  paper:
    'on': shelf
    at:
    - 0.0
    - 0.3
  paper_2:
    'on': table_big
  dirt:
    'on': floor
    at:
    - 4.5
    - 4.3
