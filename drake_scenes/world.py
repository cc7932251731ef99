"""A scene as a Drake diagram: MultibodyPlant + SceneGraph with the robot and every object.

Furniture (catalogue `fixed`) is anchored to the world; doors and the lift
platform ride on their own joints (open / up state = joint value); movable
objects are free bodies whose pose lives in a context. Collision filters make
the environment ignore itself (things resting on furniture never count): only
robot-vs-environment pairs, and what the robot carries, are checked.

`build_world(scene, inflate)` builds once per process per (scene, inflate) and
returns the cached World; change robot configuration, object poses and door
states through contexts, never by rebuilding.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from pydrake.geometry import Box, CollisionFilterDeclaration, Cylinder, GeometryId, GeometrySet, SceneGraph, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Joint,
    PrismaticJoint,
    RevoluteJoint,
    RigidBody,
    SpatialInertia,
)
from pydrake.planning import RobotDiagram, RobotDiagramBuilder
from pydrake.systems.framework import Context

from drake_scenes import robot_model as rm
from drake_scenes.robot_model import Q_TUCKED, RobotHandles, add_mobile_ur5
from drake_scenes.shapes import ObjectGeometry, Part, object_geometry
from tamp.caches import BoundedCache
from tamp.scenes import Scene
from tamp.state import Pose

SCENE_INSTANCE = "scene"
# A printable object absent from a scene (the 3-D printer makes it) has a body in every world,
# parked here until it is printed: far below the floor and away from every other park spot
# (refine.common.PARK, validation's held-object parking), so no relation probe, collision or
# camera ever meets it. Parked objects are spaced PARK_SPACING apart along x.
PARK_ORIGIN = (-200.0, -200.0, -200.0)
PARK_SPACING = 3.0
PARK_BELOW = -20.0   # an object whose base lies below this z is parked (out of the scene)
STAGE_BODY = "stage"   # fast world only: a world-welded frame for moved objects' geometry
_FRICTION = CoulombFriction(0.5, 0.5)


def pose_to_transform(p: Pose) -> RigidTransform:
    """A tamp Pose (footprint centre, base height, yaw) as a Drake transform."""
    return RigidTransform(RotationMatrix.MakeZRotation(p.yaw), [p.x, p.y, p.z])


def printable_absent(scene: Scene) -> tuple[str, ...]:
    """The scene's absent objects that the 3-D printer can make (they get parked bodies)."""
    return tuple(n for n in scene.absent if scene.catalogue[n].has("printable"))


def parked_poses(scene: Scene) -> dict[str, Pose]:
    """Where each not-yet-printed object waits: its park spot (printable absent objects without a pose)."""
    names = [n for n in printable_absent(scene) if n not in scene.poses]
    x0, y0, z0 = PARK_ORIGIN
    return {n: Pose(x0 - PARK_SPACING * k, y0, z0, 0.0) for k, n in enumerate(names)}


def is_parked(z: float) -> bool:
    """Whether an object whose base is at height `z` is parked out of the scene."""
    return z < PARK_BELOW


def start_q9(scene: Scene) -> np.ndarray:
    """The robot's start: scene.robot_start with the arm tucked."""
    x, y, yaw = scene.robot_start
    return np.concatenate([[x, y, yaw], Q_TUCKED])


