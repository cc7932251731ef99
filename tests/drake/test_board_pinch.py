"""A board standing a finger's width from a wall is pinched from above against one finger.

factory/7: the board stands 3 cm from the upper level's side, where the centred top grasp's far
finger would lie inside it. IK finds only a pinch (grasps.pinch_targets), the wall-side finger
down the gap, and the pick and the board held against the north wall refine and validate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def factory7():
    scene = load_scene("factory", 7)
    return scene, DrakeOracle(scene, cache=False), initial_state(scene)


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2])
def test_a_board_has_two_pinches_off_its_middle_across_it(factory7, yaw):
    board = factory7[0].catalogue["board"]
    pose = Pose(2.0, 3.0, 0.0, yaw)
    (top,) = gr.grasp_targets(board, pose)
    targets = gr.pinch_targets(board, pose)
    assert [t.label for t in targets] == ["pinch+", "pinch-"]
    across = np.array([math.cos(yaw), math.sin(yaw)])       # the board's 4 cm side
    shift = 0.5 * gr.GRIPPER_OPENING - 0.5 * board.size[0] - gr.PINCH_GAP
    for t, sign in zip(targets, (1.0, -1.0)):
        d = t.centre[:2] - np.array([pose.x, pose.y])
        assert d @ across == pytest.approx(sign * shift) and shift == pytest.approx(0.04)
        half = 0.5 * (np.array(t.upper) - np.array(t.lower))
        assert abs(half[:2] @ across) == pytest.approx(gr.PINCH_TOL)  # tight across the board
        assert t.lower[2] == top.lower[2] and t.upper[2] == top.upper[2]
    assert gr.grasp_target_sets(board, pose) == [[top], targets]


def test_only_thin_upright_slabs_are_pinched(factory7):
    cat = factory7[0].catalogue
    pinched = [n for n, o in cat.objects.items() if o.has("movable") and gr.pinch_targets(o, Pose(0, 0, 0, 0))]
    assert pinched == ["board"]   # not the drill or welder (a centred grasp is all they need), nor paper


def test_the_board_by_the_upper_level_is_grasped_only_by_a_pinch(factory7):
    scene, oracle, state = factory7
    world, ik = oracle.ik_world(state)
    board = scene.catalogue["board"]
    pose = state.poses["board"]
    lvl = oracle.level(state, "floor")
    ignore = [g for g in world.geometry_ids["board"]]
    # the reason: no centred grasp from any ring base
    assert ik.reach(gr.grasp_targets(board, pose), lvl.z, ignore=ignore, allowed=oracle.base_region(lvl),
                    approach=gr.APPROACH) is None
    ans = oracle.grasp(state, "board", "floor")
    assert ans.ok and ans.solution.target == "pinch-"
    x = ik.tool_pose(ans.solution.q9, ans.solution.level_z).translation()[0]
    face, side = pose.x + 0.5 * board.size[0], state.poses["upper_floor"].x - 0.5 * scene.catalogue["upper_floor"].size[0]
    assert side - face == pytest.approx(0.03)
    # the far finger (2 cm thick, 6.5 cm off the tool's axis) between the board and the upper level
    assert face < x + 0.5 * rm.GRIPPER_OPENING and x + 0.5 * rm.GRIPPER_OPENING + 0.02 < side


def test_a_board_with_room_behind_keeps_its_centred_grasp():
    scene = load_scene("factory", 1)
    ans = DrakeOracle(scene, cache=False).grasp(initial_state(scene), "board", "floor")
    assert ans.ok and ans.solution.target == "top"


def test_the_pinched_board_picked_and_held_against_the_wall_validates(factory7):
    scene, oracle, _ = factory7
    steps = (Step("move_to_object", ("board", "floor"), 0.0),
             Step("pick_up", ("board", "floor"), 0.0),
             Step("move_to", ("wall_north", "floor"), 0.0),
             Step("hold_against", ("board", "wall_north", "floor"), 0.0))
    r = refine_plan(scene, Plan(steps, scene.domain, scene.name, ""), None, seed=0, time_limit=120, oracle=oracle,
                    simplify=False, validate=True)
    assert isinstance(r, RefinedPlan), str(r)
    assert r.steps[1].after.grasp is not None and r.steps[1].after.grasp.name == "board"
    p = r.steps[3].after.poses["board"]
    assert p.y > 9.8                     # against the north wall (its face at y = 10)
