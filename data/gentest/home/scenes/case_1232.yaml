domain: home
scene: 1232
description: 'GenTest III from home/1: box replaced by a basket'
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
    'on': table_big
  tray_2:
    'on': shelf
  big_tray:
    'on': floor
    at:
    - 1.5
    - 2.0
  book:
    'on': shelf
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
  basket:
    'on': floor
    at:
    - 4.5
    - 6.5
absent:
- box
new_objects:
  basket:
    shape: open_box
    size:
    - 0.5
    - 0.5
    - 0.5
    properties:
    - container
    - movable
    - pushable
    words:
    - basket
    tool: true
