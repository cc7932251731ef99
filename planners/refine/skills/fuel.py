"""Fuel: the held fuel's far end brought over the generator (whole-body IK from the grasp
actually used), poured for a while, and consumed (it leaves the world)."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill


def _fuel(ref, s, a):
    return ref.tools.fuel(s.step, s.sym, s.geo)


FUEL = Skill("fuel", "fuel", {"fuel": Roles("g", tool="x"), "fuel_wood": Roles("g", tool="x")}, run=_fuel)

SKILLS = (FUEL,)
