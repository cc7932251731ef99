"""OMPL motion planners for the mobile manipulator over a validity callable on q (9-vector).

q = [x, y, yaw, j1..j6]; the caller's `is_valid(q) -> bool` decides collisions (the refiner
passes Drake's fast checker, the tests and bench/motion.py the 2-D worlds of planners.worlds2d),
so no pydrake is imported here.

Determinism: every query reseeds OMPL's seed generator (`ou.RNG.setSeed(seed)`) and
then builds fresh SimpleSetup / planner / sampler objects, whose RNGs draw their seeds
from that reset sequence; OMPL logs that "changing seed now will not lead to
deterministic sampling", which is true only of RNGs created earlier, so the message
is silenced. Shortening uses numpy RNGs seeded from the same seed and is bounded by
iteration counts, never wall time. Same inputs and seed -> same path, in any order.

Leak hygiene: callbacks close over plain data (an EdgeChecker), the motion validator
is constructed on a throwaway SpaceInformation (so it never keeps the planning one
alive: no cycle through C++), and every setup is torn down after the query.
"""

from __future__ import annotations

import heapq
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Callable, Iterator, Sequence

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planners.paths import (
    ARM,
    Q_DIM,
    TWO_PI,
    YAW,
    EdgeChecker,
    Path,
    Validity,
    shorten,
    simplify,
    unwrap_yaw,
    wrap_to_pi,
)

# Copy of drake_scenes.robot_model.Q_TUCKED (that module imports pydrake); a drake-marked
# test keeps the two equal.
Q_TUCKED = np.array([0.0, -3.0, 2.8, -3.1, math.pi / 2, 0.0])
ARM_LIMIT = TWO_PI
DEFAULT_RESOLUTION = 0.02  # planning edge step: m in xy, rad per angle
# An RRTConnect run stops after time_limit x RRT_CHECKS_PER_S state checks rather than after
# time_limit seconds, so that a run's outcome (and every later seed) does not depend on how busy
# the machine is; 25k checks is about a second's work on one core here (12-19k/s measured with
# the machine over-loaded, 2.7 on 2 cores, where one check took 89 us against ~45 us on an idle
# core). The wall clock still stops a run at RRT_WALL_FACTOR x.
RRT_CHECKS_PER_S = 25000
RRT_WALL_FACTOR = 2.5
# RRTConnect extension lengths. OMPL's default, 0.2 x the space's extent, is ~7.7 on
# SE(2) x R^6 with +-2 pi joints (whole-body planning ~25x slower in the 2-D test worlds)
# and ~6.2 rad on the arm: on the queries of real plans (bench/rrt_range.py) 0.5 rad
# solved 75/76 arm queries against 55/76 in a quarter of the time, and 0.5 m solved
# 61/79 base queries against 59/79 for 1.0 m, in 15 % less time.
BASE_EXTEND = 0.5
ARM_EXTEND = 0.5
WHOLE_BODY_EXTEND = 1.0


@dataclass(frozen=True)
class Bounds:
    """Base workspace box and arm joint limits."""

    x: tuple[float, float]
    y: tuple[float, float]
    arm_low: tuple[float, ...] = (-ARM_LIMIT,) * 6
    arm_high: tuple[float, ...] = (ARM_LIMIT,) * 6

    def __post_init__(self) -> None:
        for name, (lo, hi) in (("x", self.x), ("y", self.y)):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"Bounds.{name} must be finite (low, high) with low < high, got {(lo, hi)!r}")
        if len(self.arm_low) != 6 or len(self.arm_high) != 6 or any(
                not lo < hi for lo, hi in zip(self.arm_low, self.arm_high)):
            raise ValueError(f"Bounds arm limits must be 6 (low < high) pairs, got {self.arm_low!r}, {self.arm_high!r}")

    def contains_base(self, q: np.ndarray) -> bool:
        return self.x[0] <= q[0] <= self.x[1] and self.y[0] <= q[1] <= self.y[1]

    def contains_arm(self, q: np.ndarray) -> bool:
        arm = q[ARM]
        return bool(np.all(arm >= np.array(self.arm_low)) and np.all(arm <= np.array(self.arm_high)))


ARM_ONLY_BOUNDS = Bounds(x=(-1e3, 1e3), y=(-1e3, 1e3))


