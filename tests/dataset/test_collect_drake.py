"""Plan collection on the real planner: resume without loss, dask equals serial, the tool table where
geometry decides, required and excluded tools, augmentation checked on geometry."""

from __future__ import annotations

import pytest

from learning.dataset import records
from learning.dataset.augment import Replay, removal_copies, replay
from learning.dataset.collect import Job, run
from learning.dataset.table import CollectSettings, collect_pair

QUICK = CollectSettings(time_limit=40.0, anytime=False)


class Interrupt(Exception):
    pass


def _strip(recs):
    """Records without what differs between runs (wall times, planning statistics)."""
    out = []
    for r in recs:
        r = {k: v for k, v in r.items() if k not in ("planning_s", "wall_s", "stats", "lines")}
        out.append(r)
    return sorted(out, key=lambda r: (r["kind"], r["id"]))


def test_interrupted_run_resumes_with_nothing_lost_or_duplicated(tmp_path):
    jobs = [Job("home", 1, "light_off"), Job("home", 2, "light_off")]
    seen = []

    def stop_after_first(job, recs, done, total):
        if job is not None:
            seen.append(job.id)
            raise Interrupt          # as Ctrl-C after the first pair was written

    with pytest.raises(Interrupt):
        run(tmp_path, jobs, QUICK, on_pair=stop_after_first)
    first = records.load(tmp_path)
    assert first.done == {seen[0]}
    with pytest.raises(Exception, match="--resume"):
        run(tmp_path, jobs, QUICK)
    ds = run(tmp_path, jobs, QUICK, resume=True)
    assert ds.done == {j.id for j in jobs}
    ids = [(r["kind"], r["id"]) for r in ds.plans + ds.cells + ds.pairs]
    assert len(ids) == len(set(ids))
    again = [r for r in ds.plans + ds.cells if r["id"].startswith(seen[0] + "/") and r.get("source") != "removal"]
    assert _strip(again) == _strip([r for r in first.plans + first.cells])
    # every plan is augmented once, the removal copies naming the plan they come from
    origins = {p["origin"] for p in ds.plans if p["source"] == "removal"}
    assert origins == {p["id"] for p in ds.plans if p["source"] == "table"}


@pytest.mark.slow
def test_dask_workers_give_the_serial_records(tmp_path):
    jobs = [Job("home", 1, "light_off"), Job("home", 1, "weight_on_paper")]
    serial = run(tmp_path / "serial", jobs, QUICK)
    dask = run(tmp_path / "dask", jobs, QUICK, workers=2)
    assert _strip(serial.plans + serial.cells) == _strip(dask.plans + dask.cells)


@pytest.mark.slow
def test_tool_table_milk_on_the_fridge_needs_a_climbable():
    """home/1: the milk is on top of the fridge, out of the arm's reach from the floor. (Standing on
    the chair's top, the robot does not set it into the fridge within a cell's 45 s; the stick fetches
    it down too.) The stool's cell plans in ~38 s of a quiet core, so the cells get 180 s here: beside
    another CPU-bound process 45 s ran out while refining, and 90 s beside three on a machine that
    ran the planner 2.7x slower than that morning's (the limit is wall time)."""
    recs = collect_pair("home", 1, "milk_in_fridge", CollectSettings(time_limit=180.0))
    cells = {r["cell"]: r for r in recs if r["kind"] == "cell"}
    assert cells["none"]["status"] == "failed" and cells["none"]["failure"] == "no_symbolic_plan"
    for climbable in ("stool",):
        assert cells[climbable]["status"] == "planned", cells[climbable]["reason"]
        assert climbable in cells[climbable]["tools"]
    for p in (r for r in recs if r["kind"] == "plan"):
        # the plan uses its cell's tools and no other, and anytime never returns worse than its first plan
        assert set(p["tools"]) == set(p["allowed"])
        assert p["execution_time"] <= p["stats"]["first_duration"] + 1e-3


@pytest.mark.slow
def test_tool_table_without_the_vacuum_leaves_the_mop():
    recs = collect_pair("home", 1, "clean_dirt", CollectSettings(time_limit=45.0, anytime=False),
                        removed=("vacuum",))
    cells = {r["cell"]: r for r in recs if r["kind"] == "cell"}
    assert "vacuum" not in cells and cells["none"]["status"] == "failed"
    assert cells["mop"]["status"] == "planned"
    assert all(p["removed"] == ["vacuum"] for p in recs if p["kind"] == "plan")


