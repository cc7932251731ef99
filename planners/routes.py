"""Base routes found earlier in a plan's refinement, kept to be driven again (no pydrake here).

A narrow passage (the gap between a box and the couch in front of a doorway) that one short
RRTConnect run found is the same passage the next drives through that part of the room need;
a fresh run misses it now and then. `RouteBook` keeps the waypoints of the base paths found by
search and offers the stretch of each that runs from near a new query's start to near its goal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterator, Sequence

import numpy as np

ROUTES_KEPT = 12      # the most recent routes kept per refinement cache
MIN_STRETCH = 1.0     # m: a stretch shorter than this between its ends saves no search


@dataclass
class RouteBook:
    """Waypoints (x, y, yaw) of base paths found by search, at the level height they were driven."""

    keep: int = ROUTES_KEPT
    routes: list[tuple[float, np.ndarray]] = field(default_factory=list)

    def record(self, waypoints: np.ndarray, level_z: float) -> None:
        """Keep a found path's base waypoints (a straight line is no passage worth keeping)."""
        w = np.asarray(waypoints, dtype=float)[:, :3]
        if len(w) < 3:
            return
        self.routes.append((float(level_z), w.copy()))
        del self.routes[:-self.keep]

    def stretches(self, start: Sequence[float], goal: Sequence[float], level_z: float) -> Iterator[np.ndarray]:
        """For each route at this level (the most recent first), its waypoints from the one nearest
        `start` to the one nearest `goal` (reversed when the route ran the other way), yaw continuous."""
        s, g = np.asarray(start[:2], dtype=float), np.asarray(goal[:2], dtype=float)
        for z, w in reversed(self.routes):
            if abs(z - level_z) > 1e-6:
                continue
            i = int(np.argmin(np.linalg.norm(w[:, :2] - s, axis=1)))
            j = int(np.argmin(np.linalg.norm(w[:, :2] - g, axis=1)))
            seg = w[i:j + 1] if i <= j else w[j:i + 1][::-1]
            if len(seg) < 2 or float(np.linalg.norm(seg[-1, :2] - seg[0, :2])) < MIN_STRETCH:
                continue
            out = seg.copy()
            for k in range(1, len(out)):
                out[k, 2] = out[k - 1, 2] + math.remainder(out[k, 2] - out[k - 1, 2], 2 * math.pi)
            yield out
