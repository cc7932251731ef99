"""Piecewise-linear robot paths over q = [x, y, yaw, j1..j6]: dense checking, durations, shortening.

A Path is linear between consecutive waypoints in the coordinates as written: yaw is
stored unwrapped, so a waypoint-to-waypoint yaw change is executed exactly as written
(no implicit wrap-around). Everything here is pure numpy: no OMPL, no pydrake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Union

import numpy as np

Q_DIM = 9
XY = slice(0, 2)
YAW = 2
ARM = slice(3, 9)
TWO_PI = 2.0 * math.pi

Validity = Callable[[np.ndarray], bool]


def wrap_to_pi(angle: float | np.ndarray) -> float | np.ndarray:
    """Angle(s) wrapped into [-pi, pi)."""
    return (np.asarray(angle) + math.pi) % TWO_PI - math.pi


def unwrap_yaw(waypoints: np.ndarray) -> np.ndarray:
    """Copy of waypoints whose yaw changes between neighbours are the shortest turns."""
    out = np.array(waypoints, dtype=float, copy=True)
    if len(out) > 1:
        steps = wrap_to_pi(np.diff(out[:, YAW]))
        out[1:, YAW] = out[0, YAW] + np.cumsum(steps)
    return out


def segment_steps(a: np.ndarray, b: np.ndarray, resolution: float) -> int:
    """Number of sub-steps so that no step moves more than `resolution` (m in xy, rad per angle)."""
    d = b - a
    span = max(float(np.hypot(d[0], d[1])), abs(float(d[YAW])), float(np.max(np.abs(d[ARM]))))
    return max(1, int(math.ceil(span / resolution - 1e-9)))


# A drive (arm fixed) is stepped by how far it sweeps the robot: twice the planner's 2 cm
# inflation, so a point between two free samples is within 2 cm of where one of them put it.
BASE_SWEEP_STEP = 0.04


def sweep_steps(a: np.ndarray, b: np.ndarray, step: float, reach: float) -> int:
    """Sub-steps of a base-only edge (arm fixed) so that no point of the robot, whose parts lie within
    `reach` m of the base's centre, moves more than `step` m in one (translation plus reach * turn)."""
    d = b - a
    span = float(np.hypot(d[0], d[1])) + reach * abs(float(d[YAW]))
    return max(1, int(math.ceil(span / step - 1e-9)))


def _check_q(name: str, q: np.ndarray) -> np.ndarray:
    arr = np.asarray(q, dtype=float)
    if arr.shape != (Q_DIM,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 9-vector [x, y, yaw, j1..j6], got {np.asarray(q)!r}")
    return arr


def _check_resolution(resolution: float) -> float:
    if not (resolution > 0 and math.isfinite(resolution)):
        raise ValueError(f"resolution must be a positive number (m / rad), got {resolution!r}")
    return float(resolution)


@dataclass
class Path:
    """Waypoints (N x 9) of a piecewise-linear motion; `stats` is filled by the planners."""

    waypoints: np.ndarray
    stats: object | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        w = np.array(self.waypoints, dtype=float)
        if w.ndim != 2 or w.shape[1] != Q_DIM or len(w) < 1 or not np.all(np.isfinite(w)):
            raise ValueError(f"Path waypoints must be a finite (N>=1) x 9 array, got shape {w.shape}")
        self.waypoints = w

    def __len__(self) -> int:
        return len(self.waypoints)

    @property
    def start(self) -> np.ndarray:
        return self.waypoints[0]

    @property
    def goal(self) -> np.ndarray:
        return self.waypoints[-1]

    @property
    def segment_lengths(self) -> np.ndarray:
        """Euclidean length of every segment in q (metres and radians counted alike)."""
        return np.linalg.norm(np.diff(self.waypoints, axis=0), axis=1)

    @property
    def length(self) -> float:
        """Total Euclidean length in q; shortening never increases it."""
        return float(self.segment_lengths.sum())

    def interpolate(self, resolution: float) -> "Path":
        """Dense copy: every step moves at most `resolution` (m in xy, rad per angle)."""
        res = _check_resolution(resolution)
        w = self.waypoints
        parts = [w[:1]]
        for a, b in zip(w[:-1], w[1:]):
            n = segment_steps(a, b, res)
            t = np.arange(1, n + 1, dtype=float)[:, None] / n
            parts.append(a + (b - a) * t)
        return Path(np.vstack(parts))

    def segment_durations(self, base_speed: float, yaw_rate: float, joint_speed: float) -> np.ndarray:
        """Time-optimal time per segment when every axis moves at most at its speed limit.

        The planar speed limit applies to the translation's magnitude; axes are
        synchronised, so the slowest axis sets the segment time.
        """
        for name, v in (("base_speed", base_speed), ("yaw_rate", yaw_rate), ("joint_speed", joint_speed)):
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"{name} must be a positive finite speed, got {v!r}")
        d = np.abs(np.diff(self.waypoints, axis=0))
        if len(d) == 0:
            return np.zeros(0)
        t_xy = np.hypot(d[:, 0], d[:, 1]) / base_speed
        t_yaw = d[:, YAW] / yaw_rate
        t_arm = d[:, ARM].max(axis=1) / joint_speed
        return np.maximum(np.maximum(t_xy, t_yaw), t_arm)

    def duration(self, base_speed: float, yaw_rate: float, joint_speed: float) -> float:
        """Total execution time under per-axis velocity limits (see segment_durations)."""
        return float(self.segment_durations(base_speed, yaw_rate, joint_speed).sum())

    def timestamps(self, base_speed: float, yaw_rate: float, joint_speed: float) -> np.ndarray:
        """Time at which each waypoint is reached (starts at 0)."""
        return np.concatenate([[0.0], np.cumsum(self.segment_durations(base_speed, yaw_rate, joint_speed))])


