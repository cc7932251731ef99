"""The collected data set without planning: records round-trip, torn journals, refusals, labels,
tool use, removal copies and the replay draw."""

from __future__ import annotations

import gzip
import json

import pytest
from typer.testing import CliRunner

from learning.dataset import records
from learning.dataset.augment import removable, removal_copies, replay_jobs
from learning.dataset.labels import NO_TOOL, pair_labels
from tamp.actions.uses import step_uses
from tamp.cli.main import app
from tamp.scenes import load_scene

S = records.SCHEMA


def _plan(pid: str, scene: int = 1, goal: str = "milk_in_fridge", tools=(), t: float = 30.0, steps=None, **kw):
    return dict(schema=S, kind="plan", id=pid, domain="home", scene=scene, scene_file="x", scene_digest="d",
                removed=[], source="table", origin=None, goal={"key": goal, "text": goal, "constraints": []},
                allowed=list(tools), tools=list(tools), plan=steps or [["move_to", "fridge", "floor"]],
                execution_time=t, seed=0, settings={}, stats={}, code_version="t", **kw)


def _cell(scene: int, goal: str, cell: str, tools, t, status="planned"):
    return dict(schema=S, kind="cell", id=f"home/{scene}/{goal}/{cell}", domain="home", scene=scene, goal=goal,
                cell=cell, allowed=list(tools), status=status, failure=None if status == "planned" else "time",
                reason="", tools=list(tools), execution_time=t, plan_id=None, planning_s=1.0)


def _pair(scene: int, goal: str):
    return dict(schema=S, kind="pair", id=records.pair_id("home", scene, goal), domain="home", scene=scene,
                goal=goal, cells=1, planned=1, plans=1, wall_s=1.0, settings={})


def test_records_round_trip_through_journal_and_pack(tmp_path):
    records.write_manifest(tmp_path, "home", complete=False)
    unit = [_plan("home/1/g/stool/s0", tools=["stool"]), _cell(1, "g", "stool", ["stool"], 30.0), _pair(1, "g")]
    records.append_pair(tmp_path, unit)
    ds = records.load(tmp_path, "home")
    assert ds.plans == [unit[0]] and ds.cells == [unit[1]] and ds.done == {"home/1/g"}
    packed = records.pack(tmp_path)
    assert not (tmp_path / records.JOURNAL).exists()
    again = records.load(tmp_path)
    assert again.plans == packed.plans == ds.plans and again.cells == ds.cells and again.pairs == ds.pairs


def test_torn_or_unclosed_journal_tail_drops_only_that_unit(tmp_path):
    records.write_manifest(tmp_path, "home")
    records.append_pair(tmp_path, [_plan("home/1/a/none/s0"), _pair(1, "a")])
    with open(tmp_path / records.JOURNAL, "a") as f:
        f.write(json.dumps(_plan("home/1/b/none/s0")) + "\n")       # a unit never closed (killed run)
        f.write('{"schema": 1, "kind": "pa')                         # and a torn line
    ds = records.load(tmp_path)
    assert [p["id"] for p in ds.plans] == ["home/1/a/none/s0"] and ds.done == {"home/1/a"}
    # the next append starts on a fresh line and is read back whole
    records.append_pair(tmp_path, [_plan("home/1/b/none/s0"), _pair(1, "b")])
    assert records.load(tmp_path).done == {"home/1/a", "home/1/b"}


def test_unit_cut_at_a_line_end_is_not_taken_in_with_the_next(tmp_path):
    records.write_manifest(tmp_path, "home")
    with open(tmp_path / records.JOURNAL, "a") as f:
        f.write(json.dumps(_plan("home/1/b/stool/s0", tools=["stool"])) + "\n")    # its unit's write cut here
    records.append_pair(tmp_path, [_plan("home/1/b/none/s0"), _pair(1, "b")])
    assert [p["id"] for p in records.load(tmp_path).plans] == ["home/1/b/none/s0"]


