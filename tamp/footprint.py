"""Planar footprints (rotated rectangles): overlap, containment and gap distance."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Footprint:
    """A rectangle of size (l, w) centred at (x, y), rotated by yaw radians."""

    x: float
    y: float
    l: float
    w: float
    yaw: float = 0.0

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hl, hw = self.l / 2, self.w / 2
        return [(self.x + c * dx - s * dy, self.y + s * dx + c * dy)
                for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]

    def to_local(self, px: float, py: float) -> tuple[float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = px - self.x, py - self.y
        return c * dx + s * dy, -s * dx + c * dy

    def contains(self, other: Footprint, margin: float = 0.0) -> bool:
        """Whether `other` lies inside this rectangle shrunk by `margin`."""
        hl, hw = self.l / 2 - margin, self.w / 2 - margin
        for px, py in other.corners():
            lx, ly = self.to_local(px, py)
            if abs(lx) > hl + 1e-9 or abs(ly) > hw + 1e-9:
                return False
        return True

    def overlaps(self, other: Footprint, tol: float = 1e-6) -> bool:
        """Separating-axis test; touching edges (within tol) do not overlap."""
        reach = math.hypot(self.l, self.w) / 2 + math.hypot(other.l, other.w) / 2
        if abs(self.x - other.x) > reach or abs(self.y - other.y) > reach:
            return False
        for rect in (self, other):
            for ang in (rect.yaw, rect.yaw + math.pi / 2):
                ax, ay = math.cos(ang), math.sin(ang)
                pa = [px * ax + py * ay for px, py in self.corners()]
                pb = [px * ax + py * ay for px, py in other.corners()]
                if max(pa) <= min(pb) + tol or max(pb) <= min(pa) + tol:
                    return False
        return True

    def gap(self, other: Footprint) -> float:
        """Shortest distance between the two rectangles (0 when they overlap)."""
        if self.overlaps(other, tol=0.0):
            return 0.0
        a, b = self.corners(), other.corners()
        best = math.inf
        for poly, pts in ((a, b), (b, a)):
            for i in range(4):
                p, q = poly[i], poly[(i + 1) % 4]
                for r in pts:
                    best = min(best, _point_segment(r, p, q))
        return best


def _point_segment(r, p, q) -> float:
    px, py = q[0] - p[0], q[1] - p[1]
    n = px * px + py * py
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((r[0] - p[0]) * px + (r[1] - p[1]) * py) / n))
    return math.hypot(r[0] - (p[0] + t * px), r[1] - (p[1] + t * py))
