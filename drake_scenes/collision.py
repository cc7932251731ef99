"""Collision checking of robot configurations (q9 = x, y, yaw, 6 arm joints; plus level z).

Two checkers over the same scene:

- `FastChecker`: boolean `QueryObject.HasCollisions()` on a world whose
  environment geometry is inflated by `DEFAULT_INFLATE` (2 cm), for planning.
  Only robot-vs-environment, robot self-collision and carried-vs-environment
  pairs count (the environment is filtered against itself).
- `ValidationChecker`: Drake's `SceneGraphCollisionChecker` on the real
  (uninflated) geometry, for validating motions and for clearance queries.

Both carry objects the same way: `grasp(world, name)` records the object's
pose in the gripper frame and what rests on it (a tray's fruits); while held,
those objects move with the gripper and collide with the rest of the world.
`set_ignored` names objects the robot may touch (the stool it stands on).
Compute `Held` with `grasp` on a normal `build_world(scene)` World (free bodies),
then pass it to either checker.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
from pydrake.geometry import (Box, Capsule, CollisionFilterDeclaration, Cylinder, GeometryInstance, GeometrySet,
                             ProximityProperties, Role, Sphere)
from pydrake.math import RigidTransform
from pydrake.multibody.tree import BodyIndex
from pydrake.planning import RobotDiagramBuilder, SceneGraphCollisionChecker
from pydrake.systems.framework import Context

from drake_scenes.robot_model import FINGER_LINKS, FLANGE_LINK, GRIPPER_LINK, GRIPPER_OPENING, finger_boxes, is_closed
from drake_scenes.shapes import object_geometry
from drake_scenes.world import STAGE_BODY, World, finish, populate, scene_key
from tamp.caches import BoundedCache
from tamp.scenes import Scene

DEFAULT_INFLATE = 0.02
EDGE_STEP = 0.01          # validation resolution along an edge, in configuration-space units
_PARK_Z = -100.0          # where the validation checker keeps the bodies of carried objects


@dataclass(frozen=True)
class Held:
    """A carried object: its pose in the gripper body frame, its riders' poses in its frame, and how
    far apart the gripper's pads hold it (the fingers stand there while it is carried)."""

    name: str
    X_GO: RigidTransform
    riders: tuple[tuple[str, RigidTransform], ...] = ()
    opening: float = GRIPPER_OPENING

    @property
    def names(self) -> tuple[str, ...]:
        return (self.name,) + tuple(n for n, _ in self.riders)


def grasp(world: World, name: str, context: Context | None = None,
          riders: Sequence[str] | None = None) -> Held:
    """Attach `name` to the gripper where both are now in `context`.

    `riders` default to what rests on it in the scene (`World.riders`); they keep
    their current pose relative to the held object.
    """
    if not world.is_movable(name):
        raise ValueError(f"cannot grasp '{name}': it is fixed furniture")
    X_WG = world.gripper_pose(context)
    X_WO = world.object_pose(name, context)
    rs = world.riders(name) if riders is None else list(riders)
    for r in rs:
        if not world.is_movable(r):
            raise ValueError(f"rider '{r}' of '{name}' is fixed furniture")
    X_OW = X_WO.inverse()
    return Held(name, X_WG.inverse() @ X_WO, tuple((r, X_OW @ world.object_pose(r, context)) for r in rs))


def _q9(q9: Sequence[float]) -> np.ndarray:
    q = np.asarray(q9, dtype=float).reshape(-1)
    if q.shape != (9,):
        raise ValueError(f"q9 must have 9 entries (x, y, yaw, 6 arm joints), got {q.shape[0]}")
    return q


def interpolate(qa: Sequence[float], qb: Sequence[float], step: float) -> np.ndarray:
    """Configurations from qa to qb (both included), at most `step` apart (max-norm)."""
    qa, qb = _q9(qa), _q9(qb)
    n = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / step)))
    return qa + (qb - qa) * np.linspace(0.0, 1.0, n + 1)[:, None]


# Owned by fast_world: the anchored, inflated world of a FastChecker per (scene content, inflation);
# bounded as drake_scenes.world's worlds are (a run uses two per scene).
_FAST_WORLDS: BoundedCache[World] = BoundedCache(16, "drake_scenes.collision.fast_world",
                                                 "anchored inflated Worlds by (scene_key, inflate)")


