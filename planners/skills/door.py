"""Doors: the leaf swings with the robot clear of it (stepping aside first if it stands in the swing)."""

from __future__ import annotations

from planners.skills.base import Roles, Skill


def _door(ref, s, a):
    return ref.door(s.step, s.sym_after, s.geo)


# a move's look-ahead passes over a door to the manipulation behind it
DOOR = Skill("door", "door", {"open": Roles("x"), "close": Roles("x")}, run=_door, transparent=True)

SKILLS = (DOOR,)
