# Home domain: the object catalogue (single source of truth for names) and the
# fixed furniture layout shared by all 10 home scenes.
#
# Conventions
#   size: [l, w, h] in metres, in the object's own frame (l along its local x).
#   yaw: degrees about z; an openable object's door is on its local +x face.
#   at: [x, y] of the footprint centre in the room frame (room corner = origin).
#   shape: box | cylinder | sphere | cabinet (hollow, door on +x, shelves) |
#          shelf_unit (open shelves) | open_box (open-top container) |
#          tray (flat with a rim) | table (top on four legs) | wall | floor |
#          door | patch (flat on the floor) | switch (on a wall) | stick
#   levels: heights (from the object's base) of the surfaces inside a container
#   properties: see tamp/catalogue.py PROPERTIES
domain: home
room: {size: [7.0, 10.0], outside: [[5.0, 10.0], [7.0, 12.5]]}
robot_start: {at: [3.0, 3.5], yaw: 90}
classes:
  fruit: [apple, orange, banana]
  cube: [cube_red, cube_green, cube_grey]
  bottle: [bottle_blue, bottle_red, bottle_grey]
  wall: [wall_north, wall_south, wall_east, wall_west]

objects:
  floor:        {shape: floor, size: [7.0, 12.5, 0.0], properties: [surface], fixed: true, color: [0.78, 0.74, 0.66]}
  wall_north:   {shape: wall, size: [7.0, 0.1, 2.5], properties: [wall], fixed: true, words: [wall], color: [0.93, 0.93, 0.9], opening: {offset: 2.5, width: 1.0}}
  wall_south:   {shape: wall, size: [7.0, 0.1, 2.5], properties: [wall], fixed: true, words: [wall], color: [0.93, 0.93, 0.9]}
  wall_east:    {shape: wall, size: [10.0, 0.1, 2.5], properties: [wall], fixed: true, words: [wall], color: [0.93, 0.93, 0.9]}
  wall_west:    {shape: wall, size: [10.0, 0.1, 2.5], properties: [wall], fixed: true, words: [wall], color: [0.93, 0.93, 0.9]}
  door:         {shape: door, size: [1.0, 0.1, 2.0], properties: [openable], fixed: true, states: {open: false}, color: [0.55, 0.35, 0.2]}
  fridge:       {shape: cabinet, size: [0.75, 0.8, 1.6], levels: [0.06, 0.62, 1.2], properties: [container, surface, openable], fixed: true, states: {open: false}, words: [refrigerator, fridge], color: [0.85, 0.88, 0.9]}
  cupboard:     {shape: cabinet, size: [0.5, 1.0, 1.6], levels: [0.06, 0.55, 1.05], properties: [container, surface, openable], fixed: true, states: {open: false}, words: [cupboard, cabinet, closet], color: [0.6, 0.42, 0.25]}
  table_big:    {shape: table, size: [1.2, 1.8, 0.72], properties: [surface], fixed: true, words: [big table, large table, dining table], color: [0.7, 0.5, 0.3]}
  table_small:  {shape: table, size: [1.0, 1.5, 0.7], properties: [surface], fixed: true, words: [small table, side table], color: [0.72, 0.55, 0.35]}
  couch:        {shape: box, size: [1.0, 2.4, 0.9], properties: [surface], fixed: true, words: [couch, sofa], color: [0.3, 0.35, 0.55]}
  shelf:        {shape: shelf_unit, size: [0.4, 1.2, 1.1], levels: [0.4, 0.75], properties: [surface], fixed: true, words: [shelf, bookshelf], color: [0.5, 0.35, 0.2]}
  dumpster:     {shape: open_box, size: [0.9, 1.3, 0.65], properties: [container], fixed: true, words: [dumpster, bin, trash can, garbage bin], color: [0.2, 0.45, 0.25]}
  light_switch: {shape: switch, size: [0.02, 0.08, 0.12], properties: [switchable], fixed: true, states: {switched_on: true}, words: [light, lights, light switch, switch, lamp], color: [0.95, 0.95, 0.95]}
  big_tray:     {shape: tray, size: [0.6, 0.6, 0.14], properties: [surface, movable], tool: true, words: [big tray, large tray], color: [0.8, 0.8, 0.8]}
  tray:         {shape: tray, size: [0.49, 0.38, 0.04], properties: [surface, movable], tool: true, color: [0.75, 0.6, 0.45]}
  tray_2:       {shape: tray, size: [0.49, 0.38, 0.04], properties: [surface, movable], tool: true, words: [second tray, other tray], color: [0.75, 0.6, 0.45]}
  book:         {shape: box, size: [0.22, 0.25, 0.04], properties: [surface, movable], tool: true, color: [0.6, 0.1, 0.1]}
  box:          {shape: open_box, size: [0.5, 0.5, 0.5], levels: [0.02], properties: [container, movable, pushable], tool: true, words: [box, carton box, crate], color: [0.7, 0.55, 0.35]}
  chair:        {shape: box, size: [0.7, 0.7, 0.45], properties: [surface, movable, climbable], tool: true, color: [0.45, 0.3, 0.2], display_height: 1.1}
  # stool: DOMAIN_FACTS has 0.27 x 0.27 x 0.4 m; grown to a 0.72 x 0.72 m step platform so that its top
  # holds the robot's base (the wheels touch 0.52 m apart along it and 0.67 m across: tamp.stance)
  stool:        {shape: box, size: [0.72, 0.72, 0.4], properties: [surface, movable, climbable], tool: true, words: [stool, step], color: [0.4, 0.25, 0.15]}
  stick:        {shape: stick, size: [1.0, 0.03, 0.03], properties: [movable, reach_extender], tool: true, words: [stick, pole, rod], color: [0.5, 0.35, 0.2]}
  glue:         {shape: cylinder, size: [0.05, 0.05, 0.15], properties: [movable, applicable], tool: true, words: [glue, glue stick], color: [0.9, 0.9, 0.3]}
  tape:         {shape: cylinder, size: [0.1, 0.1, 0.05], properties: [movable, applicable], tool: true, words: [tape, sticky tape], color: [0.8, 0.8, 0.75]}
  mop:          {shape: stick, size: [0.06, 0.06, 1.7], properties: [movable, cleaner], tool: true, color: [0.3, 0.5, 0.8]}
  sponge:       {shape: box, size: [0.12, 0.08, 0.05], properties: [movable, cleaner], tool: true, color: [0.95, 0.85, 0.2]}
  vacuum:       {shape: cylinder, size: [0.3, 0.3, 0.35], properties: [movable, cleaner], tool: true, words: [vacuum, vacuum cleaner, hoover], color: [0.6, 0.1, 0.6]}
  cube_red:     {shape: box, size: [0.075, 0.075, 0.075], properties: [movable], class: cube, words: [red cube], color: [0.85, 0.1, 0.1]}
  cube_green:   {shape: box, size: [0.075, 0.075, 0.075], properties: [movable], class: cube, words: [green cube], color: [0.1, 0.7, 0.2]}
  cube_grey:    {shape: box, size: [0.075, 0.075, 0.075], properties: [movable], class: cube, words: [grey cube, gray cube], color: [0.5, 0.5, 0.5]}
  bottle_blue:  {shape: cylinder, size: [0.1, 0.1, 0.3], properties: [movable], class: bottle, words: [blue bottle], color: [0.1, 0.3, 0.9]}
  bottle_red:   {shape: cylinder, size: [0.1, 0.1, 0.3], properties: [movable], class: bottle, words: [red bottle], color: [0.8, 0.15, 0.15]}
  bottle_grey:  {shape: cylinder, size: [0.1, 0.1, 0.3], properties: [movable], class: bottle, words: [grey bottle, gray bottle], color: [0.55, 0.55, 0.55]}
  apple:        {shape: sphere, size: [0.09, 0.09, 0.09], properties: [movable], class: fruit, color: [0.8, 0.1, 0.1]}
  orange:       {shape: sphere, size: [0.09, 0.09, 0.09], properties: [movable], class: fruit, color: [1.0, 0.55, 0.0]}
  banana:       {shape: box, size: [0.18, 0.05, 0.05], properties: [movable], class: fruit, color: [1.0, 0.9, 0.2]}
  milk:         {shape: box, size: [0.1, 0.1, 0.3], properties: [movable], words: [milk, milk carton, carton of milk], color: [0.97, 0.97, 0.97]}
  paper:        {shape: box, size: [0.37, 0.51, 0.02], properties: [movable, surface, stickable], words: [paper, sheet of paper, poster], color: [0.98, 0.98, 0.95]}
  paper_2:      {shape: box, size: [0.37, 0.51, 0.02], properties: [movable, surface, stickable], words: [second paper, other paper], color: [0.95, 0.95, 0.98]}
  dirt:         {shape: patch, size: [1.0, 1.0, 0.005], properties: [cleanable], states: {dirty: true}, words: [dirt, mess, dust], color: [0.35, 0.25, 0.15]}