def fast_world(scene: Scene, inflate: float = DEFAULT_INFLATE) -> World:
    """The fast checker's world: inflated geometry, every object anchored where it rests; cached."""
    def make() -> World:
        builder, parts = populate(RobotDiagramBuilder(time_step=0.0), scene, inflate, anchor_movables=True)
        _drop_moving_visuals(builder)
        return finish(builder, parts)
    return _FAST_WORLDS.get_or_make((scene_key(scene), round(float(inflate), 6)), make)


def _drop_moving_visuals(builder: RobotDiagramBuilder) -> None:
    """Remove the visual geometry of every body but the world's: nobody looks at a checker's
    world, and each moving visual costs every query a pose update (the fast checker's pose
    update halves; a free validation state: 189 -> 154 us in home/6, 155 -> 132 us in factory/9)."""
    plant, sg = builder.plant(), builder.scene_graph()
    for b in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(b))
        if body.index() != plant.world_body().index():
            for g in plant.GetVisualGeometriesForBody(body):
                sg.RemoveGeometry(plant.get_source_id(), g)


BIG_REACH = 3.0


def _bounding_radius(shape) -> float | None:
    """Radius of a ball around the shape's frame origin that holds the shape (None: not known here)."""
    if isinstance(shape, Box):
        return 0.5 * math.sqrt(shape.width() ** 2 + shape.depth() ** 2 + shape.height() ** 2)
    if isinstance(shape, Cylinder):
        return math.hypot(shape.radius(), 0.5 * shape.length())
    if isinstance(shape, Sphere):
        return shape.radius()
    if isinstance(shape, Capsule):
        return shape.radius() + 0.5 * shape.length()
    return None


_SELF_OK_MAX = 50_000
SELF_SKIP_AFTER = 300


