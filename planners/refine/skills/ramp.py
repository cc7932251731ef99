"""The ramp: taken by its slope, carried by the base against a side of the upper level and set
down (place_ramp); driven up and down along a lane of its slope, and to its top."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill


def _place_ramp(ref, s, a):
    return ref.ramps.place_ramp(s.step, s.sym, s.geo)


PLACE_RAMP = Skill("place ramp", "ramp", {"place_ramp": Roles("r", "u"), "place_ramp_clear": Roles("r", "u")},
                   run=_place_ramp)
RAMP_UP = Skill("ramp up", "level", {n: Roles("r", "u") for n in ("drive_up", "drive_up_holding")},
                run=lambda ref, s, a: ref.levels.ramp_drive(s.step, s.sym, s.sym_after, s.geo, up=True))
RAMP_DOWN = Skill("ramp down", "level", {n: Roles("r", "u") for n in ("drive_down", "drive_down_holding")},
                  run=lambda ref, s, a: ref.levels.ramp_drive(s.step, s.sym, s.sym_after, s.geo, up=False))
RAMP_TOP = Skill("ramp top", "move", {"move_to_ramp_top": Roles("r", "u")},
                 run=lambda ref, s, a: ref.levels.ramp_top(a.target, s.geo))
# pushing a cart up the ramp has no motion refiner yet: the search blocks the schema at its first try
PUSH_UP_RAMP = Skill("push up ramp", "unsupported", {"push_up_ramp": Roles("o", "r")})

SKILLS = (PLACE_RAMP, RAMP_UP, RAMP_DOWN, RAMP_TOP, PUSH_UP_RAMP)
