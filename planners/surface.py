"""Motions whose base follows a ramp's surface: the stance (height, pitch) at every configuration.

A segment that names a ramp (`Segment.surface`) has no one base height: each configuration's
height and pitch come from the ramp's pose in the world state the segment runs in (tamp.stance),
so that the refiner, the validator and a replay compute them alike from the same data, and a
plan file stores no heights that could disagree with the ramp.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from planners.geo_state import GeoState
from tamp.scenes import Scene
from tamp.stance import RampSurface, Stance, ramp_stance, ramp_surface

SAMPLE_STEP = 0.01   # max-norm step in q9 between configurations checked along a surface edge


def surface_of(scene: Scene, geo: GeoState, ramp: str) -> RampSurface:
    """The support profile of `ramp` where it rests in `geo` (fixed levels from the scene)."""
    return ramp_surface(scene.catalogue, {**scene.poses, **geo.poses}, ramp)


def stance_at(surf: RampSurface, q9: Sequence[float]) -> Stance:
    """The base's height and pitch at configuration q9 on `surf`."""
    return ramp_stance(surf, float(q9[0]), float(q9[1]), float(q9[2]))


def samples(waypoints: np.ndarray, step: float = SAMPLE_STEP) -> Iterator[tuple[int, np.ndarray]]:
    """(edge index, q9) along a piecewise-linear path, at most `step` apart (max-norm), every
    waypoint included (the last one with the last edge's index)."""
    w = np.asarray(waypoints, dtype=float)
    if len(w) == 1:
        yield 0, w[0]
        return
    for i in range(len(w) - 1):
        n = max(1, int(np.ceil(np.max(np.abs(w[i + 1] - w[i])) / step)))
        for t in np.linspace(0.0, 1.0, n + 1)[(0 if i == 0 else 1):]:
            yield i, w[i] + t * (w[i + 1] - w[i])


def moves_base(waypoints: np.ndarray) -> bool:
    """Whether a path's base moves (x or y), not only its arm or heading."""
    w = np.asarray(waypoints, dtype=float)
    return bool(np.max(np.abs(w[:, :2] - w[0, :2])) > 1e-6)


def seg_stance(scene: Scene, geo: GeoState, seg, q9: Sequence[float]) -> Stance:
    """The stance of the robot at q9 during `seg` in world state `geo`: from the surface of the
    ramp it follows, else its level height, unpitched."""
    if getattr(seg, "surface", None):
        return stance_at(surface_of(scene, geo, seg.surface), q9)
    return Stance(seg.level_z, 0.0)
