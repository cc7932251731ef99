"""The robot's action schemas for both domains (paper, Table I), with nominal durations.

Each robot action comes in a few variants, one per configuration it can happen in
(an object on fixed furniture, on a floor level, on/in a carrier standing on
furniture or on a floor). Tool semantics come from these conditions plus the
geometric facts (g_*): nothing here names a goal or a height.

Where an object is, for the robot: on furniture -> the robot is at the furniture;
on a floor level -> at the object itself; on/in a carrier -> where the carrier is.
Things on or in a carrier stay on it when it moves (their facts do not change).
"""

from __future__ import annotations

from tamp.actions.schema import S, Schema

HAND = "hand"      # the tool argument of a geometric fact when the hand is empty
EMPTY = ("holding", "*")

# Fluent predicates introduced by the action model beyond tamp/state.py.
AGAINST = "against"      # against(board, wall): the board is held up against the wall
INSERTED = "inserted"    # inserted(screw|nail, board)
CONSUMED = "consumed"    # consumed(fuel): burnt in the generator
MOVED = "moved"          # moved(o): o, standing on a ramp's only spots, was moved out of its way
CLEARED = "cleared_for"  # cleared_for(b, o): b, standing where the robot must to grasp o, was moved away
STANDS_BY = "stands_by"  # stands_by(c, x): climbable c stands in front of x (climbed to reach x): in its door's
                         # swing, and where another climbable would be dropped by x
DROPS = frozenset({"drop", "drop_climbable"})   # the schemas that set a held thing down on the floor by x


def _moves() -> list[Schema]:
    drive = ("robot_at", "*")
    return [
        S("move_to", "move to", "x f", pre=[("robot_on", "?f")],
          static=[("place", "?x"), ("level_of", "?x", "?f"), ("inside", "?x")],
          neg=[("robot_at", "?x")], delete=[drive], add=[("robot_at", "?x")], duration=8),
        S("move_out", "move to", "x f d", pre=[("robot_on", "?f"), ("open", "?d")],
          static=[("place", "?x"), ("level_of", "?x", "?f"), ("outside", "?x"), ("door", "?d")],
          neg=[("robot_at", "?x")], delete=[drive], add=[("robot_at", "?x")], duration=8),
        S("move_to_object", "move to", "x f", pre=[("robot_on", "?f"), ("on", "?x", "?f")],
          static=[("floorlevel", "?f"), ("target_obj", "?x")],
          neg=[("robot_at", "?x")], delete=[drive], add=[("robot_at", "?x")], duration=8),
        S("move_to_lift", "move to", "x f", pre=[("robot_on", "?f")],
          static=[("liftable", "?x"), ("level_of", "?x", "?f")],
          neg=[("robot_at", "?x")], delete=[drive], add=[("robot_at", "?x")], duration=8),
        # to the lift's gate on the upper level (to call it, or to drive onto it when raised)
        S("move_to_lift_gate", "move to", "x u", pre=[("robot_on", "?u")],
          static=[("liftable", "?x"), ("upper_of", "?x", "?u")],
          neg=[("robot_at", "?x")], delete=[drive], add=[("robot_at", "?x")], duration=8),
        S("move_to_ramp_top", "move to", "r u", pre=[("robot_on", "?u"), ("near", "?r", "?u")],
          static=[("ramp", "?r"), ("upperlevel", "?u")],
          neg=[("robot_at", "?r")], delete=[drive], add=[("robot_at", "?r")], duration=6),
    ]


