domain: home
scene: 1087
description: 'GenTest I from home/1: tray and tray_2 swap places'
objects:
  milk:
    'on': fridge
    at:
    - 0.2
    - 0.0
  apple:
    'on': table_small
    at:
    - -0.3
    - 0.2
  orange:
    'on': table_small
    at:
    - -0.1
    - 0.2
  banana:
    'on': table_small
    at:
    - 0.15
    - 0.2
  cube_red:
    'on': floor
    at:
    - 2.0
    - 6.0
  cube_green:
    'on': floor
    at:
    - 2.3
    - 6.2
  cube_grey:
    'on': floor
    at:
    - 2.6
    - 5.9
  bottle_blue:
    'on': table_big
  bottle_red:
    'on': table_big
  bottle_grey:
    'on': table_big
  tray:
    'on': shelf
  tray_2:
    'on': table_big
  big_tray:
    'on': floor
    at:
    - 1.5
    - 2.0
  book:
    'on': shelf
  box:
    'on': floor
    at:
    - 4.5
    - 6.5
  chair:
    'on': floor
    at:
    - 5.0
    - 3.0
  stool:
    'on': floor
    at:
    - 1.6
    - 7.6
  stick:
    'on': floor
    at:
    - 2.5
    - 2.4
  glue:
    'on': table_small
  tape:
    'on': shelf
  mop:
    'on': floor
    at:
    - 6.6
    - 8.6
  sponge:
    'on': table_big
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
    - 3.5
    - 5.2
