"""Closing the gripper on an object: where each pad stops, and whether a finger starts inside it.

A parallel-jaw grasp is only real if both fingers come onto the object from outside it and the
pads meet its faces. Given the object's collision parts and its pose in the gripper frame, each
finger closes from the open gripper along the gripper's y axis until its pad meets the first part
in its path; a finger that already overlaps a part at the open gripper grasps through solid
geometry. Exact for the catalogue's boxes and convex meshes (each part is its convex hull: a
linear programme over its vertices); cylinders and spheres as polytopes just around them (the pads
stop at most 0.5 % of the radius outside a cylinder, about 4 % outside a sphere, not inside).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.geometry import Box, Convex, Cylinder, Mesh, Shape, Sphere
from pydrake.math import RigidTransform
from scipy.optimize import linprog

from drake_scenes import robot_model as rm
from drake_scenes.shapes import Part

_ROUND = 32        # sides of the polytope a cylinder is taken as (a sphere: 16 around, 8 up)
_HALF_X = 0.5 * rm.FINGER_WIDTH   # the fingers' half-width along the gripper's x
_Z = (rm.PALM_THICKNESS, rm.PALM_THICKNESS + rm.FINGER_LENGTH)   # the fingers' span along gripper z
_GRAZE = 0.002     # m of the pads' length that must lie along the material for it to be gripped


@dataclass(frozen=True)
class Closing:
    """How the gripper closes on an object from `open_at` (m between the pads).

    `stops`: per finger (left, right), how far from the gripper's axis its pad meets the object
    (0.0: nothing in its path, it closes to the axis). `through`: per finger, how deep (m) it
    already overlaps the object at the open gripper (0.0: it starts outside; a separating-axis
    depth, exact for boxes on the gripper's or the part's axes). `opening`: the pads' distance
    when the first touches."""

    open_at: float
    stops: tuple[float, float]
    through: tuple[float, float]

    @property
    def opening(self) -> float:
        return 2.0 * max(self.stops)

    @property
    def clear(self) -> bool:
        """Both fingers start outside the object (1 mm allowed: touching is not inside)."""
        return max(self.through) <= 1e-3

    @property
    def both_touch(self) -> bool:
        """Both pads meet the object within 5 mm of each other's stop (a parallel grip holds it)."""
        return min(self.stops) > 0.0 and abs(self.stops[0] - self.stops[1]) <= 0.005

    @property
    def offset(self) -> float:
        """How far (m) the gripped material's middle lies off the gripper's axis, towards the left
        finger positive: what a centred grasp would have to shift."""
        return 0.5 * (self.stops[0] - self.stops[1])


def shape_vertices(shape: Shape) -> np.ndarray:
    """Vertices (n x 3, the shape's own frame) of a convex polytope equal to or inside `shape`."""
    if isinstance(shape, Box):
        h = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float) * h
    if isinstance(shape, Cylinder):
        # around the circle (its sides touch it), so that a pad never stops inside it
        r = shape.radius() / math.cos(math.pi / _ROUND)
        a = np.linspace(0.0, 2.0 * math.pi, _ROUND, endpoint=False)
        ring = np.c_[r * np.cos(a), r * np.sin(a)]
        half = 0.5 * shape.length()
        return np.r_[np.c_[ring, np.full(_ROUND, -half)], np.c_[ring, np.full(_ROUND, half)]]
    if isinstance(shape, Sphere):
        # grown by the two angular steps' chords, so that the polytope holds the sphere
        r = shape.radius() / (math.cos(math.pi / (_ROUND // 2)) * math.cos(math.pi / 16))
        out = [[0.0, 0.0, r], [0.0, 0.0, -r]]
        for lat in np.linspace(-math.pi / 2, math.pi / 2, 9)[1:-1]:
            for lon in np.linspace(0.0, 2.0 * math.pi, _ROUND // 2, endpoint=False):
                out.append([r * math.cos(lat) * math.cos(lon), r * math.cos(lat) * math.sin(lon), r * math.sin(lat)])
        return np.array(out)
    if isinstance(shape, (Convex, Mesh)):
        hull = shape.GetConvexHull()
        return np.array([hull.vertex(i) for i in range(hull.num_vertices())], dtype=float)
    raise TypeError(f"no vertices for a {type(shape).__name__}")


def _max_y(V: np.ndarray, sign: float, lo: float, hi: float) -> float | None:
    """The largest sign*y of a point in hull(V) with |x| <= the fingers' half-width, z within their
    span and sign*y in [lo, hi]; None when there is none."""
    n = len(V)
    x, y, z = V[:, 0], sign * V[:, 1], V[:, 2]
    A = np.vstack([x, -x, z, -z, y, -y])
    # material the fingertips only graze (a top face level with them) is not gripped
    b = np.array([_HALF_X, _HALF_X, _Z[1] - _GRAZE, -_Z[0], hi, -lo])
    res = linprog(-y, A_ub=A, b_ub=b, A_eq=np.ones((1, n)), b_eq=[1.0], bounds=(0.0, None), method="highs")
    return float(-res.fun) if res.status == 0 else None


def _finger_box(sign: float, half: float) -> np.ndarray:
    """The vertices of one whole finger (pad and back) at the opening 2 * half, gripper frame."""
    y0, y1 = sorted((sign * half, sign * (half + rm.FINGER_THICKNESS)))
    return np.array([[x, y, z] for x in (-_HALF_X, _HALF_X) for y in (y0, y1) for z in _Z], float)


def _depth(A: np.ndarray, B: np.ndarray, axes: Sequence[np.ndarray]) -> float:
    """How deep two convex polytopes (vertex sets) overlap: the least overlap of their projections
    on `axes` (the separating-axis test over the two boxes' face normals; 0.0 when apart)."""
    depth = math.inf
    for a in axes:
        pa, pb = A @ a, B @ a
        depth = min(depth, min(pa.max(), pb.max()) - max(pa.min(), pb.min()))
        if depth <= 0.0:
            return 0.0
    return float(depth)


def close_on(parts: Sequence[Part], X_GO: RigidTransform, open_at: float = rm.GRIPPER_OPENING) -> Closing:
    """Close the gripper from `open_at` on the object whose collision `parts` (object frame) stand
    at `X_GO` in the gripper frame (grasp records and robot_model share that frame)."""
    polys = []
    for part in parts:
        if not part.collide:
            continue
        X = (X_GO @ part.X).GetAsMatrix4()
        V = shape_vertices(part.shape)
        # the part's own axes, then the gripper's (the finger's faces)
        polys.append((V @ X[:3, :3].T + X[:3, 3], [X[:3, k] for k in range(3)] + list(np.eye(3))))
    half = 0.5 * open_at
    stops, through = [], []
    for sign in (1.0, -1.0):
        stop, deep = 0.0, 0.0
        finger = _finger_box(sign, half)
        for V, axes in polys:
            s = _max_y(V, sign, 0.0, half)
            if s is not None:
                stop = max(stop, s)
            deep = max(deep, _depth(finger, V, axes))
        stops.append(stop)
        through.append(deep)
    return Closing(float(open_at), (stops[0], stops[1]), (through[0], through[1]))


__all__ = ["Closing", "close_on", "shape_vertices"]