@dataclass
class PlanStats:
    """What one planning call did."""

    kind: str                   # "base", "arm", "whole_body"
    success: bool = False
    method: str = ""            # "straight", "RRTConnect", "roadmap", "" on failure
    time_s: float = 0.0         # wall time of the whole call
    shorten_time_s: float = 0.0
    checks: int = 0             # calls of is_valid
    waypoints: int = 0
    reason: str = ""            # why it failed, when it did


# ---------------------------------------------------------------- OMPL plumbing


@contextmanager
def _ompl_log(level: int) -> Iterator[None]:
    old = ou.getLogLevel()
    ou.setLogLevel(level)
    try:
        yield
    finally:
        ou.setLogLevel(old)


def _reseed(seed: int) -> None:
    """Reset OMPL's seed sequence; RNGs created afterwards are deterministic."""
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    with _ompl_log(ou.LOG_NONE):
        ou.RNG.setSeed(int(seed) % (2**31 - 1) + 1)  # OMPL rejects 0


class _EdgeValidator(ob.MotionValidator):
    """Checks a whole OMPL edge in one Python call; yaw takes the shortest turn like OMPL's SE(2)."""

    def __init__(self, dummy_si: ob.SpaceInformation, checker: EdgeChecker,
                 decode: Callable[[ob.State], np.ndarray], has_yaw: bool) -> None:
        super().__init__(dummy_si)
        self._checker = checker
        self._decode = decode
        self._has_yaw = has_yaw

    def checkMotion(self, s1: ob.State, s2: ob.State) -> bool:  # noqa: N802 (OMPL name)
        try:
            a, b = self._decode(s1), self._decode(s2)
            if self._has_yaw:
                b[YAW] = a[YAW] + wrap_to_pi(b[YAW] - a[YAW])
            return self._checker.edge(a, b)
        except BaseException as exc:  # surface after solve(), never inside C++
            _record(self._checker, exc)
            return False


def _record(checker: EdgeChecker, exc: BaseException) -> None:
    if checker.error is None:
        checker.error = exc


def _reraise(checker: EdgeChecker) -> None:
    """Raise an error recorded in a callback; dropping it from the checker breaks the
    exception -> traceback -> frame -> checker cycle that would keep OMPL objects alive."""
    exc, checker.error = checker.error, None
    if exc is not None:
        raise exc


@dataclass
class _Space:
    """An OMPL space with converters between its states and q."""

    space: ob.StateSpace
    encode: Callable[[ob.State, np.ndarray], None]
    decode: Callable[[ob.State], np.ndarray]
    has_yaw: bool


def _se2_bounds(bounds: Bounds) -> ob.RealVectorBounds:
    b = ob.RealVectorBounds(2)
    b.setLow(0, bounds.x[0]); b.setHigh(0, bounds.x[1])
    b.setLow(1, bounds.y[0]); b.setHigh(1, bounds.y[1])
    return b


def _arm_bounds(bounds: Bounds) -> ob.RealVectorBounds:
    b = ob.RealVectorBounds(6)
    for i in range(6):
        b.setLow(i, bounds.arm_low[i]); b.setHigh(i, bounds.arm_high[i])
    return b


def _base_space(bounds: Bounds, arm: np.ndarray) -> _Space:
    space = ob.SE2StateSpace()
    space.setBounds(_se2_bounds(bounds))
    arm = np.array(arm, dtype=float)

    def encode(s: ob.State, q: np.ndarray) -> None:
        s.setX(float(q[0])); s.setY(float(q[1])); s.setYaw(float(wrap_to_pi(q[YAW])))

    def decode(s: ob.State) -> np.ndarray:
        return np.concatenate([[s.getX(), s.getY(), s.getYaw()], arm])

    return _Space(space, encode, decode, True)


def _arm_space(bounds: Bounds, base: np.ndarray) -> _Space:
    space = ob.RealVectorStateSpace(6)
    space.setBounds(_arm_bounds(bounds))
    base = np.array(base, dtype=float)

    def encode(s: ob.State, q: np.ndarray) -> None:
        for i in range(6):
            s[i] = float(q[3 + i])

    def decode(s: ob.State) -> np.ndarray:
        return np.concatenate([base, [s[i] for i in range(6)]])

    return _Space(space, encode, decode, False)