@lru_cache(maxsize=512)
def _bisection_order(n: int) -> tuple[int, ...]:
    """Indices 1..n: the end first, then coarse-to-fine midpoints (finds collisions early)."""
    order = [n]
    seen = {n}
    step = 1 << n.bit_length()
    while step >= 1:
        for k in range(step, n, step):
            if k not in seen:
                seen.add(k)
                order.append(k)
        step //= 2
    return tuple(order)


class EdgeChecker:
    """Counts validity checks and checks straight edges in q at a fixed resolution.

    Holds only the user's callable and plain numbers, so OMPL callbacks that close
    over it never refer back to OMPL objects (no nanobind reference cycles).
    """

    def __init__(self, is_valid: Validity, resolution: float = 0.02, base_reach: float | None = None) -> None:
        """`base_reach`: how far the robot reaches from its base's centre; given, an edge that keeps
        the arm fixed is stepped by the distance it sweeps (sweep_steps) instead of `resolution`."""
        if not callable(is_valid):
            raise ValueError(f"is_valid must be a callable q -> bool, got {is_valid!r}")
        if base_reach is not None and not (base_reach >= 0 and math.isfinite(base_reach)):
            raise ValueError(f"base_reach must be a non-negative distance (m), got {base_reach!r}")
        self.is_valid = is_valid
        self.resolution = _check_resolution(resolution)
        self.base_reach = base_reach
        self.checks = 0
        self.error: BaseException | None = None  # raised inside an OMPL callback, re-raised after

    def steps(self, a: np.ndarray, b: np.ndarray) -> int:
        """How many sub-steps the edge a->b is checked at."""
        if self.base_reach is not None and float(np.max(np.abs(b[ARM] - a[ARM]))) <= 1e-12:
            return sweep_steps(a, b, BASE_SWEEP_STEP, self.base_reach)
        return segment_steps(a, b, self.resolution)

    def state(self, q: np.ndarray) -> bool:
        self.checks += 1
        return bool(self.is_valid(q))

    def edge(self, a: np.ndarray, b: np.ndarray, include_start: bool = False) -> bool:
        """True when every step of a->b (b included, a only if asked) is valid."""
        if include_start and not self.state(a):
            return False
        n = self.steps(a, b)
        d = b - a
        for k in _bisection_order(n):
            if not self.state(a + d * (k / n)):
                return False
        return True


Checker = Union[EdgeChecker, Validity]


def _as_checker(checker: Checker, resolution: float) -> EdgeChecker:
    return checker if isinstance(checker, EdgeChecker) else EdgeChecker(checker, resolution)


def validate_path(path: Path, is_valid: Validity, resolution: float = 0.01) -> int | None:
    """Dense independent re-check in path order; the first bad segment's index, or None if valid.

    Index i means the first invalid configuration lies on the segment from waypoint i
    (inclusive) towards waypoint i+1 (exclusive); N-1 means only the last waypoint fails.
    """
    res = _check_resolution(resolution)
    w = path.waypoints
    for i in range(len(w) - 1):
        a, b = w[i], w[i + 1]
        n = segment_steps(a, b, res)
        d = b - a
        for k in range(n):
            if not is_valid(a + d * (k / n)):
                return i
    return None if is_valid(w[-1]) else len(w) - 1