@dataclass
class World:
    """A built scene. All methods take a diagram root context (default: `self.context`)."""

    scene: Scene
    inflate: float
    diagram: RobotDiagram
    plant: MultibodyPlant
    scene_graph: SceneGraph
    robot: RobotHandles
    bodies: dict[str, RigidBody]                       # object -> its body (world body if anchored)
    geometry_ids: dict[str, tuple[GeometryId, ...]]    # object -> collision geometries (incl. door/platform)
    roles: dict[GeometryId, tuple[str, str]]           # geometry -> (object, role "on" | "in" | "solid")
    joints: dict[str, Joint]                           # openable / liftable object -> its joint
    geometry: dict[str, ObjectGeometry]                # object -> uninflated parts (object frame)
    anchored_poses: dict[str, RigidTransform]          # fixed object -> X_WO
    robot_geometry_ids: tuple[GeometryId, ...]
    build_seconds: float
    context: Context = field(repr=False, default=None)
    _robot_slots: np.ndarray = field(repr=False, default=None)

    def __post_init__(self):
        if self.context is None:
            self.context = self.new_context()
        # Map (x, y, yaw, 6 arm joints, level, pitch) onto the robot instance's own q order.
        probe = np.arange(self.plant.num_positions(), dtype=float)
        inst = self.plant.GetPositionsFromArray(self.robot.model_instance, probe).astype(int)
        pitch = self.robot.pitch_q_index
        ours = list(self.robot.base_arm_q_indices) + [self.robot.level_q_index] + ([pitch] if pitch is not None else [])
        self._robot_slots = np.array([list(inst).index(i) for i in ours])
        self._nq_robot = len(inst)
        self._slots9, self._slot_level = self._robot_slots[:9], int(self._robot_slots[9])
        # None: this world's robot has no pitch joint (the anchored IK / planning worlds)
        self._slot_pitch = int(self._robot_slots[10]) if pitch is not None else None
        self._slots_fingers = [list(inst).index(i) for i in self.robot.finger_q_indices]
        self._robot_v = np.zeros(self._nq_robot)

    # --- contexts -----------------------------------------------------------------
    def new_context(self) -> Context:
        """A fresh root context with the scene's default poses and states."""
        return self.diagram.CreateDefaultContext()

    def plant_context(self, context: Context | None = None) -> Context:
        return self.plant.GetMyMutableContextFromRoot(context or self.context)

    def sg_context(self, context: Context | None = None) -> Context:
        return self.scene_graph.GetMyMutableContextFromRoot(context or self.context)

    def query_object(self, context: Context | None = None):
        ctx = context or self.context
        return self.scene_graph.get_query_output_port().Eval(self.scene_graph.GetMyContextFromRoot(ctx))

    # --- robot --------------------------------------------------------------------
    def set_robot(self, q9: Sequence[float], level: float = 0.0, context: Context | None = None,
                  plant_context: Context | None = None, pitch: float = 0.0,
                  opening: float = rm.GRIPPER_OPENING) -> None:
        """Set the robot's (x, y, yaw, 6 arm joints), level height, base pitch (0: level ground;
        on a ramp, tamp.stance) and gripper opening in a context (or straight in its plant context,
        which a caller checking many configurations keeps at hand)."""
        q = np.asarray(q9, dtype=float).reshape(-1)
        if q.shape != (9,):
            raise ValueError(f"q9 must have 9 entries (x, y, yaw, 6 arm joints), got {q.shape[0]}")
        v = self._robot_v        # SetPositions copies it
        v[self._slots9] = q
        v[self._slot_level] = level
        if self._slot_pitch is not None:
            v[self._slot_pitch] = pitch
        elif pitch != 0.0:
            raise ValueError(f"base pitch {float(pitch):.3f} rad in a world without the pitch joint "
                             "(the anchored IK / planning worlds plan on level ground)")
        if self._slots_fingers:
            v[self._slots_fingers] = rm.finger_q(opening)
        elif rm.is_closed(opening):
            raise ValueError(f"gripper opening {float(opening):.3f} m in a world whose fingers are welded open "
                             "(the anchored IK / planning worlds)")
        self.plant.SetPositions(plant_context or self.plant_context(context), self.robot.model_instance, v)

    def robot_q(self, context: Context | None = None) -> tuple[np.ndarray, float]:
        """The robot's (q9, level) in a context."""
        v = self.plant.GetPositions(self.plant_context(context), self.robot.model_instance)
        return v[self._robot_slots[:9]].copy(), float(v[self._robot_slots[9]])

    def gripper_pose(self, context: Context | None = None) -> RigidTransform:
        return self.plant.EvalBodyPoseInWorld(self.plant_context(context), self.robot.gripper_body)

    def tool_pose(self, context: Context | None = None) -> RigidTransform:
        return self.robot.tool_frame.CalcPoseInWorld(self.plant_context(context))

    # --- objects ------------------------------------------------------------------
    def is_movable(self, name: str) -> bool:
        self._check(name)
        return name not in self.anchored_poses

    def object_pose(self, name: str, context: Context | None = None) -> RigidTransform:
        """X_WO of an object (its footprint centre on its base)."""
        self._check(name)
        if name in self.anchored_poses:
            return self.anchored_poses[name]
        return self.plant.EvalBodyPoseInWorld(self.plant_context(context), self.bodies[name])

    def set_object_pose(self, name: str, X_WO: RigidTransform, context: Context | None = None) -> None:
        """Move a movable object (fixed furniture cannot move)."""
        if not self.is_movable(name):
            raise ValueError(f"'{name}' is fixed furniture and cannot be moved; movable objects: "
                             + ", ".join(n for n in self.bodies if n not in self.anchored_poses))
        self.plant.SetFloatingBaseBodyPoseInWorldFrame(self.plant_context(context), self.bodies[name], X_WO)

    def set_state(self, name: str, key: str, value: bool, context: Context | None = None) -> None:
        """Set an object's geometric state: 'open' for doors, 'up' for the lift."""
        moving = self.geometry.get(name) and self.geometry[name].moving
        if not moving or moving.state != key:
            valid = ", ".join(f"{n}.{g.moving.state}" for n, g in self.geometry.items() if g.moving)
            raise ValueError(f"'{name}' has no geometric state '{key}'; valid: {valid}")
        joint = self.joints[name]
        ctx = self.plant_context(context)
        if isinstance(joint, RevoluteJoint):
            joint.set_angle(ctx, moving.value(value))
        else:
            joint.set_translation(ctx, moving.value(value))

    def set_travel(self, name: str, travel: float, context: Context | None = None) -> None:
        """Put a sliding part (the lift's platform) `travel` m along its slide, between its two
        states: where it stands while it carries the robot up or down."""
        moving = self.geometry.get(name) and self.geometry[name].moving
        if not moving or moving.kind != "prismatic":
            raise ValueError(f"'{name}' has no sliding part")
        if not -1e-6 <= travel <= moving.active + 1e-6:
            raise ValueError(f"'{name}' slides 0..{moving.active} m, not {travel:.3f}")
        self.joints[name].set_translation(self.plant_context(context), float(travel))

    def objects_in(self, context: Context | None = None) -> list[str]:
        """The objects present in a context: the scene's, plus printed ones (not parked)."""
        out = list(self.scene.objects)
        for n in printable_absent(self.scene):
            if n in self.bodies and n not in out and not is_parked(self.object_pose(n, context).translation()[2]):
                out.append(n)
        return out

    def riders(self, name: str) -> list[str]:
        """Objects resting on or in `name` in the scene, transitively (they travel with it)."""
        out, frontier = [], [name]
        while frontier:
            cur = frontier.pop()
            for o, (_rel, sup, _lvl) in self.scene.supports.items():
                if sup == cur and o not in out and o in self.bodies and self.is_movable(o):
                    out.append(o)
                    frontier.append(o)
        return out

    def environment_ids(self, exclude: Sequence[str] = ()) -> list[GeometryId]:
        """Collision geometry of every object except `exclude`."""
        skip = set(exclude)
        return [g for n, ids in self.geometry_ids.items() if n not in skip for g in ids]

    def _check(self, name: str) -> None:
        if name not in self.bodies:
            from tamp.errors import suggest
            raise ValueError(f"no object '{name}' in scene {self.scene.name}" + suggest(name, self.bodies))


