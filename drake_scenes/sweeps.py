"""What moving scene geometry goes through: a door leaf along its swing, an object along a path.

The worlds filter the environment against itself (only the robot and carried objects are ever
checked), so a door swinging into a box or a dragged cube passing through a wall is invisible
to the collision checkers. A `SweepProbe` keeps a context of its own in which the environment's
pairs are allowed again (Drake keeps geometry on one frame filtered: fixed furniture against
fixed furniture), and measures with Drake's penetration query how deep the moving geometry goes
into everything else (the robot included) at sampled stages of its motion.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform
from pydrake.multibody.tree import RevoluteJoint

from drake_scenes.world import World, build_world, scene_key
from tamp.caches import BoundedCache
from tamp.scenes import Scene

SWEEP_STAGES = 12        # a door's swing is sampled at this many angles beyond its start


class SweepProbe:
    """A context of `world` with the environment's collision pairs allowed, for sweep queries."""

    def __init__(self, world: World):
        self.world = world
        self.ctx = world.new_context()
        env = [g for ids in world.geometry_ids.values() for g in ids]
        if env:
            mgr = world.scene_graph.collision_filter_manager(world.sg_context(self.ctx))
            mgr.Apply(CollisionFilterDeclaration().AllowWithin(GeometrySet(env)))
        self._owner = {g: n for n, ids in world.geometry_ids.items() for g in ids}
        self._robot = set(world.robot_geometry_ids)

    def load(self, q9: Sequence[float], level_z: float, poses: Mapping[str, RigidTransform],
             joints: Mapping[tuple[str, str], bool], held: Iterable[tuple[str, RigidTransform]] = ()) -> None:
        """Put the robot at (q9, level_z), the movable objects at `poses` (world transforms), the
        joints at `joints`, and each (name, X_GO) of `held` where the gripper carries it."""
        w = self.world
        w.set_robot(q9, level_z, self.ctx)
        held = list(held)
        carried = {n for n, _ in held}
        for k, n in enumerate(sorted(w.bodies)):
            if not w.is_movable(n) or n in carried:
                continue
            # a movable the state does not place (consumed, not printed) is parked far below
            w.set_object_pose(n, poses[n] if n in poses else RigidTransform([0.0, 0.0, -50.0 - 3 * k]), self.ctx)
        for (n, k), v in joints.items():
            w.set_state(n, k, v, self.ctx)
        X_WG = w.gripper_pose(self.ctx)
        for n, X_GO in held:
            w.set_object_pose(n, X_WG @ X_GO, self.ctx)

    def _name(self, g) -> str:
        return "robot" if g in self._robot else self._owner.get(g, "?")

    def _depths(self, moving: set, skip: set, out: dict) -> None:
        """Deepest penetration of the `moving` geometries into each other thing (by name) not in `skip`."""
        for pen in self.world.query_object(self.ctx).ComputePointPairPenetration():
            a, b = pen.id_A, pen.id_B
            if (a in moving) == (b in moving):
                continue
            other = self._name(b if a in moving else a)
            if other in skip:
                continue
            out[other] = max(out.get(other, 0.0), float(pen.depth))

    def moving_part_ids(self, name: str) -> set:
        """The collision geometry of `name`'s moving part (a door leaf, a lift platform)."""
        w = self.world
        mv = w.geometry[name].moving if name in w.geometry else None
        if mv is None:
            return set()
        body = w.plant.GetBodyByName(f"{name}__{mv.state}")
        return set(w.plant.GetCollisionGeometriesForBody(body))

    def swing(self, name: str, start: bool, end: bool, skip: Iterable[str] = (),
              stages: int = SWEEP_STAGES) -> dict[str, float]:
        """Deepest penetration (m) of `name`'s moving part into each other thing as its state goes
        from `start` to `end` (the loaded world otherwise), `name` itself and `skip` left out."""
        w = self.world
        mv = w.geometry[name].moving
        joint = w.joints[name]
        a, b = mv.value(start), mv.value(end)
        moving = self.moving_part_ids(name)
        out: dict[str, float] = {}
        pc = w.plant_context(self.ctx)
        for t in np.linspace(0.0, 1.0, stages + 1):
            v = a + t * (b - a)
            if isinstance(joint, RevoluteJoint):
                joint.set_angle(pc, v)
            else:
                joint.set_translation(pc, v)
            self._depths(moving, {name, *skip}, out)
        w.set_state(name, mv.state, end, self.ctx)
        return out

    def along(self, name: str, path: Sequence[RigidTransform], skip: Iterable[str] = ()) -> dict[str, float]:
        """Deepest penetration (m) of movable `name` into each other thing as it is placed at each
        transform of `path` in turn (the loaded world otherwise), `name` and `skip` left out."""
        moving = set(self.world.geometry_ids.get(name, ()))
        out: dict[str, float] = {}
        for X in path:
            self.world.set_object_pose(name, X, self.ctx)
            self._depths(moving, {name, *skip}, out)
        return out


def straight_poses(X_a: RigidTransform, X_b: RigidTransform, step: float = 0.01) -> list[RigidTransform]:
    """Transforms from X_a to X_b at most `step` m apart (positions interpolated, X_a's rotation,
    X_b's at the end): a sliding object's path."""
    pa, pb = X_a.translation(), X_b.translation()
    n = max(1, int(np.ceil(np.linalg.norm(pb - pa) / step)))
    out = [RigidTransform(X_a.rotation(), pa + k / n * (pb - pa)) for k in range(n)]
    return out + [X_b]


_PROBES: BoundedCache[SweepProbe] = BoundedCache(8, "drake_scenes.sweeps.sweep_probe", "SweepProbes by scene_key")


def sweep_probe(scene: Scene) -> SweepProbe:
    """The process-wide SweepProbe of a scene (its world is the scene's cached World; every query
    loads the state it asks about first)."""
    return _PROBES.get_or_make(scene_key(scene), lambda: SweepProbe(build_world(scene)))
