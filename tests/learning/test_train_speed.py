"""bench/train_speed.py on the tiny data set: it trains, times predictions and prints its figures."""

from __future__ import annotations

import importlib.util
from pathlib import Path

_SPEC = importlib.util.spec_from_file_location(
    "train_speed", Path(__file__).resolve().parents[2] / "bench" / "train_speed.py")
train_speed = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(train_speed)


def test_the_benchmark_runs_on_a_tiny_input(tiny_data, tmp_path, capsys):
    out = train_speed.main(["--data", str(tiny_data), "--domains", "home", "--variants", "ggcn,l",
                            "--epochs", "1", "--predictions", "1", "--scenes", "1,3",
                            "--json", str(tmp_path / "s.json")])
    home = out["domains"]["home"]
    assert [r["variant"] for r in home["variants"]] == ["ggcn", "l"]
    assert home["predict"]["calls"] == 2 and home["predict"]["median_ms"] > 0
    text = capsys.readouterr().out
    assert "prediction (l) median" in text and "ablation (2 variant(s) x 1 domain(s), one split)" in text
    assert (tmp_path / "s.json").exists()