def _whole_space(bounds: Bounds) -> _Space:
    space = ob.CompoundStateSpace()
    se2 = ob.SE2StateSpace()
    se2.setBounds(_se2_bounds(bounds))
    r6 = ob.RealVectorStateSpace(6)
    r6.setBounds(_arm_bounds(bounds))
    space.addSubspace(se2, 1.0)
    space.addSubspace(r6, 1.0)
    space.setup()  # before any state is filled, or copyFromReals segfaults

    def encode(s: ob.State, q: np.ndarray) -> None:
        s[0].setX(float(q[0])); s[0].setY(float(q[1])); s[0].setYaw(float(wrap_to_pi(q[YAW])))
        for i in range(6):
            s[1][i] = float(q[3 + i])

    def decode(s: ob.State) -> np.ndarray:
        b, a = s[0], s[1]
        return np.array([b.getX(), b.getY(), b.getYaw()] + [a[i] for i in range(6)])

    return _Space(space, encode, decode, True)


def _setup(sp: _Space, checker: EdgeChecker) -> og.SimpleSetup:
    ss = og.SimpleSetup(sp.space)
    decode = sp.decode

    def valid(s: ob.State) -> bool:
        try:
            return checker.state(decode(s))
        except BaseException as exc:
            _record(checker, exc)
            return False

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setMotionValidator(_EdgeValidator(ob.SpaceInformation(sp.space), checker, decode, sp.has_yaw))
    return ss


def _teardown(ss: og.SimpleSetup) -> None:
    ss.setStateValidityChecker(ob.AllValidStateValidityChecker(ss.getSpaceInformation()))
    ss.clear()


def _path_states(ss: og.SimpleSetup, decode: Callable[[ob.State], np.ndarray]) -> np.ndarray:
    p = ss.getSolutionPath()
    return np.array([decode(p.getState(i)) for i in range(p.getStateCount())])


def _rrt_connect(sp: _Space, checker: EdgeChecker, start: np.ndarray, goal: np.ndarray,
                 seed: int, time_limit: float, extend: float | None) -> np.ndarray | None:
    """RRTConnect from start to goal; raw OMPL waypoints (yaw wrapped) or None."""
    _reseed(seed)
    ss = _setup(sp, checker)
    try:
        s, g = sp.space.allocState(), sp.space.allocState()
        sp.encode(s, start)
        sp.encode(g, goal)
        ss.setStartAndGoalStates(s, g)
        planner = og.RRTConnect(ss.getSpaceInformation())
        if extend is not None:
            planner.setRange(extend)
        ss.setPlanner(planner)
        deadline = time.perf_counter() + RRT_WALL_FACTOR * time_limit
        last = checker.checks + max(1, int(time_limit * RRT_CHECKS_PER_S))
        ptc = ob.PlannerTerminationCondition(
            lambda: checker.error is not None or checker.checks >= last or time.perf_counter() > deadline)
        with _ompl_log(ou.LOG_ERROR):
            ss.solve(ptc)
        _reraise(checker)
        return _path_states(ss, sp.decode) if ss.haveExactSolutionPath() else None
    finally:
        _teardown(ss)


# ---------------------------------------------------------------- helpers on q


def _q(name: str, q: Sequence[float], n: int) -> np.ndarray:
    arr = np.asarray(q, dtype=float)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite {n}-vector, got {np.asarray(q)!r}")
    return arr


def _time_limit(t: float) -> float:
    if not (t > 0 and math.isfinite(t)):
        raise ValueError(f"time_limit must be a positive number of seconds, got {t!r}")
    return float(t)


def _nearest_angle(angle: float, ref: float) -> float:
    """angle + 2*pi*k closest to ref."""
    return ref + float(wrap_to_pi(angle - ref))


def _arm_goal_equivalent(goal: np.ndarray, start: np.ndarray, bounds: Bounds) -> np.ndarray:
    """Per joint, the goal angle + 2*pi*k nearest the start that stays inside the limits."""
    out = goal.copy()
    for i in range(6):
        lo, hi = bounds.arm_low[i], bounds.arm_high[i]
        best = goal[i]
        for k in range(-3, 4):
            cand = goal[i] + TWO_PI * k
            if lo <= cand <= hi and abs(cand - start[i]) < abs(best - start[i]) - 1e-12:
                best = cand
        out[i] = best
    return out


