"""Every bench/ script without a test of its own runs on a tiny input (each in a fresh process,
as a user runs it): the refiner, the search and the motion layer under them are exercised
through the scripts' own entry points, so a renamed or moved name fails here, not at a
user's first benchmark run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

RUNS = {
    "motion": (["--runs", "1"], "RRTConnect"),
    "final_simplify": (["--pairs", "home:1:light_off", "--time-limit", "30"], "home:1:light_off"),
    "simplify_budget": (["--pairs", "home:1:light_off", "--budgets", "20:10", "--time-limit", "30"], "totals"),
    "grasp_contact": (["--pairs", "home:1:light_off", "--time-limit", "30"], "steps replayed"),
    "grasp_closing": (["--objects", "home:milk,home:stool"], "objects no target of which grips (1): home:stool"),
    "fidelity_audit": (["--pairs", "home:1:light_off", "--time-limit", "30", "--validate"], "door sweep vs objects"),
    "rrt_range": (["--pairs", "home:1:light_off", "--arm", "0.5", "--base", "0.5", "--seeds", "1",
                   "--time-limit", "30"], "SE2"),
    "search_speed": (["home/1/light_off", "--time-budget", "5", "--replans", "0", "--fast-facts"], "same plan"),
    # these take minutes on any input: their options parse and their imports load
    "ik": (["--help"], "usage"),
    "symbolic_peers": (["--help"], "usage"),
}


@pytest.mark.drake
@pytest.mark.parametrize("script", sorted(RUNS))
def test_bench_script_runs_on_a_tiny_input(script):
    pytest.importorskip("pydrake")
    args, expect = RUNS[script]
    r = subprocess.run([sys.executable, str(ROOT / "bench" / f"{script}.py"), *args], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert expect in r.stdout, r.stdout[-2000:]


@pytest.mark.drake
def test_plan_all_saves_its_plans_and_the_audit_replays_every_one(tmp_path):
    """bench/plan_all.py --save-plans on one pair, then bench/fidelity_audit.py --plans DIR --pairs all
    (the audit over every plan of a run) replays what it saved."""
    pytest.importorskip("pydrake")
    plans = tmp_path / "plans"
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "plan_all.py"), "--domain", "home", "--scenes", "1",
                        "--goals", "light_off", "--workers", "0", "--time-limit", "60", "--out",
                        str(tmp_path / "r.jsonl"), "--save-plans", str(plans)],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "1 of 1 pairs planned and validated" in r.stdout, r.stdout[-2000:]
    assert [p.name for p in plans.iterdir()] == ["home_1_light_off.json.gz"]
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "fidelity_audit.py"), "--plans", str(plans),
                        "--pairs", "all"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "home:1:light_off: " in r.stdout and "steps replayed" in r.stdout, r.stdout[-2000:]
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "fidelity_audit.py"), "--pairs", "all"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode != 0 and "--pairs all needs --plans" in r.stderr
