# Factory domain: the object catalogue (single source of truth for names) and
# the fixed layout shared by all 10 factory scenes. Conventions as in
# tamp/data/home/domain.yaml. The upper level is the top of `upper_floor`.
domain: factory
room: {size: [12.0, 10.0]}
robot_start: {at: [4.0, 5.0], yaw: 0}
classes:
  crate: [crate_green, crate_red, crate_peach]
  part: [part_1, part_2, part_3]
  tool: [screwdriver, drill, welder]
  wall: [wall_north, wall_south, wall_east, wall_west]

objects:
  floor:            {shape: floor, size: [12.0, 10.0, 0.0], properties: [surface], fixed: true, color: [0.6, 0.6, 0.62]}
  upper_floor:      {shape: box, size: [3.5, 10.0, 1.0], properties: [surface, level], fixed: true, words: [upper level, upper floor, mezzanine, upstairs], color: [0.55, 0.55, 0.6]}
  wall_north:       {shape: wall, size: [12.0, 0.1, 3.5], properties: [wall], fixed: true, words: [wall], color: [0.85, 0.85, 0.82]}
  wall_south:       {shape: wall, size: [12.0, 0.1, 3.5], properties: [wall], fixed: true, words: [wall], color: [0.85, 0.85, 0.82]}
  wall_east:        {shape: wall, size: [10.0, 0.1, 3.5], properties: [wall], fixed: true, words: [wall], color: [0.85, 0.85, 0.82]}
  wall_west:        {shape: wall, size: [10.0, 0.1, 3.5], properties: [wall], fixed: true, words: [wall], color: [0.85, 0.85, 0.82]}
  lift:             {shape: lift, size: [1.6, 0.9, 0.1], properties: [surface, liftable], fixed: true, tool: true, states: {up: false}, lift_height: 1.0, words: [lift, elevator], color: [0.9, 0.7, 0.1]}
  # ramp: 1.0 m high, not DOMAIN_FACTS' 1.1 m (issue 20): the base follows the ramp's surface, and a
  # high end 10 cm above the 1.0 m upper level put the chassis 1.4 cm into that lip at the crest
  ramp:             {shape: ramp, size: [2.3, 2.3, 1.0], properties: [movable, pushable, ramp], tool: true, color: [0.5, 0.45, 0.4]}
  table:            {shape: table, size: [1.5, 1.0, 0.7], properties: [surface], fixed: true, color: [0.55, 0.4, 0.25]}
  worktable:        {shape: table, size: [1.0, 1.5, 0.7], properties: [surface], fixed: true, words: [worktable, work table, workbench, bench], color: [0.45, 0.32, 0.2]}
  long_shelf:       {shape: shelf_unit, size: [0.9, 0.9, 2.4], levels: [0.05, 0.8, 1.6], properties: [surface], fixed: true, words: [long shelf, tall shelf, shelf, rack], color: [0.35, 0.35, 0.4]}
  cupboard:         {shape: cabinet, size: [0.5, 1.0, 1.6], levels: [0.06, 0.55, 1.05], properties: [container, surface, openable], fixed: true, states: {open: false}, words: [cupboard, cabinet, locker], color: [0.4, 0.4, 0.45]}
  platform:         {shape: box, size: [1.4, 1.5, 0.3], properties: [surface], fixed: true, color: [0.2, 0.4, 0.7]}
  assembly_station: {shape: table, size: [1.2, 0.8, 0.8], properties: [surface, assembly], fixed: true, words: [assembly station, station, assembly table], color: [0.3, 0.3, 0.3]}
  generator:        {shape: box, size: [1.1, 0.7, 0.7], properties: [switchable, fuelable], fixed: true, states: {switched_on: false}, color: [0.8, 0.2, 0.1]}
  printer_3d:       {shape: box, size: [0.7, 0.7, 0.45], properties: [printer, surface], fixed: true, tool: true, words: [3d printer, 3-d printer, printer], color: [0.9, 0.9, 0.9]}
  crate_green:      {shape: box, size: [0.45, 0.6, 0.4], properties: [movable, surface, heavy], class: crate, words: [green crate], color: [0.2, 0.6, 0.2]}
  crate_red:        {shape: box, size: [0.45, 0.6, 0.4], properties: [movable, surface, heavy], class: crate, words: [red crate], color: [0.7, 0.15, 0.1]}
  crate_peach:      {shape: box, size: [0.45, 0.6, 0.4], properties: [movable, surface, heavy], class: crate, words: [peach crate], color: [1.0, 0.8, 0.65]}
  trolley:          {shape: box, size: [1.1, 0.9, 0.5], properties: [surface, movable, pushable, carrier], tool: true, words: [trolley, cart], color: [0.2, 0.2, 0.6]}
  ladder:           {shape: box, size: [0.7, 0.9, 1.5], properties: [movable, climbable], tool: true, climb_height: 1.5, color: [0.7, 0.7, 0.2]}
  # stool: DOMAIN_FACTS has 0.27 x 0.27 x 0.4 m; grown to a 0.72 x 0.72 m step platform so that its top
  # holds the robot's base (the wheels touch 0.52 m apart along it and 0.67 m across: tamp.stance)
  stool:            {shape: box, size: [0.72, 0.72, 0.4], properties: [surface, movable, climbable], tool: true, climb_height: 0.4, color: [0.4, 0.25, 0.15]}
  stick:            {shape: stick, size: [1.0, 0.03, 0.03], properties: [movable, reach_extender], tool: true, words: [stick, pole, rod], color: [0.5, 0.35, 0.2]}
  box:              {shape: open_box, size: [0.5, 0.5, 0.5], levels: [0.02], properties: [container, movable, pushable], tool: true, color: [0.7, 0.55, 0.35]}
  tray:             {shape: tray, size: [0.49, 0.38, 0.04], properties: [surface, movable], tool: true, color: [0.7, 0.7, 0.7]}
  toolbox:          {shape: open_box, size: [0.6, 0.5, 0.4], levels: [0.02], properties: [container, movable], tool: true, words: [toolbox, tool box, toolkit], color: [0.8, 0.1, 0.1]}
  glue:             {shape: cylinder, size: [0.05, 0.05, 0.15], properties: [movable, applicable], tool: true, color: [0.9, 0.9, 0.3]}
  tape:             {shape: cylinder, size: [0.1, 0.1, 0.05], properties: [movable, applicable], tool: true, color: [0.8, 0.8, 0.75]}
  mop:              {shape: stick, size: [0.06, 0.06, 1.7], properties: [movable, cleaner], tool: true, color: [0.3, 0.5, 0.8]}
  blow_dryer:       {shape: box, size: [0.25, 0.1, 0.2], properties: [movable, switchable, cleaner, not_oil], tool: true, states: {switched_on: false}, words: [blow dryer, dryer, hair dryer, blower], color: [0.9, 0.4, 0.7]}
  drill:            {shape: box, size: [0.25, 0.08, 0.22], properties: [movable, switchable, driller], tool: true, states: {switched_on: false}, class: tool, color: [0.1, 0.3, 0.8]}
  welder:           {shape: box, size: [0.3, 0.1, 0.2], properties: [movable, switchable, welder], tool: true, states: {switched_on: false}, class: tool, words: [welder, welding torch, welding machine], color: [0.2, 0.2, 0.2]}
  spray_paint:      {shape: cylinder, size: [0.07, 0.07, 0.2], properties: [movable, switchable, painter], tool: true, states: {switched_on: false}, words: [spray paint, paint, spray can, paint can], color: [0.1, 0.8, 0.3]}
  hammer:           {shape: box, size: [0.3, 0.1, 0.04], properties: [movable, printable, nail_driver], tool: true, color: [0.4, 0.2, 0.1]}
  screwdriver:      {shape: box, size: [0.2, 0.04, 0.04], properties: [movable, printable, screw_driver], tool: true, class: tool, color: [0.9, 0.5, 0.1]}
  brick:            {shape: box, size: [0.23, 0.11, 0.07], properties: [movable, nail_driver], tool: true, color: [0.7, 0.3, 0.2]}
  wood_cutter:      {shape: box, size: [0.3, 0.2, 0.15], properties: [movable, cutter], tool: true, words: [wood cutter, saw, cutter], color: [0.9, 0.8, 0.1]}
  gasoline:         {shape: cylinder, size: [0.2, 0.2, 0.3], properties: [movable, fuel], tool: true, words: [gasoline, gas, petrol, fuel can], color: [0.8, 0.0, 0.0]}
  coal:             {shape: box, size: [0.2, 0.2, 0.15], properties: [movable, fuel], tool: true, color: [0.1, 0.1, 0.1]}
  wood:             {shape: box, size: [0.4, 0.1, 0.1], properties: [movable, cuttable], words: [wood, log, plank], color: [0.6, 0.4, 0.2]}
  screw:            {shape: cylinder, size: [0.02, 0.02, 0.05], properties: [movable, printable, drivable, needs_hole], words: [screw], color: [0.7, 0.7, 0.7]}
  nail:             {shape: cylinder, size: [0.02, 0.02, 0.06], properties: [movable, printable, drivable], words: [nail], color: [0.6, 0.6, 0.6]}
  board:            {shape: box, size: [0.04, 1.0, 0.7], properties: [movable, stickable, drillable], words: [board, panel, sign], color: [0.8, 0.7, 0.5]}
  paper:            {shape: box, size: [0.37, 0.51, 0.02], properties: [movable, surface, stickable], words: [paper, sheet of paper, poster], color: [0.98, 0.98, 0.95]}
  part_1:           {shape: box, size: [0.1, 0.1, 0.1], properties: [movable, weldable, paintable], class: part, words: [first part], color: [0.6, 0.6, 0.7]}
  part_2:           {shape: box, size: [0.1, 0.1, 0.1], properties: [movable, weldable, paintable], class: part, words: [second part], color: [0.6, 0.6, 0.7]}
  part_3:           {shape: box, size: [0.1, 0.1, 0.1], properties: [movable, weldable, paintable], class: part, words: [third part], color: [0.6, 0.6, 0.7]}
  water:            {shape: patch, size: [1.0, 1.0, 0.005], properties: [cleanable], states: {dirty: true}, words: [water, spilled water, puddle], color: [0.4, 0.6, 0.95]}
  oil:              {shape: patch, size: [1.0, 1.0, 0.005], properties: [cleanable, oily], states: {dirty: true}, words: [oil, spilled oil, oil spill], color: [0.15, 0.12, 0.05]}