def axis_aligned(X: RigidTransform, shape):
    """The same solid with an identity rotation where one exists (boxes turned by k*90 deg about z,
    upright cylinders, spheres).

    FCL bounds a rotated object by a cube around its bounding sphere, so a wall at
    yaw 90 deg would be a 10 m cube to the broad phase; axis-aligned shapes keep tight boxes.
    """
    R = X.rotation().matrix()
    if isinstance(shape, Sphere):
        return RigidTransform(X.translation()), shape
    if abs(R[2, 2] - 1.0) > 1e-9:
        return X, shape
    if isinstance(shape, Cylinder):
        return RigidTransform(X.translation()), shape
    if isinstance(shape, Box):
        yaw = math.atan2(R[1, 0], R[0, 0])
        k = round(yaw / (math.pi / 2))
        if abs(yaw - k * math.pi / 2) < 1e-9:
            size = (shape.width(), shape.depth(), shape.height())
            if k % 2:
                size = (size[1], size[0], size[2])
            return RigidTransform(X.translation()), Box(*size)
    return X, shape


# Owned by build_world: one World per (scene content, inflation). A planning run uses one or two
# per scene; 16 keep every scene of a domain's benchmark alive while a clutter or GenTest run,
# which builds a variant scene after another, stays bounded.
_WORLDS: BoundedCache[World] = BoundedCache(16, "drake_scenes.world.build_world", "Worlds by (scene_key, inflate)")


