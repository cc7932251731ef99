"""Pushes: the gripper takes a thing by its rim, the base drives with it held and it is set down
on the floor beside the target (push_to); the ramp is pushed against a side of the upper level;
a thing standing on the ramp's only spots, where a floor grasp must stand, or (a climbable) in a
door's swing, is set aside."""

from __future__ import annotations

from planners.refine.skills.base import Roles, Skill


def _push(ref, s, a):
    if ref.scene.catalogue[a.target].has("ramp"):
        return ref.ramps.push_ramp(s.step, s.sym, s.sym_after, s.geo)
    return ref.manip.push(s.index, s.step, s.sym, s.sym_after, s.geo)


def _move_aside(ref, s, a):
    return ref.ramps.move_aside(s.index, s.step, s.sym, s.sym_after, s.geo)


def _push_aside(ref, s, a):
    return ref.ramps.push_aside(s.index, s.step, s.sym, s.sym_after, s.geo)


def _clear_swing(ref, s, a):
    return ref.ramps.clear_swing(s.index, s.step, s.sym, s.sym_after, s.geo)


PUSH = Skill("push", "push", {"push_to": Roles("o", "y"), "push_to_object": Roles("o", "y")}, run=_push)
# off a ramp's spot (g_ramp_clear)
MOVE_ASIDE = Skill("move aside", "push", {"move_aside": Roles("o", "r")}, run=_move_aside)
# off a floor grasp's stand (g_grasp_clear)
PUSH_ASIDE = Skill("push aside", "push", {"push_aside": Roles("b", "o")}, run=_push_aside)

# a climbable stood on to reach furniture, off the swing of its door (clear_swing)
CLEAR_SWING = Skill("clear swing", "push", {"clear_swing": Roles("c", "x")}, run=_clear_swing)

SKILLS = (PUSH, MOVE_ASIDE, PUSH_ASIDE, CLEAR_SWING)
