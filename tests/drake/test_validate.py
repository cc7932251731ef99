"""Independent validation of refined plans on the real geometry (issue 5)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes.world import build_world, pose_to_transform
from planners.geo_state import Grasp, to_matrix
from planners.motion_plan import RefinedPlan
from planners.paths import Path
from planners.refine import initial_geo, refine_plan, symbolic_states
from planners.validate import ValidationSync, validate_plan
from tamp.scenes import load_scene

from _plans import bfs_plan  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def refined():
    scene, plan, goal = bfs_plan("home", 1, "light_off", ["light_switch"])
    r = refine_plan(scene, plan, goal, seed=0, time_limit=60)
    assert isinstance(r, RefinedPlan), str(r)
    return scene, plan, goal, r


@pytest.mark.slow
def test_an_edge_through_the_shelf_is_rejected(refined):
    scene, plan, goal, r = refined
    assert validate_plan(scene, r, goal).ok
    step0 = r.steps[0]
    k, seg = next((k, s) for k, s in enumerate(step0.segments) if s.kind == "base")
    shelf = scene.poses["shelf"]
    w = seg.path.waypoints
    mid = w[0].copy()
    mid[:2] = (shelf.x, shelf.y)
    broken = dataclasses.replace(seg, path=Path(np.array([w[0], mid, w[-1]])))
    segs = step0.segments[:k] + (broken,) + step0.segments[k + 1:]
    bad = dataclasses.replace(r, steps=(dataclasses.replace(step0, segments=segs),) + r.steps[1:])
    rep = validate_plan(scene, bad, goal)
    assert not rep.ok
    assert any("collides on the real geometry" in f for f in rep.failures), rep.failures


@pytest.mark.slow
def test_unmet_goal_is_rejected(refined):
    scene, plan, goal, r = refined
    # stop before the switch is pressed: the motions are fine, the goal is not met
    partial = dataclasses.replace(r, steps=r.steps[:1])
    rep = validate_plan(scene, partial, goal, symbolic_states(scene, plan)[1:2])
    assert not rep.ok and any("goal constraint" in f for f in rep.failures)


@pytest.mark.slow
def test_validation_stopped_by_its_deadline_is_never_valid(refined):
    import time
    scene, plan, goal, r = refined
    rep = validate_plan(scene, r, goal, deadline=time.perf_counter() - 1.0)
    assert rep.timed_out and not rep.ok
    assert rep.checked_segments == 0 and "time limit" in rep.failures[0]
    rep = validate_plan(scene, r, goal, deadline=time.perf_counter() + 600.0)
    assert rep.ok and not rep.timed_out


def test_a_held_tray_with_fruits_is_checked_against_the_world():
    scene = load_scene("home", 1)
    sync = ValidationSync(scene)
    world = build_world(scene)
    ctx = world.new_context()
    geo = initial_geo(scene)
    table = scene.poses["table_big"]
    top = scene.catalogue["table_big"].size[2]
    # robot beside the table; the tray held 0.5 m above the table top (clear of the bottles), the apple rider 0.55 m below the tray
    q = np.array([table.x - 1.4, table.y, 0.0, *geo.q9[3:]])
    world.set_robot(q, 0.0, ctx)
    X_WG = world.gripper_pose(ctx)
    X_WT = pose_to_transform(dataclasses.replace(table, z=table.z + top + 0.5))
    tray_only = Grasp("tray", to_matrix((X_WG.inverse() @ X_WT).GetAsMatrix4()))
    X_TA = np.eye(4)
    X_TA[2, 3] = -0.55
    with_apple = dataclasses.replace(tray_only, riders=(("apple", to_matrix(X_TA)),))
    held = dataclasses.replace(geo.with_q(q), poses={n: p for n, p in geo.poses.items() if n not in ("tray", "apple")})
    sync.sync(held, None)
    assert sync.free(q, 0.0)
    sync.sync(held, tray_only)
    assert sync.free(q, 0.0)
    sync.sync(held, with_apple)
    assert not sync.free(q, 0.0), "the apple riding on the tray must collide with the table"
    sync.sync(held, None)


def test_a_new_validation_sync_forgets_the_bodies_an_earlier_one_ignored():
    """The checker is shared per scene: bodies one validation ignored (the stool under the robot)
    must collide again for the next one."""
    from drake_scenes.collision import validation_checker
    scene = load_scene("home", 1)
    vc = validation_checker(scene)
    geo = initial_geo(scene)
    p = scene.poses["stool"]
    q = np.r_[p.x, p.y, 0.0, geo.arm]          # the base standing on the stool's spot
    first = ValidationSync(scene, vc)
    first.sync(geo, None, ("stool",))
    assert first.free(q, 0.0)                  # only the stool is in the way there
    second = ValidationSync(scene, vc)
    second.sync(geo, None)
    assert not second.free(q, 0.0)


@pytest.mark.slow
def test_a_released_object_must_rest_where_the_hand_let_it_go():
    """Every place is checked: an object whose resting pose lies 10 cm from where the gripper
    opened is rejected (a turn by its own symmetry, a crate half round, is not)."""
    from planners.tamp_search import plan_tamp
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state
    scene = load_scene("home", 1)
    goal = goal_from_key("home", "weight_on_paper", initial_state(scene))
    res = plan_tamp(scene, goal, seed=0, time_limit=60, fast_facts=True)
    assert res.solved, res.reason
    r = res.refined
    k = next(k for k in range(1, len(r.steps)) if r.steps[k - 1].after.grasp is not None
             and r.steps[k].after.grasp is None)       # the step that puts the held object down
    step = r.steps[k]
    name = r.steps[k - 1].after.grasp.name
    p = step.after.poses[name]

    def with_pose(pose):
        after = dataclasses.replace(step.after, poses={**dict(step.after.poses), name: pose})
        return dataclasses.replace(r, steps=r.steps[:k] + (dataclasses.replace(step, after=after),) + r.steps[k + 1:])

    assert validate_plan(scene, r, goal).ok
    rep = validate_plan(scene, with_pose(dataclasses.replace(p, x=p.x + 0.1)), goal)
    assert any(f"'{name}' released" in f for f in rep.failures), rep.failures
    half = validate_plan(scene, with_pose(dataclasses.replace(p, yaw=p.yaw + np.pi)), goal)
    assert not any("released" in f for f in half.failures), half.failures


def test_two_syncs_of_one_shared_checker_each_see_their_own_world():
    """The refiner's sync and the validator's share the scene's checker: a sync whose state another
    has overwritten loads its own again, and a query before that is refused, never answered wrong."""
    from drake_scenes.collision import validation_checker
    scene = load_scene("home", 1)
    vc = validation_checker(scene)
    geo = initial_geo(scene)
    p = scene.poses["stool"]
    q = np.r_[p.x, p.y, 0.0, geo.arm]
    refiner, validator = ValidationSync(scene, vc), ValidationSync(scene, vc)
    refiner.sync(geo, None, ("stool",))
    assert refiner.free(q, 0.0)
    validator.sync(geo, None)
    assert not validator.free(q, 0.0)
    with pytest.raises(RuntimeError, match="before its sync"):
        refiner.free(q, 0.0)
    refiner.sync(geo, None, ("stool",))       # its record was of a world no longer loaded
    assert refiner.free(q, 0.0)


def test_an_ignored_movable_is_parked_and_collides_again_when_no_longer_ignored():
    """Ignoring the stool the robot stands on parks it out of reach (no new filter matrix);
    the same sync's next world without it ignored has the stool back where it rests."""
    from drake_scenes.collision import validation_checker
    scene = load_scene("home", 1)
    vc = validation_checker(scene)
    geo = initial_geo(scene)
    p = scene.poses["stool"]
    q = np.r_[p.x, p.y, 0.0, geo.arm]
    sync = ValidationSync(scene, vc)
    sync.sync(geo, None, ("stool",))
    assert sync.free(q, 0.0) and not vc._filtered
    sync.sync(geo, None)
    assert not sync.free(q, 0.0)
