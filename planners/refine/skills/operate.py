"""Operates: a held tool at work on its target (clean, apply, cut, weld, paint) with its far end
just above the target (whole-body IK from the grasp actually used), held there a while."""

from __future__ import annotations

from planners.blocked import Blocked, Kind
from planners.refine.skills.base import Roles, Skill


def _manipulate(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


def reach_with_tool(cx, st, a, level):
    """The oracle's answer for the tool's far end at the target."""
    return cx.oracle.grasp(st, a.target, level, a.tool)


def cannot_reach(a, level) -> Blocked:
    return Blocked(Kind.CANNOT_REACH, obj=a.target, level=level, tool=a.tool)


def why_not(a, level) -> str:
    return f"IK cannot reach {a.target} with {a.tool} from level {level}"


_SCHEMAS = {
    **{n: Roles("o", "s", "t") for n in ("clean", "apply", "cut", "weld", "paint")},
    **{n: Roles("o", "f", "t") for n in ("clean_on_floor", "apply_on_floor", "cut_on_floor")},
}

OPERATE = Skill("operate", "operate", _SCHEMAS, run=_manipulate, tip=True, ask=reach_with_tool,
                blocks=cannot_reach, why=why_not)

SKILLS = (OPERATE,)
