"""Inverse kinematics for the mobile UR5: fixed-base IK in two stages, base poses on a ring.

Stage 1 solves position + orientation constraints without collision and checks the
result with a boolean collision query; only if that fails, stage 2 retries with a
MinimumDistanceLowerBoundConstraint. The base (x, y, yaw) and the level z are fixed
per solve; whole-body reach samples base poses around the target (collision free
with the arm tucked) and runs fixed-base IK from each.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Iterable, Iterator, Sequence

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    Cylinder,
    GeometryInstance,
    GeometrySet,
    ProximityProperties,
    Role,
    SceneGraph,
    Shape,
)
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import SnoptSolver, SolverOptions
from pydrake.systems.framework import Context, Diagram

from drake_scenes import robot_model as rm
from drake_scenes.grasps import OFFSET_ANGLE, OFFSET_TOL, ToolTarget, frame_target

MAX_MAJOR_ITERATIONS = 60
MIN_DISTANCE = 0.01
# The farthest the tool frame gets from the shoulder (the j2 axis, d1 above the arm's mount):
# upper arm, forearm and the wrist's in-plane d5 lie in the plane normal to j2, d4 across it,
# then d6 and the tool offset in any direction (20k random postures reached at most 1.011 m).
ARM_REACH = (math.hypot(abs(rm.UR5_DH_A[1]) + abs(rm.UR5_DH_A[2]) + rm.UR5_DH_D[4], rm.UR5_DH_D[3])
             + rm.UR5_DH_D[5] + rm.TOOL_OFFSET)


def out_of_reach(target: ToolTarget, base: Sequence[float], level_z: float) -> bool:
    """Whether no arm posture at this base can put the tool point in the target's box: the box lies
    farther from the shoulder than the arm reaches (IK would spend all its seeds failing)."""
    x, y, yaw = base
    s = np.array([x + rm.ARM_MOUNT_X * math.cos(yaw), y + rm.ARM_MOUNT_X * math.sin(yaw),
                  level_z + rm.ARM_MOUNT_HEIGHT + rm.UR5_DH_D[0]])
    gap = np.maximum(np.maximum(np.asarray(target.lower) - s, s - np.asarray(target.upper)), 0.0)
    return float(np.linalg.norm(gap)) > ARM_REACH + float(np.linalg.norm(target.point_in_tool)) + 1e-3


# Fractions of a grasp's approach back-off tried for its pre-grasp posture (the refiner's
# approach: planners.refine.manip tries the same, longest first).
APPROACH_FRACTIONS = (1.0, 0.5, 0.25)
MAX_REPAIRS = 8  # stage-2 repairs per whole-body reach (see ArmIK.reach; home/1's blue bottle needs 7)
RING_RADII = (0.55, 0.7, 0.85, 0.45)  # arm mount to target, metres; nearest-to-ideal first
# Seeds for fixed-base IK: ready pose, then elbow-up variants reaching high and low.
ARM_SEEDS = (
    rm.Q_READY,
    np.array([0.0, -2.0, 1.6, -1.2, -math.pi / 2, 0.0]),
    np.array([0.0, -1.2, 1.9, -2.3, -math.pi / 2, 0.0]),
    np.array([0.0, -2.4, 1.2, 1.2, math.pi / 2, 0.0]),
)


def wrap_angles(q: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(q, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class IKSolution:
    """A whole-body configuration reaching one tool target."""

    base: tuple[float, float, float]  # x, y, yaw (rad)
    level_z: float
    arm_q: tuple[float, ...]  # six joints, wrapped to +-pi
    target: str  # ToolTarget.label
    stage: int  # 1: no collision constraint was needed, 2: minimum-distance stage
    seconds: float = field(default=0.0, compare=False)

    @property
    def q9(self) -> np.ndarray:
        return np.r_[self.base, self.arm_q]

    def as_dict(self) -> dict:
        return {"base": list(self.base), "level_z": self.level_z, "arm_q": list(self.arm_q),
                "target": self.target, "stage": self.stage}

    @staticmethod
    def from_dict(d: dict) -> "IKSolution":
        return IKSolution(tuple(d["base"]), float(d["level_z"]), tuple(d["arm_q"]), d["target"], int(d["stage"]))


@dataclass(frozen=True)
class Attachment:
    """A shape carried in the gripper (held object, stick), in the tool frame."""

    kind: str  # "box" | "cylinder" | "shape"
    size: tuple[float, ...]  # box (x, y, z); cylinder (radius, length); shape: unused
    X_TG: RigidTransform  # shape pose in the tool frame
    shape: Shape | None = None  # kind "shape": a Drake shape as it is (a ramp's wedge)


class ArmIK:
    """IK and collision queries for the robot inside one built diagram.

    Holds its own diagram context. Environment geometry never collides with itself
    here (only robot-involving pairs matter), and geometries passed to ``ignore`` are
    filtered against the robot for one call (the object being grasped).
    """

    def __init__(self, diagram: Diagram, plant: MultibodyPlant, scene_graph: SceneGraph,
                 robot: rm.RobotHandles, max_iterations: int = MAX_MAJOR_ITERATIONS,
                 min_distance: float = MIN_DISTANCE) -> None:
        self.diagram, self.plant, self.scene_graph, self.robot = diagram, plant, scene_graph, robot
        self.max_iterations = max_iterations
        self.min_distance = min_distance
        self.inspector = scene_graph.model_inspector()
        self._solver = SnoptSolver()
        if not self._solver.available():
            raise RuntimeError("SNOPT is not available in this drake build; ArmIK needs it")
        self._options_by_cap: dict[int, SolverOptions] = {}
        self._options = self._solver_options(max_iterations)
        self._robot_ids = [g for i in plant.GetBodyIndices(robot.model_instance)
                           for g in plant.GetCollisionGeometriesForBody(plant.get_body(i))]
        base_ids = list(plant.GetCollisionGeometriesForBody(robot.base_body))
        env_ids = list(set(self.inspector.GetAllGeometryIds()) - set(self._robot_ids))
        self._env_ids = env_ids
        self._env = GeometrySet(env_ids)
        # Two contexts: IK (the base is fixed and was checked already, so base-vs-world
        # pairs are filtered: wheels a few mm above the floor would fail any distance
        # bound) and base checks (everything that involves the robot).
        self.context = diagram.CreateDefaultContext()
        self.check_context = diagram.CreateDefaultContext()
        for ctx, base_too in ((self.context, True), (self.check_context, False)):
            fm = scene_graph.collision_filter_manager(scene_graph.GetMyMutableContextFromRoot(ctx))
            decl = CollisionFilterDeclaration().ExcludeWithin(self._env)
            if base_too:
                decl.ExcludeBetween(GeometrySet(base_ids), self._env)
            fm.Apply(decl)
        self.plant_context: Context = plant.GetMyMutableContextFromRoot(self.context)
        self._check_plant_context: Context = plant.GetMyMutableContextFromRoot(self.check_context)
        self.sg_context: Context = scene_graph.GetMyMutableContextFromRoot(self.context)
        self._attached: list = []
        self._q_world = np.array(plant.GetPositions(self.plant_context))
        self._transient: list = []
        self._wanted: tuple = ()              # the geometries ignore() asked for
        self._ignoring: tuple = ((), ())      # (ids, attached ids) the transient filters were made for

    def _solver_options(self, iterations: int) -> SolverOptions:
        """SNOPT options capping the major iterations at ``iterations`` (one per cap, reused)."""
        opts = self._options_by_cap.get(int(iterations))
        if opts is None:
            opts = SolverOptions()
            opts.SetOption(self._solver.solver_id(), "Major iterations limit", int(iterations))
            self._options_by_cap[int(iterations)] = opts
        return opts

    def set_world_positions(self, q: Sequence[float]) -> None:
        """Positions of every plant joint (robot entries are overwritten per solve)."""
        self._q_world = np.asarray(q, dtype=float).copy()

    def attach(self, shapes: Sequence[Attachment]) -> None:
        """Replace the shapes carried in the gripper (collide with the world, not the gripper)."""
        self._drop_transient()
        self.detach()
        source = self.plant.get_source_id()
        frame = self.plant.GetBodyFrameIdOrThrow(self.robot.gripper_body.index())
        X_GT = self.robot.tool_frame.GetFixedPoseInBodyFrame()
        new_ids = []
        for k, a in enumerate(shapes):
            shape = a.shape if a.kind == "shape" else (
                Box(*a.size) if a.kind == "box" else Cylinder(a.size[0], a.size[1]))
            inst = GeometryInstance(X_GT @ a.X_TG, shape, f"ik_attached_{k}")
            inst.set_proximity_properties(ProximityProperties())
            new_ids.append(self.scene_graph.RegisterGeometry(self.sg_context, source, frame, inst))
        if new_ids:
            fm = self.scene_graph.collision_filter_manager(self.sg_context)
            hand = GeometrySet(new_ids)
            for name in (rm.GRIPPER_LINK, rm.FLANGE_LINK, "wrist_2_link", *rm.FINGER_LINKS):
                body = self.plant.GetBodyByName(name, self.robot.model_instance)
                hand.Add(list(self.plant.GetCollisionGeometriesForBody(body)))
            fm.Apply(CollisionFilterDeclaration().ExcludeWithin(hand))
        self._attached = new_ids

    def edit_world(self, drop: Iterable, add: Sequence[tuple[str, Shape, RigidTransform]], frame) -> list:
        """Change this instance's copy of the world (both contexts; the diagram is shared): the
        geometries `drop` stop colliding, and shapes `add` (name, shape, X_FG) rest on `frame` (a
        body welded to the world), filtered like the rest of the world (never against each other
        or the world; not against the base in the IK context). Returns the new geometry ids."""
        self._drop_transient()
        source = self.plant.get_source_id()
        drop = list(drop)
        insts = []
        for name, shape, X in add:
            gi = GeometryInstance(X, shape, name)
            gi.set_proximity_properties(ProximityProperties())
            insts.append(gi)
        new = [gi.id() for gi in insts]
        world = GeometrySet(list(self._env_ids) + new)
        base = GeometrySet(list(self.plant.GetCollisionGeometriesForBody(self.robot.base_body)))
        for ctx, base_too in ((self.context, True), (self.check_context, False)):
            sgc = self.scene_graph.GetMyMutableContextFromRoot(ctx)
            for g in drop:
                self.scene_graph.RemoveRole(sgc, source, g, Role.kProximity)
            for gi in insts:
                # a copy keeps the instance's id: both contexts then name the shape alike
                self.scene_graph.RegisterGeometry(sgc, source, frame, copy.copy(gi))
            if new:
                decl = CollisionFilterDeclaration().ExcludeBetween(GeometrySet(new), world)
                if base_too:
                    decl.ExcludeBetween(base, GeometrySet(new))
                self.scene_graph.collision_filter_manager(sgc).Apply(decl)
        return new

    def detach(self) -> None:
        source = self.plant.get_source_id()
        for gid in self._attached:
            self.scene_graph.RemoveGeometry(self.sg_context, source, gid)
        self._attached = []

    def ignore(self, geometry_ids: Iterable) -> None:
        """Let the robot touch these geometries (the object being grasped) until the next call.
        Applied at the next collision query: each declaration changed costs ~1 ms a context, and
        reach() and its callers set and clear the same set again and again."""
        self._wanted = tuple(geometry_ids)

    def _drop_transient(self) -> None:
        """Remove the transient filters (Drake allows no persistent filter change while any is
        active); the next query applies what ignore() asked for again."""
        for ctx, (fm, fid) in self._transient:
            fm.RemoveDeclaration(fid)
        self._transient = []
        self._ignoring = ((), ())

    def _apply_ignore(self) -> None:
        key = (self._wanted, tuple(self._attached))
        if key == self._ignoring:
            return
        self._drop_transient()
        self._ignoring = key
        if not self._wanted:
            return
        for ctx in (self.context, self.check_context):
            fm = self.scene_graph.collision_filter_manager(self.scene_graph.GetMyMutableContextFromRoot(ctx))
            robot = GeometrySet(self._robot_ids + (list(self._attached) if ctx is self.context else []))
            decl = CollisionFilterDeclaration().ExcludeBetween(robot, GeometrySet(list(self._wanted)))
            self._transient.append((ctx, (fm, fm.ApplyTransient(decl))))

    # ---- queries ------------------------------------------------------------------------
    def full_q(self, q9: Sequence[float], level_z: float) -> np.ndarray:
        return self.robot.full_q(q9, level_z, self._q_world)

    def _hits(self, plant_context: Context, q9: Sequence[float], level_z: float) -> bool:
        self._apply_ignore()
        self.plant.SetPositions(plant_context, self.full_q(q9, level_z))
        return bool(self.plant.get_geometry_query_input_port().Eval(plant_context).HasCollisions())

    def colliding(self, q9: Sequence[float], level_z: float) -> bool:
        """Whether the whole robot at q9 / level touches anything not ignored."""
        return self._hits(self._check_plant_context, q9, level_z)

    def held_colliding(self, q9: Sequence[float], level_z: float) -> bool:
        """Whether the arm or the attached shapes at q9 touch anything not ignored (the base is not
        checked here: `colliding` checks it, without the attached shapes)."""
        return self._hits(self.plant_context, q9, level_z)

    def tool_pose(self, q9: Sequence[float], level_z: float) -> RigidTransform:
        """The tool frame's pose in the world with the robot at q9 on level z."""
        self.plant.SetPositions(self._check_plant_context, self.full_q(q9, level_z))
        return self.robot.tool_frame.CalcPoseInWorld(self._check_plant_context)

    def base_free(self, base: Sequence[float], level_z: float) -> bool:
        """Whether the base pose is collision free with the arm tucked."""
        return not self.colliding(np.r_[base, rm.Q_TUCKED], level_z)

    def solve_fixed_base(self, target: ToolTarget, base: Sequence[float], level_z: float,
                         seeds: Sequence[np.ndarray] = ARM_SEEDS, repair: bool = True) -> IKSolution | None:
        """Arm q reaching ``target`` from a fixed base, or None.

        ``repair``: when every seed reaches the target but touches something, solve again from
        that posture with a minimum-distance constraint (stage 2: ~70 ms a solve against ~5 ms,
        and it seldom succeeds; callers that try many bases leave it for a last pass)."""
        t0 = time.perf_counter()
        base = tuple(float(v) for v in base)
        sol, hit = self._stage1(target, base, level_z, seeds, self._options)
        if sol is None and repair and hit is not None:
            # Stage 2 starts from the posture that reached the target touching something.
            sol = self._repair(target, base, level_z, (hit, seeds[0]), self._options)
        return None if sol is None else dataclasses.replace(sol, seconds=time.perf_counter() - t0)

    def _solve_once(self, target: ToolTarget, base: tuple, level_z: float, seed: np.ndarray,
                    with_distance: bool, options: SolverOptions) -> np.ndarray | None:
        plant, robot = self.plant, self.robot
        ik = InverseKinematics(plant, self.plant_context, with_joint_limits=True)
        q = ik.q()
        prog = ik.get_mutable_prog()
        # the base yaw within +-pi: a refined plan's yaw is unwrapped along its drives and may pass
        # the base joint's +-4 pi limit, which the program would take as a bound the fixed base breaks
        heading = float(wrap_angles(np.array([base[2]]))[0])
        q0 = self.full_q(np.r_[base[:2], heading, seed], level_z)
        arm = set(robot.arm_q_indices)
        for i in range(plant.num_positions()):
            if i not in arm:
                prog.AddBoundingBoxConstraint(q0[i], q0[i], q[i])
        world = plant.world_frame()
        ik.AddPositionConstraint(frameB=robot.tool_frame, p_BQ=np.array(target.point_in_tool),
                                 frameA=world, p_AQ_lower=np.array(target.lower), p_AQ_upper=np.array(target.upper))
        for v_tool, v_world, lo, hi in target.align:
            ik.AddAngleBetweenVectorsConstraint(frameA=world, na_A=np.array(v_world), frameB=robot.tool_frame,
                                                nb_B=np.array(v_tool), angle_lower=lo, angle_upper=hi)
        if with_distance:
            self._apply_ignore()
            ik.AddMinimumDistanceLowerBoundConstraint(self.min_distance, 0.02)
        result = self._solver.Solve(prog, q0, options)
        if not result.is_success():
            return None
        q_sol = result.GetSolution(q)
        return wrap_angles(q_sol[list(robot.arm_q_indices)])

    def base_ring(self, xy: Sequence[float], level_z: float, rng: np.random.Generator, count: int = 8,
                  radii: Sequence[float] = RING_RADII, yaw_jitter: float = 0.3,
                  allowed: Callable[[float, float], bool] | None = None) -> Iterator[tuple[float, float, float]]:
        """Collision-free base poses (arm tucked) whose arm mount lies on a ring around ``xy``,
        facing it; the first ring first, angles spread from a seeded random start. Lazy:
        each pose is checked only when the caller asks for it. A region that names its only
        poses (`allowed.bases`: a climbable's top) yields those that are free instead."""
        fixed = getattr(allowed, "bases", None)
        if fixed is not None:
            yield from [b for b in fixed if self.base_free(b, level_z)][:count]
            return
        found = 0
        start = rng.uniform(0.0, 2.0 * math.pi)
        n_ang = 16
        # Bit-reversed angle order spreads consecutive candidates around the ring.
        order = sorted(range(n_ang), key=lambda k: int(f"{k:04b}"[::-1], 2))
        for r in radii:
            for k in order:
                a = start + 2.0 * math.pi * k / n_ang
                mx, my = xy[0] + r * math.cos(a), xy[1] + r * math.sin(a)
                yaw = a + math.pi + rng.uniform(-yaw_jitter, yaw_jitter)
                bx, by = mx - rm.ARM_MOUNT_X * math.cos(yaw), my - rm.ARM_MOUNT_X * math.sin(yaw)
                if allowed is not None and not allowed(bx, by):
                    continue
                base = (bx, by, float(wrap_angles(np.array([yaw]))[0]))
                if self.base_free(base, level_z):
                    yield base
                    found += 1
                    if found >= count:
                        return

    def reach(self, targets: Sequence[ToolTarget], level_z: float, seed: int = 0,
              ignore: Sequence = (), bases: Iterable[tuple[float, float, float]] | None = None,
              allowed: Callable[[float, float], bool] | None = None, max_bases: int = 8,
              extension: float = 0.0, repair: bool = True, repairs: int = MAX_REPAIRS,
              iterations: int | None = None, seeds: int | None = None,
              approach: float = 0.0, approach_ignore: Sequence = ()) -> IKSolution | None:
        """Whole-body reach: base poses on a ring around the targets, then fixed-base IK.

        Every (base, target) pair gets the cheap stage 1; the minimum-distance repair (stage 2,
        ~15x the cost) runs for the first ``repairs`` pairs whose stage 1 reached the target
        but touched something, as they come (the same order as repairing every one). A "no"
        is thus budgeted: no base of the ring reached without contact, and the first
        ``repairs`` contacts could not be repaired (in cramped spots, a sheet deep inside a
        toolbox, every posture touches, and repairing each was ~80 % of the time).
        ``extension``: how far a held tool reaches beyond the tool frame (rings grow by it);
        ``repair``: False runs stage 1 only; ``iterations``: SNOPT's major-iteration cap for
        this call (None: the instance's); ``seeds``: how many of ARM_SEEDS stage 1 starts from
        (None: all; a caller with many bases of its own gives up on a base sooner); ``approach``:
        a solution counts only if the tool can back off this far along its axis clear of
        everything but ``approach_ignore`` (`approachable`)."""
        if not targets:
            return None
        t0 = time.perf_counter()
        self.ignore(ignore)
        options = self._solver_options(iterations) if iterations else self._options
        try:
            centre = np.mean([t.centre for t in targets], axis=0)
            if bases is None:
                radii = tuple(r + 0.85 * extension for r in RING_RADII)
                bases = self.base_ring(centre[:2], level_z, np.random.default_rng(seed), count=max_bases,
                                       radii=radii, allowed=allowed)
            repairs_left = max(0, repairs) if repair else 0
            for base in bases:
                base = tuple(float(v) for v in base)
                for target in targets:
                    if out_of_reach(target, base, level_z):
                        continue
                    # Aim the shoulder at the target: a yawed seed converges in fewer iterations.
                    aimed = [self._aimed_seed(s, base, target) for s in ARM_SEEDS[:seeds]]
                    sol, hit = self._stage1(target, base, level_z, aimed, options)
                    if sol is None and hit is not None and repairs_left > 0:
                        repairs_left -= 1
                        sol = self._repair(target, base, level_z, (hit, aimed[0]), options)
                    if sol is not None and approach > 0 and not self.approachable(sol, approach, approach_ignore):
                        self.ignore(ignore)
                        continue
                    if sol is not None:
                        return dataclasses.replace(sol, seconds=time.perf_counter() - t0)
            return None
        finally:
            self.ignore(())

    def approachable(self, sol: IKSolution, approach: float, ignore: Sequence = ()) -> bool:
        """Whether the grasp `sol` can be approached: from its base, the tool backed off along its
        axis (APPROACH_FRACTIONS of `approach`) in the same orientation, clear of everything but
        `ignore` (the grasped object counts: the fingers start outside it), or `sol` itself clear.
        A rim taken with the arm fully stretched has no room to come down onto it."""
        self.ignore(ignore)
        try:
            q9 = np.r_[sol.base, sol.arm_q]
            if not self._hits(self.plant_context, q9, sol.level_z):
                return True
            X = self.tool_pose(q9, sol.level_z)
            R = X.rotation().matrix()
            for frac in APPROACH_FRACTIONS:
                # the refiner's offset_config asks the same of its pre-grasp pose
                target = frame_target("approach", X.translation() - frac * approach * R[:, 2], R, OFFSET_TOL,
                                      OFFSET_ANGLE)
                if self.solve_fixed_base(target, sol.base, sol.level_z, seeds=[np.asarray(sol.arm_q)]) is not None:
                    return True
            return False
        finally:
            self.ignore(())

    def _repair(self, target: ToolTarget, base: tuple, level_z: float,
                seeds: Sequence[np.ndarray], options: SolverOptions) -> IKSolution | None:
        """Stage 2: IK under a minimum-distance constraint from each seed (a touching posture first)."""
        t0 = time.perf_counter()
        for seed in seeds:
            q_arm = self._solve_once(target, base, level_z, seed, True, options)
            if q_arm is not None and not self._hits(self.plant_context, np.r_[base, q_arm], level_z):
                return IKSolution(base, float(level_z), tuple(float(v) for v in q_arm), target.label,
                                  2, time.perf_counter() - t0)
        return None

    def _stage1(self, target: ToolTarget, base: tuple, level_z: float, seeds: Sequence[np.ndarray],
                options: SolverOptions) -> tuple[IKSolution | None, np.ndarray | None]:
        """Stage 1 from each seed: a collision-free solution, else the first posture that
        reached the target touching something (None when no seed reached it)."""
        t0 = time.perf_counter()
        hit = None
        for seed in seeds:
            q_arm = self._solve_once(target, base, level_z, seed, False, options)
            if q_arm is None:
                continue
            if not self._hits(self.plant_context, np.r_[base, q_arm], level_z):
                return IKSolution(base, float(level_z), tuple(float(v) for v in q_arm), target.label,
                                  1, time.perf_counter() - t0), None
            if hit is None:
                hit = q_arm
        return None, hit

    @staticmethod
    def _aimed_seed(seed: np.ndarray, base: Sequence[float], target: ToolTarget) -> np.ndarray:
        c = 0.5 * (np.array(target.lower) + np.array(target.upper))
        x, y, yaw = base
        mx, my = x + rm.ARM_MOUNT_X * math.cos(yaw), y + rm.ARM_MOUNT_X * math.sin(yaw)
        bearing = math.atan2(c[1] - my, c[0] - mx) - yaw
        s = np.array(seed, dtype=float).copy()
        s[0] = float(wrap_angles(np.array([s[0] + bearing]))[0])
        return s