def _picks() -> list[Schema]:
    out = []
    take = dict(neg=[EMPTY], add=[("holding", "?o")], duration=2, pose=("pick", "?o"))
    STOOD_ON = (STANDS_BY, "?o", "*")   # a climbable blocking a door's swing is set aside first (clear_swing)
    # from fixed furniture (top, or inside an open cabinet / an open-top container)
    out.append(S("pick_from", "pick", "o s l", pre=[("robot_at", "?s"), ("robot_on", "?l"), ("on", "?o", "?s")],
                 static=[("furniture", "?s"), ("light", "?o"), ("holdable", "?o"), ("g_reach_on", "?o", "?s", "?l", HAND)],
                 delete=[("on", "?o", "?s")], **take))
    out.append(S("pick_heavy_from", "pick", "o s l", pre=[("robot_at", "?s"), ("robot_on", "?l"), ("on", "?o", "?s")],
                 static=[("furniture", "?s"), ("heavy", "?o"), ("holdable", "?o"),
                         ("g_reach_on", "?o", "?s", "?l", HAND)],
                 delete=[("on", "?o", "?s")], **{**take, "neg": [EMPTY, ("on", "*", "?o")]}))
    out.append(S("pick_from_inside", "pick", "o s l",
                 pre=[("robot_at", "?s"), ("robot_on", "?l"), ("in", "?o", "?s"), ("open", "?s")],
                 static=[("lidded", "?s"), ("light", "?o"), ("holdable", "?o"), ("g_reach_in", "?o", "?s", "?l", HAND)],
                 delete=[("in", "?o", "?s")], **take))
    out.append(S("pick_from_bin", "pick", "o s l", pre=[("robot_at", "?s"), ("robot_on", "?l"), ("in", "?o", "?s")],
                 static=[("open_container", "?s"), ("light", "?o"), ("holdable", "?o"),
                         ("g_reach_in", "?o", "?s", "?l", HAND)],
                 delete=[("in", "?o", "?s")], **take))
    # from a floor level: the robot is at the object
    out.append(S("pick_up", "pick", "o f", pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f")],
                 static=[("floorlevel", "?f"), ("holdable", "?o"), ("light", "?o")],
                 delete=[("on", "?o", "?f"), ("near", "?o", "*"), ("near", "*", "?o")], **{**take, "neg": [EMPTY, STOOD_ON]}))
    out.append(S("pick_up_heavy", "pick", "o f", pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f")],
                 static=[("floorlevel", "?f"), ("holdable", "?o"), ("heavy", "?o")],
                 delete=[("on", "?o", "?f"), ("near", "?o", "*"), ("near", "*", "?o")],
                 **{**take, "neg": [EMPTY, ("on", "*", "?o"), STOOD_ON]}))
    # from a floor level once `b`, the only thing in the way of every grasp, was moved away (push_aside)
    out.append(S("pick_up_cleared", "pick", "o f b",
                 pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f"), (CLEARED, "?b", "?o")],
                 static=[("floorlevel", "?f"), ("holdable", "?o"), ("light", "?o"), ("may_block", "?b", "?o"),
                         ("g_grasp_clear", "?o", "?f", "?b")],
                 delete=[("on", "?o", "?f"), ("near", "?o", "*"), ("near", "*", "?o")], **{**take, "neg": [EMPTY, STOOD_ON]}))
    # from a carrier on furniture, and from a carrier on a floor level
    for rel, cls in (("on", "surface_carrier"), ("in", "container_carrier")):
        sfx = "" if rel == "on" else "_inside"
        out.append(S(f"pick_from_carrier{sfx}", "pick", "o c s l",
                     pre=[("robot_at", "?s"), ("robot_on", "?l"), (rel, "?o", "?c"), ("on", "?c", "?s")],
                     static=[("furniture", "?s"), (cls, "?c"), ("light", "?o"), ("holdable", "?o"),
                             ("g_reach_c", "?o", "?c", "?s", "?l", HAND)],
                     delete=[(rel, "?o", "?c")], **take))
        out.append(S(f"pick_from_carrier{sfx}_on_floor", "pick", "o c f",
                     pre=[("robot_at", "?c"), ("robot_on", "?f"), (rel, "?o", "?c"), ("on", "?c", "?f")],
                     static=[("floorlevel", "?f"), (cls, "?c"), ("light", "?o"), ("holdable", "?o"),
                             ("g_reach_c", "?o", "?c", "?f", "?f", HAND)],
                     delete=[(rel, "?o", "?c")], **take))
    # heavy things stacked on heavy things (crates): one at a time, the top one first
    out.append(S("pick_heavy_from_stack", "pick", "o c f",
                 pre=[("robot_at", "?c"), ("robot_on", "?f"), ("on", "?o", "?c"), ("on", "?c", "?f")],
                 static=[("floorlevel", "?f"), ("surface_carrier", "?c"), ("heavy", "?o"), ("holdable", "?o"),
                         ("g_reach_c", "?o", "?c", "?f", "?f", HAND)],
                 delete=[("on", "?o", "?c")], **{**take, "neg": [EMPTY, ("on", "*", "?o")]}))
    out.append(S("pick_heavy_from_stack3", "pick", "o c b f",
                 pre=[("robot_at", "?b"), ("robot_on", "?f"), ("on", "?o", "?c"), ("on", "?c", "?b"), ("on", "?b", "?f")],
                 static=[("floorlevel", "?f"), ("heavy", "?c"), ("heavy", "?o"), ("holdable", "?o"),
                         ("g_reach_c2", "?o", "?c", "?b", "?f")],
                 delete=[("on", "?o", "?c")], **{**take, "neg": [EMPTY, ("on", "*", "?o")]}))
    return out


