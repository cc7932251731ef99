"""Pushes: the gripper takes a thing by its rim, the base drives with it held and it is set down
on the floor beside the target (push_to); the ramp is pushed against a side of the upper level;
a thing standing on the ramp's only spots, or where a floor grasp must stand, is set aside."""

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


PUSH = Skill("push", "push", {"push_to": Roles("o", "y"), "push_to_object": Roles("o", "y")}, run=_push)
# off a ramp's spot (g_ramp_clear)
MOVE_ASIDE = Skill("move aside", "push", {"move_aside": Roles("o", "r")}, run=_move_aside)
# off a floor grasp's stand (g_grasp_clear)
PUSH_ASIDE = Skill("push aside", "push", {"push_aside": Roles("b", "o")}, run=_push_aside)

SKILLS = (PUSH, MOVE_ASIDE, PUSH_ASIDE)
