domain: home
scene: 1066
description: 'GenTest I from home/7: apple moved onto table_big'
absent:
- tape
- big_tray
objects:
  light_switch:
    at:
    - 1.5
    - 9.99
    height: 0.5
  milk:
    'on': floor
    at:
    - 1.5
    - 5.0
  apple:
    'on': table_big
  orange:
    'on': table_small
    at:
    - 0.3
    - 0.4
  banana:
    'on': table_small
    at:
    - 0.3
    - 0.0
  cube_red:
    'on': floor
    at:
    - 4.0
    - 6.5
  cube_green:
    'on': floor
    at:
    - 4.3
    - 6.7
  cube_grey:
    'on': floor
    at:
    - 4.1
    - 6.9
  bottle_blue:
    'on': table_big
  bottle_red:
    'on': table_big
  bottle_grey:
    'on': table_big
  tray:
    'on': table_big
  tray_2:
    'on': table_small
  book:
    'on': table_big
  box:
    'on': floor
    at:
    - 6.0
    - 8.0
  chair:
    'on': floor
    at:
    - 2.4
    - 7.8
  stool:
    'on': floor
    at:
    - 5.0
    - 3.0
  stick:
    'on': floor
    at:
    - 1.5
    - 1.5
  glue:
    'on': shelf
  mop:
    'on': floor
    at:
    - 6.7
    - 7.0
  sponge:
    'on': table_small
  vacuum:
    'on': floor
    at:
    - 6.5
    - 1.0
  paper:
    'on': table_big
  paper_2:
    'on': shelf
    at:
    - 0.0
    - 0.3
  dirt:
    'on': fridge
