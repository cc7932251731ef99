"""Pulling a thing off far furniture with a stick as it is really held (picked up crosswise).

home/9: the paper lies beyond the arm's reach on the big table. The oracle's fact models a stick
held along the gripper; the refiner holds it crosswise (its far end ~0.8 m off the gripper's
side), so the pull is solved again for the real grasp (refine.manip `_solve_tip`, mode "pull",
grasps.held_pull_targets) from a base where the paper has a floor spot to land on (refine.pull).
The book lies between the paper and every edge the stick can drag it over: it is fetched first
(issue 20: a pulled object's path is checked), and the direct pull fails naming it.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.math import RigidTransform

from drake_scenes import grasps as gr
from drake_scenes.world import build_world
from planners.motion_plan import RefinedPlan
from planners.refine import refine_plan, symbolic_states
from planners.refine.pull import edge_distance
from planners.validate import validate_plan
from tamp.catalogue import load_catalogue
from tamp.footprint import Footprint
from tamp.plan import Step
from tamp.scenes import load_scene
from tamp.state import Pose
from _plans import as_plan, drag_length  # tests/drake is on sys.path (rootdir-relative import mode)

pytestmark = pytest.mark.drake

PULL = (
    ("move_to_object", ("stick", "floor")),
    ("pick_up", ("stick", "floor")),
    ("move_to", ("table_big", "floor")),
    ("pull_with", ("book", "table_big", "floor", "stick", "floor")),
    ("pull_with", ("paper", "table_big", "floor", "stick", "floor")),
    ("drop", ("stick", "table_big", "floor")),
)
PAPER = 4          # the index of the paper's pull in PULL


def test_held_pull_target_keeps_the_real_tip_level_just_above_the_support():
    paper = load_catalogue("home")["paper"]
    pose = Pose(6.74, 5.2, 0.72, 0.0)            # on the big table's top
    tip, axis = np.array([-0.83, 0.07, 0.15]), np.array([-0.98, 0.1, 0.15])   # crosswise in the tool frame
    (t,) = gr.held_pull_targets(paper, pose, tip, axis, radius=0.015, approach=0.06)
    assert np.allclose(t.point_in_tool, tip)
    # the stick's underside 1 cm or more above the table top, the tip within the sheet's footprint
    assert t.lower[2] - 0.015 >= pose.z + 0.01 - 1e-9 and t.upper[2] < pose.z + 0.1
    assert abs(t.centre[0] - pose.x) < 1e-9 and t.upper[0] - t.lower[0] < min(paper.size[:2])
    ((v_tool, v_world, lo, hi),) = t.align
    assert np.allclose(np.linalg.norm(v_tool), 1.0) and np.allclose(v_world, (0.0, 0.0, 1.0))
    assert lo < np.pi / 2 < hi and hi - lo <= 0.7 + 1e-9      # near level, either way


def test_held_pull_target_on_a_tall_thing_lies_within_the_approach_of_its_top():
    drill = load_catalogue("factory")["drill"]           # 0.22 m tall: its middle is deeper than LIFT
    pose = Pose(3.0, 0.6, 0.7, 0.0)
    tip, axis = np.array([-0.83, 0.07, 0.15]), np.array([-0.98, 0.1, 0.15])
    (t,) = gr.held_pull_targets(drill, pose, tip, axis, radius=0.015, approach=0.06)
    top = pose.z + drill.size[2]
    # the stick's underside less than the approach below the top: lifted that far, it is clear
    assert t.lower[2] - 0.015 + 0.06 > top and t.upper[2] < top + 0.06


@pytest.fixture(scope="module")
def pulled():
    scene = load_scene("home", 9)
    plan = as_plan(scene, [Step(a, args, 1.0) for a, args in PULL])
    return scene, plan, refine_plan(scene, plan, None, seed=0, time_limit=90, simplify=False)


def test_stick_pulls_the_paper_off_the_big_table_home_9(pulled):
    scene, plan, r = pulled
    # before: "no arm path ... (goal configuration is invalid)": the oracle's posture stood the
    # crosswise stick up from the hand, its short end through the table top
    assert isinstance(r, RefinedPlan), str(r)
    rep = validate_plan(scene, r, None, symbolic_states(scene, plan)[1:])
    assert rep.ok, str(rep)
    p, s = r.steps[PAPER].after.poses["paper"], scene.catalogue["paper"].size
    t, o = scene.poses["table_big"], scene.catalogue["table_big"]
    assert p.z == pytest.approx(0.0, abs=1e-9)
    table = Footprint(t.x, t.y, o.size[0], o.size[1], t.yaw)
    assert not table.overlaps(Footprint(p.x, p.y, s[0], s[1], p.yaw))
    # the tip dragged it all the way past the table's edge (before the drag's check it could end
    # 1.3 m short when neither the arm nor the base could go on)
    start = scene.poses["paper"]
    d = np.array([p.x - start.x, p.y - start.y])
    assert drag_length(scene, r.steps[PAPER], start, p) >= edge_distance(table, start, d / np.linalg.norm(d))


def test_the_real_stick_tip_is_on_the_paper_when_it_pulls(pulled):
    scene, plan, r = pulled
    assert isinstance(r, RefinedPlan), str(r)
    pull = r.steps[PAPER]
    (seg,) = [s for s in pull.segments if s.kind == "approach"]
    world = build_world(scene)
    ctx = world.new_context()
    world.set_robot(seg.path.goal, seg.level_z, ctx)
    X_WO = world.gripper_pose(ctx) @ RigidTransform(np.reshape(seg.grasp.X_GO, (4, 4)))
    length, half = scene.catalogue["stick"].size[0], 0.5 * scene.catalogue["stick"].size[2]
    ends = [X_WO.multiply([sx * 0.5 * length, 0.0, half]) for sx in (1.0, -1.0)]
    paper = scene.poses["paper"]
    tip = min(ends, key=lambda e: np.hypot(e[0] - paper.x, e[1] - paper.y))
    size = scene.catalogue["paper"].size
    lx, ly = Footprint(paper.x, paper.y, size[0], size[1], paper.yaw).to_local(tip[0], tip[1])
    assert abs(lx) <= 0.5 * size[0] - 0.02 and abs(ly) <= 0.5 * size[1] - 0.02   # well on the sheet
    assert paper.z < tip[2] < paper.z + 0.1


@pytest.mark.slow
def test_the_paper_pulled_with_the_book_in_its_way_fails_naming_the_book():
    from planners.blocked import Kind
    scene = load_scene("home", 9)
    direct = [st for st in PULL if st[1][0] != "book"]
    plan = as_plan(scene, [Step(a, args, 1.0) for a, args in direct])
    r = refine_plan(scene, plan, None, seed=0, time_limit=90, simplify=False)
    assert not isinstance(r, RefinedPlan)
    assert r.blocked.kind is Kind.PATH_BLOCKED and "book" in r.blocked.others, str(r)
    assert r.step_index == direct.index(("pull_with", ("paper", "table_big", "floor", "stick", "floor")))
