"""Moves: the base drives to the next manipulation's base pose at a place, or to a free pose by it."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill


def _move(ref, s, a):
    return ref.moves.move(s.index, s.steps, s.syms, s.geo)


MOVE = Skill("move", "move", {"move_to": Roles("x"), "move_out": Roles("x"), "move_to_object": Roles("x"),
                              "move_to_lift": Roles("x")}, run=_move)

SKILLS = (MOVE,)
