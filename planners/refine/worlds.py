"""The collision worlds a refinement plans in, kept in step with GeoStates, and the scene's start and bounds."""

from __future__ import annotations

import math
from typing import Sequence

from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.collision import DEFAULT_INFLATE, FastChecker
from drake_scenes.world import parked_poses, pose_to_transform
from planners.geo_state import GeoState, Grasp
from planners.motion import Bounds
from planners.refine.common import PARK
from planners.validate import ValidationSync, held_of, rest_transform
from tamp.caches import BoundedCache
from tamp.scenes import Scene
from tamp.state import Pose


class FastSync:
    """A FastChecker kept in step with GeoStates (only what changed is moved)."""

    def __init__(self, scene: Scene, inflate: float = DEFAULT_INFLATE):
        self.fc = FastChecker(scene, inflate)
        cat = scene.catalogue
        # what places each object's geometry now: (Pose, tilted transform or None), as GeoState.rest_key
        self.poses = {n: (p, None) for n, p in scene.poses.items() if n in self.fc.world.bodies and not cat[n].fixed}
        # the fast world anchors them at their park spots
        self.poses.update({n: (p, None) for n, p in parked_poses(scene).items()})
        self.joints: dict = {}
        self.held: Grasp | None = None
        self.ignored: tuple[str, ...] = ()

    def sync(self, geo: GeoState, grasp: Grasp | None, ignored: Sequence[str] = ()) -> None:
        fc = self.fc
        if grasp != self.held and self.held is not None:
            fc.set_held(None)
            for k, n in enumerate(self.held.names):
                # left on the stage where the gripper was: park it unless geo rests it somewhere
                if n not in geo.poses:
                    park = Pose(PARK.x - 3.0 * k, PARK.y, PARK.z, 0.0)
                    fc.set_object_pose(n, pose_to_transform(park))
                    self.poses[n] = (park, None)
                else:
                    self.poses.pop(n, None)
            self.held = None
        for n in geo.poses:
            rest = geo.rest_key(n)
            if self.poses.get(n) != rest and (grasp is None or n not in grasp.names):
                fc.set_object_pose(n, rest_transform(geo, n))
                self.poses[n] = rest
        for (n, k), v in geo.joints.items():
            if self.joints.get((n, k)) != v:
                fc.set_state(n, k, v)
                self.joints[(n, k)] = v
        if grasp != self.held:
            fc.set_held(held_of(grasp) if grasp else None)
            for n in (grasp.names if grasp else ()):
                self.poses.pop(n, None)
            self.held = grasp
        ign = tuple(sorted(set(geo.ignored) | set(ignored)))
        if ign != self.ignored:
            fc.set_ignored(ign)
            self.ignored = ign


# Owned by fast_sync and val_sync: the collision worlds every refinement of a scene shares (a
# StepContext takes them from here; each query syncs them to its GeoState first, so sharing
# changes no answer). Two FastSyncs (inflated, real) and one ValidationSync per scene; bounded
# as the Drake worlds they wrap are (drake_scenes.world).
_FAST: BoundedCache[FastSync] = BoundedCache(16, "planners.refine.worlds.fast_sync", "FastSyncs by (scene_key, inflate)")
_VAL: BoundedCache[ValidationSync] = BoundedCache(8, "planners.refine.worlds.val_sync", "ValidationSyncs by scene_key")


def fast_sync(scene: Scene, inflate: float = DEFAULT_INFLATE) -> FastSync:
    """The process-wide FastSync of a scene at an inflation (0: the real geometry, boolean and fast)."""
    from drake_scenes.world import scene_key
    return _FAST.get_or_make((scene_key(scene), round(float(inflate), 6)), lambda: FastSync(scene, inflate))


def val_sync(scene: Scene) -> ValidationSync:
    """The refiner's sync of the scene's real-geometry checker (the validator's checker, shared)."""
    from drake_scenes.collision import validation_checker
    from drake_scenes.world import scene_key
    return _VAL.get_or_make(scene_key(scene), lambda: ValidationSync(scene, validation_checker(scene)))


def initial_geo(scene: Scene) -> GeoState:
    """The scene's start: robot at robot_start with the arm tucked, on the floor, objects at scene poses
    (a printable absent object at its park spot, until a print step puts it on the printer)."""
    x, y, yaw = scene.robot_start
    cat = scene.catalogue
    poses = {n: p for n, p in scene.poses.items() if not cat[n].fixed and cat[n].shape != "floor"}
    poses.update(parked_poses(scene))
    joints = {}
    for n, st in scene.states.items():
        for k in ("open", "up"):
            if k in st and cat[n].fixed:
                joints[(n, k)] = bool(st[k])
    return GeoState(tuple([x, y, yaw] + list(rm.Q_TUCKED)), "floor", 0.0, None, poses, joints)


def room_bounds(scene: Scene) -> Bounds:
    cat = scene.catalogue
    floor = next((o for o in cat.objects.values() if o.shape == "floor"), None)
    size = floor.size if floor is not None else cat.room.get("size", [10.0, 10.0])
    return Bounds(x=(0.0, float(size[0])), y=(0.0, float(size[1])))


def pose_of(X: RigidTransform) -> Pose:
    t, R = X.translation(), X.rotation().matrix()
    return Pose(float(t[0]), float(t[1]), float(t[2]), math.atan2(R[1, 0], R[0, 0]))

