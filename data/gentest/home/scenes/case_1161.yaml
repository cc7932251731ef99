domain: home
scene: 1161
description: 'GenTest II from home/6: stick removed'
absent:
- stick
- vacuum
objects:
  light_switch:
    at:
    - 3.8
    - 9.99
    height: 1.2
  milk:
    'on': table_small
    at:
    - 0.3
    - -0.5
  apple:
    'on': table_small
    at:
    - -0.3
    - 0.5
  orange:
    'on': table_big
    at:
    - -0.4
    - -0.7
  banana:
    'on': floor
    at:
    - 2.0
    - 5.0
  cube_red:
    'on': floor
    at:
    - 5.0
    - 2.0
  cube_green:
    'on': floor
    at:
    - 5.3
    - 2.2
  cube_grey:
    'on': floor
    at:
    - 5.1
    - 2.4
  bottle_blue:
    'on': table_small
  bottle_red:
    'on': table_small
  bottle_grey:
    'on': table_small
  tray:
    'on': table_big
  tray_2:
    'on': shelf
  big_tray:
    'on': floor
    at:
    - 1.5
    - 1.5
  book:
    'on': shelf
  box:
    'on': floor
    at:
    - 2.5
    - 7.5
  chair:
    'on': floor
    at:
    - 5.5
    - 8.0
  stool:
    'on': floor
    at:
    - 1.5
    - 3.5
  glue:
    'on': table_big
  tape:
    'on': table_small
  mop:
    'on': floor
    at:
    - 6.6
    - 0.5
  sponge:
    'on': table_big
  paper:
    'on': shelf
    level: 1
  paper_2:
    'on': table_big
  dirt:
    'on': floor
    at:
    - 4.5
    - 6.5