layout:
  upper_floor:      {at: [10.25, 5.0], yaw: 0}
  wall_north:       {at: [6.0, 10.05], yaw: 0}
  wall_south:       {at: [6.0, -0.05], yaw: 0}
  wall_east:        {at: [12.05, 5.0], yaw: 90}
  wall_west:        {at: [-0.05, 5.0], yaw: 90}
  lift:             {at: [7.7, 2.5], yaw: 0}
  table:            {at: [3.0, 0.6], yaw: 0}
  long_shelf:       {at: [0.5, 5.0], yaw: 0}
  cupboard:         {at: [0.28, 8.3], yaw: 0}
  assembly_station: {at: [5.5, 0.5], yaw: 0}
  worktable:        {at: [11.4, 8.5], yaw: 0, on: upper_floor}
  platform:         {at: [10.9, 5.0], yaw: 0, on: upper_floor}
  generator:        {at: [11.4, 2.0], yaw: 90, on: upper_floor}
  printer_3d:       {at: [11.5, 0.5], yaw: 0, on: upper_floor}

# The 8 goals of the domain (paper). Constraint syntax: see tamp/goals.py.
goals:
  crates_on_platform:
    text: Keep all crates on the platform
    constraints: ["forall crate: on(*, platform)"]
  stick_paper:
    text: Stick paper to the wall
    constraints: ["stuck(paper, ?wall)"]
  fix_board:
    text: Fix the board to the wall
    constraints: ["fixed(board, ?wall)"]
  generator_on:
    text: Turn on the generator
    constraints: ["fueled(generator)", "switched_on(generator)"]
  assemble_parts:
    text: Assemble and paint all parts
    constraints: ["forall part: welded(*)", "forall part: painted(*)"]
  tools_on_worktable:
    text: Keep all tools on the worktable
    constraints: ["forall tool: on(*, worktable)"]
  clean_water:
    text: Clean the spilled water
    constraints: ["not dirty(water)"]
  clean_oil:
    text: Clean the spilled oil
    constraints: ["not dirty(oil)"]
