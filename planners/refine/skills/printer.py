"""3-D printing: the printer makes an absent object at the action model's spot on it, clear of the robot."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill


def _print(ref, s, a):
    return ref.printer.print_step(s.step, s.sym, s.sym_after, s.geo)


PRINT = Skill("print", "print", {"print": Roles("x", "p")}, run=_print)

SKILLS = (PRINT,)
