"""bench/move_cost_fit.py on a tiny input: the fit and one real plan's drives."""

from __future__ import annotations

import importlib.util
from pathlib import Path

_SPEC = importlib.util.spec_from_file_location("move_cost_fit", Path(__file__).resolve().parents[1] / "bench" / "move_cost_fit.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def test_fit_recovers_a_line():
    a, b = bench.fit([(0.0, 3.0), (1.0, 4.5), (2.0, 6.0)])
    assert abs(a - 3.0) < 1e-9 and abs(b - 1.5) < 1e-9


def test_drives_of_a_real_plan_and_the_report(capsys):
    res = bench.main(["home/1/light_off"])
    assert res["drives"] >= 1 and "drives" in capsys.readouterr().out
