"""Plan files as a trusted boundary (issue 21): every claim a file makes is checked on load, the goal is the
constraints as written, and the scene is found by its content wherever the plan is read from."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from planners.plan_file import load_plan_file, save_plan_file, scene_digest
from tamp.errors import TampError
from tamp.scenes import load_scene, load_scene_file, scene_path
from test_plan_json import _result


@pytest.fixture()
def saved(tmp_path):
    res = _result(load_scene("home", 1))
    return res, save_plan_file(res, tmp_path / "plan.json")


def _edit(path, change) -> None:
    d = json.loads(path.read_text())
    change(d)
    path.write_text(json.dumps(d))


def test_the_old_import_path_still_works():
    from planners import tamp_search
    assert tamp_search.load_plan_file is load_plan_file and tamp_search.save_plan_file is save_plan_file


def test_constraints_edited_under_an_unchanged_key_are_rejected(saved):
    _, path = saved
    _edit(path, lambda d: d["goal"].update(constraints=["in(milk, cupboard)"]))
    with pytest.raises(TampError, match=r"do not match goal key 'light_off'.*in\(milk, cupboard\)"):
        load_plan_file(path)


def test_without_a_key_the_goal_is_the_constraints_as_written(saved):
    _, path = saved
    _edit(path, lambda d: d["goal"].update(key="", constraints=["in(milk, cupboard)"]))
    pf = load_plan_file(path)
    assert [str(c) for c in pf.goal.constraints] == ["in(milk, cupboard)"] and pf.goal_key is None


@pytest.mark.parametrize("change, message", [
    (lambda d: d["refined"]["final"]["poses"]["banana"].__setitem__(0, 9.0), "refined.final is not the state after"),
    (lambda d: d["steps"][0].update(duration=0.5), r"steps\[0\].duration"),
    (lambda d: d["steps"][1].update(args=["light_switch", "stool"]), r"steps\[1\].args"),
    (lambda d: d["steps"][0].update(planners=["PRM"]), r"steps\[0\].planners"),
    (lambda d: d["steps"].pop(), "summaries for 2 refined steps"),
    (lambda d: d.update(actions=3), "actions 3"),
    (lambda d: d.update(tools=["stool"]), "tools"),
    (lambda d: d["refined"]["steps"][1].update(start_time=5.0), "step 2 starts at 5.0"),
    (lambda d: d["refined"]["plan"]["steps"][0].update(args=["light_switch", "upper_floor"]), "symbolic plan says"),
    (lambda d: d["refined"].update(duration=1.0), "refined.duration"),
    (lambda d: d.update(duration=float("nan")), "finite number"),
    (lambda d: d["goal"].update(constraints=[]), "empty"),
    (lambda d: d["goal"].update(constraints=[3]), "each must be a string"),
    (lambda d: d["goal"].update(key="nope", constraints=["not switched_on(light_switch)"]), "unknown goal id"),
    (lambda d: d.update(scene_digest=123), "scene_digest must be a string"),
])
def test_every_claim_that_follows_from_the_steps_is_checked(saved, change, message):
    _, path = saved
    _edit(path, change)
    with pytest.raises(TampError, match=message) as e:
        load_plan_file(path)
    assert "\n" not in str(e.value) and str(path) in str(e.value)


def _user_scene(tmp_path):
    d = tmp_path / "scenes"
    d.mkdir()
    p = d / "mine.yaml"
    # (not the shipped file's bytes: the shipped scene would match its digest)
    p.write_text(scene_path("home", 1).read_text() + "# my copy\n")
    return load_scene_file(p)


def test_scene_path_is_stored_resolved_and_found_from_another_folder(tmp_path, monkeypatch):
    res = _result(load_scene("home", 1))
    monkeypatch.chdir(tmp_path)
    sc = load_scene_file(os.path.relpath(_user_scene(tmp_path).path, tmp_path))
    assert not os.path.isabs(sc.path)
    res = type(res)(res.refined, res.stats, res.reason, sc, res.goal, seed=res.seed)
    out = tmp_path / "plans"
    save_plan_file(res, out / "plan.json")
    rec = json.loads((out / "plan.json").read_text())
    assert os.path.isabs(rec["scene_file"]) and rec["scene_file_relative"] == "../scenes/mine.yaml"
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert load_plan_file(out / "plan.json").scene.path == rec["scene_file"]
    # plan and scene moved together: found relative to the plan file
    moved = tmp_path / "moved"
    shutil.copytree(tmp_path / "scenes", moved / "scenes")
    shutil.copytree(out, moved / "plans")
    shutil.rmtree(tmp_path / "scenes")
    pf = load_plan_file(moved / "plans" / "plan.json")
    assert pf.scene.path.endswith(os.path.join("moved", "plans", "..", "scenes", "mine.yaml"))
    assert scene_digest(pf.scene) == rec["scene_digest"]


def test_an_edited_scene_is_named_with_what_was_tried(tmp_path):
    res = _result(load_scene("home", 1))
    sc = _user_scene(tmp_path)
    res = type(res)(res.refined, res.stats, res.reason, sc, res.goal, seed=res.seed)
    path = save_plan_file(res, tmp_path / "plan.json")
    p = tmp_path / "scenes" / "mine.yaml"
    p.write_text(p.read_text().replace("stool: {on: floor, at: [1.6, 7.6]}", "stool: {on: floor, at: [1.7, 7.6]}"))
    with pytest.raises(TampError, match="another version of scene home/1.*mine.yaml"):
        load_plan_file(path)


def test_the_anytime_stats_round_trip(tmp_path):
    """The statistics main's anytime search added are written and read back as they were."""
    from planners.tamp_search import TampStats

    res = _result(load_scene("home", 1))
    stats = TampStats(anytime=True, plans_accepted=3, anytime_searches=2, first_s=1.25, first_duration=9.5)
    res = type(res)(res.refined, stats, res.reason, res.scene, res.goal, seed=res.seed)
    pf = load_plan_file(save_plan_file(res, tmp_path / "plan.json"))
    assert TampStats.from_dict(pf.stats) == stats
