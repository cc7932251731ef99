"""bench/collision.py on a tiny input: it runs and reports every checker's rate."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

pytestmark = pytest.mark.drake

_SPEC = importlib.util.spec_from_file_location("bench_collision", Path(__file__).resolve().parents[1] / "bench" / "collision.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_collision_bench_runs_on_a_few_configurations(capsys):
    bench.main(["--n", "40", "home/1"])
    out = capsys.readouterr().out
    assert "world build: 20 scenes" in out
    assert out.count("fast/sgcc") == 2 and "home/1:" in out
