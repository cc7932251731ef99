domain: home
scene: 1276
description: 'GenTest III from home/3: box replaced by a crate'
absent:
- box
- stool
objects:
  light_switch:
    at:
    - 3.8
    - 9.99
    height: 1.2
  milk:
    inside: cupboard
    level: 1
  apple:
    'on': couch
    at:
    - 0.0
    - -0.6
  orange:
    'on': couch
    at:
    - 0.0
    - -0.4
  banana:
    'on': couch
    at:
    - 0.0
    - 0.5
  cube_red:
    'on': table_small
    at:
    - -0.3
    - -0.5
  cube_green:
    'on': table_small
    at:
    - -0.3
    - -0.35
  cube_grey:
    'on': table_small
    at:
    - -0.3
    - -0.2
  bottle_blue:
    'on': floor
    at:
    - 1.5
    - 3.0
  bottle_red:
    'on': floor
    at:
    - 1.7
    - 3.1
  bottle_grey:
    'on': floor
    at:
    - 1.6
    - 2.8
  tray:
    'on': table_small
    at:
    - 0.2
    - 0.3
  tray_2:
    'on': table_big
  big_tray:
    'on': floor
    at:
    - 5.5
    - 2.5
  book:
    'on': table_big
  chair:
    'on': floor
    at:
    - 5.0
    - 7.5
  stick:
    'on': floor
    at:
    - 4.5
    - 3.0
  glue:
    'on': shelf
  tape:
    'on': table_big
  mop:
    'on': floor
    at:
    - 6.7
    - 8.6
  sponge:
    'on': shelf
  vacuum:
    'on': floor
    at:
    - 1.5
    - 0.6
  paper:
    'on': table_big
  paper_2:
    'on': table_small
  dirt:
    'on': fridge
  crate:
    'on': floor
    at:
    - 4.5
    - 5.5
new_objects:
  crate:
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
    - crate
    tool: true