# Furniture placement, identical in every home scene.
layout:
  wall_north:   {at: [3.5, 10.05], yaw: 0}
  wall_south:   {at: [3.5, -0.05], yaw: 0}
  wall_east:    {at: [7.05, 5.0], yaw: 90}
  wall_west:    {at: [-0.05, 5.0], yaw: 90}
  door:         {at: [6.0, 10.05], yaw: 0}
  fridge:       {at: [0.4, 8.6], yaw: 0}
  cupboard:     {at: [0.28, 6.6], yaw: 0}
  shelf:        {at: [0.22, 4.4], yaw: 0}
  table_big:    {at: [6.38, 5.2], yaw: 0}
  table_small:  {at: [3.6, 1.0], yaw: 90}
  couch:        {at: [3.8, 9.45], yaw: 90}
  dumpster:     {at: [6.0, 11.5], yaw: 90}
  light_switch: {at: [2.2, 9.99], yaw: -90, height: 1.2}

# The 8 goals of the domain (paper). Constraint syntax: see tamp/goals.py.
goals:
  milk_in_fridge:
    text: Put the milk carton inside the fridge
    constraints: ["in(milk, fridge)", "not open(fridge)"]
  fruits_in_cupboard:
    text: Put all the fruits inside the cupboard
    constraints: ["forall fruit: in(*, cupboard)"]
  clean_dirt:
    text: Clean the dirt
    constraints: ["not dirty(dirt)"]
  stick_paper:
    text: Stick the paper to the wall
    constraints: ["stuck(paper, ?wall)"]
  cubes_in_box:
    text: Put all the cubes in the box and push the box close to the cupboard
    constraints: ["forall cube: in(*, box)", "near(box, cupboard)"]
  bottles_in_dumpster:
    text: Put all the bottles in the dumpster
    constraints: ["forall bottle: in(*, dumpster)"]
  weight_on_paper:
    text: Prevent the paper from flying away
    constraints: ["on(?, paper)"]
  light_off:
    text: Switch off the light
    constraints: ["not switched_on(light_switch)"]