def _finish_path(raw: np.ndarray, start: np.ndarray, goal: np.ndarray, has_yaw: bool) -> np.ndarray:
    """Unwrap OMPL's yaw, then pin the exact start and the goal's unwrapped equivalent."""
    w = unwrap_yaw(raw) if has_yaw else raw.copy()
    if has_yaw:
        w[:, YAW] += start[YAW] - w[0, YAW]
    w[0] = start
    end = goal.copy()
    if has_yaw:
        end[YAW] = _nearest_angle(goal[YAW], w[-1, YAW])
    w[-1] = end
    return w


def _endpoints_or_straight(stats: PlanStats, checker: EdgeChecker, t0: float,
                           start: np.ndarray, goal: np.ndarray) -> tuple[bool, Path | None]:
    """(done, result): an invalid start or goal ends the query, and so does a free straight line."""
    if not checker.state(start):
        return True, _result(stats, checker, t0, None, reason="start configuration is invalid")
    if not checker.state(goal):
        return True, _result(stats, checker, t0, None, reason="goal configuration is invalid")
    if checker.edge(start, goal):
        return True, _result(stats, checker, t0, Path(np.array([start, goal])), method="straight")
    return False, None


def _result(stats: PlanStats, checker: EdgeChecker, t0: float, path: Path | None,
            method: str = "", reason: str = "") -> Path | None:
    stats.checks = checker.checks
    stats.time_s = time.perf_counter() - t0
    stats.success = path is not None
    stats.method = method if path is not None else ""
    stats.reason = reason if path is None else ""
    if path is not None:
        stats.waypoints = len(path)
        path.stats = stats
    return path


def _plan(kind: str, sp: _Space, start: np.ndarray, goal: np.ndarray, is_valid: Validity,
          seed: int, time_limit: float, resolution: float, do_simplify: bool,
          stats: PlanStats | None, extend: float | None, base_reach: float | None = None) -> Path | None:
    """Endpoint checks, straight line, RRTConnect, shortening: shared by the three planners."""
    time_limit = _time_limit(time_limit)
    if extend is not None and not (extend > 0 and math.isfinite(extend)):
        raise ValueError(f"extend (RRTConnect range) must be a positive distance, got {extend!r}")
    stats = stats if stats is not None else PlanStats(kind)
    stats.kind = kind
    t0 = time.perf_counter()
    checker = EdgeChecker(is_valid, resolution, base_reach)
    done, early = _endpoints_or_straight(stats, checker, t0, start, goal)
    if done:
        return early
    raw = _rrt_connect(sp, checker, start, goal, seed, time_limit, extend)
    if raw is None:
        return _result(stats, checker, t0, None, reason=f"RRTConnect found no path in {time_limit:g} s of checks")
    path = Path(_finish_path(raw, start, goal, sp.has_yaw))
    t1 = time.perf_counter()
    path = simplify(path, checker, seed=seed) if do_simplify else shorten(path, checker, seed=seed)
    stats.shorten_time_s = time.perf_counter() - t1
    return _result(stats, checker, t0, path, method="RRTConnect")


# ---------------------------------------------------------------- public planners


def plan_base(start_q: Sequence[float], goal_xyyaw: Sequence[float], is_valid: Validity,
              bounds: Bounds, arm: Sequence[float] = Q_TUCKED, seed: int = 0,
              time_limit: float = 5.0, resolution: float = DEFAULT_RESOLUTION,
              simplify_path: bool = False, stats: PlanStats | None = None,
              extend: float | None = BASE_EXTEND, base_reach: float | None = None) -> Path | None:
    """SE(2) navigation with the arm fixed: straight line first, then RRTConnect; None if no path.

    `base_reach` (m, the robot's reach from its base's centre): edges are stepped by the distance
    they sweep the robot (paths.sweep_steps) instead of `resolution` per axis.

    start_q is (x, y, yaw) or a 9-vector whose arm equals `arm`. The path starts at the
    exact start yaw and ends at the goal yaw + 2*pi*k nearest the arriving heading.
    """
    arm = _q("arm", arm, 6)
    s = np.asarray(start_q, dtype=float)
    if s.shape == (Q_DIM,):
        if np.max(np.abs(s[ARM] - arm)) > 1e-9:
            raise ValueError(f"start_q's arm {s[ARM]!r} differs from arm {arm!r}: plan the arm motion first")
        s = s[:3]
    start = np.concatenate([_q("start_q (x, y, yaw)", s, 3), arm])
    g = _q("goal_xyyaw", goal_xyyaw, 3)
    goal = np.concatenate([g[:2], [_nearest_angle(g[2], start[YAW])], arm])
    for name, q in (("start_q", start), ("goal_xyyaw", goal)):
        if not bounds.contains_base(q):
            raise ValueError(f"{name} ({q[0]:.3f}, {q[1]:.3f}) lies outside the base bounds x={bounds.x}, y={bounds.y}")
    return _plan("base", _base_space(bounds, arm), start, goal, is_valid, seed, time_limit,
                 resolution, simplify_path, stats, extend, base_reach)