def _places() -> list[Schema]:
    out = []
    put = dict(delete=[("holding", "?o")], duration=2)
    out.append(S("place_on", "place on", "o s l", pre=[("holding", "?o"), ("robot_at", "?s"), ("robot_on", "?l")],
                 static=[("furniture", "?s"), ("g_place_on", "?o", "?s", "?l")],
                 add=[("on", "?o", "?s")], pose=("place", "?o", "on", "?s"), **put))
    out.append(S("place_inside", "place inside", "o s l",
                 pre=[("holding", "?o"), ("robot_at", "?s"), ("robot_on", "?l"), ("open", "?s")],
                 static=[("lidded", "?s"), ("g_place_in", "?o", "?s", "?l")],
                 add=[("in", "?o", "?s")], pose=("place", "?o", "in", "?s"), **{**put, "duration": 2.5}))
    out.append(S("place_in_bin", "place inside", "o s l", pre=[("holding", "?o"), ("robot_at", "?s"), ("robot_on", "?l")],
                 static=[("open_container", "?s"), ("g_place_in", "?o", "?s", "?l")],
                 add=[("in", "?o", "?s")], pose=("place", "?o", "in", "?s"), **put))
    for rel, cls in (("on", "surface_carrier"), ("in", "container_carrier")):
        sfx = "on_carrier" if rel == "on" else "in_carrier"
        verb = "place on" if rel == "on" else "place inside"
        out.append(S(f"place_{sfx}", verb, "o c s l",
                     pre=[("holding", "?o"), ("robot_at", "?s"), ("robot_on", "?l"), ("on", "?c", "?s")],
                     static=[("furniture", "?s"), (cls, "?c"), ("light", "?o"), ("g_place_c", "?o", "?c", "?s", "?l")],
                     add=[(rel, "?o", "?c")], pose=("place", "?o", rel, "?c"), **put))
        out.append(S(f"place_{sfx}_on_floor", verb, "o c f",
                     pre=[("holding", "?o"), ("robot_at", "?c"), ("robot_on", "?f"), ("on", "?c", "?f")],
                     static=[("floorlevel", "?f"), (cls, "?c"), ("light", "?o"), ("g_place_c", "?o", "?c", "?f", "?f")],
                     add=[(rel, "?o", "?c")], pose=("place", "?o", rel, "?c"), **put))
    # a heavy object onto a movable support (a crate, the trolley): only onto a bare one
    out.append(S("place_heavy_on_carrier", "place on", "o c f",
                 pre=[("holding", "?o"), ("robot_at", "?c"), ("robot_on", "?f"), ("on", "?c", "?f")],
                 static=[("floorlevel", "?f"), ("surface_carrier", "?c"), ("heavy", "?o"),
                         ("g_place_c", "?o", "?c", "?f", "?f")],
                 neg=[("on", "*", "?c")], add=[("on", "?o", "?c")], pose=("place", "?o", "on", "?c"), **put))
    drop = dict(pre=[("holding", "?o"), ("robot_at", "?x"), ("robot_on", "?f")],
                add=[("on", "?o", "?f"), ("near", "?o", "?x"), ("near", "?x", "?o")], delete=[("holding", "?o")],
                duration=1.5, pose=("drop", "?o", "on", "?f", "?x"))
    out.append(S("drop", "drop", "o x f", static=[("floorlevel", "?f"), ("drop_spot", "?x"), ("non_climbable", "?o")],
                 **drop))
    # a climbable, not in front of x while another climbable stood on to reach x stands there: the
    # ladder fetched for the upper board finds the front of the long shelf taken by the stool until
    # clear_swing moves it
    out.append(S("drop_climbable", "drop", "o x f", static=[("floorlevel", "?f"), ("drop_spot", "?x"),
                                                            ("climbable", "?o")],
                 neg=[(STANDS_BY, "*", "?x")], **drop))
    return out