def test_corrupt_packed_file_and_foreign_folders_are_refused(tmp_path):
    records.write_manifest(tmp_path, "home")
    (tmp_path / records.PLANS).write_bytes(gzip.compress(b'{"kind": "plan"\n'))
    with pytest.raises(records.DataError, match=r"plans.jsonl.gz: line 1 is not valid JSON"):
        records.load(tmp_path)
    other = tmp_path / "f"
    records.write_manifest(other, "factory")
    with pytest.raises(records.DataError, match="holds 'factory' data, not 'home'"):
        records.check_folder(other, "home")
    (other / records.MANIFEST).write_text(json.dumps({"format": records.FORMAT, "schema": 99, "domain": "home"}))
    with pytest.raises(records.DataError, match="schema 99"):
        records.load(other)


def test_cli_bad_inputs_get_one_line_and_exit_2(tmp_path):
    runner = CliRunner()
    r = runner.invoke(app, ["collect", "--domain", "kitchen"])
    assert r.exit_code == 2 and "kitchen" in r.output and "Traceback" not in r.output
    r = runner.invoke(app, ["collect", "--domain", "home", "--goals", "milk_in_fridg"])
    assert r.exit_code == 2 and "milk_in_fridge" in r.output
    records.write_manifest(tmp_path, "factory")
    r = runner.invoke(app, ["collect", "--domain", "home", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "factory" in r.output
    (tmp_path / records.PLANS).write_bytes(b"not gzip")
    r = runner.invoke(app, ["data", "summary", str(tmp_path)])
    assert r.exit_code == 2 and "regenerate" in r.output and "Traceback" not in r.output


def test_labels_fastest_acceptable_and_no_tool_as_a_candidate():
    cells = [_cell(1, "g", "none", [], 40.0), _cell(1, "g", "stool", ["stool"], 33.0),
             _cell(1, "g", "chair", ["chair"], 41.0), _cell(1, "g", "stick", [], None, status="failed"),
             _cell(2, "g", "none", [], 10.0), _cell(2, "g", "tray", ["tray"], 12.4)]
    lab = pair_labels(cells, [_plan("home/1/g/x", tools=["mop"], scene=1, goal="g")])
    one, two = lab[(1, "g")], lab[(2, "g")]
    assert one.fastest == {"stool"} and one.best_time == 33.0
    assert one.acceptable == {"stool", NO_TOOL, "chair"}            # 40 and 41 <= 1.25 * 33
    assert one.lenient >= {"stool", "chair", NO_TOOL, "mop"}        # anything some plan used
    assert one.correct("chair") and not one.strict("chair") and not one.correct("stick")
    assert two.fastest == {NO_TOOL} and two.acceptable == {NO_TOOL, "tray"}
    assert not pair_labels([_cell(1, "g", "tray", ["tray"], 12.6), _cell(1, "g", "none", [], 10.0)])[(1, "g")].correct("tray")
    # a diverse plan (another seed) with the tray at 12.4 s makes the tray acceptable after all
    div = dict(_plan("home/1/g/tray/s0/div1", goal="g", tools=["tray"], t=12.4), source="diverse")
    assert pair_labels([_cell(1, "g", "tray", ["tray"], 12.6), _cell(1, "g", "none", [], 10.0)], [div])[(1, "g")].correct("tray")


def test_tool_use_picking_and_dropping_is_no_use():
    assert step_uses("pick_from", ("tray", "table_big", "floor")) == ("table_big", "floor")
    assert step_uses("drop_climbable", ("stool", "fridge", "floor")) == ()
    assert "tray" in step_uses("place_on_carrier", ("apple", "tray", "table_big", "floor"))
    assert "stool" in step_uses("climb_up", ("stool", "fridge", "floor"))
    assert "stick" in step_uses("pull_with", ("milk", "fridge", "top", "stick", "floor"))
    assert step_uses("move_to", ("fridge", "floor")) == ()


def test_removal_copies_take_only_untouched_objects_and_are_seeded():
    sc = load_scene("home", 1)
    steps = [["move_to", "fridge", "floor"], ["open", "fridge", "floor"]]
    plan = _plan("home/1/g/none/s0", steps=steps)
    cand = removable(sc, steps, {"milk"})
    assert cand and "fridge" not in cand and "milk" not in cand
    assert not any(sc.catalogue[n].fixed for n in cand)
    supports = {sup for (_, sup, _) in sc.supports.values()}
    assert not supports & set(cand)
    copies = removal_copies(plan, sc, {"milk"}, seed=3)
    assert len(copies) == 5 and len({tuple(c["removed"]) for c in copies}) == 5
    assert all(1 <= len(c["removed"]) <= 5 and set(c["removed"]) <= set(cand) for c in copies)
    assert all(c["source"] == "removal" and c["origin"] == plan["id"] and c["plan"] == steps for c in copies)
    assert removal_copies(plan, sc, {"milk"}, seed=3) == copies
    assert removal_copies(plan, sc, {"milk"}, seed=4) != copies


def test_replay_draw_is_seeded_skips_own_scene_and_done_attempts():
    plans = [_plan(f"home/{s}/g/none/s0", scene=s) for s in (1, 2, 3)]
    plans.append(dict(_plan("home/1/g/none/s0/rm0"), source="removal", removed=["book"]))
    a = replay_jobs(plans, list(range(1, 11)), 10, seed=0)
    assert len(a) == 10 and all(r.target != r.origin["scene"] for r in a)
    assert all(r.origin["source"] == "table" for r in a)
    assert [r.id for r in replay_jobs(plans, list(range(1, 11)), 10, seed=0)] == [r.id for r in a]
    rest = replay_jobs(plans, list(range(1, 11)), 10, seed=0, done={a[0].id, a[1].id})
    assert [r.id for r in rest] == [r.id for r in a[2:]]
    assert len(replay_jobs(plans, list(range(1, 11)), 1000, seed=0)) == 27


def test_portable_scene_paths():
    assert records.portable_path("/work/x/tamp/data/home/scenes/scene_01.yaml") == "tamp/data/home/scenes/scene_01.yaml"
    assert records.portable_path("/home/me/mine.yaml") == "/home/me/mine.yaml"


def test_plan_use_and_without_name_objects_of_the_scene():
    runner = CliRunner()
    r = runner.invoke(app, ["plan", "-d", "home", "-s", "1", "-g", "milk_in_fridge", "--use", "chari"])
    assert r.exit_code == 2 and "did you mean: chair" in r.output
    r = runner.invoke(app, ["plan", "-d", "home", "-s", "1", "-g", "milk_in_fridge", "--use", "chair",
                            "--without", "chair"])
    assert r.exit_code == 2 and "in both --use and --without" in r.output


def test_data_summary_counts_and_plots(tmp_path):
    records.write_manifest(tmp_path, "home")
    p = dict(_plan("home/1/g/stool/s0", goal="g", tools=["stool"], t=30.0),
             stats={"anytime": True, "first_duration": 36.0, "first_s": 2.0, "total_s": 5.0})
    records.append_pair(tmp_path, [p, _cell(1, "g", "stool", ["stool"], 30.0), _cell(1, "g", "none", [], 50.0),
                                   _pair(1, "g")])
    r = CliRunner().invoke(app, ["data", "summary", str(tmp_path), "--plot", str(tmp_path / "t.png")])
    assert r.exit_code == 0, r.output
    assert "1 pairs" in r.stdout and "stool 1" in r.stdout
    assert "1 of 1 table plans improved" in r.stdout and "median 16.7 %" in r.stdout
    assert (tmp_path / "t.png").stat().st_size > 1000


def test_the_pair_progress_counts_pairs_and_prints_each_pairs_cells(capsys):
    """`tamp collect` and `tamp gentest --label` run for hours: the bar counts the pairs (with an
    ETA), and each finished pair prints its cells, planned with their execution time or failed with
    the failure's kind."""
    from learning.dataset.collect import Job
    from tamp.cli.collect import pair_progress

    cells = [{"kind": "cell", "cell": "stool", "status": "planned", "execution_time": 21.8},
             {"kind": "plan"},
             {"kind": "cell", "cell": "none", "status": "failed", "failure": "no_symbolic_plan"}]
    with pair_progress("home GenTest cases", 2) as (bar, on_pair):
        on_pair(Job("home", 1007, "milk_in_fridge", "scenes/case_1007.yaml"), cells, 1, 2)
        task = bar.tasks[0]
        assert task.completed == 1 and task.total == 2 and task.fields["plans"] == 1
    out = capsys.readouterr().out
    assert "home/1007/milk_in_fridge: stool 21.8 s, none (no_symbolic_plan)" in out
    assert "home GenTest cases" in out and "1/2" in out and "ETA" in out
