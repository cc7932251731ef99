domain: home
scene: 1122
description: 'GenTest II from home/2: box removed'
absent:
- box
- tray
objects:
  light_switch:
    at:
    - 1.5
    - 9.99
    height: 0.5
  milk:
    'on': shelf
    level: 1
  apple:
    'on': shelf
    at:
    - 0.0
    - -0.45
  orange:
    'on': shelf
    at:
    - 0.0
    - -0.3
  banana:
    'on': shelf
    at:
    - 0.0
    - -0.1
    yaw: 90
  cube_red:
    'on': floor
    at:
    - 5.0
    - 7.8
  cube_green:
    'on': floor
    at:
    - 5.2
    - 7.6
  cube_grey:
    'on': floor
    at:
    - 4.8
    - 7.5
  bottle_blue:
    'on': table_small
  bottle_red:
    'on': table_small
  bottle_grey:
    'on': table_small
  tray_2:
    'on': table_big
  big_tray:
    'on': table_big
  book:
    'on': shelf
    at:
    - 0.0
    - 0.3
  chair:
    'on': floor
    at:
    - 1.6
    - 2.2
  stool:
    'on': floor
    at:
    - 1.5
    - 7.6
  stick:
    'on': floor
    at:
    - 5.5
    - 2.0
  glue:
    'on': table_big
  tape:
    'on': shelf
    at:
    - 0.0
    - 0.5
  mop:
    'on': floor
    at:
    - 6.7
    - 6.8
  sponge:
    'on': table_small
  vacuum:
    'on': floor
    at:
    - 0.4
    - 2.0
  paper:
    'on': table_small
  paper_2:
    'on': table_big
  dirt:
    'on': floor
    at:
    - 4.8
    - 4.5
