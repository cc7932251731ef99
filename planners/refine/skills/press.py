"""Presses: a switch (or an engine's button) pressed by the fingertips, or by the far end of a
held reach extender (the stick); the arm then backs off along the tool's axis."""

from __future__ import annotations

from planners.blocked import Blocked, Kind
from planners.refine.skills.base import Roles, Skill


def _manipulate(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


def _press(name: str, schemas: dict[str, Roles], tip: bool) -> Skill:
    return Skill(name, "press", schemas, run=_manipulate, tip=tip,
                 ask=lambda cx, st, a, level: cx.oracle.press(st, a.target, level, a.tool),
                 blocks=lambda a, level: Blocked(Kind.CANNOT_PRESS, obj=a.target, level=level, tool=a.tool or "hand"),
                 why=lambda a, level: f"IK cannot reach {a.target} from level {level}"
                 + (f" with {a.tool}" if a.tool else ""))


PRESS = _press("press", {n: Roles("x") for n in ("switch_off", "switch_on", "switch_on_engine",
                                                  "switch_off_engine")}, tip=False)
PRESS_WITH = _press("press with", {n: Roles("x", tool="t") for n in ("switch_off_with", "switch_on_with")}, tip=True)

SKILLS = (PRESS, PRESS_WITH)
