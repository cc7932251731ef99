"""The factory's ladder is held by a side rail (grasps.rail_grasp_targets), carried and put down.

Its top (1.5 m) is beyond the arm's reach from the floor, so the rim-from-above grasp of wide
objects never works for it; these tests check the geometry of the rail targets, that the old
top grasp really is out of reach (the reason for the rail), that IK reaches a rail from the
floor, and that the ladder carried to the long shelf, dropped there and climbed validates.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes import grasps as gr
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene
from tamp.state import Pose

pytestmark = pytest.mark.drake


@pytest.fixture(scope="module")
def factory9():
    scene = load_scene("factory", 9)
    return scene, DrakeOracle(scene, cache=False), initial_state(scene)


def _in_box(p, t: gr.ToolTarget, tol: float = 2e-3) -> bool:
    return all(lo - tol <= v <= hi + tol for v, lo, hi in zip(p, t.lower, t.upper))


# ---------------------------------------------------------------------- target geometry


@pytest.mark.parametrize("yaw", [0.0, 0.4, math.pi / 2])
def test_ladder_targets_are_level_grasps_of_its_vertical_edges(factory9, yaw):
    scene = factory9[0]
    ladder = scene.catalogue["ladder"]
    l, w, h = ladder.size
    pose = Pose(3.0, 4.0, 0.0, yaw)
    targets = gr.grasp_targets(ladder, pose)
    assert len(targets) == 8 and all(t.label.startswith("rail_") for t in targets)
    c, s = math.cos(yaw), math.sin(yaw)
    for t in targets:
        # every target at arm height, far below the top the arm cannot reach
        assert pose.z + 0.5 <= t.lower[2] < t.upper[2] <= pose.z + h - 0.3
        into = np.array(next(v for vt, v, lo, hi in t.align if vt == gr._Z and hi < 1.0))
        assert abs(into[2]) < 1e-12                              # a horizontal approach
        # the tool point, in the ladder's frame: on a corner's vertical edge (across the edge),
        # just inside the face the gripper points into (the fingertips past it, the palm outside)
        d = t.centre[:2] - np.array([pose.x, pose.y])
        u = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        n_local = np.array([c * into[0] + s * into[1], -s * into[0] + c * into[1]])
        k = int(np.argmax(np.abs(n_local)))                        # the face's normal axis
        half = np.array([l, w]) / 2
        assert abs(abs(u[1 - k]) - half[1 - k]) < 1e-9            # at the edge
        depth = half[k] - abs(u[k])                                # tool frame inside the face
        assert 0.0 < depth + gr.FINGERTIP <= 0.08                 # fingertips a few cm past it
        assert depth < gr.PALM                                     # the palm outside the face
        assert np.sign(u[k]) == -np.sign(n_local[k])               # pointing into the ladder
    # the four edges, each from its two faces
    assert len({(round(t.centre[0], 6), round(t.centre[1], 6)) for t in targets}) == 8


def test_other_wide_objects_keep_their_grasps_from_above():
    for domain in ("factory", "home"):
        cat = load_scene(domain, 1).catalogue
        for name, o in cat.objects.items():
            if not o.has("movable") or name == "ladder":
                continue
            labels = [t.label for t in gr.grasp_targets(o, Pose(1.0, 1.0, 0.0, 0.0))]
            assert not any(lb.startswith("rail_") for lb in labels), (domain, name)


def test_place_targets_follow_the_rail_grasp(factory9):
    ladder = factory9[0].catalogue["ladder"]
    pose = Pose(2.0, 2.0, 0.0, 0.0)
    grasp, place = gr.grasp_targets(ladder, pose), gr.place_targets(ladder, pose)
    assert [p.label for p in place] == ["place_" + g.label for g in grasp]
    for g, p in zip(grasp, place):
        assert p.lower[2] == pytest.approx(g.lower[2] + gr.PLACE_LIFT)


# ---------------------------------------------------------------------- IK on factory 9


def test_ladder_top_is_out_of_reach_from_the_floor(factory9):
    """The grasp wide objects get (the edge from above at their top) fails IK on the ladder."""
    scene, oracle, state = factory9
    ladder, pose = scene.catalogue["ladder"], state.poses["ladder"]
    # a 0.3 m slab whose top is the ladder's top gets exactly the edge-from-above targets
    slab = dataclasses.replace(ladder, size=(ladder.size[0], ladder.size[1], 0.3))
    top = gr.grasp_targets(slab, Pose(pose.x, pose.y, pose.z + ladder.size[2] - 0.3, pose.yaw))
    assert top and all(t.label.startswith("edge_") and t.lower[2] > 1.4 for t in top)
    world, ik = oracle.ik_world(state)
    ignore = [g for g in world.geometry_ids["ladder"]]
    assert ik.reach(top, 0.0, seed=0, ignore=ignore, allowed=oracle.on_floor) is None


def test_oracle_grasps_the_ladder_by_a_rail_from_the_floor(factory9):
    scene, oracle, state = factory9
    ans = oracle.grasp(state, "ladder", "floor")
    assert ans.ok, "no rail grasp of the ladder from the floor"
    sol = ans.solution
    assert sol.level_z == 0.0 and sol.target.startswith("rail_")
    target = next(t for t in gr.grasp_targets(scene.catalogue["ladder"], state.poses["ladder"])
                  if t.label == sol.target)
    world, ik = oracle.ik_world(state)
    ctx = world.new_context()
    world.set_robot(sol.q9, sol.level_z, ctx)
    X_WT = world.gripper_pose(ctx) @ world.robot.tool_frame.GetFixedPoseInBodyFrame()
    assert _in_box(X_WT.translation(), target)
    assert abs(X_WT.rotation().matrix()[2, 2]) < math.sin(gr.ANGLE_TOL) + 1e-3   # tool z level


# ---------------------------------------------------------------------- carried and dropped


@pytest.mark.slow
def test_ladder_carried_to_the_long_shelf_dropped_and_climbed_validates(factory9):
    scene, oracle, _ = factory9
    steps = (("move_to_object", "ladder", "floor"), ("pick_up", "ladder", "floor"),
             ("move_to", "long_shelf", "floor"), ("drop_climbable", "ladder", "long_shelf", "floor"),
             ("climb_up", "ladder", "long_shelf", "floor"))
    plan = Plan(tuple(Step(s[0], tuple(s[1:]), 0.0) for s in steps), scene.domain, scene.name, "")
    r = refine_plan(scene, plan, None, seed=0, time_limit=150, oracle=oracle, simplify=False, validate=True)
    assert isinstance(r, RefinedPlan), str(r)     # refine_plan validated it on the real geometry
    picked, dropped = r.steps[1].after, r.steps[3].after
    assert picked.grasp is not None and picked.grasp.name == "ladder"
    assert dropped.grasp is None
    p, shelf = dropped.poses["ladder"], scene.poses["long_shelf"]
    assert p.z == pytest.approx(0.0, abs=0.02)                          # standing on the floor
    assert math.hypot(p.x - shelf.x, p.y - shelf.y) < 1.6               # by the long shelf
    assert math.hypot(p.x - scene.poses["ladder"].x, p.y - scene.poses["ladder"].y) > 0.3   # moved
    assert r.final.level == "ladder" and r.final.level_z == pytest.approx(1.5)
