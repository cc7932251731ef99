"""Refinement of every goal on scene 1 of its domain (issue 5): each plan refines AND validates.

The symbolic plans come from the heuristic search over the action model restricted to
the goal's objects (plus fixed furniture), with the Drake oracle's geometric facts.
Goals whose plans do not refine yet are left out here (see GOALS_NOT_YET).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes.reach import DrakeOracle
from planners.blocked import Blocked, Kind
from planners.motion_plan import RefinedPlan
from planners.refine import family, refine_plan, symbolic_states
from planners.task_search import search
from planners.validate import validate_plan
from tamp.actions import ActionModel
from tamp.catalogue import load_catalogue
from tamp.goals import canonical_goals, ground_goal
from tamp.scenes import initial_state, load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake

# (domain, goal) -> the objects the symbolic search may use on scene 1
WORKING = {
    ("home", "light_off"): ["light_switch"],
    ("home", "weight_on_paper"): ["paper", "book"],
    ("home", "clean_dirt"): ["dirt", "mop"],
    ("factory", "clean_water"): ["water", "mop"],
    ("factory", "clean_oil"): ["oil", "mop"],
}


def _plan(domain: str, goal_name: str, objects: list[str]):
    scene = load_scene(domain, 1)
    state = initial_state(scene)
    oracle = DrakeOracle(scene)
    goal = ground_goal(canonical_goals(domain)[goal_name], state)
    r = search(state, goal, model=ActionModel(state, oracle, objects=objects), time_budget=120)
    assert r.solved, f"no symbolic plan for {domain}/1 {goal_name}: {r.stats.reason}"
    return scene, r.plan, goal, oracle


@pytest.mark.slow
@pytest.mark.parametrize("domain,goal_name", sorted(WORKING))
def test_goal_refines_and_validates_on_scene_1(domain, goal_name):
    scene, plan, goal, oracle = _plan(domain, goal_name, WORKING[(domain, goal_name)])
    r = refine_plan(scene, plan, goal, seed=0, time_limit=120, oracle=oracle)
    assert isinstance(r, RefinedPlan), str(r)
    rep = validate_plan(scene, r, goal, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
    assert r.duration > 0


# ---------------------------------------------------------------------- fast unit tests


def test_push_has_a_refiner_family():
    assert family("push_to") == "push" and family("push_to_object") == "push"
    assert family("clean_on_floor") == "operate"


def test_held_tip_is_the_far_end_along_the_longest_side():
    # a 1.7 m mop held 1.0 m above its foot, its axis along the tool's -y
    X = np.eye(4)
    X[:3, :3] = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # object z -> tool -y
    X[:3, 3] = (0.0, 1.0, 0.0)                                                   # foot 1.0 m along tool +y
    tip, axis = gr.held_tip((0.06, 0.06, 1.7), X)
    assert np.allclose(tip, (0.0, 1.0, 0.0), atol=1e-9)      # the foot is nearer the far end than the top
    assert np.allclose(axis, (0.0, 1.0, 0.0), atol=1e-9)


def test_held_tip_picks_the_end_away_from_the_gripper():
    X = np.eye(4)
    X[:3, 3] = (0.0, 0.0, 0.05)     # a 0.3 m tall glue stick standing on the tool frame's axis
    tip, axis = gr.held_tip((0.05, 0.05, 0.3), X)
    assert tip[2] == pytest.approx(0.35) and axis[2] == pytest.approx(1.0)


def test_tool_tip_target_lies_just_above_a_spill_inside_it():
    cat = load_catalogue("factory")
    water = cat["water"]
    (t,) = gr.tool_tip_targets(water, Pose(2.8, 3.2, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), clearance=0.03)
    lo, hi = np.array(t.lower), np.array(t.upper)
    assert lo[2] >= water.size[2] + 0.03 - 1e-9 and hi[2] <= water.size[2] + 0.03 + 0.04 + 1e-9
    assert lo[0] > 2.8 - 0.5 and hi[0] < 2.8 + 0.5 and lo[1] > 3.2 - 0.5 and hi[1] < 3.2 + 0.5
    assert t.point_in_tool == (0.0, 1.0, 0.0)
    assert t.align and t.align[0][1] == (0.0, 0.0, -1.0)


def test_tool_tip_target_without_axis_has_no_angle_constraint():
    cat = load_catalogue("home")
    (t,) = gr.tool_tip_targets(cat["paper"], Pose(1.0, 1.0, 0.7, 0.3), (0.0, 0.0, 0.2))
    assert t.align == ()
    assert np.all(np.array(t.lower) < np.array(t.upper))


# ---------------------------------------------------------------------- failures stay clean


def test_a_base_goal_outside_the_room_is_a_refinement_failure_not_a_crash():
    import time
    from planners.refine import Refiner, StepFailure, initial_geo
    scene = load_scene("home", 1)
    ref = Refiner(scene, DrakeOracle(scene), 0, time.perf_counter() + 10.0, False, None)
    with pytest.raises(StepFailure) as e:   # behind the west wall, where IK once put the base for a drop by the cupboard
        ref.motions.drive(initial_geo(scene), (-0.757, 5.458, 0.72), "cupboard")
    assert e.value.blocked == Blocked(Kind.NO_BASE_POSE, obj="cupboard") and "outside the room" in e.value.reason


@pytest.mark.slow
def test_fruits_in_cupboard_fast_facts_ends_cleanly_within_its_limit():
    import time
    from planners.tamp_search import plan_tamp
    scene = load_scene("home", 1)
    goal = ground_goal(canonical_goals("home")["fruits_in_cupboard"], initial_state(scene))
    t0 = time.perf_counter()
    r = plan_tamp(scene, goal, seed=0, time_limit=15, fast_facts=True)   # raised ValueError before
    assert time.perf_counter() - t0 < 40
    # solved, or a clean failure that says why (on a loaded machine the 15 s can run out while
    # refining or validating the first proposal)
    assert r.solved or r.reason


def test_closing_a_door_the_robot_stands_in_backs_off_first():
    """The robot left in the fridge door's sweep (it just put the milk in): close() drives it clear
    of the door in both positions, then swings the door; the end state is collision free."""
    import time
    from planners.refine import Refiner, initial_geo
    from tamp.plan import Step
    scene = load_scene("home", 1)
    ref = Refiner(scene, DrakeOracle(scene), 0, time.perf_counter() + 30.0, False, None)
    g0 = initial_geo(scene)
    p = scene.poses["fridge"]
    q = np.r_[p.x + 0.8, p.y, 0.0, g0.arm]        # backed against the fridge front
    standing = g0.with_joint("fridge", "open", True).with_q(q)
    assert ref.cx.valid(standing, None)(q) and not ref.cx.valid(g0, None)(q)   # the closing door would hit it
    segs, after = ref.levels.door(Step("close", ("fridge", "floor"), 0.0), standing, False)
    assert [s.kind for s in segs][-1] == "hold" and any(s.kind == "base" for s in segs)
    assert after.joints[("fridge", "open")] is False
    assert ref.cx.valid(after, None)(after.q)
    ref.cx.val.sync(after, None)
    assert ref.cx.val.free(after.q, 0.0)
