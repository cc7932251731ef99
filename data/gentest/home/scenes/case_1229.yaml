domain: home
scene: 1229
description: 'GenTest III from home/9: stool replaced by a step ladder'
absent:
- sponge
- stool
- tray_2
objects:
  light_switch:
    at:
    - 3.8
    - 9.99
    height: 1.2
  milk:
    'on': shelf
    level: 0
  apple:
    'on': shelf
    at:
    - 0.0
    - 0.1
  orange:
    'on': shelf
    at:
    - 0.0
    - 0.25
  banana:
    'on': shelf
    at:
    - 0.0
    - 0.45
    yaw: 90
  cube_red:
    'on': floor
    at:
    - 5.0
    - 7.0
  cube_green:
    'on': floor
    at:
    - 5.2
    - 7.2
  cube_grey:
    'on': floor
    at:
    - 4.9
    - 7.3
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
    - 5.5
    - 2.0
  book:
    'on': table_big
  box:
    'on': floor
    at:
    - 2.0
    - 1.8
  chair:
    'on': floor
    at:
    - 4.5
    - 2.5
  stick:
    'on': floor
    at:
    - 3.5
    - 7.5
  glue:
    'on': table_small
  tape:
    'on': table_big
  mop:
    'on': floor
    at:
    - 6.7
    - 7.0
  vacuum:
    'on': floor
    at:
    - 0.5
    - 1.0
  paper:
    'on': table_big
  paper_2:
    'on': table_small
  dirt:
    'on': floor
    at:
    - 2.5
    - 6.0
  step_ladder:
    'on': floor
    at:
    - 1.5
    - 7.6
new_objects:
  step_ladder:
    shape: box
    size:
    - 0.72
    - 0.72
    - 0.4
    properties:
    - climbable
    - movable
    - surface
    words:
    - step ladder
    tool: true
