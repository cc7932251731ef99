"""bench/hparam_sweep.py on the tiny data set: it trains each grid entry over the folds, chooses on
validation, writes its results and resumes from them; a bad grid entry is a clear error."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

_SPEC = importlib.util.spec_from_file_location(
    "hparam_sweep", Path(__file__).resolve().parents[2] / "bench" / "hparam_sweep.py")
hparam_sweep = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(hparam_sweep)


def test_the_sweep_chooses_on_validation_and_resumes(tiny_data, tmp_path, capsys):
    js = tmp_path / "sweep.json"
    args = ["--data", str(tiny_data), "--domains", "home", "--variant", "l", "--folds", "3",
            "--grid", "default,hidden=16", "--epochs", "1", "--json", str(js), "--out", str(tmp_path / "t.md")]
    out = hparam_sweep.main(args)
    home = out["domains"]["home"]
    assert list(home["entries"]) == ["default", "hidden=16"]
    assert home["entries"]["hidden=16"]["config"]["hidden"] == 16
    best = max(home["entries"], key=lambda e: home["entries"][e]["val"])
    assert home["chosen"] in home["entries"] and home["entries"][home["chosen"]]["val"] == home["entries"][best]["val"]
    assert json.loads(js.read_text())["domains"]["home"]["chosen"] == home["chosen"]
    assert "(chosen)" in (tmp_path / "t.md").read_text()
    capsys.readouterr()
    hparam_sweep.main(args)                     # everything from the file: nothing trained again
    text = capsys.readouterr().out
    assert "default: from" in text and "fold 3" not in text


def test_a_bad_grid_entry_names_the_valid_fields():
    from learning.train import TrainConfig
    with pytest.raises(ValueError, match="'depth=3'.*lr"):
        hparam_sweep.parse_entry("depth=3", TrainConfig())
    with pytest.raises(ValueError, match="lr must be a number"):
        hparam_sweep.parse_entry("lr=fast", TrainConfig())
    assert hparam_sweep.parse_entry("lr=1e-3+hidden=128", TrainConfig()).hidden == 128
