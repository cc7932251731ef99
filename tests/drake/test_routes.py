"""Base routes driven earlier are driven again when a fresh short search misses (planners.routes).

home/7: the box stands 1.8 m in front of the doorway, and the only way from the big table to the
door passes diagonally between its corner and the couch's; one 1 s RRTConnect run from the table
to the dumpster found it in 4 of 6 seeds (0.5-3.3 s when it did), and bottles_in_dumpster drives
that way five times."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

pytest.importorskip("pydrake")

import planners.refine.motions as rb
from drake_scenes import robot_model as rm
from drake_scenes.reach import DrakeOracle
from planners.motion import PlanStats, plan_base
from planners.paths import EdgeChecker
from planners.refine import Refiner, initial_geo
from planners.blocked import StepFailure
from planners.routes import RouteBook
from tamp.scenes import load_scene

pytestmark = pytest.mark.drake

TABLE = (5.23, 4.94, 0.12)      # the grey bottle's pick base by the big table
BIN = (6.19, 10.44, 1.15)       # a place base in the doorway, by the dumpster


def test_route_stretches_run_between_the_waypoints_nearest_the_ends():
    book = RouteBook(keep=2)
    w = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 3.0], [2.0, 0.0, -3.0], [3.0, 0.0, 0.0]])
    book.record(w[[0, 3]], 0.0)                   # a straight line: nothing to keep
    assert book.routes == []
    book.record(w, 0.0)
    (fwd,) = book.stretches((0.1, 0.1), (2.1, 0.0), 0.0)
    assert np.allclose(fwd[:, :2], w[:3, :2])
    assert abs(fwd[2, 2] - fwd[1, 2]) < math.pi   # yaw continuous: 3 -> -3 + 2 pi
    (back,) = book.stretches((3.0, 0.0), (0.9, 0.0), 0.0)
    assert np.allclose(back[:, :2], w[:0:-1, :2])
    assert list(book.stretches((0.0, 0.0), (0.4, 0.0), 0.0)) == []      # both ends by one waypoint
    assert list(book.stretches((0.0, 0.0), (3.0, 0.0), 0.5)) == []      # another level
    book.record(w + 1.0, 0.0)
    book.record(w + 2.0, 0.0)
    assert len(book.routes) == 2


@pytest.fixture(scope="module")
def home7():
    scene = load_scene("home", 7)
    ref = Refiner(scene, DrakeOracle(scene), 0, math.inf, False, None)
    geo = initial_geo(scene).with_joint("door", "open", True)
    return ref, geo.with_q(np.r_[TABLE, rm.Q_TUCKED])


def test_a_drive_a_short_search_misses_follows_a_route_driven_before(home7, monkeypatch):
    ref, geo = home7
    # every fresh search of the drive gets no time (as when a 1 s run misses the gap)
    monkeypatch.setattr(rb, "FIRST_BASE_SECONDS", 1e-4)
    monkeypatch.setattr(rb, "DOCK_SECONDS", 1e-4)
    monkeypatch.setattr(rb, "ROADMAP_AFTER", 99)     # (a roadmap's fallback search has 2 s)
    ref.cx.deadline = time.perf_counter() + 60.0
    ref.cx.routes = RouteBook()
    with pytest.raises(StepFailure, match="no base path"):
        ref.motions.drive(geo, BIN, "dumpster")
    # a route from the dumpster to the table, found by a long search, in the book
    valid = ref.cx.valid(geo, None)
    reach = ref.cx.fast.fc.reach_radius(geo.q, geo.level_z)
    found = None
    for seed in range(1, 6):
        found = plan_base(np.r_[BIN, rm.Q_TUCKED], TABLE, valid, ref.cx.bounds, seed=seed, time_limit=20.0,
                          stats=PlanStats("base"), base_reach=reach)
        if found is not None:
            break
    assert found is not None
    ref.cx.routes.record(found.waypoints, geo.level_z)
    segs, after = ref.motions.drive(geo, BIN, "dumpster")
    assert segs[-1].method == "route"
    w = segs[-1].path.waypoints
    assert np.allclose(w[0], geo.q) and np.allclose(after.base[:2], BIN[:2])
    assert abs(math.remainder(after.base[2] - BIN[2], 2 * math.pi)) < 1e-9
    assert np.all(np.abs(np.diff(w[:, 2])) <= math.pi + 1e-9)            # shortest turns only
    ec = EdgeChecker(valid, 0.01)
    assert all(ec.edge(a, b) for a, b in zip(w, w[1:]))                  # free at 1 cm on the planner's world
    ref.cx.val.sync(geo, None)
    assert ref.cx.val.first_collision(segs[-1].path, geo.level_z) is None   # and on the real geometry
