"""bench/plan_all.py's summary: CPU time beside wall time, and the host's steal share of a run."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location("plan_all", Path(__file__).resolve().parents[1] / "bench" / "plan_all.py")
plan_all = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(plan_all)


def _rec(scene: int, wall: float, cpu: float | None) -> dict:
    r = {"domain": "home", "scene": scene, "goal": "light_off", "solved": True, "actions": 2, "duration": 9.0,
         "tools": [], "planning_s": wall, "stats": {}}
    if cpu is not None:
        r["cpu_s"] = cpu
    return r


def test_the_summary_gives_the_cpu_time_and_how_much_of_the_wall_time_it_was():
    s = plan_all.summarise([_rec(1, 2.0, 1.0), _rec(2, 4.0, 3.0), _rec(3, 6.0, 5.0)])
    assert s["median_planning_s"] == 4.0 and s["median_cpu_s"] == 3.0
    assert s["cpu_share"] == pytest.approx(9.0 / 12.0, abs=1e-3)


def test_records_from_before_cpu_time_was_kept_still_summarise():
    s = plan_all.summarise([_rec(1, 2.0, None), _rec(2, 4.0, 1.0)])
    assert s["median_cpu_s"] == 1.0 and s["cpu_share"] == pytest.approx(0.25)
    s = plan_all.summarise([_rec(1, 2.0, None)])
    assert s["median_cpu_s"] is None and s["cpu_share"] is None


def test_steal_is_the_host_share_of_the_cpu_time_between_two_readings():
    before = [100, 0, 50, 1000, 0, 0, 0, 10]
    after = [190, 0, 60, 1080, 0, 0, 0, 30]        # 90 + 10 + 80 + 20 = 200 ticks, 20 of them stolen
    assert plan_all._steal(before, after) == pytest.approx(0.1)
    assert plan_all._steal(None, after) is None and plan_all._steal(before, before) is None