def _dedupe(w: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep = [0]
    for i in range(1, len(w)):
        if np.max(np.abs(w[i] - w[keep[-1]])) > tol:
            keep.append(i)
    if keep[-1] != len(w) - 1:  # always keep the exact goal
        keep[-1] = len(w) - 1
    return w[keep]


def reduce_vertices(path: Path, checker: Checker, resolution: float = 0.02) -> Path:
    """Vertex reduction: from each kept waypoint, jump to the farthest later one it sees by a valid edge.

    The skip is found by doubling, then bisecting (a few edge checks per kept waypoint). The
    greedy drop-one-at-a-time form checked one ever longer edge per dropped waypoint, which
    is quadratic in the states checked on the long, finely stepped paths of RRTConnect.
    """
    ec = _as_checker(checker, resolution)
    w = _dedupe(path.waypoints)
    n, i, keep = len(w), 0, [0]
    while i < n - 1:
        good, bad, step = i + 1, None, 2      # i -> i+1 is an edge of the input path
        while bad is None and good < n - 1:
            j = min(i + step, n - 1)
            if ec.edge(w[i], w[j]):
                good, step = j, step * 2
            else:
                bad = j
        while bad is not None and bad - good > 1:
            m = (good + bad) // 2
            if ec.edge(w[i], w[m]):
                good = m
            else:
                bad = m
        keep.append(good)
        i = good
    return Path(w[keep], stats=path.stats)


def shortcut(path: Path, checker: Checker, seed: int = 0, iterations: int = 50,
             resolution: float = 0.02) -> Path:
    """Random partial shortcuts: join two random points of the path when the straight edge is valid.

    Deterministic for a seed (iteration count, not wall time, bounds the work); by the
    triangle inequality no accepted shortcut lengthens the path or its duration.
    """
    if iterations < 0:
        raise ValueError(f"iterations must be >= 0, got {iterations!r}")
    ec = _as_checker(checker, resolution)
    rng = np.random.default_rng(seed)
    w = _dedupe(path.waypoints)
    for _ in range(iterations):
        if len(w) < 3:
            break
        seg = np.linalg.norm(np.diff(w, axis=0), axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        total = cum[-1]
        t1, t2 = np.sort(rng.uniform(0.0, total, 2))
        i1 = min(int(np.searchsorted(cum, t1, side="right")) - 1, len(seg) - 1)
        i2 = min(int(np.searchsorted(cum, t2, side="right")) - 1, len(seg) - 1)
        if i1 == i2 or seg[i1] <= 0 or seg[i2] <= 0:
            continue
        p1 = w[i1] + (w[i1 + 1] - w[i1]) * ((t1 - cum[i1]) / seg[i1])
        p2 = w[i2] + (w[i2 + 1] - w[i2]) * ((t2 - cum[i2]) / seg[i2])
        if (t2 - t1) - float(np.linalg.norm(p2 - p1)) < 1e-6:
            continue
        # p1 and p2 lie between checked samples, so check them too, and the two pieces of the
        # old edges they cut: a piece is sampled at other points than its whole was, and every
        # edge of the result must have been checked at the resolution itself.
        if (ec.edge(p1, p2, include_start=True) and ec.edge(w[i1], p1) and ec.edge(p2, w[i2 + 1])):
            w = _dedupe(np.vstack([w[: i1 + 1], p1, p2, w[i2 + 1:]]))
    return Path(w, stats=path.stats)


def shorten(path: Path, checker: Checker, seed: int = 0, resolution: float = 0.02) -> Path:
    """Cheap in-search shortening: vertex reduction plus a few shortcuts."""
    ec = _as_checker(checker, resolution)
    return reduce_vertices(shortcut(reduce_vertices(path, ec), ec, seed=seed, iterations=20), ec)


def simplify(path: Path, checker: Checker, seed: int = 0, iterations: int = 120,
             patience: int = 30, resolution: float = 0.02) -> Path:
    """Full simplification for a final plan: shortcut until `patience` tries in a row gain nothing."""
    ec = _as_checker(checker, resolution)
    rng = np.random.default_rng(seed)
    best = reduce_vertices(path, ec)
    stale = 0
    done = 0
    while done < iterations and stale < patience:
        chunk = min(10, iterations - done)
        cand = shortcut(best, ec, seed=int(rng.integers(2**31)), iterations=chunk)
        done += chunk
        if cand.length < best.length - 1e-9:
            best, stale = cand, 0
        else:
            stale += chunk
    return reduce_vertices(best, ec)
