"""A sheet stuck on a wall rests flat against the wall's face in every geometric world.

home/10 stick_paper: before, the stuck paper rested as a horizontal slab at the sheet's
centre (a Pose keeps only a yaw), reaching ~20 cm into the room, and the hand backing off
the wall ended inside it ("the robot still touches something at the end of stick").
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes.collision import DEFAULT_INFLATE
from drake_scenes.reach import DrakeOracle
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan, symbolic_states
from planners.refine.worlds import fast_sync, val_sync
from planners.task_search import search
from planners.validate import validate_plan
from tamp.actions import ActionModel
from tamp.geometry_oracle import MetricFactTable
from tamp.goals import canonical_goals, ground_goal
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake

OBJECTS = ["paper", "tape", "shelf", "table_small", "wall_east"]


@pytest.fixture(scope="module")
def stuck():
    """home/10 stick_paper refined (symbolic plan over OBJECTS with the metric facts)."""
    scene = load_scene("home", 10)
    state = initial_state(scene)
    goal = ground_goal(canonical_goals("home")["stick_paper"], state)
    r = search(state, goal, model=ActionModel(state, MetricFactTable(scene.catalogue), objects=OBJECTS),
               time_budget=30)
    assert r.solved, r.stats.reason
    refined = refine_plan(scene, r.plan, goal, seed=0, time_limit=90, oracle=DrakeOracle(scene), simplify=False,
                          validate=False)
    assert isinstance(refined, RefinedPlan), str(refined)
    k = next(k for k, rs in enumerate(refined.steps) if rs.step.action == "stick")
    return scene, r.plan, goal, refined, k


def _corners_off_face(scene, X: np.ndarray, name: str, wall: str) -> np.ndarray:
    """Signed distances of the object's box corners (rest transform X) from the wall's room face."""
    cat = scene.catalogue
    wp, w = scene.poses[wall], cat[wall]
    n = np.array([-np.sin(wp.yaw), np.cos(wp.yaw), 0.0])
    if n @ (np.array([3.5, 6.0, 0.0]) - [wp.x, wp.y, 0.0]) < 0:
        n = -n                                       # towards the room
    face = np.array([wp.x, wp.y, 0.0]) + 0.5 * w.size[1] * n
    l, wd, h = cat[name].size
    c = np.array([[sx * l / 2, sy * wd / 2, z] for sx in (-1, 1) for sy in (-1, 1) for z in (0.0, h)])
    return (c @ X[:3, :3].T + X[:3, 3] - face) @ n


def test_the_stuck_sheet_rests_flat_on_the_wall_face(stuck):
    scene, plan, goal, refined, k = stuck
    after = refined.steps[k].after
    X = after.tilt("paper")
    assert X is not None, "the stuck paper rests upright (as a slab)"
    d = _corners_off_face(scene, X, "paper", "wall_east")
    thin = min(scene.catalogue["paper"].size)
    assert d.min() > -0.002, f"the sheet is {-d.min() * 100:.1f} cm inside the wall"
    assert d.min() < 0.01, f"the sheet rests {d.min() * 100:.1f} cm off the wall"
    assert d.max() < thin + 0.01, f"the sheet sticks {d.max() * 100:.1f} cm into the room"
    p = after.poses["paper"]
    assert np.allclose([p.x, p.y, p.z], X[:3, 3])     # the Pose keeps the same origin


def test_the_robot_ends_the_stick_step_clear_of_everything_on_the_real_geometry(stuck):
    scene, plan, goal, refined, k = stuck
    after = refined.steps[k].after
    vs = val_sync(scene)
    vs.sync(after, after.grasp)
    assert vs.free(after.q9, after.level_z)
    fs = fast_sync(scene, 0.0)
    fs.sync(after, after.grasp)
    assert fs.fc.free(after.q9, after.level_z)
    for inflate in (0.0, DEFAULT_INFLATE):      # the planner's worlds hold the sheet where it rests
        fs = fast_sync(scene, inflate)
        fs.sync(after, after.grasp)
        assert np.allclose(fs.fc.moved["paper"].GetAsMatrix4(), after.tilt("paper"))


def test_the_refined_plan_validates_and_a_moved_sheet_does_not(stuck):
    scene, plan, goal, refined, k = stuck
    syms = symbolic_states(scene, plan)[1:]
    rep = validate_plan(scene, refined, goal, syms)
    assert rep.ok, str(rep)
    # the sheet resting 10 cm along the wall from where the hand let it go is caught
    rs = refined.steps[k]
    X = rs.after.tilt("paper").copy()
    X[2, 3] += 0.1
    p = rs.after.poses["paper"]
    after = dataclasses.replace(rs.after, poses={**dict(rs.after.poses), "paper": dataclasses.replace(p, z=p.z + 0.1)},
                                tilted={"paper": tuple(X.reshape(-1))})
    moved = dataclasses.replace(refined, steps=refined.steps[:k] + (dataclasses.replace(rs, after=after),)
                                + refined.steps[k + 1:])
    bad = validate_plan(scene, moved, goal, syms)
    assert any("'paper' released" in f for f in bad.failures), bad.failures


def _shifted(refined, k, d):
    """`refined` with step k's stuck paper resting `d` (m, world) away from where it rests."""
    rs = refined.steps[k]
    X = rs.after.tilt("paper").copy()
    X[:3, 3] += d
    p = rs.after.poses["paper"]
    after = dataclasses.replace(rs.after, poses={**dict(rs.after.poses), "paper": dataclasses.replace(
        p, x=p.x + d[0], y=p.y + d[1], z=p.z + d[2])}, tilted={"paper": tuple(X.reshape(-1))})
    return dataclasses.replace(refined, steps=refined.steps[:k] + (dataclasses.replace(rs, after=after),)
                               + refined.steps[k + 1:])


def test_a_sheet_pressed_onto_the_wall_along_its_normal_is_where_it_was_let_go(stuck):
    """The release check lets a stuck sheet travel up to STUCK_PRESS_MAX along the wall's normal
    (pressed onto it), not across it."""
    from planners.validate import RELEASE_TOL, STUCK_PRESS_MAX

    scene, plan, goal, refined, k = stuck
    syms = symbolic_states(scene, plan)[1:]
    normal = refined.steps[k].after.tilt("paper")[:3, int(np.argmin(scene.catalogue["paper"].size))]
    across = np.cross(normal, [0.0, 0.0, 1.0])
    # 1.5 cm further along the normal than it rests now: still within the press, so still valid
    rep = validate_plan(scene, _shifted(refined, k, 0.015 * normal), goal, syms)
    assert not any("'paper' released" in f for f in rep.failures), rep.failures
    for d in ((STUCK_PRESS_MAX + 0.03) * normal, (RELEASE_TOL + 0.01) * across):
        bad = validate_plan(scene, _shifted(refined, k, d), goal, syms)
        assert any("'paper' released" in f for f in bad.failures), (d, bad.failures)


def test_the_replay_shows_the_sheet_flat_on_the_wall(stuck):
    from tamp.cli.plan import replay_frames
    scene, plan, goal, refined, k = stuck
    last = replay_frames(scene, refined, fps=2.0)[-1]
    assert np.allclose(last.objects["paper"].GetAsMatrix4(), refined.steps[k].after.tilt("paper"))
