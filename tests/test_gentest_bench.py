"""GenTest cases as benchmark problems (learning/gentest_bench.py, `tamp bench --gentest`): the problems
come from the case folder, each run plans the case's own scene file, and the report has a table per type."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from learning import guided_bench as gb
from learning.gentest import generate
from learning.gentest_bench import by_type, by_type_markdown, case_clutter, gentest_problems
from tamp.errors import TampError


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gentest")
    made, _ = generate("home", folder, per_type=1, scenes=[1])
    return folder, made


def test_the_problems_are_the_cases_types_in_turn_and_bad_narrowing_is_named(cases):
    folder, made = cases
    todo = gentest_problems(folder, "home")
    assert sorted(todo) == sorted((c.number, c.goal) for c in made)
    one = next(c for c in made if c.type == "IV")
    assert gentest_problems(folder, "home", types=["IV"]) == [(one.number, one.goal)]
    with pytest.raises(TampError, match="no case of type 'VI'; valid: I, II, III, IV, V"):
        gentest_problems(folder, "home", types=["VI"])
    with pytest.raises(TampError, match="holds home cases, not factory's"):
        gentest_problems(folder, "factory")


def test_a_case_problem_plans_the_case_scene_file_not_the_shipped_scene(cases):
    folder, made = cases
    removed = next(c for c in made if c.type == "II")
    gone = removed.change.split()[0]
    settings = gb.BenchSettings("home", ("none",), gentest=str(folder))
    sc = gb.bench_scene(settings, removed.number)
    assert sc.number == removed.number and gone not in sc.objects
    assert gone in gb.bench_scene(gb.BenchSettings("home", ("none",)), 1).objects
    assert case_clutter(str(folder), "home", removed.number).objects == sum(
        1 for n in sc.objects if not sc.catalogue[n].fixed)


def test_the_report_has_a_table_per_type():
    def rec(p, ok, t):
        return {"planner": p, "solved": ok, "planning_s": t, "stats": {}, **({"duration": 10.0} if ok else {})}

    rows = [{"kind": "problem", "id": "home/1001/g", "scene": 1001, "goal": "g",
             "results": {"none": rec("none", True, 10.0), "toolnet": rec("toolnet", True, 5.0)}},
            {"kind": "problem", "id": "home/1002/g", "scene": 1002, "goal": "g",
             "results": {"none": rec("none", True, 8.0), "toolnet": rec("toolnet", False, 60.0)}}]
    t = by_type(rows, ("none", "toolnet"), 60.0, {1001: "I", 1002: "IV"})
    assert list(t) == ["I", "IV"] and t["I"]["planners"]["toolnet"]["speedup_vs_none"] == pytest.approx(2.0)
    assert t["IV"]["planners"]["toolnet"]["solved"] == 0 and t["IV"]["planners"]["toolnet"]["speedup_vs_none"] is None
    md = "\n".join(by_type_markdown(t))
    assert "| I | 1 | 1/1, 10.00 s, 1.00x | 1/1, 5.00 s, 2.00x |" in md and "| IV | 1 |" in md


def test_the_cli_refuses_gentest_with_scenes_or_clutter_and_types_without_gentest(cases, tmp_path):
    from tamp.cli.main import app

    folder, _ = cases
    runner = CliRunner()
    r = runner.invoke(app, ["bench", "-d", "home", "--gentest", str(folder), "--scenes", "1", "-o", str(tmp_path / "b")])
    assert r.exit_code == 2 and "drop --scenes and --clutter" in r.stderr
    r = runner.invoke(app, ["bench", "-d", "home", "--types", "I", "-o", str(tmp_path / "b")])
    assert r.exit_code == 2 and "--types needs --gentest" in r.stderr
    # the oracle reads the cases' labels, which are not made yet: one error before anything runs
    r = runner.invoke(app, ["bench", "-d", "home", "-p", "none,oracle", "--gentest", str(folder), "-o", str(tmp_path / "b")])
    assert r.exit_code == 2 and "labels" in r.stderr and not (tmp_path / "b" / "journal.jsonl").exists()


@pytest.mark.drake
def test_bench_on_one_gentest_case_plans_it_and_writes_the_type_table(cases, tmp_path):
    pytest.importorskip("pydrake")
    from tamp.cli.main import app

    folder, made = cases
    out = tmp_path / "bench"
    r = CliRunner().invoke(app, ["bench", "-d", "home", "-p", "none,random", "--gentest", str(folder), "--types", "II",
                                 "--out", str(out), "--no-warm-up", "-t", "180"])
    assert r.exit_code == 0, r.output
    case = next(c for c in made if c.type == "II")
    head, rows = gb.read_journal(out)
    assert head["gentest"] == str(folder) and [x["scene"] for x in rows] == [case.number]
    assert rows[0]["results"]["none"]["solved"], rows[0]["results"]["none"].get("reason")
    assert case.change.split()[0] not in " ".join(rows[0]["results"]["none"]["steps"])
    md = (out / "summary.md").read_text()
    assert "## By GenTest type" in md and "| II | 1 |" in md
