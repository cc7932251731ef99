"""Pulls: the held stick's far end laid on a thing across far furniture, dragged back until the
thing falls to the floor in front of it (planners.refine.pull finds where it lands)."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill
from planners.refine.skills.operate import cannot_reach, reach_with_tool, why_not


def _manipulate(ref, s, a):
    return ref.manip.manipulate(s.index, s.step, s.sym, s.sym_after, s.geo)


PULL = Skill("pull", "operate", {"pull_with": Roles("o", "s", "t")}, run=_manipulate, tip=True, pulls=True,
             ask=reach_with_tool, blocks=cannot_reach, why=why_not)

SKILLS = (PULL,)
