"""`tamp data diff`: two collections of a domain compared pair by pair (labels, cells, times)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from learning.dataset import records
from learning.dataset.diff import table_diff
from tamp.cli.main import app

from tests.dataset.test_records_labels import _cell, _pair


def _collection(folder, rows, domain="home"):
    records.write_manifest(folder, domain)
    for unit in rows:
        records.append_pair(folder, unit)
    return folder


@pytest.fixture
def two(tmp_path):
    old = _collection(tmp_path / "old", [
        [_cell(1, "milk_in_fridge", "stool", ["stool"], 20.0), _cell(1, "milk_in_fridge", "chair", ["chair"], 22.0),
         _pair(1, "milk_in_fridge")],
        [_cell(1, "light_off", "none", [], 8.0), _pair(1, "light_off")],
        [_cell(2, "light_off", "none", [], 9.0), _pair(2, "light_off")],
    ])
    # the chair no longer plans, the stool got slower, the stick plans; scene 2 is not collected yet
    new = _collection(tmp_path / "new", [
        [_cell(1, "milk_in_fridge", "stool", ["stool"], 30.0),
         _cell(1, "milk_in_fridge", "chair", ["chair"], None, status="failed"),
         _cell(1, "milk_in_fridge", "stick", ["stick"], 28.0), _pair(1, "milk_in_fridge")],
        [_cell(1, "light_off", "none", [], 8.0), _pair(1, "light_off")],
    ])
    return old, new


def test_diff_names_the_labels_and_cells_that_moved_over_the_pairs_both_hold(two):
    old, new = two
    d = table_diff(records.load(old), records.load(new))
    c = d.counts()
    assert (c["pairs_compared"], c["only_old"], c["only_new"]) == (2, 1, 0)
    (milk,) = [p for p in d.pairs if p.changed]
    assert milk.goal == "milk_in_fridge"
    assert milk.old.fastest == {"stool"} and milk.new.fastest == {"stick"}
    assert milk.old.acceptable == {"stool", "chair"} and milk.new.acceptable == {"stick", "stool"}
    assert [(x.cell, x.old, x.new) for x in milk.cells] == [("chair", "planned", "time")]
    assert milk.time_ratio == pytest.approx(28.0 / 20.0)
    assert c["fastest_changed"] == 1 and c["cells_planned_to_failed"] == 1 and c["cells_failed_to_planned"] == 0
    assert c["best_time_ratio_median"] == pytest.approx((1.4 + 1.0) / 2)
    # cells per tool over the pairs both hold: (old planned, old failed, new planned, new failed)
    assert d.tools == {"chair": (1, 0, 0, 1), "stool": (1, 0, 1, 0), "stick": (0, 0, 1, 0), "none": (1, 0, 1, 0)}


def test_cli_diff_prints_the_changed_pairs_and_writes_json(two, tmp_path):
    old, new = two
    out = tmp_path / "diff.json"
    r = CliRunner().invoke(app, ["data", "diff", str(old), str(new), "--json", str(out)], env={"COLUMNS": "200"})
    assert r.exit_code == 0, r.output
    assert "home/1/milk_in_fridge" in r.output and "chair planned -> time" in r.output
    assert "home/1/light_off" not in r.output
    j = json.loads(out.read_text())
    assert j["counts"]["fastest_changed"] == 1
    assert j["tools"]["chair"] == {"old_planned": 1, "old_failed": 0, "new_planned": 0, "new_failed": 1}
    assert [p["goal"] for p in j["pairs"]] == ["milk_in_fridge"]


def test_diff_refuses_two_domains_and_a_folder_without_data(two, tmp_path):
    old, _ = two
    factory = _collection(tmp_path / "factory", [], domain="factory")
    r = CliRunner().invoke(app, ["data", "diff", str(old), str(factory)])
    assert r.exit_code == 2 and "same domain" in r.output
    r = CliRunner().invoke(app, ["data", "diff", str(old), str(tmp_path / "nothing")])
    assert r.exit_code == 2 and "no data set here" in r.output