@pytest.mark.slow
def test_required_tool_is_used_and_excluded_tools_stay_as_obstacles():
    from planners.tamp_search import plan_tamp
    from planners.tool_use import tool_names, tools_in_plan
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene

    sc = load_scene("home", 1)
    st = initial_state(sc)
    goal = goal_from_key("home", "fruits_in_cupboard", st)
    others = sorted((tool_names(sc.catalogue) & set(st.objects)) - {"tray"})
    r = plan_tamp(sc, goal, seed=0, time_limit=60, exclude=others, require=["tray"])
    assert r.solved, r.reason
    assert tools_in_plan(r.plan, goal, sc.catalogue) == ["tray"]
    assert not {a for s in r.plan.steps for a in s.args} & set(others)
    # the tools kept out are still in the world the plan was validated in
    assert set(others) <= set(r.refined.initial.poses)
    with pytest.raises(Exception, match="kept out"):
        plan_tamp(sc, goal, exclude=["tray"], require=["tray"])


def test_removal_copies_validate_on_the_reduced_scene_and_replays_are_checked():
    from planners.tamp_search import plan_tamp
    from planners.tool_use import goal_objects
    from planners.validate import validate_plan
    from tamp.goal_parser import goal_from_key
    from tamp.scenes import initial_state, load_scene, without_objects

    sc = load_scene("home", 1)
    goal = goal_from_key("home", "light_off", initial_state(sc))
    r = plan_tamp(sc, goal, seed=0, time_limit=40)
    assert r.solved
    rec = {"id": "home/1/light_off/none/s0", "domain": "home", "scene": 1, "source": "table",
           "goal": {"key": "light_off", "text": goal.text, "constraints": []}, "allowed": [], "tools": [],
           "plan": [[s.action, *s.args] for s in r.plan.steps], "execution_time": r.refined.duration}
    for copy in removal_copies(rec, sc, goal_objects(goal), seed=0)[:2]:
        small = without_objects(sc, copy["removed"])
        rep = validate_plan(small, _without(r.refined, copy["removed"]), goal)
        assert rep.ok, rep.failures
    # replayed in another scene: kept only when it refines and validates there
    out = replay(Replay(rec, 2), seed=0)
    attempt = out[-1]
    assert attempt["kind"] == "attempt" and attempt["method"] == "replay"
    kept = [p for p in out if p["kind"] == "plan"]
    assert attempt["kept"] == bool(kept)
    if kept:
        assert kept[0]["scene"] == 2 and kept[0]["source"] == "replay" and kept[0]["execution_time"] > 0
    stool = dict(rec, id="home/1/milk_in_fridge/stool/s0", plan=[["move_to", "stool", "floor"],
                                                                 ["pick_up", "stool", "floor"]])
    assert "stool" not in initial_state(load_scene("home", 3)).objects
    out = replay(Replay(stool, 3), seed=0)          # home/3 has no stool
    assert out[-1]["kept"] is False and out[-1]["reason"].startswith("symbolic") and "stool" in out[-1]["reason"]


def _without(refined, names):
    """The refined plan with the removed objects out of its recorded geometric states."""
    import dataclasses

    def geo(g):
        return dataclasses.replace(g, poses={k: v for k, v in g.poses.items() if k not in names})

    steps = tuple(dataclasses.replace(s, after=geo(s.after)) for s in refined.steps)
    return dataclasses.replace(refined, initial=geo(refined.initial), steps=steps)


@pytest.mark.slow
def test_plan_cli_with_a_required_tool_and_anytime(tmp_path):
    import json

    from typer.testing import CliRunner

    from tamp.cli.main import app

    out = tmp_path / "p.json"
    r = CliRunner().invoke(app, ["plan", "-d", "home", "-s", "1", "-g", "clean_dirt", "--use", "mop",
                                 "--anytime", "--travel-costs", "--json", str(out)])
    assert r.exit_code == 0, r.output
    doc = json.loads(out.read_text())
    steps = doc["refined"]["plan"]["steps"]
    assert any(s["action"].startswith("clean") and "mop" in s["args"] for s in steps)
    # every validated plan is in the timeline, in time order; the returned one is the best of them
    acc = doc["stats"]["accepted"]
    assert len(acc) == doc["stats"]["plans_accepted"] >= 1
    assert [t for t, _ in acc] == sorted(t for t, _ in acc) and acc[0][1] == doc["stats"]["first_duration"]
    assert doc["refined"]["duration"] == pytest.approx(min(d for _, d in acc), abs=1e-3)
