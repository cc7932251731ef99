"""Level changes: climbing onto / off a climbable, and the lift (boarding, raising, lowering,
leaving, its gate on the upper level): the base height changes with what is under the robot ignored."""

from __future__ import annotations

from planners.skills.base import Roles, Skill


def _level(ref, s, a):
    return ref.level(s.step, s.sym, s.sym_after, s.geo)


def _lift(ref, s, a):
    return ref.lift_step(s.step, s.sym, s.sym_after, s.geo)


# climbing up leads to the manipulation from the raised height: a move's look-ahead passes over it
CLIMB_UP = Skill("climb up", "level", {"climb_up": Roles("c", "x")}, run=_level, transparent=True)
CLIMB_DOWN = Skill("climb down", "level", {"climb_down": Roles("c", "f")}, run=_level)
LIFT = Skill("lift", "level", {"board_lift": Roles("x", "f"), "board_raised_lift": Roles("x", "u"),
                               "leave_lift": Roles("x", "f"), "leave_raised_lift": Roles("x", "u"),
                               "lift_up": Roles("x"), "lift_down": Roles("x")}, run=_lift)
LIFT_GATE = Skill("lift gate", "move", {"move_to_lift_gate": Roles("x", "u")}, run=_lift)

SKILLS = (CLIMB_UP, CLIMB_DOWN, LIFT, LIFT_GATE)
