"""A GeoState's pieces as Drake transforms: where an object rests, what the gripper carries.

Shared by the validator, the refiner's worlds and the sweep checks (doors, pulls), which sit
below the validator and so cannot import it.
"""

from __future__ import annotations

from pydrake.math import RigidTransform

from drake_scenes.collision import Held
from drake_scenes.world import pose_to_transform
from planners.geo_state import GeoState, Grasp, as_matrix


def held_of(g: Grasp) -> Held:
    """A geo_state Grasp as the collision module's Held."""
    return Held(g.name, RigidTransform(as_matrix(g.X_GO)),
                tuple((n, RigidTransform(as_matrix(m))) for n, m in g.riders), g.opening)


def held_in_gripper(g: Grasp | None) -> list[tuple[str, RigidTransform]]:
    """(name, pose in the gripper frame) of the held object and each of its riders; [] for no grasp."""
    if g is None:
        return []
    h = held_of(g)
    return [(h.name, h.X_GO)] + [(r, h.X_GO @ X_OR) for r, X_OR in h.riders]


def rest_transform(geo: GeoState, name: str) -> RigidTransform:
    """Where `name`'s geometry rests in `geo`: its full tilted transform, else its upright Pose."""
    m = geo.tilt(name)
    return RigidTransform(m) if m is not None else pose_to_transform(geo.poses[name])


__all__ = ["held_of", "held_in_gripper", "rest_transform"]
