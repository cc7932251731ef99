"""Picks: the gripper at the oracle's grasp (re-solved on more bases where the planner's inflated
world rejects its base), a straight approach, the grasp attached, lifted off the support."""

from __future__ import annotations

from planners.blocked import Blocked, Kind
from planners.refine.skills.base import Roles, Skill

_SCHEMAS = {
    **{n: Roles("o", "s") for n in ("pick_from", "pick_heavy_from", "pick_from_inside", "pick_from_bin")},
    **{n: Roles("o", "f") for n in ("pick_up", "pick_up_heavy", "pick_up_cleared")},
    **{n: Roles("o", "c") for n in ("pick_from_carrier", "pick_from_carrier_on_floor", "pick_from_carrier_inside",
                                    "pick_from_carrier_inside_on_floor", "pick_heavy_from_stack",
                                    "pick_heavy_from_stack3")},
}


def _manipulate(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


PICK = Skill("pick", "pick", _SCHEMAS, run=_manipulate,
             ask=lambda cx, st, a, level: cx.oracle.grasp(st, a.target, level, None),
             blocks=lambda a, level: Blocked(Kind.CANNOT_GRASP, obj=a.target, level=level),
             why=lambda a, level: f"IK found no grasp for {a.target} from level {level}")

SKILLS = (PICK,)
