"""The fidelity audit (bench/fidelity_audit.py) finds what the checks of 6b95146 let through in
its saved "before" plans (bench/reports/fidelity/before_plans): the fridge's door closing
through the chair home/1 climbed, and the robot standing inside that chair."""

from __future__ import annotations

import gzip
import json
import sys
from pathlib import Path

import pytest

pytest.importorskip("pydrake")

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.fidelity_audit import Worst, audit_plan  # noqa: E402
from planners.motion_plan import RefinedPlan  # noqa: E402
from tamp.scenes import load_scene  # noqa: E402

pytestmark = pytest.mark.drake


def test_the_audit_measures_the_before_plan_of_milk_in_fridge():
    with gzip.open(ROOT / "bench/reports/fidelity/before_plans/home_1_milk_in_fridge.json.gz", "rt") as f:
        refined = RefinedPlan.from_dict(json.load(f))
    worst = Worst()
    audit_plan(load_scene("home", 1), refined, worst, "home:1:milk_in_fridge")
    assert worst.depth["door sweep vs objects"] > 0.3 and "into chair" in worst.where["door sweep vs objects"]
    assert worst.depth["robot vs climbable"] > 0.3
    assert "| door sweep vs objects |" in worst.table()