def plan_arm(base_xyyaw: Sequence[float], q_arm_start: Sequence[float], q_arm_goal: Sequence[float],
             is_valid: Validity, seed: int = 0, time_limit: float = 2.0,
             bounds: Bounds = ARM_ONLY_BOUNDS, resolution: float = DEFAULT_RESOLUTION,
             wrap_goal: bool = True, simplify_path: bool = False,
             stats: PlanStats | None = None, extend: float | None = ARM_EXTEND) -> Path | None:
    """R^6 arm motion with the base fixed: straight line first, then RRTConnect; None if no path.

    With wrap_goal, each goal joint is replaced by its 2*pi-equivalent nearest the start
    inside the joint limits (same pose, shorter motion).
    """
    base = _q("base_xyyaw", base_xyyaw, 3)
    qa = _q("q_arm_start", q_arm_start, 6)
    qg = _q("q_arm_goal", q_arm_goal, 6)
    start = np.concatenate([base, qa])
    if not bounds.contains_arm(start):
        raise ValueError(f"q_arm_start {qa!r} lies outside the joint limits {bounds.arm_low}..{bounds.arm_high}")
    if wrap_goal:
        qg = _arm_goal_equivalent(qg, qa, bounds)
    goal = np.concatenate([base, qg])
    if not bounds.contains_arm(goal):
        raise ValueError(f"q_arm_goal {qg!r} lies outside the joint limits {bounds.arm_low}..{bounds.arm_high}")
    return _plan("arm", _arm_space(bounds, base), start, goal, is_valid, seed, time_limit,
                 resolution, simplify_path, stats, extend)


def plan_whole_body(q_start: Sequence[float], q_goal: Sequence[float], is_valid: Validity,
                    bounds: Bounds, seed: int = 0, time_limit: float = 10.0,
                    resolution: float = DEFAULT_RESOLUTION, simplify_path: bool = False,
                    stats: PlanStats | None = None, extend: float | None = WHOLE_BODY_EXTEND) -> Path | None:
    """SE(2) x R^6 fallback moving base and arm together; None if no path."""
    start = _q("q_start", q_start, Q_DIM)
    goal = _q("q_goal", q_goal, Q_DIM).copy()
    goal[YAW] = _nearest_angle(goal[YAW], start[YAW])
    for name, q in (("q_start", start), ("q_goal", goal)):
        if not bounds.contains_base(q):
            raise ValueError(f"{name} base ({q[0]:.3f}, {q[1]:.3f}) lies outside x={bounds.x}, y={bounds.y}")
        if not bounds.contains_arm(q):
            raise ValueError(f"{name} arm {q[ARM]!r} lies outside the joint limits")
    return _plan("whole_body", _whole_space(bounds), start, goal, is_valid, seed, time_limit,
                 resolution, simplify_path, stats, extend)


def simplify_final(path: Path, is_valid: Validity, seed: int = 0,
                   resolution: float = DEFAULT_RESOLUTION) -> Path:
    """Full simplification of a final plan's path (every new edge checked at `resolution`)."""
    out = simplify(path, EdgeChecker(is_valid, resolution), seed=seed)
    out.stats = path.stats
    return out


# ---------------------------------------------------------------- reusable base roadmap


