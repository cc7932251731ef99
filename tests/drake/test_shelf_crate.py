"""A crate on a shelf board with another board above it (factory/4's green crate on long_shelf level 1).

From the floor the arm reaches the crate's near rim only fully stretched, the gripper pointing
down: no posture backs the fingers off the rim, so the grasp cannot be approached and is no fact
(ArmIK.approachable). From the stool it can; holding the crate, the robot backs 0.6 m away before
it climbs down, so that the crate clears the shelf board and the climbable it is lowered past
(planners.refine.climb.DOWN_SHIFTS).
"""

from __future__ import annotations

import time

import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes.reach import DrakeOracle
from planners.refine import Refiner, initial_geo, symbolic_states
from planners.refine.common import RefinementCache
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


def _crate_world():
    scene = load_scene("factory", 4)
    state = initial_state(scene)
    oracle = DrakeOracle(scene, cache=False)
    return scene, state, oracle


def test_rim_reached_fully_stretched_is_no_grasp():
    scene, state, oracle = _crate_world()
    world, ik = oracle.ik_world(state)
    lvl = oracle.level(state, "floor")
    ids = lambda names: [g for n in names if n in world.geometry_ids for g in world.geometry_ids[n]]  # noqa: E731
    targets = gr.grasp_targets(scene.catalogue["crate_green"], state.poses["crate_green"])
    # IK alone reaches the rim (the old fact) ...
    sol = ik.reach(targets, lvl.z, ignore=ids(("crate_green",) + lvl.ignore), allowed=oracle._allowed(lvl))
    assert sol is not None
    # ... with the arm at full stretch: the fingers cannot back off the rim
    assert not ik.approachable(sol, gr.APPROACH, ids(lvl.ignore))
    assert not oracle.can_grasp(state, "crate_green", "floor", None)


def _fetch_from(climbable: str, crate: str):
    """A plan taking `crate` off the long shelf from `climbable`, and its symbolic states."""
    S = lambda a, *args: Step(a, tuple(args), 0.0)  # noqa: E731
    scene, _, oracle = _crate_world()
    steps = [S("move_to_object", climbable, "floor"), S("pick_up", climbable, "floor"),
             S("move_to", "long_shelf", "floor"), S("drop_climbable", climbable, "long_shelf", "floor"),
             S("climb_up", climbable, "long_shelf", "floor"), S("pick_heavy_from", crate, "long_shelf", climbable),
             S("climb_down", climbable, "floor")]
    plan = Plan(tuple(steps), "factory", scene.name, "")
    ref = Refiner(scene, oracle, 0, time.perf_counter() + 120, False, RefinementCache())
    return ref, plan, symbolic_states(scene, plan), initial_geo(scene)


def test_grasp_from_the_stool_and_climb_down_holding_the_crate():
    ref, plan, syms, geo = _fetch_from("stool", "crate_green")
    for i in range(len(plan.steps)):
        _, geo = ref.refine_step(i, plan.steps, syms, geo)
    # before: "the robot does not fit at level floor" (the crate lowered into the shelf board)
    assert geo.grasp is not None and geo.grasp.name == "crate_green"
    assert abs(geo.level_z) < 1e-9
    assert ref.cx.valid(geo, geo.grasp, ("stool",))(geo.q)


def test_climb_down_the_ladder_holding_the_top_crate():
    # refined as the planner refines it: the ladder's drop, the climb, the pick from its top and the
    # climb down are one span, tried for each of the ladder's spots in turn (climb.MAX_CLIMB_SPOTS):
    # from the first three spots no way down clears both the shelf board and the ladder with the crate
    from planners.motion_plan import RefinedPlan
    from planners.refine import refine_plan

    ref, plan, syms, geo = _fetch_from("ladder", "crate_peach")
    out = refine_plan(ref.cx.scene, plan, None, seed=0, time_limit=120, oracle=ref.cx.oracle, simplify=False,
                      validate=True)
    assert isinstance(out, RefinedPlan), out.reason
    end = out.final
    assert end.grasp is not None and end.grasp.name == "crate_peach"
    assert abs(end.level_z) < 1e-9 and end.level == "floor"


def test_the_ladder_is_let_go_on_its_spot():
    # held by its rail ~1 m from its foot, a 0.02 rad tilt of the tool let it go 3.5 cm off the
    # spot (seed 4: 'ladder released 3.5 cm ... from its resting pose'); the place IK now bounds
    # the tilt by the lever
    from planners.motion_plan import RefinedPlan
    from planners.refine import refine_plan

    scene, _, oracle = _crate_world()
    S = lambda a, *args: Step(a, tuple(args), 0.0)  # noqa: E731
    plan = Plan((S("move_to_object", "ladder", "floor"), S("pick_up", "ladder", "floor"),
                 S("move_to", "long_shelf", "floor"), S("drop_climbable", "ladder", "long_shelf", "floor")),
                "factory", scene.name, "")
    out = refine_plan(scene, plan, None, seed=4, time_limit=120, oracle=oracle, simplify=False, validate=True)
    assert isinstance(out, RefinedPlan), out.reason
