domain: home
scene: 1171
description: 'GenTest II from home/5: stool removed'
absent:
- glue
- stool
objects:
  light_switch:
    at:
    - 1.5
    - 9.99
    height: 0.5
  milk:
    'on': table_big
    at:
    - -0.3
    - -0.6
  apple:
    'on': cupboard
    at:
    - 0.0
    - -0.3
  orange:
    'on': cupboard
    at:
    - 0.0
    - -0.1
  banana:
    'on': cupboard
    at:
    - 0.0
    - 0.2
  cube_red:
    'on': table_big
    at:
    - 0.3
    - 0.5
  cube_green:
    'on': table_big
    at:
    - 0.3
    - 0.65
  cube_grey:
    'on': table_big
    at:
    - 0.15
    - 0.65
  bottle_blue:
    'on': floor
    at:
    - 5.0
    - 4.0
  bottle_red:
    'on': floor
    at:
    - 5.2
    - 4.2
  bottle_grey:
    'on': floor
    at:
    - 5.0
    - 4.4
  tray:
    'on': shelf
    at:
    - 0.0
    - -0.3
    yaw: 90
  tray_2:
    'on': table_small
  big_tray:
    'on': couch
  book:
    'on': table_small
  box:
    'on': floor
    at:
    - 3.5
    - 6.0
  chair:
    'on': floor
    at:
    - 1.8
    - 2.4
  stick:
    'on': floor
    at:
    - 4.5
    - 2.0
  tape:
    'on': table_big
  mop:
    'on': floor
    at:
    - 6.6
    - 8.6
  sponge:
    'on': table_small
  vacuum:
    'on': floor
    at:
    - 6.5
    - 0.6
  paper:
    'on': table_big
  paper_2:
    'on': shelf
    at:
    - 0.0
    - 0.3
  dirt:
    'on': cupboard