@dataclass
class BaseRoadmap:
    """A lazy PRM over the base (arm fixed), grown once by OMPL and queried many times in one scene.

    OMPL's PRM samples valid milestones and links each to its nearest neighbours, stopped
    by a milestone count (not wall time, so it is deterministic); edges get only a coarse
    check then (`grow_resolution`), which drops most blocked ones cheaply. The graph is copied out and OMPL torn down. A query links start and goal to
    their nearest milestones and runs Dijkstra, checking only the edges of candidate
    routes (results cached across queries) until a route is fully valid: the shortest
    valid route, whatever earlier queries checked. On failure it falls back to plan_base.
    """

    is_valid: Validity
    bounds: Bounds
    arm: np.ndarray = field(default_factory=lambda: Q_TUCKED.copy())
    seed: int = 0
    milestones: int = 300
    grow_time_limit: float = 10.0
    resolution: float = DEFAULT_RESOLUTION
    connect_k: int = 10
    grow_resolution: float = 0.25  # coarse edge pre-check while growing; fine checks are lazy
    nodes: np.ndarray = field(init=False, repr=False)                  # (K, 3) x, y, yaw
    neighbours: list[dict[int, float]] = field(init=False, repr=False)  # i -> {j: cost}
    grow_time_s: float = field(init=False, default=0.0)
    grow_checks: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        self.arm = _q("arm", self.arm, 6)
        if self.milestones < 2:
            raise ValueError(f"milestones must be >= 2, got {self.milestones!r}")
        self._edge_ok: dict[tuple[int, int], bool] = {}
        self._grow()

    def _grow(self) -> None:
        t0 = time.perf_counter()
        checker = EdgeChecker(self.is_valid, self.resolution)
        sp = _base_space(self.bounds, self.arm)
        _reseed(self.seed)
        ss = _setup(sp, checker)
        try:
            si = ss.getSpaceInformation()
            coarse = EdgeChecker(self.is_valid, self.grow_resolution)
            si.setMotionValidator(_EdgeValidator(ob.SpaceInformation(sp.space), coarse, sp.decode, True))
            prm = og.PRM(si)
            prm.setMaxNearestNeighbors(self.connect_k)
            ss.setPlanner(prm)
            ss.setup()
            target, deadline = self.milestones, time.perf_counter() + self.grow_time_limit
            with _ompl_log(ou.LOG_ERROR):
                prm.growRoadmapPtc(ob.PlannerTerminationCondition(
                    lambda: prm.milestoneCount() >= target or time.perf_counter() > deadline
                    or checker.error is not None))
            _reraise(checker)
            data = ob.PlannerData(si)
            prm.getPlannerData(data)
            n = data.numVertices()
            self.nodes = np.array([[v.getX(), v.getY(), v.getYaw()]
                                   for v in (data.getVertex(i).getState() for i in range(n))]).reshape(n, 3)
            self.neighbours = [{} for _ in range(n)]
            for i in range(n):
                for j in data.getEdges(i):
                    if i != j:
                        c = self._dist(self.nodes[i], self.nodes[j])
                        self.neighbours[i][j] = c
                        self.neighbours[j][i] = c
            del data, prm
        finally:
            _teardown(ss)
        self.grow_time_s = time.perf_counter() - t0
        self.grow_checks = checker.checks + coarse.checks

    @staticmethod
    def _dist(a: np.ndarray, b: np.ndarray) -> float:
        return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + float(wrap_to_pi(a[2] - b[2])) ** 2)

    def _links(self, q: np.ndarray) -> dict[int, float]:
        """Unchecked links from q to its connect_k nearest milestones."""
        d = np.sqrt((self.nodes[:, 0] - q[0]) ** 2 + (self.nodes[:, 1] - q[1]) ** 2
                    + wrap_to_pi(self.nodes[:, 2] - q[YAW]) ** 2)
        return {int(i): float(d[i]) for i in np.argsort(d, kind="stable")[: self.connect_k]}

    def _config(self, i: int, start: np.ndarray, goal: np.ndarray) -> np.ndarray:
        if i == _START:
            return start
        if i == _GOAL:
            return goal
        return np.concatenate([self.nodes[i], self.arm])

    def _check(self, i: int, j: int, start: np.ndarray, goal: np.ndarray, checker: EdgeChecker) -> bool:
        key = (min(i, j), max(i, j))
        # Milestone edges are scene facts, kept across queries; start / goal links per query.
        cache = self._edge_ok if key[0] >= 0 else self._links_ok
        if key in cache:
            return cache[key]
        a, b = self._config(i, start, goal), self._config(j, start, goal).copy()
        b[YAW] = a[YAW] + float(wrap_to_pi(b[YAW] - a[YAW]))
        cache[key] = ok = checker.edge(a, b)
        return ok

    def _astar(self, src: dict[int, float], dst: dict[int, float], goal: np.ndarray,
               bad: set[tuple[int, int]]) -> list[int] | None:
        """Shortest route start -> milestones -> goal avoiding known-bad edges (A*, consistent h)."""
        h = np.sqrt((self.nodes[:, 0] - goal[0]) ** 2 + (self.nodes[:, 1] - goal[1]) ** 2
                    + wrap_to_pi(self.nodes[:, 2] - goal[YAW]) ** 2)
        closed: dict[int, int] = {}
        heap = [(c + h[i], c, i, _START) for i, c in src.items() if (_START, i) not in bad]
        heapq.heapify(heap)
        while heap:
            _, c, i, p = heapq.heappop(heap)
            if i in closed:
                continue
            closed[i] = p
            if i == _GOAL:
                route = [i]
                while route[-1] != _START:
                    route.append(closed[route[-1]])
                return route[::-1]
            if i in dst and (i, _GOAL) not in bad:
                heapq.heappush(heap, (c + dst[i], c + dst[i], _GOAL, i))
            for j, w in self.neighbours[i].items():
                if j not in closed and self._edge_ok.get((min(i, j), max(i, j)), True):
                    heapq.heappush(heap, (c + w + h[j], c + w, j, i))
        return None

    def _route(self, start: np.ndarray, goal: np.ndarray, checker: EdgeChecker,
               deadline: float) -> list[int] | None:
        if len(self.nodes) == 0:
            return None
        src, dst = self._links(start), self._links(goal)
        self._links_ok: dict[tuple[int, int], bool] = {}
        bad: set[tuple[int, int]] = set()  # links of this query's start / goal found invalid
        while time.perf_counter() < deadline:
            route = self._astar(src, dst, goal, bad)
            if route is None:
                return None
            ok = True
            for a, b in zip(route[:-1], route[1:]):  # check every edge: removes several per round
                if not self._check(a, b, start, goal, checker):
                    ok = False
                    if a == _START:
                        bad.add((_START, b))
                    elif b == _GOAL:
                        bad.add((a, _GOAL))
            if ok:
                return route[1:-1]
        return None

    def query(self, start_q: Sequence[float], goal_xyyaw: Sequence[float], time_limit: float = 5.0,
              seed: int | None = None, simplify_path: bool = False,
              stats: PlanStats | None = None) -> Path | None:
        """Straight line, then the roadmap, then plan_base as a fallback; None if all fail."""
        seed = self.seed if seed is None else seed
        time_limit = _time_limit(time_limit)
        stats = stats if stats is not None else PlanStats("base")
        t0 = time.perf_counter()
        s = np.asarray(start_q, dtype=float)
        start = np.concatenate([_q("start_q (x, y, yaw)", s[:3] if s.shape == (Q_DIM,) else s, 3), self.arm])
        g = _q("goal_xyyaw", goal_xyyaw, 3)
        goal = np.concatenate([g[:2], [_nearest_angle(g[2], start[YAW])], self.arm])
        checker = EdgeChecker(self.is_valid, self.resolution)
        done, early = _endpoints_or_straight(stats, checker, t0, start, goal)
        if done:
            return early
        route = self._route(start, goal, checker, t0 + time_limit / 2)
        if route is None:
            remaining = max(time_limit - (time.perf_counter() - t0), 0.05)
            path = plan_base(start, g, self.is_valid, self.bounds, arm=self.arm, seed=seed,
                             time_limit=remaining, resolution=self.resolution,
                             simplify_path=simplify_path, stats=stats)
            stats.checks += checker.checks
            stats.time_s = time.perf_counter() - t0
            return path
        raw = np.array([start] + [self._config(i, start, goal) for i in route] + [goal])
        path = Path(_finish_path(raw, start, goal, True))
        t1 = time.perf_counter()
        path = simplify(path, checker, seed=seed) if simplify_path else shorten(path, checker, seed=seed)
        stats.shorten_time_s = time.perf_counter() - t1
        return _result(stats, checker, t0, path, method="roadmap")


_START, _GOAL = -1, -2
