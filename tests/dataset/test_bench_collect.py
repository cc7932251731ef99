"""bench/collect_throughput.py on a tiny input: it runs, counts plans and reads a finished folder."""

from __future__ import annotations

import importlib.util
from pathlib import Path

_SPEC = importlib.util.spec_from_file_location(
    "collect_throughput", Path(__file__).resolve().parents[2] / "bench" / "collect_throughput.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_throughput_bench_smoke(tmp_path, capsys):
    from learning.dataset.collect import Job, run
    from learning.dataset.table import CollectSettings

    res = bench.main(["--domain", "home", "--scenes", "1", "--goals", "light_off", "--workers", "1",
                      "--first-plan", "--json", str(tmp_path / "r.json")])
    r = res["runs"][1]
    assert res["pairs"] == 1 and r["plans"] == 1 and r["plans_per_hour"] > 0
    assert "plans/hour" in capsys.readouterr().out and (tmp_path / "r.json").exists()
    run(tmp_path / "home", [Job("home", 1, "light_off")], CollectSettings(anytime=False))
    (row,) = bench.collection_time(tmp_path / "home")
    assert row["pairs"] == 1 and row["table_plans"] == 1 and row["datapoints"] >= 1 and row["workers"] == 1