class FastChecker:
    """Boolean collision check against inflated environment geometry (for planning).

    One `HasCollisions()` query covers robot self-collision (the robot model's own
    filters skip adjacent and built-in-contact links), robot-vs-environment and
    carried-vs-environment. Every object is anchored where it rests, so forward
    kinematics covers the robot alone; a carried object's geometry is attached to
    the gripper frame, and a moved object's geometry to a world-welded stage,
    inside this checker's own context.
    """

    def __init__(self, scene: Scene, inflate: float = DEFAULT_INFLATE):
        self.world = fast_world(scene, inflate)
        w = self.world
        self.scene = scene
        self.context = w.new_context()
        self._pc = w.plant_context(self.context)
        self._sgc_mut = w.sg_context(self.context)
        self._sgc = w.scene_graph.GetMyContextFromRoot(self.context)
        self._port = w.scene_graph.get_query_output_port()
        self._fm = w.scene_graph.collision_filter_manager(self._sgc_mut)
        self._filter = None
        self._self_off = None            # the transient "skip robot self pairs" declaration, while on
        self._self_ok: set[bytes] = set()   # arm configurations known free of self-collision
        self._known_run = 0                  # consecutive checks of such configurations
        plant = w.plant
        self._source = plant.get_source_id()
        self._gripper_frame = plant.GetBodyFrameIdOrThrow(w.robot.gripper_body.index())
        self._stage_frame = plant.GetBodyFrameIdOrThrow(plant.GetBodyByName(STAGE_BODY).index())
        # what a carried object may touch: the flange and the fingers (the palm shares its frame)
        def ids(links):
            return [g for n in links for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(n, w.robot.model_instance))]

        self._hand_ids = ids([FLANGE_LINK, *FINGER_LINKS])
        # this world's fingers are welded open: a grasp that closes them puts two boxes where they
        # stand instead (on the gripper's frame), the welded ones then touch nothing
        self._finger_ids = ids(FINGER_LINKS)
        self._wrist_ids = ids(["wrist_1_link", "wrist_2_link", FLANGE_LINK, GRIPPER_LINK, *FINGER_LINKS])
        self._closed_ids: list = []
        self._base_ids = list(plant.GetCollisionGeometriesForBody(w.robot.base_body))
        self.held: Held | None = None
        self.ignored: tuple[str, ...] = ()
        self.moved: dict[str, RigidTransform] = {}     # object -> where it now rests (off its scene pose)
        self._resting = {n: list(ids) for n, ids in w.geometry_ids.items()}   # anchored ids still active
        self._stage_ids: dict[str, list] = {}
        self._held_ids: list = []
        self._last_set: tuple[np.ndarray, float] | None = None
        self._apply_filters()

    # --- world changes --------------------------------------------------------------
    def _movable(self, name: str) -> None:
        self.world.object_pose(name)  # unknown names raise a clear error
        if self.scene.catalogue[name].fixed:
            raise ValueError(f"'{name}' is fixed furniture and cannot be moved or carried")

    def _inflated_parts(self, name: str):
        return [p for p in object_geometry(self.scene.catalogue[name], self.world.inflate).all_parts() if p.collide]

    def _register(self, frame, name: str, X_FO: RigidTransform) -> list:
        ids = []
        for k, part in enumerate(self._inflated_parts(name)):
            gi = GeometryInstance(X_FO @ part.X, part.shape, f"{name}/{part.name}#{len(self._held_ids)}.{k}")
            gi.set_proximity_properties(ProximityProperties())
            ids.append(self.world.scene_graph.RegisterGeometry(self._sgc_mut, self._source, frame, gi))
        return ids

    def _unrest(self, name: str) -> None:
        """Drop an object's geometry from where it rested (scene pose or stage)."""
        sg = self.world.scene_graph
        for g in self._resting.pop(name, []):
            sg.RemoveRole(self._sgc_mut, self._source, g, Role.kProximity)
        for g in self._stage_ids.pop(name, []):
            sg.RemoveGeometry(self._sgc_mut, self._source, g)

    def set_object_pose(self, name: str, X_WO: RigidTransform) -> None:
        """Move a movable object to rest at X_WO (its scene-pose geometry is dropped)."""
        self._movable(name)
        if self.held and name in self.held.names:
            raise ValueError(f"'{name}' is carried; call set_held(None) before putting it down")
        self._drop_filters()
        self._unrest(name)
        self._stage_ids[name] = self._register(self._stage_frame, name, X_WO)
        self.moved[name] = X_WO
        self._apply_filters()

    def set_state(self, name: str, key: str, value: bool) -> None:
        self.world.set_state(name, key, value, self.context)

    def set_held(self, held: Held | None) -> None:
        """Carry `held`, or nothing (None). Put released objects down with `set_object_pose`;
        until then they rest where the last checked configuration left them."""
        for n in held.names if held else ():
            self._movable(n)
        self._drop_filters()
        sg = self.world.scene_graph
        for g in self._held_ids + self._closed_ids:
            sg.RemoveGeometry(self._sgc_mut, self._source, g)
        self._held_ids, self._closed_ids = [], []
        if self.held is not None and self._last_set is not None:
            # released where the last checked configuration left it
            self.world.set_robot(self._last_set[0], self._last_set[1], self.context)
            X_WO = self.world.gripper_pose(self.context) @ self.held.X_GO
            released = [(self.held.name, X_WO)] + [(r, X_WO @ X) for r, X in self.held.riders]
            for n, X in released:
                self._stage_ids[n] = self._register(self._stage_frame, n, X)
                self.moved[n] = X
        self.held = held
        if held is not None:
            for n, X_GN in [(held.name, held.X_GO)] + [(r, held.X_GO @ X) for r, X in held.riders]:
                self._unrest(n)
                self._held_ids += self._register(self._gripper_frame, n, X_GN)
            if is_closed(held.opening):
                self._closed_ids = self._register_fingers(held.opening)
        self._apply_filters()

    def _register_fingers(self, opening: float) -> list:
        """Both fingers as boxes on the gripper's frame, their pads `opening` apart."""
        ids = []
        for side, (size, X) in zip(("left", "right"), finger_boxes(opening)):
            gi = GeometryInstance(X, Box(*size), f"closed_finger_{side}")
            gi.set_proximity_properties(ProximityProperties())
            ids.append(self.world.scene_graph.RegisterGeometry(self._sgc_mut, self._source, self._gripper_frame, gi))
        return ids

    def set_ignored(self, names: Iterable[str]) -> None:
        """Objects the robot may touch (e.g. the climbable it stands on)."""
        names = tuple(names)
        for n in names:
            self.world.object_pose(n)
        self._drop_filters()
        self.ignored = names
        self._apply_filters()

    def _drop_filters(self) -> None:
        self._self_pairs(True)
        if self._filter is not None:
            self._fm.RemoveDeclaration(self._filter)
            self._filter = None

    def _self_pairs(self, on: bool) -> None:
        """Check the robot's self pairs in the query (on) or skip them (off: the arm is known free)."""
        if on and self._self_off is not None:
            self._fm.RemoveDeclaration(self._self_off)
            self._self_off = None
        elif not on and self._self_off is None:
            robot = GeometrySet(list(self.world.robot_geometry_ids))
            self._self_off = self._fm.ApplyTransient(CollisionFilterDeclaration().ExcludeWithin(robot))

    def _apply_filters(self) -> None:
        robot = list(self.world.robot_geometry_ids)
        env = [g for ids in self._resting.values() for g in ids] + [g for ids in self._stage_ids.values() for g in ids]
        # Robot self-collision stays in the one query (the model's own filters apply): a second
        # query on a robot-only world cost 42 us of a 79 us arm check (measured in-process, old against new).
        decl = CollisionFilterDeclaration()
        # The base only translates and yaws above z = 0 (wheels 5 mm up, never pitched here), so it can never
        # reach into the floor: skipping that pair is exact and saves narrow-phase work.
        floor = [g for n in self.world.geometry_ids if self.scene.catalogue[n].shape == "floor"
                 for g in self.world.geometry_ids[n]]
        if floor:
            decl.ExcludeBetween(GeometrySet(self._base_ids), GeometrySet(floor))
        decl.ExcludeWithin(GeometrySet(env))  # moved objects rest on furniture too
        if self._held_ids:
            decl.ExcludeBetween(GeometrySet(self._held_ids), GeometrySet(self._hand_ids + self._closed_ids))
        if self._closed_ids:
            # the closed fingers stand in for the welded open ones, and sit in the hand as they did
            decl.ExcludeBetween(GeometrySet(self._finger_ids), GeometrySet(robot + env + self._held_ids + self._closed_ids))
            decl.ExcludeBetween(GeometrySet(self._closed_ids), GeometrySet(self._wrist_ids))
        ign = [g for n in self.ignored for g in self._resting.get(n, []) + self._stage_ids.get(n, [])]
        if ign:
            decl.ExcludeBetween(GeometrySet(robot + self._held_ids + self._closed_ids), GeometrySet(ign))
        self._filter = self._fm.ApplyTransient(decl)

    # --- queries --------------------------------------------------------------------
    def _set(self, q9: np.ndarray, level: float) -> None:
        # the base's pitch stays 0: this checker plans on level ground (a ramp's surface is
        # followed on the real geometry, ValidationChecker, which also checks the floor)
        self.world.set_robot(q9, level, plant_context=self._pc)
        if self.held is not None:
            self._last_set = (q9.copy(), level)

    def free(self, q9: Sequence[float], level: float = 0.0) -> bool:
        """True if the robot (and what it carries) touches nothing at this configuration."""
        q = _q9(q9)
        # Self pairs depend on the arm alone: a long drive with a fixed arm skips them (they add
        # ~6 us to a 60 us check), an arm motion keeps them in the one query. Switching the
        # filter costs ~0.7 ms, hence only after SELF_SKIP_AFTER known arms in a row.
        key = q[3:].tobytes()
        known = key in self._self_ok
        self._known_run = self._known_run + 1 if known else 0
        if not known:
            self._self_pairs(True)
        elif self._known_run >= SELF_SKIP_AFTER:
            self._self_pairs(False)
        self._set(q, level)
        ok = not self._port.Eval(self._sgc).HasCollisions()
        if ok and not known:
            if len(self._self_ok) >= _SELF_OK_MAX:
                self._self_ok.clear()
            self._self_ok.add(key)
        return ok

    def forget_self_free(self) -> None:
        """Forget the arm postures known free of self-collision (a benchmark's cold start)."""
        self._self_ok.clear()
        self._known_run = 0

    def reach_radius(self, q9: Sequence[float], level: float = 0.0) -> float:
        """The farthest any part of the robot (and what it carries) reaches from the base's centre
        in the plane at q9: how far a base turn of 1 rad can sweep a point. A shape whose extent
        is not known here counts as BIG_REACH (the caller's metric then stays conservative)."""
        q = _q9(q9)
        self._set(q, level)
        qo = self._port.Eval(self._sgc)
        insp = qo.inspector()
        far = 0.0
        for g in list(self.world.robot_geometry_ids) + list(self._held_ids) + list(self._closed_ids):
            r = _bounding_radius(insp.GetShape(g))
            if r is None:
                return BIG_REACH
            p = qo.GetPoseInWorld(g).translation()
            far = max(far, math.hypot(p[0] - q[0], p[1] - q[1]) + r)
        return far

    def free_many(self, qs: Iterable[Sequence[float]], level: float = 0.0) -> np.ndarray:
        return np.array([self.free(q, level) for q in qs], dtype=bool)

    def edge_free(self, qa: Sequence[float], qb: Sequence[float], level: float = 0.0,
                  step: float = 0.05) -> bool:
        """Straight-line edge check at `step` resolution (yaw is not wrapped: unwrap first)."""
        qs = interpolate(qa, qb, step)
        # Endpoints first: most failing edges fail there.
        order = [len(qs) - 1] + list(range(1, len(qs) - 1))
        return all(self.free(qs[i], level) for i in order)

    def colliding_pairs(self, q9: Sequence[float], level: float = 0.0) -> list[tuple[str, str]]:
        """Names of geometry pairs in contact (for diagnostics; slower than `free`)."""
        self._set(_q9(q9), level)
        qo = self._port.Eval(self._sgc)
        insp = qo.inspector()
        out = {tuple(sorted((insp.GetName(p.id_A), insp.GetName(p.id_B))))
                for p in qo.ComputePointPairPenetration()}
        return sorted(out)