def _body() -> list[Schema]:
    out = []
    # push a movable thing standing on a floor level next to something else
    push = dict(neg=[EMPTY, ("robot_at", "?y"), ("near", "?o", "?y")],
                delete=[("near", "?o", "*"), ("near", "*", "?o")], add=[("near", "?o", "?y"), ("near", "?y", "?o")],
                duration=5, pose=("drop", "?o", "on", "?f", "?y"))
    out.append(S("push_to", "push", "o y f", pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f")],
                 static=[("pushable", "?o"), ("place", "?y"), ("level_of", "?y", "?f"), ("inside", "?y")], **push))
    out.append(S("push_to_object", "push", "o y f",
                 pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f"), ("on", "?y", "?f")],
                 static=[("pushable", "?o"), ("target_obj", "?y")], **push))
    # the ramp: pushed against the upper level, then driven up and down; where every spot along the
    # level is taken as the scene stands, at one that is free once `b` standing there is moved aside
    # (taken and set down on the floor off that spot: only for such a `b`, so that no other pick or
    # push tells states apart by what was moved)
    out.append(S("move_aside", "push", "o r f u",
                 pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f"), ("on", "?r", "?f")],
                 static=[("lowerlevel", "?f"), ("upperlevel", "?u"), ("ramp", "?r"), ("movable", "?o"),
                         ("g_ramp_clear", "?r", "?u", "?o")],
                 neg=[EMPTY, (MOVED, "?o")], delete=[("near", "?o", "*"), ("near", "*", "?o")], add=[(MOVED, "?o")],
                 duration=5, pose=("drop", "?o", "on", "?f")))
    # a thing standing where the robot must stand to grasp `o` off the floor (a trolley too wide to
    # hold is pushed like any cart): taken and set down off that stand, for the pick_up_cleared after
    out.append(S("push_aside", "push", "b o f",
                 pre=[("robot_at", "?b"), ("robot_on", "?f"), ("on", "?b", "?f"), ("on", "?o", "?f")],
                 static=[("floorlevel", "?f"), ("may_block", "?b", "?o"), ("g_grasp_clear", "?o", "?f", "?b")],
                 neg=[EMPTY, (CLEARED, "?b", "?o")], delete=[("near", "?b", "*"), ("near", "*", "?b")],
                 add=[(CLEARED, "?b", "?o")], duration=5, pose=("drop", "?b", "on", "?f")))
    ramp = dict(neg=[EMPTY, ("near", "?r", "?u")], delete=[("near", "?r", "*"), ("near", "*", "?r")],
                add=[("near", "?r", "?u"), ("near", "?u", "?r")], duration=8, pose=("ramp", "?r", "on", "?f", "?u"))
    out.append(S("place_ramp", "place ramp", "r f u", pre=[("robot_at", "?r"), ("robot_on", "?f"), ("on", "?r", "?f")],
                 static=[("ramp", "?r"), ("lowerlevel", "?f"), ("upperlevel", "?u"), ("g_ramp", "?r", "?u")], **ramp))
    out.append(S("place_ramp_clear", "place ramp", "r f u b",
                 pre=[("robot_at", "?r"), ("robot_on", "?f"), ("on", "?r", "?f"), (MOVED, "?b")],
                 static=[("ramp", "?r"), ("lowerlevel", "?f"), ("upperlevel", "?u"), ("movable", "?b"),
                         ("g_ramp_clear", "?r", "?u", "?b")], **ramp))
    for sfx, extra_pre, extra_static, extra_neg in (("", [], [], [EMPTY]),
                                                    ("_holding", [("holding", "?o")], [("light", "?o")], [])):
        ps = " o" if sfx else ""
        out.append(S(f"drive_up{sfx}", "drive up", "r f u" + ps,
                     pre=[("robot_at", "?r"), ("robot_on", "?f"), ("on", "?r", "?f"), ("near", "?r", "?u")] + extra_pre,
                     static=[("ramp", "?r"), ("lowerlevel", "?f"), ("upperlevel", "?u")] + extra_static,
                     neg=extra_neg, delete=[("robot_on", "?f")], add=[("robot_on", "?u")], duration=5))
        out.append(S(f"drive_down{sfx}", "drive down", "r f u" + ps,
                     pre=[("robot_at", "?r"), ("robot_on", "?u"), ("on", "?r", "?f"), ("near", "?r", "?u")] + extra_pre,
                     static=[("ramp", "?r"), ("lowerlevel", "?f"), ("upperlevel", "?u")] + extra_static,
                     neg=extra_neg, delete=[("robot_on", "?u")], add=[("robot_on", "?f")], duration=5))
    out.append(S("push_up_ramp", "push up", "o r f u",
                 pre=[("robot_at", "?o"), ("robot_on", "?f"), ("on", "?o", "?f"), ("near", "?o", "?r"),
                      ("near", "?r", "?u"), ("on", "?r", "?f")],
                 static=[("cart", "?o"), ("ramp", "?r"), ("lowerlevel", "?f"), ("upperlevel", "?u")], neg=[EMPTY],
                 delete=[("on", "?o", "?f"), ("near", "?o", "*"), ("near", "*", "?o"), ("robot_on", "?f")],
                 add=[("on", "?o", "?u"), ("robot_on", "?u")], duration=8, pose=("drop", "?o", "on", "?u", "?r")))
    # the lift
    out.append(S("lift_up", "lift up", "x", pre=[("robot_at", "?x")], static=[("liftable", "?x")],
                 neg=[("up", "?x")], add=[("up", "?x")], duration=6))
    out.append(S("lift_down", "lift down", "x", pre=[("robot_at", "?x"), ("up", "?x")], static=[("liftable", "?x")],
                 delete=[("up", "?x")], duration=6))
    out.append(S("board_lift", "drive onto", "x f", pre=[("robot_at", "?x"), ("robot_on", "?f")],
                 static=[("liftable", "?x"), ("level_of", "?x", "?f")], neg=[("up", "?x")],
                 delete=[("robot_on", "?f")], add=[("robot_on", "?x")], duration=3))
    out.append(S("board_raised_lift", "drive onto", "x u", pre=[("robot_at", "?x"), ("robot_on", "?u"), ("up", "?x")],
                 static=[("liftable", "?x"), ("upper_of", "?x", "?u")],
                 delete=[("robot_on", "?u")], add=[("robot_on", "?x")], duration=3))
    out.append(S("leave_lift", "drive off", "x f", pre=[("robot_at", "?x"), ("robot_on", "?x")],
                 static=[("liftable", "?x"), ("level_of", "?x", "?f")], neg=[("up", "?x")],
                 delete=[("robot_on", "?x")], add=[("robot_on", "?f")], duration=3))
    out.append(S("leave_raised_lift", "drive off", "x u", pre=[("robot_at", "?x"), ("robot_on", "?x"), ("up", "?x")],
                 static=[("liftable", "?x"), ("upper_of", "?x", "?u")],
                 delete=[("robot_on", "?x")], add=[("robot_on", "?u")], duration=3))
    # climbing: the robot stands on the top of a climbable set down by where it is. That spot is in
    # front of x, where x's door would swing: standing by x (STANDS_BY), it blocks x's door and
    # stays put until clear_swing sets it aside
    climb = dict(delete=[("robot_on", "?f")], add=[("robot_on", "?c"), (STANDS_BY, "?c", "?x")],
                 duration=3)
    # (with or without something in the hand: the milk comes down from the fridge top in it)
    out.append(S("climb_up", "climb up", "c x f",
                 pre=[("robot_at", "?x"), ("robot_on", "?f"), ("on", "?c", "?f"), ("near", "?c", "?x")],
                 static=[("climbable", "?c"), ("floorlevel", "?f")], **climb))
    out.append(S("climb_down", "climb down", "c f", pre=[("robot_on", "?c"), ("on", "?c", "?f")],
                 static=[("climbable", "?c"), ("floorlevel", "?f")],
                 delete=[("robot_on", "?c")], add=[("robot_on", "?f")], duration=3))
    # the climbable the robot stood on to reach x, set aside on the floor off the swing of x's door
    # (the robot is back down, by x): until then x cannot open or close, no other climbable is dropped
    # by x, nor can the climbable be picked up (its stand by x is what blocks the door)
    out.append(S("clear_swing", "move aside", "c x f",
                 pre=[("robot_at", "?x"), ("robot_on", "?f"), ("on", "?c", "?f"), (STANDS_BY, "?c", "?x")],
                 static=[("climbable", "?c"), ("floorlevel", "?f")], neg=[EMPTY],
                 delete=[(STANDS_BY, "?c", "?x"), ("near", "?c", "*"), ("near", "*", "?c")],
                 duration=5, pose=("drop", "?c", "on", "?f")))
    # the stick fetches: it pulls a thing off far furniture onto the floor in front of it
    out.append(S("pull_with", "fetch with", "o s l t f",
                 pre=[("holding", "?t"), ("robot_at", "?s"), ("robot_on", "?l"), ("on", "?o", "?s")],
                 static=[("reach_extender", "?t"), ("furniture", "?s"), ("light", "?o"), ("level_of", "?s", "?f"),
                         ("g_reach_on", "?o", "?s", "?l", "?t")],
                 delete=[("on", "?o", "?s")], add=[("on", "?o", "?f"), ("near", "?o", "?s"), ("near", "?s", "?o")],
                 duration=3, pose=("drop", "?o", "on", "?f", "?s")))
    return out


