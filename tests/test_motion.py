"""Motion layer on exact 2-D worlds (no Drake): validity, determinism, shortening, durations."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time

import numpy as np
import pytest

from planners.motion import (
    Q_TUCKED,
    RRT_CHECKS_PER_S,
    BaseRoadmap,
    Bounds,
    PlanStats,
    plan_arm,
    plan_base,
    plan_whole_body,
    simplify_final,
)
from planners.paths import EdgeChecker, Path, reduce_vertices, shortcut, shorten, simplify, validate_path
from planners.worlds2d import Box, arm_world, doorway_world, rect_hits_box, whole_body_world

START = [2.0, 1.0, math.pi / 2]
GOAL = [8.0, 5.0, math.pi / 2]
ARM_START = np.array([-1.0, -1.0, 1.0, 0.0, 0.0, 0.0])
ARM_GOAL = np.array([1.0, -1.0, 1.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def door():
    return doorway_world()


@pytest.fixture(scope="module")
def padded(door):
    """The doorway world with a 2 cm margin: plan on it, validate on the real one."""
    return door.inflated(0.02)


@pytest.fixture(scope="module")
def base_path(padded):
    stats = PlanStats("base")
    path = plan_base(START, GOAL, padded.is_valid, padded.bounds, seed=1, stats=stats)
    assert path is not None, stats.reason
    return path


def test_rect_box_overlap_is_exact():
    box = Box(0.0, 0.0, 1.0, 1.0)
    assert rect_hits_box(1.3, 0.5, 0.0, (1.0, 0.4), box)          # overlaps by 0.2 along x
    assert not rect_hits_box(1.6, 0.5, 0.0, (1.0, 0.4), box)      # 0.1 gap
    assert rect_hits_box(1.15, 0.5, math.pi / 2, (1.0, 0.4), box)  # rotated: half width 0.2 reaches x=0.95
    assert not rect_hits_box(1.25, 0.5, math.pi / 2, (1.0, 0.4), box)
    # Diagonal near a corner: only the rectangle's own axes separate them.
    assert not rect_hits_box(1.4, 1.4, math.pi / 4, (1.0, 0.2), box)
    assert rect_hits_box(1.3, 1.3, math.pi / 4, (1.0, 0.2), box)


def test_base_path_through_doorway_is_valid(door, base_path):
    assert base_path.stats.method == "RRTConnect"  # the straight line crosses the wall
    assert np.allclose(base_path.start, np.concatenate([START, Q_TUCKED]))
    assert np.allclose(base_path.goal[:2], GOAL[:2])
    assert math.isclose(math.remainder(base_path.goal[2] - GOAL[2], 2 * math.pi), 0.0, abs_tol=1e-9)
    assert np.allclose(base_path.waypoints[:, 3:], Q_TUCKED)
    assert validate_path(base_path, door.is_valid, resolution=0.005) is None
    crossed = base_path.interpolate(0.05).waypoints
    assert crossed[:, 0].min() < 4.9 and crossed[:, 0].max() > 5.1
    s = base_path.stats
    assert s.success and s.checks > 0 and s.time_s > 0 and s.waypoints == len(base_path)


def test_straight_line_first_when_free(door):
    path = plan_base([1.0, 1.0, 0.0], [3.5, 1.0, 0.3], door.is_valid, door.bounds)
    assert path is not None and path.stats.method == "straight" and len(path) == 2


def test_impossible_base_problem_returns_none_within_limit():
    closed = doorway_world(closed=True)
    stats = PlanStats("base")
    t0 = time.perf_counter()
    path = plan_base(START, GOAL, closed.is_valid, closed.bounds, time_limit=0.5, stats=stats)
    elapsed = time.perf_counter() - t0
    assert path is None and not stats.success and "no path" in stats.reason
    assert elapsed < 1.5


def test_rrt_outcome_does_not_depend_on_machine_speed(padded):
    # RRTConnect stops after a budget of state checks, not of seconds: a checker made slower (a
    # busy machine) gives the same path for the same seed, and a hopeless query the same "no"
    def slow(q):
        t = time.perf_counter()
        while time.perf_counter() - t < 2e-5:
            pass
        return padded.is_valid(q)

    fast = plan_base(START, GOAL, padded.is_valid, padded.bounds, seed=5, time_limit=2.0)
    slowed = plan_base(START, GOAL, slow, padded.bounds, seed=5, time_limit=2.0)
    assert fast is not None and slowed is not None
    assert np.array_equal(fast.waypoints, slowed.waypoints)
    closed = doorway_world(closed=True)

    def slow_closed(q):
        t = time.perf_counter()
        while time.perf_counter() - t < 2e-5:
            pass
        return closed.is_valid(q)

    counts = []
    for check in (closed.is_valid, slow_closed):
        st = PlanStats("base")
        assert plan_base(START, GOAL, check, closed.bounds, seed=5, time_limit=0.2, stats=st) is None
        counts.append(st.checks)
    assert counts[0] == counts[1] >= 0.2 * RRT_CHECKS_PER_S


def test_invalid_start_is_reported(door):
    stats = PlanStats("base")
    assert plan_base([5.0, 1.0, 0.0], GOAL, door.is_valid, door.bounds, stats=stats) is None
    assert "start" in stats.reason


def test_bad_input_names_the_input(door):
    with pytest.raises(ValueError, match="goal_xyyaw"):
        plan_base(START, [8.0, 5.0], door.is_valid, door.bounds)
    with pytest.raises(ValueError, match="outside the base bounds"):
        plan_base(START, [11.0, 5.0, 0.0], door.is_valid, door.bounds)
    with pytest.raises(ValueError, match="time_limit"):
        plan_base(START, GOAL, door.is_valid, door.bounds, time_limit=0)
    with pytest.raises(ValueError, match="Bounds.x"):
        Bounds(x=(1.0, 0.0), y=(0.0, 1.0))
    with pytest.raises(ValueError, match="arm"):
        plan_base(np.concatenate([START, np.zeros(6)]), GOAL, door.is_valid, door.bounds)


def test_same_seed_same_path_regardless_of_history(padded, base_path):
    again = plan_base(START, GOAL, padded.is_valid, padded.bounds, seed=1)
    assert np.array_equal(again.waypoints, base_path.waypoints)
    others = [plan_base(START, GOAL, padded.is_valid, padded.bounds, seed=s).waypoints for s in (2, 3)]
    assert any(not np.array_equal(o, base_path.waypoints) for o in others)
    assert np.array_equal(plan_base(START, GOAL, padded.is_valid, padded.bounds, seed=1).waypoints,
                          base_path.waypoints)


def test_same_seed_same_path_in_a_fresh_process(base_path):
    code = (
        "import json, math; from planners.motion import plan_base; from planners.worlds2d import doorway_world;"
        "w = doorway_world().inflated(0.02);"
        f"p = plan_base({START!r}, {GOAL!r}, w.is_valid, w.bounds, seed=1);"
        "print(json.dumps(p.waypoints.tolist()))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    other = np.array(json.loads(out.stdout.strip().splitlines()[-1]))
    assert np.array_equal(other, base_path.waypoints)


def test_arm_plan_avoids_forbidden_region():
    world = arm_world()
    stats = PlanStats("arm")
    path = plan_arm([0.0, 0.0, 0.0], ARM_START, ARM_GOAL, world.inflated(0.02).is_valid, seed=0, stats=stats)
    assert path is not None, stats.reason
    assert stats.method == "RRTConnect"
    assert np.allclose(path.start[3:], ARM_START) and np.allclose(path.goal[3:], ARM_GOAL)
    assert np.allclose(path.waypoints[:, :3], 0.0)
    assert validate_path(path, world.is_valid, resolution=0.005) is None


def test_arm_goal_wraps_to_nearest_equivalent():
    world = arm_world()
    goal = np.array([-1.0, -1.0 + 2 * math.pi, 1.0, 0.0, 0.0, 2 * math.pi - 0.1])
    path = plan_arm([0.0, 0.0, 0.0], ARM_START, goal, world.is_valid)
    assert path is not None and path.stats.method == "straight"
    assert np.allclose(path.goal[3:], [-1.0, -1.0, 1.0, 0.0, 0.0, -0.1])
    kept = plan_arm([0.0, 0.0, 0.0], ARM_START, goal, world.is_valid, wrap_goal=False)
    assert np.allclose(kept.goal[3:], goal)


def test_whole_body_plan_tucks_arm_through_door():
    world = whole_body_world()
    q0 = np.array([2.0, 1.0, math.pi / 2, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0])
    q1 = np.array([8.0, 5.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0])
    stats = PlanStats("whole_body")
    padded = world.inflated(0.02)
    path = plan_whole_body(q0, q1, padded.is_valid, world.bounds, seed=0, time_limit=20.0, stats=stats)
    assert path is not None, stats.reason
    assert np.allclose(path.start, q0)
    assert np.allclose(np.delete(path.goal, 2), np.delete(q1, 2))
    assert math.isclose(math.remainder(path.goal[2] - q1[2], 2 * math.pi), 0.0, abs_tol=1e-9)
    assert validate_path(path, world.is_valid, resolution=0.005) is None
    dense = path.interpolate(0.01).waypoints
    in_door = np.abs(dense[:, 0] - 5.0) < 0.1
    assert in_door.any() and np.all(dense[in_door, 4] < -2.0)


def test_validate_path_catches_edge_through_wall(door):
    # Both waypoints are valid; the edge between them crosses the wall at x = 5.
    a = np.concatenate([[4.0, 1.0, 0.0], Q_TUCKED])
    b = np.concatenate([[6.0, 1.0, 0.0], Q_TUCKED])
    c = np.concatenate([[6.0, 2.0, 0.0], Q_TUCKED])
    assert door.is_valid(a) and door.is_valid(b)
    assert validate_path(Path(np.array([c, b, a])), door.is_valid) == 1
    assert validate_path(Path(np.array([a, b])), door.is_valid) == 0
    bad_end = np.concatenate([[5.0, 1.0, 0.0], Q_TUCKED])
    assert validate_path(Path(np.array([b, c, bad_end])), door.is_valid) == 1
    assert validate_path(Path(np.array([b, c])), door.is_valid) is None


def test_shortening_keeps_validity_and_never_lengthens(door, padded, base_path):
    checker = EdgeChecker(padded.is_valid, 0.02)
    # A deliberately wiggly valid path: the dense planned path with noise-free detours.
    dense = base_path.interpolate(0.25)
    for fn in (lambda p: reduce_vertices(p, checker), lambda p: shortcut(p, checker, seed=4, iterations=60),
               lambda p: shorten(p, checker, seed=4), lambda p: simplify(p, checker, seed=4)):
        out = fn(dense)
        assert out.length <= dense.length + 1e-9
        assert out.duration(1.0, 2.0, math.pi) <= dense.duration(1.0, 2.0, math.pi) + 1e-9
        assert np.array_equal(out.start, dense.start) and np.array_equal(out.goal, dense.goal)
        assert validate_path(out, padded.is_valid, resolution=0.02) is None
    full = simplify_final(base_path, padded.is_valid, seed=0)
    assert full.length <= base_path.length + 1e-9
    assert validate_path(full, door.is_valid, resolution=0.01) is None
    assert len(reduce_vertices(dense, checker)) < len(dense)


def test_duration_respects_velocity_limits():
    w = np.zeros((3, 9))
    w[1, :2] = [3.0, 4.0]            # 5 m of translation
    w[2] = w[1]
    w[2, 2] = 1.0                     # 1 rad of yaw
    w[2, 3:] = [0.5, -2.0, 0, 0, 0, 0]  # joints; 2 rad is the slowest axis
    p = Path(w)
    seg = p.segment_durations(1.0, 2.0, math.pi)
    assert np.allclose(seg, [5.0, 2.0 / math.pi])
    assert math.isclose(p.duration(1.0, 2.0, math.pi), 5.0 + 2.0 / math.pi)
    assert np.allclose(p.timestamps(1.0, 2.0, math.pi), [0.0, 5.0, 5.0 + 2.0 / math.pi])
    # Every axis's speed within every segment stays within its limit, and one axis hits it.
    d = np.abs(np.diff(w, axis=0))
    assert np.all(np.hypot(d[:, 0], d[:, 1]) / seg <= 1.0 + 1e-12)
    assert np.all(d[:, 2] / seg <= 2.0 + 1e-12)
    assert np.all(d[:, 3:].max(axis=1) / seg <= math.pi + 1e-12)
    with pytest.raises(ValueError, match="yaw_rate"):
        p.duration(1.0, 0.0, 1.0)


def test_interpolate_respects_resolution(base_path):
    dense = base_path.interpolate(0.01)
    step = np.abs(np.diff(dense.waypoints, axis=0))
    assert np.all(np.hypot(step[:, 0], step[:, 1]) <= 0.01 + 1e-12)
    assert np.all(step[:, 2:] <= 0.01 + 1e-12)
    assert math.isclose(dense.length, base_path.length, rel_tol=1e-9)


def test_roadmap_answers_several_queries(door, padded):
    roadmap = BaseRoadmap(padded.is_valid, padded.bounds, seed=0, milestones=150)
    assert len(roadmap.nodes) >= 150
    queries = [(START, GOAL), ([8.5, 1.0, 0.0], [1.0, 5.0, math.pi]), ([1.0, 3.0, 0.0], [9.0, 3.0, 0.0])]
    for s, g in queries:
        stats = PlanStats("base")
        path = roadmap.query(s, g, stats=stats)
        assert path is not None, stats.reason
        assert stats.method in ("roadmap", "RRTConnect", "straight")
        assert validate_path(path, door.is_valid, resolution=0.01) is None
        assert np.allclose(path.start[:3], s) and np.allclose(path.goal[:2], g[:2])
    again = BaseRoadmap(padded.is_valid, padded.bounds, seed=0, milestones=150)
    assert np.array_equal(again.nodes, roadmap.nodes)
    assert np.array_equal(again.query(START, GOAL).waypoints, roadmap.query(START, GOAL).waypoints)


def test_checker_errors_surface():
    world = doorway_world()
    calls = {"n": 0}

    def flaky(q):
        calls["n"] += 1
        if calls["n"] > 50:
            raise RuntimeError("checker broke")
        return world.is_valid(q)

    with pytest.raises(RuntimeError, match="checker broke"):
        plan_base(START, GOAL, flaky, world.bounds, time_limit=2.0)


def test_no_nanobind_leaks_at_exit():
    code = (
        "import math; from planners.motion import plan_base, plan_arm, plan_whole_body, BaseRoadmap;"
        "from planners.worlds2d import doorway_world, arm_world; w = doorway_world();"
        f"plan_base({START!r}, {GOAL!r}, w.is_valid, w.bounds, seed=1);"
        f"BaseRoadmap(w.is_valid, w.bounds, milestones=30).query({START!r}, {GOAL!r});"
        "a = arm_world(); plan_arm([0,0,0], [-1,-1,1,0,0,0], [1,-1,1,0,0,0], a.is_valid)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert "leaked" not in out.stderr, out.stderr[-2000:]


@pytest.mark.drake
def test_tucked_pose_matches_robot_model():
    robot_model = pytest.importorskip("drake_scenes.robot_model")
    assert np.array_equal(Q_TUCKED, robot_model.Q_TUCKED)


def test_drive_edges_are_stepped_by_the_distance_they_sweep():
    """With the robot's reach known, a base-only edge is checked at most BASE_SWEEP_STEP of sweep apart;
    an edge that moves the arm keeps the per-axis resolution."""
    from planners.paths import BASE_SWEEP_STEP, EdgeChecker

    seen = []
    ec = EdgeChecker(lambda q: seen.append(np.array(q)) or True, 0.02, base_reach=0.7)
    a = np.zeros(9)
    b = a.copy()
    b[:3] = (1.0, 0.0, 0.5)                       # 1 m ahead while turning 0.5 rad
    assert ec.edge(a, b)
    pts = sorted(seen, key=lambda q: q[0])
    sweeps = [np.hypot(*(q2[:2] - q1[:2])) + 0.7 * abs(q2[2] - q1[2]) for q1, q2 in zip([a] + pts, pts)]
    assert max(sweeps) <= BASE_SWEEP_STEP + 1e-9
    assert len(seen) == int(np.ceil((1.0 + 0.7 * 0.5) / BASE_SWEEP_STEP))   # 34, against 50 per axis
    seen.clear()
    c = b.copy()
    c[4] += 0.5                                   # the arm moves too: 0.02 rad / m per axis
    assert ec.edge(a, c)
    assert len(seen) == 50
