"""Doors: the leaf swings with the robot clear of it (stepping aside first if it stands in the swing)."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill

# a move's look-ahead passes over a door to the manipulation behind it
OPEN = Skill("open", "door", {"open": Roles("x")}, transparent=True,
             run=lambda ref, s, a: ref.levels.door(s.step, s.geo, True))
CLOSE = Skill("close", "door", {"close": Roles("x")}, transparent=True,
              run=lambda ref, s, a: ref.levels.door(s.step, s.geo, False))

SKILLS = (OPEN, CLOSE)