class ValidationChecker:
    """Drake's SceneGraphCollisionChecker on the real geometry (validation and clearance)."""

    def __init__(self, scene: Scene, edge_step: float = EDGE_STEP, padding: float = 0.0):
        # The checker owns its diagram, so this World is private to the checker.
        builder, parts = populate(RobotDiagramBuilder(time_step=0.0), scene, 0.0)
        _drop_moving_visuals(builder)
        self.world = finish(builder, parts)
        w = self.world
        self.checker = SceneGraphCollisionChecker(
            model=w.diagram, robot_model_instances=[w.robot.model_instance],
            edge_step_size=edge_step, env_collision_padding=padding, self_collision_padding=0.0)
        self.plant = self.checker.plant()
        self._q = np.array(w.plant.GetPositions(w.plant_context(w.context)), dtype=float)
        self._q0 = self._q.copy()
        self.held: Held | None = None
        self.owner: object | None = None     # who set the state now loaded (planners' ValidationSync)
        self.nominal_filter = np.array(self.checker.GetNominalFilteredCollisionMatrix(), dtype=np.int32)
        self._filtered = False

    def set_filter(self, matrix: np.ndarray | None) -> None:
        """The checker's collision filter matrix (None: the nominal one); one call, since each
        costs ~7 ms (every context is updated)."""
        if matrix is None and not self._filtered:
            return
        self.checker.SetCollisionFilterMatrix(self.nominal_filter if matrix is None else matrix)
        self._filtered = matrix is not None

    def reset(self) -> None:
        """Back to the scene as built: nothing carried, every object and joint where the scene has it,
        the nominal collision filters."""
        self.owner = None
        self.set_filter(None)
        self.set_held(None)
        self._q = self._q0.copy()
        w = self.world
        w.plant.SetPositions(w.plant_context(w.context), self._q0)

    def _body_slice(self, name: str) -> slice:
        b = self.world.bodies[name]
        s = b.floating_positions_start()
        return slice(s, s + 7)

    def set_object_pose(self, name: str, X_WO: RigidTransform) -> None:
        w = self.world
        w.set_object_pose(name, X_WO, w.context)
        self._q[self._body_slice(name)] = w.plant.GetPositions(w.plant_context(w.context))[self._body_slice(name)]

    def park(self, name: str) -> None:
        """Put a movable object out of everything's reach, far below the scene (until its next
        `set_object_pose`): an ignored object the robot may touch."""
        k = int(self.world.bodies[name].index())
        self._q[self._body_slice(name)] = [1, 0, 0, 0, 4.0 * k, 0, _PARK_Z - 20.0]

    def set_state(self, name: str, key: str, value: bool) -> None:
        self.world.set_state(name, key, value, self.world.context)
        self._record_joint(name)

    def set_travel(self, name: str, travel: float) -> None:
        """A sliding part (the lift's platform) between its states (World.set_travel)."""
        self.world.set_travel(name, travel, self.world.context)
        self._record_joint(name)

    def _record_joint(self, name: str) -> None:
        """Copy the joint of `name` (a door, the lift) from the world's context into this checker's q."""
        w = self.world
        i = w.joints[name].position_start()
        self._q[i] = w.plant.GetPositions(w.plant_context(w.context))[i]

    def set_held(self, held: Held | None) -> None:
        """Carry `held`: its shapes go onto the gripper body; its own bodies are parked out of the way."""
        w = self.world
        self.checker.RemoveAllAddedCollisionShapes("held")
        if self.held is not None:  # put released objects back where the world context has them
            q = w.plant.GetPositions(w.plant_context(w.context))
            for n in self.held.names:
                self._q[self._body_slice(n)] = q[self._body_slice(n)]
        self.held = held
        if held is None:
            return
        gripper = self.plant.GetBodyByName(GRIPPER_LINK, w.robot.model_instance)
        for k, (n, X_GN) in enumerate([(held.name, held.X_GO)] + [(r, held.X_GO @ X) for r, X in held.riders]):
            for part in w.geometry[n].all_parts():
                if part.collide:
                    self.checker.AddCollisionShapeToBody("held", gripper, part.shape, X_GN @ part.X)
            sl = self._body_slice(n)
            self._q[sl] = [1, 0, 0, 0, 0, 0, _PARK_Z - 3.0 * k]

    def full_q(self, q9: Sequence[float], level: float = 0.0, pitch: float = 0.0) -> np.ndarray:
        """Plant q at q9 in this checker's world, the fingers where what is held has them."""
        opening = GRIPPER_OPENING if self.held is None else self.held.opening
        return self.world.robot.full_q(_q9(q9), level, self._q, pitch, opening)

    def free(self, q9: Sequence[float], level: float = 0.0, pitch: float = 0.0) -> bool:
        return bool(self.checker.CheckConfigCollisionFree(self.full_q(q9, level, pitch)))

    def edge_free(self, qa: Sequence[float], qb: Sequence[float], level: float = 0.0) -> bool:
        """Dense straight-line check at the checker's edge step (yaw is not wrapped: unwrap first)."""
        return bool(self.checker.CheckEdgeCollisionFree(self.full_q(qa, level), self.full_q(qb, level)))

    def clearance(self, q9: Sequence[float], level: float = 0.0, influence: float = 0.5) -> float:
        """Smallest signed distance from the robot (and what it carries) to anything; `influence` if none nearer."""
        c = self.checker.CalcRobotClearance(self.full_q(q9, level), influence)
        d = c.distances()
        return float(np.min(d)) if len(d) else float(influence)


# Owned by validation_checker: one real-geometry checker per scene content (the validator and the
# refiner share it; reset before each use). 8: a run validates in one scene at a time.
_VALIDATION: BoundedCache[ValidationChecker] = BoundedCache(8, "drake_scenes.collision.validation_checker",
                                                            "ValidationCheckers by scene_key")


def validation_checker(scene: Scene) -> ValidationChecker:
    """The process-wide ValidationChecker of a scene (built once), returned as the scene was built:
    an earlier validation's carried object and moved objects are put back."""
    vc = _VALIDATION.get_or_make(scene_key(scene), lambda: ValidationChecker(scene))
    vc.reset()
    return vc
