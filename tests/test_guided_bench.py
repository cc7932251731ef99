"""The guided-planning benchmark (learning/guided_bench.py, `tamp bench`): its figures, report, journal and
resume as pure logic, and one tiny problem end to end (home/1 light_off, two planners, real planning)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from learning import guided_bench as gb
from tamp.errors import TampError


def run_rec(planner: str, solved: bool, t: float, duration: float = 10.0, attempt: int = 0, **stats) -> dict:
    s = {"nodes_expanded": 10, "nodes_generated": 40, "geometric_questions": 30, "refinements_tried": 1,
         "refinements_failed": 0, "motions": 3, **stats}
    if attempt:
        s.update(guide=planner, guide_attempts=attempt, guide_attempt=attempt, guide_full=attempt == 3,
                 guide_score_s=0.1)
    r = {"planner": planner, "solved": solved, "planning_s": t, "cpu_s": t, "peak_mb": 300.0, "setup_s": 0.0,
         "stats": s}
    if solved:
        r.update(duration=duration, actions=4, b_star=1.5)
    return r


def row(scene: int, results: dict) -> dict:
    return {"kind": "problem", "id": f"home/{scene}/g", "scene": scene, "goal": "g", "results": results}


ROWS = [row(1, {"none": run_rec("none", True, 10.0), "toolnet": run_rec("toolnet", True, 5.0, 9.0, attempt=1)}),
        row(2, {"none": run_rec("none", True, 8.0), "toolnet": run_rec("toolnet", True, 2.0, 10.0, attempt=1)}),
        row(3, {"none": run_rec("none", False, 60.0), "toolnet": run_rec("toolnet", True, 30.0, 12.0, attempt=3)})]


def test_the_summary_counts_unsolved_at_the_limit_and_compares_with_none_on_shared_solutions():
    s = gb.summarise(ROWS, ("none", "toolnet"), 60.0)
    n, t = s["planners"]["none"], s["planners"]["toolnet"]
    assert n["solved"] == 2 and t["solved"] == 3 and s["problems"] == 3
    assert n["median_s"] == 10.0 and n["max_s"] == 60.0             # the unsolved run counts at 60 s
    assert t["median_s"] == 5.0 and t["mean_s"] == pytest.approx(37.0 / 3, abs=1e-3)
    assert t["speedup_vs_none"] == pytest.approx(3.0)              # median of 10/5 and 8/2 (pair 3: none unsolved)
    assert t["median_ratio_vs_none"] == pytest.approx(2.0) and n["speedup_vs_none"] == 1.0
    assert t["execution_ratio_vs_none"] == pytest.approx((0.9 + 1.0) / 2)   # 9 and 10 s against 10 and 10 s
    assert t["attempts_mean"] == pytest.approx(5 / 3, abs=1e-3) and t["first_attempt_share"] == pytest.approx(0.667, abs=1e-3)
    assert t["full_problem_share"] == pytest.approx(0.333, abs=1e-3) and n["attempts_mean"] is None
    assert t["successors_per_expansion"] == 4.0 and t["b_star"] == 1.5
    md = gb.markdown(s, gb.BenchSettings("home", ("none", "toolnet")))
    assert "| toolnet | 3/3 | 5.00 |" in md and "3.00x" in md and "b* solves N = b* + b*^2" in md


def test_the_report_writes_markdown_json_and_plots(tmp_path):
    st = gb.BenchSettings("home", ("none", "toolnet"))
    summary, paths = gb.write_report(tmp_path, ROWS, st)
    assert sorted(p.name for p in paths) == ["branching.png", "summary.json", "summary.md", "time.png"]
    j = json.loads((tmp_path / "summary.json").read_text())
    assert j["settings"]["planners"] == ["none", "toolnet"] and j["planners"]["toolnet"]["solved"] == 3
    assert all(p.stat().st_size > 1000 for p in paths if p.suffix == ".png")


def test_the_journal_resumes_refuses_other_settings_and_drops_a_torn_line(tmp_path):
    st = gb.BenchSettings("home", ("none", "toolnet"), time_limit=30.0)
    assert gb.open_journal(tmp_path, st) == []
    with open(tmp_path / gb.JOURNAL, "a") as f:
        f.write(json.dumps(ROWS[0]) + "\n" + '{"kind": "problem", "id": "home/2/g", "resu')   # torn by a crash
    assert [r["id"] for r in gb.open_journal(tmp_path, st)] == ["home/1/g"]
    assert (tmp_path / gb.JOURNAL).read_text().count("\n") == 2                                 # rewritten whole
    with pytest.raises(TampError, match=r"other settings \(time_limit 30.0 there, 60.0 now\)"):
        gb.open_journal(tmp_path, gb.BenchSettings("home", ("none", "toolnet"), time_limit=60.0))
    # every problem already in the journal: nothing runs, the journal's rows come back
    rows = gb.run_bench(tmp_path, st, [(1, "g")])
    assert [r["id"] for r in rows] == ["home/1/g"] and (tmp_path / gb.JOURNAL).read_text().count("\n") == 2


def test_problems_and_planners_are_checked():
    assert gb.problems("home", [1], ["light_off", "milk_in_fridge"]) == [(1, "light_off"), (1, "milk_in_fridge")]
    assert len(gb.problems("home")) == 80
    assert gb.parse_planners(" none, toolnet ") == ("none", "toolnet")
    with pytest.raises(TampError, match="unknown planner 'tolnet' in --planners \\(did you mean: toolnet"):
        gb.parse_planners("none,tolnet")


@pytest.mark.drake
def test_bench_on_one_tiny_problem_writes_its_table_and_plots_and_resumes(tmp_path):
    pytest.importorskip("pydrake")
    from tamp.cli.main import app

    runner = CliRunner()
    out = tmp_path / "bench"
    args = ["bench", "-d", "home", "-p", "none,random", "--out", str(out), "--scenes", "1", "--goals", "light_off",
            "-t", "60"]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    assert "1/1 home/1/light_off: none " in r.stdout and "| random | 1/1 |" in r.stdout
    for name in ("journal.jsonl", "summary.md", "summary.json", "time.png", "branching.png"):
        assert (out / name).exists(), name
    head, rows = gb.read_journal(out)
    assert head["planners"] == ["none", "random"] and len(rows) == 1
    res = rows[0]["results"]
    assert res["none"]["solved"] and res["random"]["solved"] and rows[0]["warm_up"]["solved"]
    assert res["random"]["stats"]["guide"] == "random" and res["random"]["attempts"]
    assert res["none"]["stats"]["guide"] == "" and res["none"]["b_star"] >= 1.0
    # resumed: nothing planned again, the same table
    again = runner.invoke(app, args)
    assert again.exit_code == 0 and "1/1 home/1" not in again.stdout and len(gb.read_journal(out)[1]) == 1
    other = runner.invoke(app, args[:-1] + ["30"])
    assert other.exit_code == 2 and "other settings (time_limit 60.0 there, 30.0 now)" in other.stderr


def test_time_to_a_good_plan_takes_the_first_plan_within_5_percent_of_the_best_known():
    # none finds 12 s at 2 s and 10 s at 20 s; toolnet 10.4 s at 4 s: the best known is 10 s (or the table's)
    rows = [row(1, {"none": run_rec("none", True, 30.0, 10.0, anytime=True, accepted=[[2.0, 12.0], [20.0, 10.0]]),
                    "toolnet": run_rec("toolnet", True, 30.0, 10.4, attempt=1, anytime=True, accepted=[[4.0, 10.4]])}),
            row(2, {"none": run_rec("none", True, 30.0, 8.0, anytime=True, accepted=[[6.0, 8.0]]),
                    "toolnet": run_rec("toolnet", False, 60.0, anytime=True)})]
    a = gb.summarise(rows, ("none", "toolnet"), 60.0)["anytime"]
    assert a["reference"] == "run" and a["planners"]["none"]["reached"] == 2
    t = a["planners"]["toolnet"]
    assert t["reached"] == 1 and t["median_s"] == pytest.approx(32.0)      # 4 s, and 60 s (none reached)
    assert t["speedup_vs_none"] == pytest.approx(5.0)                    # 20 / 4 on problem 1
    # the tool table knew a 9.8 s plan for scene 1: 10.4 s is then not good (> 1.05 x 9.8), 10 s is
    b = gb.summarise(rows, ("none", "toolnet"), 60.0, {(1, "g"): 9.8})["anytime"]
    assert b["reference"] == "table" and b["planners"]["toolnet"]["reached"] == 0
    md = gb.markdown(gb.summarise(rows, ("none", "toolnet"), 60.0), gb.BenchSettings("home", ("none", "toolnet"), anytime=True))
    assert "## Time to a good plan (anytime)" in md and "| toolnet | 1/2 | 32.00 |" in md


def test_the_classical_peers_get_their_own_symbolic_table_and_stay_out_of_the_main_one():
    def peer(status: str, t: float, **kw) -> dict:
        return {"planner": "lama-first", "symbolic_only": True, "solved": status == "solved", "planning_s": t,
                "peer": {"status": status, "time_s": t - 1, "export_s": 0.5, "replayed": True, **kw},
                "ours": {"status": "solved", "time_s": 1.0, "expanded": 5, "generated": 30, "length": 3, "cost": 9.0,
                         "b_star": 2.0}}
    rows = [row(1, {"none": run_rec("none", True, 10.0), "lama-first": peer("solved", 20.0, expanded=4, generated=60,
                                                                         length=3, cost=9.0)}),
            row(2, {"none": run_rec("none", True, 8.0), "lama-first": peer("timeout", 61.0)})]
    s = gb.summarise(rows, ("none", "lama-first"), 60.0)
    assert list(s["planners"]) == ["none"]
    lama, ours = s["symbolic"]["lama-first"], s["symbolic"]["ours (wastar h_FF)"]
    assert lama["solved"] == 1 and lama["runs"] == 2 and lama["median_s"] == pytest.approx(40.5) and lama["expanded"] == 4
    assert ours["solved"] == 2 and ours["median_s"] == 1.0
    md = gb.markdown(s, gb.BenchSettings("home", ("none", "lama-first")))
    assert "## The symbolic part only (classical peers)" in md and "| lama-first | 1/2 |" in md
    assert gb.parse_planners("none,lama-first,pyperplan") == ("none", "lama-first", "pyperplan")


def test_a_journal_from_before_a_setting_existed_resumes_under_its_default(tmp_path):
    st = gb.BenchSettings("home", ("none",))
    head = {"kind": "settings", "format": gb.FORMAT, "version": gb.VERSION, **st.to_dict()}
    del head["anytime"]
    (tmp_path / gb.JOURNAL).write_text(json.dumps(head) + "\n")
    assert gb.open_journal(tmp_path, st) == []
    with pytest.raises(TampError, match=r"anytime False there, True now"):
        gb.open_journal(tmp_path, gb.BenchSettings("home", ("none",), anytime=True))


@pytest.mark.drake
def test_a_classical_peer_solves_the_symbolic_part_and_its_plan_replays(tmp_path):
    pytest.importorskip("pyperplan")
    rec = gb.run_one(gb.BenchSettings("home", ("pyperplan",), time_limit=120.0), 1, "light_off", "pyperplan")
    assert rec["symbolic_only"] and rec["solved"], rec
    assert rec["peer"]["replayed"] is True and rec["actions"] >= 1 and rec["ours"]["status"] == "solved"


def test_the_growth_report_compares_the_problems_every_clutter_factor_ran(tmp_path):
    x1 = ROWS
    x4 = [row(1, {"none": run_rec("none", True, 40.0), "toolnet": run_rec("toolnet", True, 10.0, attempt=1)}),
          row(2, {"none": run_rec("none", True, 16.0), "toolnet": run_rec("toolnet", True, 4.0, attempt=1)})]
    table, paths = gb.growth_report(tmp_path, [(1, x1, {1: (26, 26), 2: (26, 26)}), (4, x4, {1: (26, 80), 2: (26, 70)})],
                                    ("none", "toolnet"), 60.0)
    assert table["problems"] == 2                                     # scene 3 ran at x1 only
    f1, f4 = table["factors"]
    assert f1["objects"] == 26 and f4["objects"] == 75 and f4["shipped_objects"] == 26
    assert f1["planners"]["none"]["median_s"] == 9.0 and f4["planners"]["none"]["median_s"] == 28.0
    assert f4["planners"]["toolnet"]["speedup_vs_none"] == pytest.approx(4.0)
    md = (tmp_path / "growth.md").read_text()
    assert "| x4 | 75 |" in md and "Growth of the median time from the first factor to the last: none 3.11x" in md
    assert sorted(p.name for p in paths) == ["cost_vs_size.png", "growth.json", "growth.md"]


def test_clutter_factors_are_checked():
    from tamp.cli.bench import _factors

    assert _factors("1, 2,4") == [1, 2, 4]
    for bad, msg in (("0", "whole numbers >= 1"), ("2,x", "got 'x'"), ("2,2", "names 2 twice"), (",", "is empty")):
        with pytest.raises(TampError, match=msg):
            _factors(bad)


@pytest.mark.slow
def test_bench_over_two_clutter_factors_writes_the_growth_report(tmp_path):
    from tamp.cli.main import app

    out = tmp_path / "growth"
    r = CliRunner().invoke(app, ["bench", "-d", "home", "-p", "none,oracle", "--out", str(out), "--scenes", "1",
                                 "--goals", "light_off", "-t", "90", "--clutter", "1,2", "--no-warm-up"])
    assert r.exit_code == 0, r.output
    assert "clutter x2: movable objects per scene 1: 26 -> " in r.stdout
    for name in ("x1/summary.md", "x2/summary.md", "growth.md", "growth.json", "cost_vs_size.png"):
        assert (out / name).exists(), name
    head, rows = gb.read_journal(out / "x2")
    assert head["clutter"] == 2 and rows[0]["results"]["none"]["solved"] and rows[0]["results"]["oracle"]["solved"]
    assert json.loads((out / "growth.json").read_text())["factors"][1]["objects"] > 26


def test_a_planner_without_an_answer_for_a_problem_is_left_out_of_its_figures_not_failed():
    na = {"planner": "oracle", "solved": False, "error": True,
          "reason": "input: the oracle guide has no tool-table entry for home/3 goal 'g'"}
    rows = ROWS[:2] + [row(3, {"none": run_rec("none", True, 20.0), "oracle": na})]
    rows[0]["results"]["oracle"] = run_rec("oracle", True, 5.0, attempt=1)
    rows[1]["results"]["oracle"] = run_rec("oracle", True, 4.0, attempt=1)
    s = gb.summarise(rows, ("none", "oracle"), 60.0)
    o = s["planners"]["oracle"]
    assert o["runs"] == 2 and o["solved"] == 2 and o["not_applicable"] == 1 and o["max_s"] == 5.0
    assert "oracle 1 problem(s)" in gb.markdown(s, gb.BenchSettings("home", ("none", "oracle")))


def test_the_report_says_where_the_time_goes():
    rows = [row(1, {"none": run_rec("none", True, 10.0, ground_s=1.0, search_s=0.5, ik_s=2.0, motion_s=3.0,
                                    validation_s=1.5)})]
    s = gb.summarise(rows, ("none",), 60.0)
    split = s["planners"]["none"]["time_split"]
    assert split["motion_s"] == 3.0 and split["guide_score_s"] == 0.0 and split["rest_s"] == pytest.approx(2.0)
    md = gb.markdown(s, gb.BenchSettings("home", ("none",)))
    assert "| planner | ground | search | ik | motion |" in md and "| none | 1.00 | 0.50 | 2.00 | 3.00 |" in md


def test_a_run_of_the_classical_peers_alone_writes_its_symbolic_table(tmp_path):
    rec = {"planner": "pyperplan", "symbolic_only": True, "solved": True, "planning_s": 3.0, "actions": 2, "cost": 9.0,
           "peer": {"status": "solved", "time_s": 2.0, "replayed": True, "length": 2, "cost": 9.0},
           "ours": {"status": "solved", "time_s": 1.0, "expanded": 2, "generated": 9, "length": 2, "cost": 9.0}}
    summary, paths = gb.write_report(tmp_path, [row(1, {"pyperplan": rec})], gb.BenchSettings("home", ("pyperplan",)))
    assert summary["planners"] == {} and summary["symbolic"]["pyperplan"]["solved"] == 1
    assert sorted(p.name for p in paths) == ["summary.json", "summary.md"]


def _journal(folder, settings, rows) -> None:
    gb.open_journal(folder, settings)
    with open(folder / gb.JOURNAL, "a") as f:
        f.writelines(json.dumps(r) + "\n" for r in rows)


def test_parts_of_one_run_merge_into_one_journal_and_other_settings_are_refused(tmp_path):
    st = gb.BenchSettings("home", ("none", "toolnet"))
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    _journal(a, st, ROWS[:2])
    _journal(b, st, ROWS[1:])                      # home/2 in both parts: a keeps its own line
    assert gb.merge_journals(a, [b]) == 1
    assert [r["id"] for r in gb.read_journal(a)[1]] == ["home/1/g", "home/2/g", "home/3/g"]
    assert gb.merge_journals(a, [b]) == 0          # merging again adds nothing
    assert gb.journal_settings(a) == st
    _journal(c, gb.BenchSettings("home", ("none", "toolnet"), time_limit=30.0), ROWS[:1])
    with pytest.raises(TampError, match=r"other settings .*time_limit 30.0 there, 60.0 in --out"):
        gb.merge_journals(a, [c])
    with pytest.raises(TampError, match="no benchmark journal at"):
        gb.merge_journals(a, [tmp_path / "nowhere"])


def test_journal_only_reports_a_merged_run_without_planning(tmp_path):
    from tamp.cli.main import app

    st = gb.BenchSettings("home", ("none", "toolnet"))
    a, b = tmp_path / "a", tmp_path / "b"
    _journal(a, st, ROWS[:1])
    _journal(b, st, ROWS[1:])
    runner = CliRunner()
    # the journal's own settings decide the report, whatever -p says; nothing is planned
    r = runner.invoke(app, ["bench", "-d", "home", "-p", "none", "-o", str(a), "--merge", str(b), "--journal-only"])
    assert r.exit_code == 0, r.output
    assert "merged 2 problem(s)" in r.stdout and "nothing planned" in r.stdout and "| toolnet | 3/3 |" in r.stdout
    assert json.loads((a / "summary.json").read_text())["planners"]["toolnet"]["solved"] == 3
    wrong = runner.invoke(app, ["bench", "-d", "factory", "-o", str(a), "--journal-only"])
    assert wrong.exit_code == 2 and "is a home benchmark, not factory" in wrong.stderr
    none = runner.invoke(app, ["bench", "-d", "home", "-o", str(tmp_path / "empty"), "--journal-only"])
    assert none.exit_code == 2 and "no benchmark journal at" in none.stderr


def test_a_journal_from_before_preloading_is_not_resumed_with_the_planner_preloaded(tmp_path):
    """Before `preload` existed every run imported the planner on its clock: such a journal reads as
    preload False, so a run that preloads (the default) does not mix its timings into it."""
    st = gb.BenchSettings("home", ("none",))
    head = {"kind": "settings", "format": gb.FORMAT, "version": gb.VERSION, **st.to_dict()}
    del head["preload"]
    (tmp_path / gb.JOURNAL).write_text(json.dumps(head) + "\n")
    with pytest.raises(TampError, match=r"preload False there, True now"):
        gb.open_journal(tmp_path, st)
    assert gb.open_journal(tmp_path, gb.BenchSettings("home", ("none",), preload=False)) == []
    assert gb.journal_settings(tmp_path).preload is False


def test_the_planners_modules_all_exist():
    import importlib.util

    assert all(importlib.util.find_spec(m) is not None for m in gb.PLANNER_MODULES)