def _devices() -> list[Schema]:
    out = []
    for verb, name, neg, add, delete in (("open", "open", [("open", "?x")], [("open", "?x")], []),
                                         ("close", "close", [], [], [("open", "?x")])):
        out.append(S(name, verb, "x f", pre=[("robot_at", "?x"), ("robot_on", "?f")] + ([("open", "?x")] if not neg else []),
                     static=[("openable", "?x"), ("level_of", "?x", "?f")], neg=[EMPTY, (STANDS_BY, "*", "?x")] + neg,
                     add=add, delete=delete, duration=2))
    for how, hpre, hneg, tool in (("", [], [EMPTY], HAND), ("_with", [("holding", "?t")], [], "?t")):
        tp = " t" if how else ""
        tstat = [("reach_extender", "?t")] if how else []
        out.append(S(f"switch_off{how}", "switch off", "x l" + tp,
                     pre=[("robot_at", "?x"), ("robot_on", "?l"), ("switched_on", "?x")] + hpre,
                     static=[("wall_switch", "?x")] + tstat + [("g_press", "?x", "?l", tool)],
                     neg=hneg, delete=[("switched_on", "?x")], duration=1))
        out.append(S(f"switch_on{how}", "switch on", "x l" + tp, pre=[("robot_at", "?x"), ("robot_on", "?l")] + hpre,
                     static=[("wall_switch", "?x")] + tstat + [("g_press", "?x", "?l", tool)],
                     neg=hneg + [("switched_on", "?x")], add=[("switched_on", "?x")], duration=1))
    out.append(S("switch_on_engine", "switch on", "x l", pre=[("robot_at", "?x"), ("robot_on", "?l"), ("fueled", "?x")],
                 static=[("fuelable", "?x"), ("g_press", "?x", "?l", HAND)], neg=[EMPTY, ("switched_on", "?x")],
                 add=[("switched_on", "?x")], duration=2))
    out.append(S("switch_off_engine", "switch off", "x l",
                 pre=[("robot_at", "?x"), ("robot_on", "?l"), ("switched_on", "?x")],
                 static=[("fuelable", "?x"), ("g_press", "?x", "?l", HAND)], neg=[EMPTY],
                 delete=[("switched_on", "?x")], duration=2))
    # working on a target with a held tool: on furniture, or on a floor level
    def on_target(name, verb, params, tool_static, pre_extra, neg_extra, add, duration, target="?o"):
        res = []
        res.append(S(f"{name}", verb, f"{params} s l",
                     pre=[("holding", "?t"), ("robot_at", "?s"), ("robot_on", "?l"), ("on", target, "?s")] + pre_extra,
                     static=[("furniture", "?s")] + tool_static + [("g_reach_on", target, "?s", "?l", "?t")],
                     neg=neg_extra, add=add, duration=duration))
        res.append(S(f"{name}_on_floor", verb, f"{params} f",
                     pre=[("holding", "?t"), ("robot_at", target), ("robot_on", "?f"), ("on", target, "?f")] + pre_extra,
                     static=[("floorlevel", "?f")] + tool_static, neg=neg_extra, add=add, duration=duration))
        return res
    out += [S(s.name, s.verb, " ".join(p[1:] for p in s.params), s.pre, s.static, s.neg, s.add,
              [("dirty", "?o")], s.duration) for s in
            on_target("clean", "clean", "o t", [("cleans", "?t", "?o")], [("dirty", "?o")], [], [], 8)]
    out += on_target("apply", "apply", "o t", [("applicable", "?t"), ("stickable", "?o")], [], [("sticky", "?o")],
                     [("sticky", "?o")], 3)
    out += on_target("cut", "cut", "o t", [("cutter", "?t"), ("cuttable", "?o")], [], [("cut", "?o")], [("cut", "?o")], 5)
    out.append(S("stick", "stick", "o w l", pre=[("holding", "?o"), ("sticky", "?o"), ("robot_at", "?w"), ("robot_on", "?l")],
                 static=[("wall", "?w"), ("g_stick", "?o", "?w", "?l")], add=[("stuck", "?o", "?w")],
                 delete=[("holding", "?o")], duration=3, pose=("wall", "?o", "on", "?w")))
    # fixing a board: hold it against the wall, drill, insert a screw (or a nail), drive it
    out.append(S("hold_against", "place against", "b w l", pre=[("holding", "?b"), ("robot_at", "?w"), ("robot_on", "?l")],
                 static=[("board", "?b"), ("wall", "?w"), ("g_stick", "?b", "?w", "?l")], add=[("against", "?b", "?w")],
                 delete=[("holding", "?b")], duration=4, pose=("wall", "?b", "on", "?w")))
    out.append(S("drill", "drill", "b w t", pre=[("holding", "?t"), ("robot_at", "?w"), ("against", "?b", "?w")],
                 static=[("driller", "?t")], neg=[("drilled", "?b")], add=[("drilled", "?b")], duration=5))
    out.append(S("insert_screw", "insert", "x b w",
                 pre=[("holding", "?x"), ("robot_at", "?w"), ("against", "?b", "?w"), ("drilled", "?b")],
                 static=[("needs_hole", "?x")], add=[("inserted", "?x", "?b")], delete=[("holding", "?x")], duration=3))
    out.append(S("insert_nail", "insert", "x b w", pre=[("holding", "?x"), ("robot_at", "?w"), ("against", "?b", "?w")],
                 static=[("nail", "?x")], add=[("inserted", "?x", "?b")], delete=[("holding", "?x")], duration=3))
    out.append(S("drive", "drive", "x b w t",
                 pre=[("holding", "?t"), ("robot_at", "?w"), ("against", "?b", "?w"), ("inserted", "?x", "?b")],
                 static=[("drives", "?t", "?x")], neg=[("driven", "?x", "?b")],
                 add=[("driven", "?x", "?b"), ("fixed", "?b", "?w")], duration=4))
    # the assembly station: weld, then paint, each part with the tool held
    for name, verb, tool, pre_extra, fact, dur in (("weld", "weld", "welder", [], "welded", 6),
                                                   ("paint", "paint", "painter", [("welded", "?o")], "painted", 5)):
        out.append(S(name, verb, "o s l t",
                     pre=[("holding", "?t"), ("robot_at", "?s"), ("robot_on", "?l"), ("on", "?o", "?s")] + pre_extra,
                     static=[(tool, "?t"), ("assembly", "?s"), (f"{fact[:-2]}able" if fact == "welded" else "paintable", "?o"),
                             ("g_reach_on", "?o", "?s", "?l", "?t")],
                     neg=[(fact, "?o")], add=[(fact, "?o")], duration=dur))
    # the generator burns gasoline, coal, or cut wood
    out.append(S("fuel", "fuel", "g x", pre=[("holding", "?x"), ("robot_at", "?g")],
                 static=[("fuelable", "?g"), ("fuel", "?x")], neg=[("fueled", "?g")],
                 add=[("fueled", "?g"), ("consumed", "?x")], delete=[("holding", "?x")], duration=4))
    out.append(S("fuel_wood", "fuel", "g x", pre=[("holding", "?x"), ("robot_at", "?g"), ("cut", "?x")],
                 static=[("fuelable", "?g"), ("cuttable", "?x")], neg=[("fueled", "?g")],
                 add=[("fueled", "?g"), ("consumed", "?x")], delete=[("holding", "?x")], duration=4))
    # the 3-D printer makes a missing screw, nail, screwdriver or hammer
    out.append(S("print", "3-D print", "x p f", pre=[("robot_at", "?p"), ("robot_on", "?f"), ("absent", "?x")],
                 static=[("printer", "?p"), ("printable", "?x"), ("level_of", "?p", "?f")], neg=[EMPTY],
                 add=[("on", "?x", "?p")], delete=[("absent", "?x")], duration=20, pose=("place", "?x", "on", "?p")))
    return out


SCHEMAS: tuple[Schema, ...] = tuple(_moves() + _picks() + _places() + _body() + _devices())
BY_NAME: dict[str, Schema] = {s.name: s for s in SCHEMAS}
_REGISTERED: list[Schema] = []   # schemas added by register_schema, in order


def register_schema(schema: Schema) -> Schema:
    """Add a schema outside this module (an extension's, a test's): it is grounded by every
    ActionModel built from then on, and plans naming it are checked and refined. Refuses a name taken."""
    if schema.name in BY_NAME:
        raise ValueError(f"schema {schema.name} exists already")
    BY_NAME[schema.name] = schema
    _REGISTERED.append(schema)
    return schema


def unregister_schema(name: str) -> None:
    """Undo register_schema (a test's own schema, once it is done); the built-in schemas stay."""
    schema = BY_NAME[name]
    if schema not in _REGISTERED:
        raise ValueError(f"schema {name} is built in, not registered")
    _REGISTERED.remove(schema)
    del BY_NAME[name]


def all_schemas() -> tuple[Schema, ...]:
    """The built-in schemas and those registered since."""
    return SCHEMAS + tuple(_REGISTERED)
assert len(BY_NAME) == len(SCHEMAS), "schema names must be unique"
