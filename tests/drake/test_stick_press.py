"""Pressing a wall switch with a stick as it is really held (picked up crosswise from the floor).

home/9: the couch stands before the light switch with bottles on it. The oracle's fact models a
stick held along the gripper; the refiner holds it crosswise, so its press posture is solved again
for the real grasp (refine.manip `Skill.works_with_tip`, grasps.held_press_targets).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan, symbolic_states
from planners.validate import validate_plan
from tamp.catalogue import load_catalogue
from tamp.state import Pose
from _plans import bfs_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake


def test_held_press_target_puts_the_real_tip_on_the_switch_face():
    switch = load_catalogue("home")["light_switch"]
    pose = Pose(3.8, 9.99, 1.2, -np.pi / 2)       # on the north wall, facing the room (south)
    tip, axis = np.array([-0.8, 0.0, 0.1]), np.array([-1.0, 0.0, 0.0])   # crosswise in the tool frame
    (t,) = gr.held_press_targets(switch, pose, (5.0, 5.0), tip, axis)
    # the point 1 cm beyond the tip lies on the switch's face, on the room's side
    assert np.allclose(t.point_in_tool, tip + 0.01 * axis)
    assert t.centre[1] < pose.y and abs(t.centre[0] - pose.x) < 1e-9
    ((v_tool, v_world, lo, hi),) = t.align
    assert np.allclose(v_tool, axis) and np.allclose(v_world, (0.0, 1.0, 0.0), atol=1e-9)   # into the wall
    assert lo == 0.0 and 0.0 < hi <= 0.6


def test_stick_presses_the_switch_behind_the_couch_home_9():
    scene, plan, goal = bfs_plan("home", 9, "light_off", ["stick"], depth=6)
    assert [s.action for s in plan.steps][-1] == "switch_off_with"
    r = refine_plan(scene, plan, goal, seed=0, time_limit=60)
    # before: "no arm path ... (goal configuration is invalid)": the oracle's posture put the
    # crosswise stick through the couch
    assert isinstance(r, RefinedPlan), str(r)
    rep = validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
