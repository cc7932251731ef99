"""The plan file (docs/plan_schema.md): round trip, and a clear error for every corrupt or mismatched file."""

from __future__ import annotations

import json
import numpy as np
import pytest

from planners.geo_state import GeoState, Grasp
from planners.motion_plan import RefinedPlan, RefinedStep, Segment
from planners.paths import Path as QPath
from planners.tamp_search import (PLAN_FORMAT, TampResult, TampStats, load_plan_file, plan_record,
                                  save_plan_file, scene_digest)
from tamp.errors import TampError
from tamp.goals import canonical_goals, ground_goal
from tamp.plan import Plan, Step
from tamp.scenes import initial_state, load_scene, load_scene_file, scene_path

TUCK = [0.0, -1.5, 2.4, -0.9, -1.57, 0.0]


def _result(scene) -> TampResult:
    """A two-step refined plan over real scene objects (a record to (de)serialise, not a planner output)."""
    state = initial_state(scene)
    goal = ground_goal(canonical_goals("home")["light_off"], state)
    x, y, yaw = scene.robot_start
    q0 = np.r_[x, y, yaw, TUCK]
    q1 = q0.copy()
    q1[0] += 1.0
    q2 = q1.copy()
    q2[4] += 0.5
    poses = {n: p for n, p in scene.poses.items() if not scene.catalogue[n].fixed}
    g0 = GeoState(tuple(q0), poses=poses)
    g1 = g0.with_q(q1)
    grasp = Grasp("milk", tuple(np.eye(4).reshape(-1)), (("apple", tuple(np.eye(4).reshape(-1))),))
    g2 = g1.with_q(q2).picked(grasp)
    s1 = Segment("base", QPath(np.array([q0, q1])), 2.0, 0.0, None, (), "RRTConnect", (0.0, 2.0))
    s2 = Segment("arm", QPath(np.array([q1, (q1 + q2) / 2, q2])), 1.0, 0.0, grasp, ("milk",), "straight",
                 (0.0, 0.5, 1.0))
    steps = (Step("move_to", ("light_switch", "floor"), 1.0, "move to"),
             Step("switch_off", ("light_switch", "floor"), 1.0, "switch off"))
    plan = Plan(steps, scene.domain, scene.name, goal.text)
    refined = RefinedPlan(plan, (RefinedStep(steps[0], (s1,), g1, 0.0), RefinedStep(steps[1], (s2,), g2, 2.0)),
                          g0, 7, {"steps": 2})
    stats = TampStats(nodes_expanded=3, refinements_tried=1, total_s=1.5, failures=["step 1 x: y"])
    return TampResult(refined, stats, "solved", scene, goal, seed=7)


@pytest.fixture()
def saved(tmp_path):
    scene = load_scene("home", 1)
    res = _result(scene)
    return res, save_plan_file(res, tmp_path / "plan.json")


def _rewrite(path, change) -> None:
    d = json.loads(path.read_text())
    change(d)
    path.write_text(json.dumps(d))


def test_round_trip_keeps_every_motion_and_stat(saved):
    res, path = saved
    pf = load_plan_file(path)
    assert pf.refined.to_dict() == res.refined.to_dict()
    assert pf.scene.name == "home/1" and pf.seed == 7
    assert pf.goal_text == res.goal.text and pf.goal_key == "light_off"
    assert pf.constraints == tuple(str(c) for c in res.goal.constraints)
    assert pf.stats["nodes_expanded"] == 3 and pf.stats["failures"] == ["step 1 x: y"]
    rec = pf.record
    assert rec["format"] == PLAN_FORMAT and rec["actions"] == 2 and rec["duration"] == pytest.approx(3.0)
    assert [s["start_time"] for s in rec["steps"]] == [0.0, 2.0]
    assert rec["steps"][0]["planners"] == ["RRTConnect"]
    assert rec["scene_digest"] == scene_digest(load_scene("home", 1))
    seg = pf.refined.steps[1].segments[0]
    assert seg.grasp.riders[0][0] == "apple" and seg.times == (0.0, 0.5, 1.0)


def test_writing_is_atomic_and_leaves_no_temporary(saved, tmp_path):
    res, path = saved
    save_plan_file(res, path)        # over an existing file
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]
    with pytest.raises(TampError, match="is a folder"):
        save_plan_file(res, tmp_path)


def test_no_plan_cannot_be_written():
    scene = load_scene("home", 1)
    res = _result(scene)
    res.refined = None
    with pytest.raises(TampError, match="no plan to write"):
        plan_record(res)


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(format="something-else"), "not a toolnet-tamp plan file"),
    (lambda d: d.update(version=99), "version 99 is not supported"),
    (lambda d: d.pop("seed"), "has no 'seed'"),
    (lambda d: d.update(scene="one"), "scene must be int"),
    (lambda d: d["goal"].pop("text"), "goal has no 'text'"),
    (lambda d: d["refined"].update(version=0), "refined-plan version 0"),
    (lambda d: d["refined"]["steps"][0]["segments"][0].update(waypoints=[[0.0] * 8, [0.0] * 8]),
     "9"),
    (lambda d: d["refined"]["steps"][1]["segments"][0].update(times=[0.0, 1.0]), "one per waypoint"),
    (lambda d: d["refined"]["steps"][1]["segments"][0].update(times=[0.0, 0.7, 0.4]), "non-decreasing"),
    (lambda d: d["refined"]["steps"][0]["segments"][0].update(duration=5.0), "disagrees with its times"),
    (lambda d: d.update(duration=10.0), "disagrees with its steps"),
    (lambda d: d["refined"]["steps"][0]["step"].update(args=["unicorn", "floor"]), "unicorn"),
    (lambda d: d["refined"]["steps"][0].pop("after"), "malformed refined plan"),
    (lambda d: d["refined"]["steps"][0]["after"].update(tilted=[["milk", [1.0, 0.0]]]), "16 numbers"),
    (lambda d: d["refined"]["steps"][0]["after"].update(tilted=[["fridge", [0.0] * 16]]), "no resting pose"),
    (lambda d: d.update(domain="kitchen"), "for a kitchen scene"),
    (lambda d: d.update(domain="kitchen", scene_file="/nowhere.yaml"), "cannot load the plan's scene"),
])
def test_corrupt_file_is_a_clear_error(saved, change, message):
    _, path = saved
    _rewrite(path, change)
    with pytest.raises(TampError, match=message) as e:
        load_plan_file(path)
    assert str(path) in str(e.value)


def test_truncated_or_missing_file(saved, tmp_path):
    _, path = saved
    text = path.read_text()
    path.write_text(text[: len(text) // 2])
    with pytest.raises(TampError, match="not valid JSON"):
        load_plan_file(path)
    with pytest.raises(TampError, match="not found"):
        load_plan_file(tmp_path / "nothing.json")
    path.write_text("[1, 2]")
    with pytest.raises(TampError, match="not a toolnet-tamp plan file"):
        load_plan_file(path)


def test_plan_for_a_changed_scene_is_rejected(tmp_path):
    scene_file = tmp_path / "scene.yaml"
    scene_file.write_text(scene_path("home", 1).read_text().replace("The milk is", "Here the milk is"))
    scene = load_scene_file(scene_file)
    path = save_plan_file(_result(scene), tmp_path / "plan.json")
    assert load_plan_file(path).scene.path == str(scene_file)
    scene_file.write_text(scene_file.read_text().replace("Here the milk is", "Now the milk is"))
    with pytest.raises(TampError, match="another version of scene home/1"):
        load_plan_file(path)