def scene_key(scene: Scene) -> tuple:
    """A key identifying a scene's content (path, number and every pose/state)."""
    poses = tuple(sorted((n, p.as_list().__repr__()) for n, p in scene.poses.items()))
    states = tuple(sorted((n, tuple(sorted(s.items()))) for n, s in scene.states.items()))
    return (scene.domain, scene.number, scene.path, poses, states, scene.robot_start)


def build_world(scene: Scene, inflate: float = 0.0) -> World:
    """The scene's World with collision geometry grown by `inflate` metres (cached per process)."""
    def make() -> World:
        builder, parts = populate(RobotDiagramBuilder(time_step=0.0), scene, inflate)
        return finish(builder, parts)
    return _WORLDS.get_or_make((scene_key(scene), round(float(inflate), 6)), make)


@dataclass
class _Parts:
    scene: Scene
    inflate: float
    robot: RobotHandles
    bodies: dict
    geometry_ids: dict
    roles: dict
    joints: dict
    geometry: dict
    anchored: dict
    t0: float


def populate(builder: RobotDiagramBuilder, scene: Scene, inflate: float,
             anchor_movables: bool = False) -> tuple[RobotDiagramBuilder, _Parts]:
    """Add the robot and every object of `scene` to the builder's plant and finalize it.

    Printable absent objects without a pose get a body too, parked (`parked_poses`) until
    they are printed. Exposed so that other diagrams (e.g. one with a Meshcat visualizer) reuse the
    same construction; `finish` then builds the World. With `anchor_movables`
    (the fast checker's world) movable objects are anchored at their scene poses
    too, and a `stage` body welded to the world takes geometry of objects moved
    later (see collision.FastChecker): no free bodies, so FK stays the robot's.
    """
    t0 = time.perf_counter()
    plant = builder.plant()
    sg = builder.scene_graph()
    # the anchored worlds (IK, the planner's level-ground checker) never pitch the base and hold
    # the fingers open: without those joints their programs and queries are those before the ramp's
    # surface was followed and the fingers moved (an extra fixed IK variable moved SNOPT onto other
    # answers: factory/2's stick, home/4's fridge; the fingers' two moved home/3 milk_in_fridge's plan)
    robot = add_mobile_ur5(plant, pitch=not anchor_movables, fingers=not anchor_movables)
    inst = plant.AddModelInstance(SCENE_INSTANCE)
    cat = scene.catalogue
    world_body = plant.world_body()
    bodies, gids, roles, joints, geoms, anchored = {}, {}, {}, {}, {}, {}

    def register(body: RigidBody, name: str, X_BO: RigidTransform, vis: Sequence[Part], col: Sequence[Part],
                 color) -> None:
        for pv, pc in zip(vis, col):
            if pv.visual:
                plant.RegisterVisualGeometry(body, X_BO @ pv.X, pv.shape, f"{name}/{pv.name}", np.asarray(color))
            if pc.collide:
                X, shape = axis_aligned(X_BO @ pc.X, pc.shape)
                g = plant.RegisterCollisionGeometry(body, X, shape, f"{name}/{pc.name}", _FRICTION)
                gids.setdefault(name, []).append(g)
                roles[g] = (name, pc.role)

    parked = parked_poses(scene)
    for name in list(scene.objects) + list(parked):
        obj = cat[name]
        vis_geom = object_geometry(obj, 0.0)
        col_geom = object_geometry(obj, inflate) if inflate > 0 else vis_geom
        geoms[name] = vis_geom
        gids.setdefault(name, [])
        if name in parked:
            X_WO = pose_to_transform(parked[name])
        elif obj.shape == "floor":  # spans [0, l] x [0, w]: the room and what lies outside it
            X_WO = RigidTransform([obj.size[0] / 2, obj.size[1] / 2, 0.0])
        else:
            X_WO = pose_to_transform(scene.poses[name])
        if obj.fixed or anchor_movables:
            anchored[name] = X_WO
            bodies[name] = world_body
            register(world_body, name, X_WO, vis_geom.parts, col_geom.parts, obj.color)
        else:
            l, w, h = obj.size
            body = plant.AddRigidBody(name, inst, SpatialInertia.SolidBoxWithMass(1.0, max(l, 1e-3),
                                                                                    max(w, 1e-3), max(h, 1e-3)))
            bodies[name] = body
            register(body, name, RigidTransform(), vis_geom.parts, col_geom.parts, obj.color)
            plant.SetDefaultFloatingBaseBodyPose(body, X_WO)
        mv, mc = vis_geom.moving, col_geom.moving
        if mv is not None:
            if not obj.fixed:
                raise ValueError(f"'{name}': moving parts are supported on fixed furniture only")
            body = plant.AddRigidBody(f"{name}__{mv.state}", inst, SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
            frame = plant.AddFrame(FixedOffsetFrame(f"{name}__joint_frame", plant.world_frame(), X_WO @ mv.X_OJ, inst))
            jname = f"{name}__{'hinge' if mv.kind == 'revolute' else 'slide'}"
            on = bool(scene.states.get(name, {}).get(mv.state, False))
            if mv.kind == "revolute":
                lo, hi = sorted((0.0, mv.active))
                j = plant.AddJoint(RevoluteJoint(jname, frame, body.body_frame(), [0, 0, 1], lo, hi))
                j.set_default_angle(mv.value(on))
            else:
                lo, hi = sorted((0.0, mv.active))
                j = plant.AddJoint(PrismaticJoint(jname, frame, body.body_frame(), [0, 0, 1], lo, hi))
                j.set_default_translation(mv.value(on))
            joints[name] = j
            register(body, name, RigidTransform(), mv.parts, mc.parts, obj.color)
    if anchor_movables:
        stage = plant.AddRigidBody(STAGE_BODY, inst, SpatialInertia.SolidBoxWithMass(1.0, 0.1, 0.1, 0.1))
        plant.WeldFrames(plant.world_frame(), stage.body_frame())
    plant.Finalize()
    # Robot default: start pose, arm tucked, on the floor.
    q = robot.full_q(start_q9(scene), 0.0, plant.GetDefaultPositions())
    plant.SetDefaultPositions(q)

    env = [g for ids in gids.values() for g in ids]
    if env:
        sg.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(env)))
    return builder, _Parts(scene, inflate, robot, bodies, {k: tuple(v) for k, v in gids.items()}, roles,
                           joints, geoms, anchored, t0)


def finish(builder: RobotDiagramBuilder, p: _Parts) -> World:
    """Build the diagram and wrap it as a World."""
    diagram = builder.Build()
    plant = diagram.plant()
    robot_ids = tuple(g for b in plant.GetBodyIndices(p.robot.model_instance)
                      for g in plant.GetCollisionGeometriesForBody(plant.get_body(b)))
    return World(scene=p.scene, inflate=p.inflate, diagram=diagram, plant=plant, scene_graph=diagram.scene_graph(),
                 robot=p.robot, bodies=p.bodies, geometry_ids=p.geometry_ids, roles=p.roles, joints=p.joints,
                 geometry=p.geometry, anchored_poses=p.anchored, robot_geometry_ids=robot_ids,
                 build_seconds=time.perf_counter() - p.t0)
