"""Level changes: climbing onto / off a climbable's top, and the lift (boarding, raising, lowering,
leaving, its gate on the upper level)."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill

# climbing up leads to the manipulation from the raised height: a move's look-ahead passes over it
CLIMB_UP = Skill("climb up", "level", {"climb_up": Roles("c", "x")}, transparent=True,
                 run=lambda ref, s, a: ref.climbing.up(s.step, s.sym, s.sym_after, s.geo))
CLIMB_DOWN = Skill("climb down", "level", {"climb_down": Roles("c", "f")},
                   run=lambda ref, s, a: ref.climbing.down(s.step, s.sym, s.sym_after, s.geo))

# the lift `x`; `u`: the upper level its raised platform meets
BOARD_LIFT = Skill("board lift", "level", {"board_lift": Roles("x", "f")},
                   run=lambda ref, s, a: ref.levels.board_lift(a.target, s.geo, s.sym))
BOARD_RAISED_LIFT = Skill("board raised lift", "level", {"board_raised_lift": Roles("x", "u")},
                          run=lambda ref, s, a: ref.levels.board_raised_lift(a.target, a.support, s.geo))
LEAVE_LIFT = Skill("leave lift", "level", {"leave_lift": Roles("x", "f")},
                   run=lambda ref, s, a: ref.levels.leave_lift(a.target, s.geo))
LEAVE_RAISED_LIFT = Skill("leave raised lift", "level", {"leave_raised_lift": Roles("x", "u")},
                          run=lambda ref, s, a: ref.levels.leave_raised_lift(a.target, a.support, s.sym_after, s.geo))
LIFT_UP = Skill("lift up", "level", {"lift_up": Roles("x")},
                run=lambda ref, s, a: ref.levels.move_lift(a.target, s.sym, s.geo, up=True))
LIFT_DOWN = Skill("lift down", "level", {"lift_down": Roles("x")},
                  run=lambda ref, s, a: ref.levels.move_lift(a.target, s.sym, s.geo, up=False))
LIFT_GATE = Skill("lift gate", "move", {"move_to_lift_gate": Roles("x", "u")},
                  run=lambda ref, s, a: ref.levels.to_lift_gate(a.target, a.support, s.geo))

SKILLS = (CLIMB_UP, CLIMB_DOWN, BOARD_LIFT, BOARD_RAISED_LIFT, LEAVE_LIFT, LEAVE_RAISED_LIFT, LIFT_UP, LIFT_DOWN,
          LIFT_GATE)
