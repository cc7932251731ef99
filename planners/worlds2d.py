"""Small exact 2-D worlds for testing and benchmarking the motion planners without Drake.

The base is a rotated rectangle (the Husky footprint) checked against axis-aligned boxes
by the separating-axis test; the arm lives in joint space with forbidden boxes. Real
geometry, just flat: used by tests/test_motion.py and bench/motion.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planners.motion import Bounds

FOOTPRINT = (0.99, 0.67)  # drake_scenes.robot_model.BASE_FOOTPRINT


@dataclass(frozen=True)
class Box:
    """Axis-aligned box [x0, x1] x [y0, y1] in the plane."""

    x0: float
    y0: float
    x1: float
    y1: float


def rect_hits_box(x: float, y: float, yaw: float, size: tuple[float, float], box: Box) -> bool:
    """Exact overlap test of a rectangle (centre, yaw, length x width) with an axis-aligned box."""
    hl, hw = size[0] / 2.0, size[1] / 2.0
    c, s = math.cos(yaw), math.sin(yaw)
    bx, by = (box.x0 + box.x1) / 2.0, (box.y0 + box.y1) / 2.0
    bhx, bhy = (box.x1 - box.x0) / 2.0, (box.y1 - box.y0) / 2.0
    dx, dy = bx - x, by - y
    # World axes: the rectangle's projected half extent against the box's.
    if abs(dx) > bhx + hl * abs(c) + hw * abs(s):
        return False
    if abs(dy) > bhy + hl * abs(s) + hw * abs(c):
        return False
    # Rectangle axes.
    if abs(dx * c + dy * s) > hl + bhx * abs(c) + bhy * abs(s):
        return False
    if abs(-dx * s + dy * c) > hw + bhx * abs(s) + bhy * abs(c):
        return False
    return True


@dataclass
class PlaneWorld:
    """Room with box obstacles; optional joint-space boxes the arm must avoid.

    `tuck_zone`: boxes in the plane where the base may only be while joint 2
    (shoulder lift) is below `tuck_j2` (the arm folded), coupling base and arm.
    """

    bounds: Bounds
    boxes: list[Box]
    arm_forbidden: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    tuck_zone: list[Box] = field(default_factory=list)
    tuck_j2: float = -2.0
    footprint: tuple[float, float] = FOOTPRINT

    def inflated(self, margin: float) -> "PlaneWorld":
        """Copy with `margin` added everywhere (m on the footprint's sides, rad on the joint-space
        boxes and the tuck limit): plan on it, validate on the real one."""
        size = (self.footprint[0] + 2 * margin, self.footprint[1] + 2 * margin)
        arm = [(lo - margin, hi + margin) for lo, hi in self.arm_forbidden]
        return PlaneWorld(self.bounds, self.boxes, arm, self.tuck_zone, self.tuck_j2 - margin, size)

    def base_ok(self, q: np.ndarray) -> bool:
        x, y, yaw = float(q[0]), float(q[1]), float(q[2])
        return not any(rect_hits_box(x, y, yaw, self.footprint, b) for b in self.boxes)

    def arm_ok(self, q: np.ndarray) -> bool:
        arm = q[3:9]
        return not any(bool(np.all(arm > lo) and np.all(arm < hi)) for lo, hi in self.arm_forbidden)

    def tuck_ok(self, q: np.ndarray) -> bool:
        if q[4] < self.tuck_j2:
            return True
        return not any(b.x0 <= q[0] <= b.x1 and b.y0 <= q[1] <= b.y1 for b in self.tuck_zone)

    def is_valid(self, q: np.ndarray) -> bool:
        return self.base_ok(q) and self.arm_ok(q) and self.tuck_ok(q)


def _room(w: float, h: float, t: float = 0.1) -> list[Box]:
    return [Box(-t, -t, w + t, 0.0), Box(-t, h, w + t, h + t), Box(-t, -t, 0.0, h + t), Box(w, -t, w + t, h + t)]


def doorway_world(door_width: float = 1.0, closed: bool = False) -> PlaneWorld:
    """10 x 6 m room split by a wall at x = 5 (0.2 m thick) with a doorway centred at y = 3."""
    lo, hi = 3.0 - door_width / 2.0, 3.0 + door_width / 2.0
    wall = [Box(4.9, 0.0, 5.1, 6.0)] if closed else [Box(4.9, 0.0, 5.1, lo), Box(4.9, hi, 5.1, 6.0)]
    pillars = [Box(2.5, 2.0, 3.0, 4.0), Box(7.0, 1.0, 7.5, 2.5)]
    return PlaneWorld(Bounds(x=(0.0, 10.0), y=(0.0, 6.0)), _room(10.0, 6.0) + wall + pillars)


def arm_world() -> PlaneWorld:
    """Open floor; the arm must avoid a slab of joint space blocking the straight swing of joint 1."""
    lo = np.array([-0.4, -2.2, -math.inf, -math.inf, -math.inf, -math.inf])
    hi = np.array([0.4, 0.6, math.inf, math.inf, math.inf, math.inf])
    return PlaneWorld(Bounds(x=(-5.0, 5.0), y=(-5.0, 5.0)), [], arm_forbidden=[(lo, hi)])


def whole_body_world() -> PlaneWorld:
    """The doorway world where the base may pass the door only with the arm folded (j2 < -2)."""
    w = doorway_world()
    w.tuck_zone = [Box(4.2, 0.0, 5.8, 6.0)]
    return w
