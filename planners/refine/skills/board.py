"""Fixing a board to a wall: the board held against the wall (placed from a stand-off: the travel
posture does not fit beside a wall with a 1 m board held out), drilled, a screw or nail set in its
top edge, driven with the hammer, brick or screwdriver's far end."""

from __future__ import annotations

from planners.blocked import Blocked, Kind
from planners.refine.skills.base import Roles, Skill
from planners.refine.skills.operate import cannot_reach, reach_with_tool, why_not
from tamp.state import ON


def _hold_against(ref, s, a):
    blocked = Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=ON, support=a.support, level=s.sym.robot_on())
    return ref.tools.place_by_approach(s.step, s.sym, s.geo, ref.tools.wall_spots(s.step, s.sym, s.geo), blocked)


def _insert(ref, s, a):
    return ref.tools.place_at_spots(s.index, s.step, s.sym, s.sym_after, s.geo, ref.tools.insert_spots(s.step, s.geo),
                              Blocked(Kind.CANNOT_INSERT, obj=a.target, support=a.support))


def _tool_at(ref, s, a):
    return ref.tools.tool_at(s.index, s.step, s.sym, s.sym_after, s.geo, a.target, a.tool)


HOLD_AGAINST = Skill("hold against", "place", {"hold_against": Roles("b", "w")}, run=_hold_against, wall=True,
                     ask=lambda cx, st, a, level: cx.oracle.place(st, a.target, ON, a.support, level),
                     blocks=lambda a, level: Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=ON,
                                                     support=a.support, level=level),
                     why=lambda a, level: f"IK cannot put {a.target} on {a.support} from level {level}")
INSERT = Skill("insert", "place", {"insert_screw": Roles("x", "b"), "insert_nail": Roles("x", "b")}, run=_insert)
TOOL_WORK = Skill("tool work", "operate", {"drive": Roles("x", "b", "t"), "drill": Roles("b", "w", "t")},
                  run=_tool_at, tip=True, ask=reach_with_tool, blocks=cannot_reach, why=why_not)

SKILLS = (HOLD_AGAINST, INSERT, TOOL_WORK)
