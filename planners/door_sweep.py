"""Whether a door's swing between two geometric states goes through anything: one check that the
refiner (before it accepts an open / close) and the validator (on the replayed plan) both ask.

The leaf is swept from its state before to its state after on the real geometry, with the
objects resting where `after` has them, the robot standing where it does for the swing and its
held object with it (drake_scenes.sweeps). The door's own cabinet (its frame, which the closed
leaf meets) is the one declared contact.
"""

from __future__ import annotations


from drake_scenes.sweeps import sweep_probe
from planners.geo_drake import held_in_gripper, rest_transform
from planners.geo_state import GeoState
from tamp.scenes import Scene

SWEEP_TOL = 0.002        # m: deeper than this into anything is a collision (numerical contact below)


def swing_hits(scene: Scene, door: str, before: GeoState, after: GeoState, q9, level_z: float,
               tol: float = SWEEP_TOL) -> dict[str, float]:
    """{thing: penetration (m)} deeper than `tol` of `door`'s leaf going from its state in `before`
    to its state in `after`, the robot at (q9, level_z) holding after.grasp ("robot" names it)."""
    key = (door, "open")
    if key not in before.joints or key not in after.joints or before.joints[key] == after.joints[key]:
        return {}
    probe = sweep_probe(scene)
    poses = {n: rest_transform(after, n) for n in after.poses}
    probe.load(q9, level_z, poses, dict(before.joints), held_in_gripper(after.grasp))
    depths = probe.swing(door, before.joints[key], after.joints[key])
    return {n: d for n, d in depths.items() if d > tol}


def swing_errors(scene: Scene, before: GeoState, after: GeoState, level_z: float, q9) -> list[str]:
    """The validator's check: every door whose leaf swings between `before` and `after` swings
    through nothing (the objects where `after` leaves them, the robot at (q9, level_z))."""
    out = []
    for (n, k), v in after.joints.items():
        if k != "open" or before.joints.get((n, k), v) == v:
            continue
        for other, d in sorted(swing_hits(scene, n, before, after, q9, level_z).items()):
            out.append(f"the door of {n} swings {d * 100:.1f} cm into {other}")
    return out


def swing_footprint(scene: Scene, name: str, pose) -> "Footprint | None":
    """The floor rectangle (world) that the leaf of `name` (resting at `pose`) passes over on its
    way between shut and open: where a thing set down would stand in the door's way; None for an
    object without a hinged part."""
    import math

    import numpy as np
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_scenes.shapes import object_geometry
    from tamp.footprint import Footprint

    mv = object_geometry(scene.catalogue[name], 0.0).moving
    if mv is None or mv.kind != "revolute":
        return None
    pts = []
    for t in np.linspace(0.0, 1.0, 7):
        X = mv.X_OJ @ RigidTransform(RotationMatrix.MakeZRotation(t * mv.active))
        for part in mv.parts:
            half = 0.5 * np.asarray(part.shape.size())
            for sx in (-1, 1):
                for sy in (-1, 1):
                    pts.append((X @ part.X).multiply(np.array([sx * half[0], sy * half[1], 0.0]))[:2])
    pts = np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    mid = 0.5 * (lo + hi)
    return Footprint(float(pose.x + c * mid[0] - s * mid[1]), float(pose.y + s * mid[0] + c * mid[1]),
                     float(hi[0] - lo[0]), float(hi[1] - lo[1]), pose.yaw)


def swing_footprints(scene: Scene) -> list:
    """The swing footprints (`swing_footprint`) of every hinged door of the scene's fixed furniture."""
    out = []
    for n in scene.objects:
        o = scene.catalogue[n]
        if o.fixed and o.has("openable") and n in scene.poses:
            fp = swing_footprint(scene, n, scene.poses[n])
            if fp is not None:
                out.append(fp)
    return out
