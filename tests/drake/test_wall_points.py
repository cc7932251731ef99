"""Laying a held sheet on a wall away from the oracle's press point (refine.manip `_wall_points`).

home/5 stick_paper: the oracle's fingertips reach the wall where the sheet as really held does
not fit; before, each such proposal failed ("IK cannot lay paper flat on wall_east as it is held",
4 of 5 refinements); now other places along the wall are tried in the same refinement.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

from drake_scenes.reach import DrakeOracle
from planners.refine import Refiner
from planners.tamp_search import plan_tamp
from tamp.goal_parser import goal_from_key
from tamp.scenes import initial_state, load_scene

pytestmark = pytest.mark.drake


def test_other_wall_points_avoid_the_ends_and_the_doorway():
    scene = load_scene("home", 5)    # wall_north: 7 m, centred at x = 3.5, a doorway at x = 6.0 (1 m wide)
    ref = Refiner(scene, DrakeOracle(scene, cache=False), 0, time.perf_counter() + 30.0, False, None)
    first = np.array([4.8, 10.0, 1.2])
    pts = ref.placing.wall_points("wall_north", first)
    assert np.array_equal(pts[0], first) and len(pts) >= 2
    for p in pts[1:]:
        assert 0.5 - 1e-9 <= p[0] <= 6.5 + 1e-9          # off the wall's ends
        assert not (5.0 < p[0] < 7.0)                      # out of the doorway and its margin
        assert abs(p[0] - first[0]) > 0.25 and p[1] == first[1] and p[2] == first[2]
    assert [abs(p[0] - first[0]) for p in pts[1:]] == sorted(abs(p[0] - first[0]) for p in pts[1:])


@pytest.mark.slow
def test_stick_paper_home_5_lays_the_sheet_without_replanning():
    scene = load_scene("home", 5)
    goal = goal_from_key("home", "stick_paper", initial_state(scene))
    res = plan_tamp(scene, goal, seed=0, time_limit=60)
    assert res.solved, res.reason
    assert not [f for f in res.stats.failures if "lay paper flat" in f], res.stats.failures
    assert math.isfinite(res.refined.duration)
