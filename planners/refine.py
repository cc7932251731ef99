"""Motion refinement of a symbolic plan: every step becomes OMPL motions checked against Drake.

One refiner per action family, dispatched by schema name (`FAMILIES`):

- move: base SE(2) path (arm tucked when the hand is empty, else the carry posture
  it has) to the base pose of the next manipulation at that place (look-ahead to
  the oracle's IK solution), or a free pose on a ring around the place; a
  BaseRoadmap is grown for a world state that is queried again.
- pick / place / press / operate (clean, apply, cut, weld, paint, fetch): the base
  at the oracle's IK solution (a short drive if it is elsewhere), arm to a
  pre-pose (the tool frame backed off along its axis: IK seeded from the solution),
  R^6 straight line then RRTConnect (whole body as a fallback), a straight approach
  and retreat checked on the real geometry, the grasp attached to the gripper
  (with what rests on the object), then the arm back to its travel posture.
  A held tool (clean, apply, cut, weld, paint) works with its far end: whole-body IK for the
  tool tip just above the target, from the grasp actually used (grasps.tool_tip_targets).
  Places re-solve IK from the real held grasp on more bases; picks / presses whose oracle
  base the inflated world rejects are re-solved on more bases; an arm motion whose start or
  goal only the real geometry admits is planned on the real geometry (re-checked at 1 cm).
- push_to / push_to_object: the gripper takes the object by its rim, the base drives with it
  held (colliding), and it is set down on the floor beside the target.
- open / close: the door swings with the robot clear of it; climb / lift / ramp:
  the base height changes (the climbable or platform ignored under the robot).

After each step the GeoState is updated. Refinements are cached by (step, the
geometric state before it, the look-ahead it depended on, seed). Failures are
`RefinementFailure`s naming the step, the reason and the fact to block.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.collision import FastChecker
from drake_scenes.grasps import ToolTarget
from drake_scenes.reach import DrakeOracle, ReachAnswer
from drake_scenes.world import build_world, pose_to_transform
from planners.geo_state import GeoState, Grasp, to_matrix
from planners.motion import BaseRoadmap, Bounds, PlanStats, plan_arm, plan_base, plan_whole_body
from planners.motion_plan import RefinedPlan, RefinedStep, RefinementFailure, Segment
from planners.paths import Path
from planners.validate import ValidationSync, held_of, symbolic_states, validate_plan
from tamp.goals import Goal
from tamp.plan import Plan, Step
from tamp.scenes import Scene, initial_state
from tamp.state import IN, ON, Pose, State

APPROACH = 0.08          # m: pre-grasp / pre-press back-off along the tool axis
LIFT = 0.06              # m: lift after a grasp, descent before a release
LIFT_CONTACT = 0.2       # the first 20 % (1.2 cm) of a lift-off touches the support
CLIMB_SPEED = 0.2        # m/s of base height change (climbing, lift, ramp)
DOOR_SECONDS = 1.5       # a door swing
OPERATE_SECONDS = 1.0    # a tool at work on its target (scrub, glue, weld...) with the arm still
PER_MOTION_LIMIT = 4.0   # s cap of one OMPL query
ROADMAP_AFTER = 2        # grow a roadmap for a world state from its second base query on
PARK = Pose(-50.0, -50.0, -50.0, 0.0)  # consumed objects (fuel) leave the world
SPEEDS = (rm.BASE_MAX_SPEED, rm.BASE_MAX_YAW_RATE, rm.ARM_MAX_JOINT_SPEED)

MOVES = {"move_to", "move_out", "move_to_object", "move_to_lift", "move_to_raised_lift", "move_to_ramp_top"}
PLACES = {"place_on": ON, "place_inside": IN, "place_in_bin": IN, "place_on_carrier": ON, "place_in_carrier": IN,
          "place_on_carrier_on_floor": ON, "place_in_carrier_on_floor": IN, "place_heavy_on_carrier": ON}
WALL_PLACES = {"stick", "hold_against"}
PRESSES = {"switch_off", "switch_on", "switch_off_with", "switch_on_with", "switch_on_engine", "switch_off_engine"}
OPERATES = {"clean", "clean_on_floor", "apply", "apply_on_floor", "cut", "cut_on_floor", "weld", "paint", "pull_with"}
FUELS = {"fuel", "fuel_wood"}
DOORS = {"open", "close"}
PUSHES = {"push_to", "push_to_object"}
LEVELS = {"climb_up", "climb_down", "board_lift", "board_raised_lift", "leave_lift", "leave_raised_lift",
          "drive_up", "drive_down", "drive_up_holding", "drive_down_holding", "lift_up", "lift_down"}


def family(action: str) -> str:
    """The refiner family of a schema name ('unsupported' for actions without a refiner yet)."""
    if action in MOVES:
        return "move"
    if action.startswith("pick"):
        return "pick"
    if action in PLACES or action == "drop" or action in WALL_PLACES or action in FUELS:
        return "place"
    if action in PRESSES:
        return "press"
    if action in OPERATES:
        return "operate"
    if action in DOORS:
        return "door"
    if action in PUSHES:
        return "push"
    if action in LEVELS:
        return "level"
    return "unsupported"


# ------------------------------------------------------------------------------- caching


@dataclass
class RefinementCache:
    """Refined steps keyed by (step, geometric state before it, look-ahead, seed, simplify)."""

    entries: dict = field(default_factory=dict)
    hits: int = 0
    misses: int = 0

    def get(self, key):
        v = self.entries.get(key)
        if v is None:
            self.misses += 1
        else:
            self.hits += 1
        return v

    def put(self, key, value) -> None:
        self.entries[key] = value


class _Fail(Exception):
    def __init__(self, reason: str, blocked: tuple[str, ...] = ()):
        super().__init__(reason)
        self.reason, self.blocked = reason, blocked


# ------------------------------------------------------------------------------- the fast world


class _FastSync:
    """A FastChecker kept in step with GeoStates (only what changed is moved)."""

    def __init__(self, scene: Scene):
        self.fc = FastChecker(scene)
        cat = scene.catalogue
        self.poses = {n: p for n, p in scene.poses.items() if n in self.fc.world.bodies and not cat[n].fixed}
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
                    self.poses[n] = park
                else:
                    self.poses.pop(n, None)
            self.held = None
        for n, p in geo.poses.items():
            if self.poses.get(n) != p and (grasp is None or n not in grasp.names):
                fc.set_object_pose(n, pose_to_transform(p))
                self.poses[n] = p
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


_FAST: dict = {}
_VAL: dict = {}


def _fast_sync(scene: Scene) -> _FastSync:
    from drake_scenes.world import scene_key
    k = scene_key(scene)
    if k not in _FAST:
        _FAST[k] = _FastSync(scene)
    return _FAST[k]


def _val_sync(scene: Scene) -> ValidationSync:
    from drake_scenes.world import scene_key
    k = scene_key(scene)
    if k not in _VAL:
        _VAL[k] = ValidationSync(scene)
    return _VAL[k]


def initial_geo(scene: Scene) -> GeoState:
    """The scene's start: robot at robot_start with the arm tucked, on the floor, objects at scene poses."""
    x, y, yaw = scene.robot_start
    cat = scene.catalogue
    poses = {n: p for n, p in scene.poses.items() if not cat[n].fixed and cat[n].shape != "floor"}
    joints = {}
    for n, st in scene.states.items():
        for k in ("open", "up"):
            if k in st and cat[n].fixed:
                joints[(n, k)] = bool(st[k])
    return GeoState(tuple([x, y, yaw] + list(rm.Q_TUCKED)), "floor", 0.0, None, poses, joints)


def _bounds(scene: Scene) -> Bounds:
    cat = scene.catalogue
    floor = next((o for o in cat.objects.values() if o.shape == "floor"), None)
    size = floor.size if floor is not None else cat.room.get("size", [10.0, 10.0])
    return Bounds(x=(0.0, float(size[0])), y=(0.0, float(size[1])))


def _pose_of(X: RigidTransform) -> Pose:
    t, R = X.translation(), X.rotation().matrix()
    return Pose(float(t[0]), float(t[1]), float(t[2]), math.atan2(R[1, 0], R[0, 0]))


# ------------------------------------------------------------------------------- the refiner


@dataclass
class RefineStats:
    steps: int = 0
    motions: int = 0
    motion_s: float = 0.0
    ik_s: float = 0.0
    oracle_s: float = 0.0
    validation_s: float = 0.0
    cache_hits: int = 0
    roadmaps: int = 0

    def as_dict(self) -> dict:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in self.__dict__.items()}


class Refiner:
    """Refines the steps of one plan in one scene (state carried in GeoStates)."""

    def __init__(self, scene: Scene, oracle: DrakeOracle, seed: int, deadline: float, simplify: bool,
                 cache: RefinementCache | None):
        self.scene, self.oracle, self.seed, self.deadline, self.simplify = scene, oracle, seed, deadline, simplify
        self.cache = cache
        self.fast = _fast_sync(scene)
        self.val = _val_sync(scene)
        self.world = build_world(scene)
        self.ctx = self.world.new_context()
        self.bounds = _bounds(scene)
        self.stats = RefineStats()
        self._n = 0
        self._base_queries: dict[str, int] = {}
        self._roadmaps: dict[str, BaseRoadmap] = {}
        self._tips: dict = {}
        self._solutions: dict = {}

    # ---- helpers ------------------------------------------------------------------
    def _seed(self) -> int:
        self._n += 1
        return (self.seed * 7919 + self._n) % (2**31 - 2)

    def _limit(self) -> float:
        left = self.deadline - time.perf_counter()
        if left <= 0.01:
            raise _Fail("no time left within the refinement time limit", ("timeout",))
        return min(PER_MOTION_LIMIT, left)

    def _valid(self, geo: GeoState, grasp: Grasp | None, ignored: Sequence[str] = ()) -> Callable:
        self.fast.sync(geo, grasp, ignored)
        fc, z = self.fast.fc, geo.level_z
        return lambda q: fc.free(q, z)

    def _tool_pose(self, q9, z: float) -> RigidTransform:
        self.world.set_robot(q9, z, self.ctx)
        return self.world.tool_pose(self.ctx)

    def _gripper_pose(self, q9, z: float) -> RigidTransform:
        self.world.set_robot(q9, z, self.ctx)
        return self.world.gripper_pose(self.ctx)

    def _segment(self, kind: str, path: Path, geo: GeoState, grasp: Grasp | None, ignored=(), method="") -> Segment:
        times = path.timestamps(*SPEEDS)
        return Segment(kind, path, float(times[-1]), geo.level_z, grasp, tuple(sorted(set(geo.ignored) | set(ignored))),
                       method, tuple(float(t) for t in times))

    def _plan_stats(self, st: PlanStats, t0: float) -> None:
        self.stats.motions += 1
        self.stats.motion_s += time.perf_counter() - t0

    # ---- motions ------------------------------------------------------------------
    def arm_to(self, geo: GeoState, arm_goal: Sequence[float], kind: str = "arm", ignored=()) -> tuple[list, GeoState]:
        """Arm motion with the base fixed (straight, RRTConnect), whole body as the fallback."""
        goal = np.asarray(arm_goal, dtype=float)
        if np.max(np.abs(geo.arm - goal)) < 1e-9:
            return [], geo
        valid = self._valid(geo, geo.grasp, ignored)
        t0, st = time.perf_counter(), PlanStats("arm")
        path = plan_arm(geo.base, geo.arm, goal, valid, seed=self._seed(), time_limit=self._limit(),
                        simplify_path=self.simplify, stats=st, wrap_goal=False)
        method = st.method
        if path is None and "invalid" in st.reason:
            # the inflated copy rejects a start or goal that the real geometry allows (close
            # to a shelf board): plan this arm motion on the real geometry, densely re-checked
            path, method = self._arm_real(geo, goal, ignored)
        if path is None:
            st = PlanStats("whole_body")
            path = plan_whole_body(geo.q, np.r_[geo.base, goal], valid, self.bounds, seed=self._seed(),
                                   time_limit=self._limit(), simplify_path=self.simplify, stats=st)
            method, kind = "whole_body:" + st.method, "whole_body"
        self._plan_stats(st, t0)
        if path is None:
            raise _Fail(f"no arm path within the time limit ({st.reason})", ("no_arm_path",))
        return [self._segment(kind, path, geo, geo.grasp, ignored, method)], geo.with_q(path.goal)

    def _arm_real(self, geo: GeoState, goal: np.ndarray, ignored=()) -> tuple[Path | None, str]:
        """An arm path planned against the real (uninflated) geometry, kept only if it passes at 1 cm."""
        val, z = self.val, geo.level_z
        val.sync(geo, geo.grasp, ignored)
        st = PlanStats("arm")
        t0 = time.perf_counter()
        path = plan_arm(geo.base, geo.arm, goal, lambda q: val.free(q, z), seed=self._seed(),
                        time_limit=self._limit(), simplify_path=self.simplify, stats=st, wrap_goal=False)
        self._plan_stats(st, t0)
        if path is None or val.first_collision(path, z) is not None:
            return None, ""
        return path, "real:" + st.method

    def drive(self, geo: GeoState, base: Sequence[float], place: str, ignored=()) -> tuple[list, GeoState]:
        """Base motion with the arm as it is (tucked first when the hand is empty)."""
        segs = []
        if geo.grasp is None and np.max(np.abs(geo.arm - rm.Q_TUCKED)) > 1e-9:
            s, geo = self.arm_to(geo, rm.Q_TUCKED)
            segs += s
        b = np.asarray(base, dtype=float)
        if not self.bounds.contains_base(b):
            # an IK base outside the room (behind a wall): a clean failure the search can replan around
            raise _Fail(f"the base pose ({b[0]:.2f}, {b[1]:.2f}) by {place} lies outside the room "
                        f"x={self.bounds.x}, y={self.bounds.y}", ("no_base_pose", place))
        if np.hypot(*(geo.base[:2] - b[:2])) < 1e-4 and abs(math.remainder(geo.base[2] - b[2], 2 * math.pi)) < 1e-4:
            return segs, geo
        valid = self._valid(geo, geo.grasp, ignored)
        key = geo.env_key() + repr(tuple(np.round(geo.arm, 6))) + repr(tuple(ignored))
        t0, st = time.perf_counter(), PlanStats("base")
        n = self._base_queries[key] = self._base_queries.get(key, 0) + 1
        rmap = self._roadmaps.get(key)
        if rmap is None and n >= ROADMAP_AFTER and geo.grasp is None:
            rmap = self._roadmaps[key] = BaseRoadmap(valid, self.bounds, arm=geo.arm, seed=self.seed,
                                                     grow_time_limit=self._limit())
            self.stats.roadmaps += 1
        if rmap is not None:
            rmap.is_valid = valid
            path = rmap.query(geo.q, b, time_limit=self._limit(), seed=self._seed(),
                              simplify_path=self.simplify, stats=st)
        else:
            path = plan_base(geo.q, b, valid, self.bounds, arm=geo.arm, seed=self._seed(), time_limit=self._limit(),
                             simplify_path=self.simplify, stats=st)
        self._plan_stats(st, t0)
        if path is None:
            raise _Fail(f"no base path to {place} within the time limit ({st.reason})", ("no_path", place))
        return segs + [self._segment("base", path, geo, geo.grasp, ignored, st.method)], geo.with_q(path.goal)

    def straight(self, geo: GeoState, q_goal, kind: str, grasp: Grasp | None, ignored,
                 contact: float = 0.0) -> tuple[list, GeoState]:
        """A straight approach / retreat, checked on the real geometry (it passes close to things);
        `contact`: the fraction at its start where a lifted object still touches its support."""
        q_goal = np.asarray(q_goal, dtype=float)
        self.val.sync(geo, grasp, ignored)
        qa = geo.q + contact * (q_goal - geo.q)
        if not self.val.edge_free(qa, q_goal, geo.level_z):
            raise _Fail(f"the {kind} motion collides", (f"no_{kind}",))
        seg = self._segment(kind, Path(np.array([geo.q, q_goal])), geo, grasp, ignored, "straight")
        return [dataclasses.replace(seg, contact=contact)], geo.with_q(q_goal)

    def offset_config(self, sym: State, q9, z: float, offset: Sequence[float], ignore: Sequence[str]) -> np.ndarray | None:
        """Arm IK (base fixed) for the tool frame at q9 moved by `offset` (world), same orientation."""
        t0 = time.perf_counter()
        X = self._tool_pose(q9, z)
        p = X.translation() + np.asarray(offset, dtype=float)
        R = X.rotation().matrix()
        tol = 0.01
        target = ToolTarget("offset", tuple(p - tol), tuple(p + tol),
                            (((0.0, 0.0, 1.0), tuple(R[:, 2]), 0.0, 0.05), ((0.0, 1.0, 0.0), tuple(R[:, 1]), 0.0, 0.05)))
        world, ik = self.oracle.ik_world(sym)
        ik.ignore([g for n in ignore if n in world.geometry_ids for g in world.geometry_ids[n]])
        try:
            sol = ik.solve_fixed_base(target, tuple(q9[:3]), z, seeds=[np.asarray(q9[3:], dtype=float)])
        finally:
            ik.ignore(())
        self.stats.ik_s += time.perf_counter() - t0
        if sol is None:
            return None
        arm = np.array(sol.arm_q)
        # the IK wraps to +-pi: take the equivalent nearest the solution it was seeded with
        arm = np.asarray(q9[3:]) + np.remainder(arm - np.asarray(q9[3:]) + math.pi, 2 * math.pi) - math.pi
        return np.r_[q9[:3], arm]

    def travel_arm(self, geo: GeoState, sym: State | None = None) -> tuple[list, GeoState]:
        """Back to the travel posture: tucked if the robot and what it holds fit, else stay."""
        goal = np.r_[geo.base, rm.Q_TUCKED]
        if self._valid(geo, geo.grasp)(goal):
            try:
                return self.arm_to(geo, rm.Q_TUCKED)
            except _Fail:
                pass
        if sym is not None and geo.grasp is not None and not self._valid(geo, geo.grasp)(geo.q):
            # a wide held object (paper, tray) just above its support: raise it clear of the
            # planner's inflated furniture before the base drives
            st = sym
            for dz in (0.12, 0.25):
                q = self.offset_config(st, geo.q, geo.level_z, (0.0, 0.0, dz), geo.grasp.names)
                if q is not None and self._valid(geo, geo.grasp)(q):
                    try:
                        return self.arm_to(geo, q[3:])
                    except _Fail:
                        continue
        return [], geo

    # ---- oracle ---------------------------------------------------------------------
    def solution(self, step: Step, sym: State, geo: GeoState) -> ReachAnswer:
        """The oracle's concrete answer (IK solution) for a manipulation step in state `sym`."""
        t0 = time.perf_counter()
        st = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        a, name = step.args, step.action
        level = sym.robot_on()
        fam = family(name)
        if fam == "pick":
            ans = self.oracle.grasp(st, a[0], level, None)
            why = (f"IK found no grasp for {a[0]} from level {level}", ("cannot_grasp", a[0], level))
        elif name in PLACES:
            rel, support = PLACES[name], (a[1])
            ans = self.oracle.place(st, a[0], rel, support, level)
            why = (f"IK found no place pose for {a[0]} {rel} {support} from level {level}",
                   ("cannot_place", a[0], rel, support, level))
        elif name in WALL_PLACES:
            ans = self.oracle.place(st, a[0], ON, a[1], level)
            why = (f"IK cannot put {a[0]} on {a[1]} from level {level}", ("cannot_place", a[0], ON, a[1], level))
        elif name in FUELS:
            ans = self.oracle.press(st, a[0], level, None)
            why = (f"IK cannot reach {a[0]} to fuel it from level {level}", ("cannot_press", a[0], level))
        elif name == "drop":
            ans = self._drop_answer(st, a[0], a[1], level)
            why = (f"no free spot by {a[1]} to put {a[0]} down", ("cannot_drop", a[0], a[1]))
        elif fam == "press":
            tool = a[2] if len(a) > 2 else None
            ans = self.oracle.press(st, a[0], level, tool)
            why = (f"IK cannot reach {a[0]} from level {level}" + (f" with {tool}" if tool else ""),
                   ("cannot_press", a[0], level, tool or "hand"))
        elif fam == "operate":
            obj, tool = a[0], (a[1] if name not in ("weld", "paint", "pull_with") else a[3])
            ans = self.oracle.grasp(st, obj, level, tool)
            why = (f"IK cannot reach {obj} with {tool} from level {level}", ("cannot_reach", obj, level, tool))
        else:
            raise _Fail(f"no manipulation refiner for {name}", ("unrefinable", name))
        self.stats.oracle_s += time.perf_counter() - t0
        if not ans.ok or ans.solution is None:
            raise _Fail(*why)
        return ans

    @staticmethod
    def _blocked(step: Step, sym: State) -> tuple[str, ...]:
        """The fact a manipulation's IK failure blocks (as `solution` names it)."""
        a, name, level = step.args, step.action, sym.robot_on()
        fam = family(name)
        if fam == "pick":
            return ("cannot_grasp", a[0], level)
        if name in PLACES:
            return ("cannot_place", a[0], PLACES[name], a[1], level)
        if name in WALL_PLACES:
            return ("cannot_place", a[0], ON, a[1], level)
        if name == "drop":
            return ("cannot_drop", a[0], a[1])
        if fam == "press" or name in FUELS:
            return ("cannot_press", a[0], level, a[2] if len(a) > 2 and fam == "press" else "hand")
        tool = a[1] if name not in ("weld", "paint", "pull_with") else a[3]
        return ("cannot_reach", a[0], level, tool)

    def _held_in_tool(self, g: Grasp) -> np.ndarray:
        """The held object's pose in the tool frame (4x4)."""
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        return (X_GT.inverse() @ RigidTransform(np.reshape(g.X_GO, (4, 4)))).GetAsMatrix4()

    def _tip_ik(self, sym: State, geo: GeoState, obj: str):
        """Whole-body IK putting the far end of the held tool just above `obj` (base ring, seeded)."""
        key = (geo.env_key(), obj, sym.robot_on())
        if key not in self._tips:
            self._tips[key] = self._solve_tip(sym, geo, obj)
        return self._tips[key]

    def _solve_tip(self, sym: State, geo: GeoState, obj: str):
        from drake_scenes import grasps as gr
        from drake_scenes.ik import Attachment
        t0 = time.perf_counter()
        g = geo.grasp
        cat = self.scene.catalogue
        st = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        world, ik = self.oracle.ik_world(st)
        X_TO = self._held_in_tool(g)
        size = cat[g.name].size
        tip, axis = gr.held_tip(size, X_TO)
        pose = geo.poses.get(obj) or st.poses[obj]
        targets = gr.tool_tip_targets(cat[obj], pose, tip, axis, clearance=0.035, max_tilt=0.35)
        lvl = self.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + g.names + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        # the held tool collides in IK too (as a box in the gripper)
        box = RigidTransform(X_TO) @ RigidTransform([0.0, 0.0, 0.5 * size[2]])
        ik.attach([Attachment("box", tuple(float(v) for v in size), box)])
        valid = self._valid(geo, g, (obj,))
        rng = np.random.default_rng(self.seed)
        found = None
        try:
            reach = float(np.linalg.norm(tip))
            radii = tuple(r + 0.6 * reach for r in (0.45, 0.6, 0.75))
            bases = ik.base_ring(targets[0].centre[:2], lvl.z, rng, count=12, radii=radii,
                                 allowed=self.oracle.base_region(lvl))
            for base in bases:
                if time.perf_counter() > self.deadline:
                    break
                sol = ik.reach(targets, lvl.z, seed=self.seed, ignore=ignore, bases=[base])
                if sol is not None and valid(np.r_[sol.base, sol.arm_q]):
                    found = sol
                    break
        finally:
            ik.detach()
        self.stats.ik_s += time.perf_counter() - t0
        return found

    def _place_ik(self, sym: State, geo: GeoState, spot: Pose):
        """Whole-body IK putting the held object at `spot` (yaw or yaw + pi), released just above it."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        g = geo.grasp
        st = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        world, ik = self.oracle.ik_world(st)
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        X_OG = RigidTransform(np.reshape(g.X_GO, (4, 4))).inverse()
        targets = []
        for turn in (0.0, math.pi):
            X_WO = pose_to_transform(Pose(spot.x, spot.y, spot.z + gr.PLACE_LIFT, spot.yaw + turn))
            X_WT = X_WO @ X_OG @ X_GT
            p, R = X_WT.translation(), X_WT.rotation().matrix()
            targets.append(ToolTarget(f"place_held{'_turned' if turn else ''}", tuple(p - 0.004), tuple(p + 0.004),
                                      (((0.0, 0.0, 1.0), tuple(R[:, 2]), 0.0, 0.02),
                                       ((0.0, 1.0, 0.0), tuple(R[:, 1]), 0.0, 0.02))))
        ignore = [gid for n in g.names if n in world.geometry_ids for gid in world.geometry_ids[n]]
        lvl = self.oracle.level(st, sym.robot_on())
        valid = self._valid(geo, None)   # the robot alone: the object is 1.5 cm above its support
        centre = np.mean([t.centre for t in targets], axis=0)
        rng = np.random.default_rng(self.seed)
        found = fallback = None
        # IK checks the real geometry, planning the inflated one: take a base whose solution fits
        # both; more bases on wider rings than the oracle tries, and as the last resort a solution
        # that only the real geometry accepts (its arm motion is then planned on the real geometry)
        for base in ik.base_ring(centre[:2], lvl.z, rng, count=20, allowed=self.oracle.base_region(lvl),
                                 radii=(0.45, 0.55, 0.65, 0.75, 0.85)):
            if time.perf_counter() > self.deadline:
                break
            sol = ik.reach(targets, lvl.z, seed=self.seed, ignore=ignore, bases=[base])
            if sol is None:
                continue
            drivable = self._valid(geo, g)(np.r_[sol.base, geo.arm])
            if not drivable:
                continue
            # IK ignores the held object: it must not pass through the robot (a wide box by the chassis)
            if self._held_hits_robot(geo, g, np.r_[sol.base, sol.arm_q], lvl.z):
                continue
            if self._valid(geo, None)(np.r_[sol.base, sol.arm_q]):
                found = sol
                break
            if fallback is None:
                fallback = sol
        self.stats.ik_s += time.perf_counter() - t0
        return found or fallback

    def _held_hits_robot(self, geo: GeoState, g: Grasp, q9: np.ndarray, z: float) -> bool:
        """Whether an object held with `g` overlaps the robot's own links at q9 (planner's world)."""
        self.fast.sync(geo, g)
        names = tuple(n + "/" for n in g.names)
        for a, b in self.fast.fc.colliding_pairs(q9, z):
            if (a.startswith(names) and b.startswith("mobile_ur5::")) or (
                    b.startswith(names) and a.startswith("mobile_ur5::")):
                return True
        return False

    def _fits(self, geo: GeoState, sol, touch: Sequence[str]) -> bool:
        """Whether the planner's inflated world admits driving to `sol`'s base (the reach itself ends
        in a straight approach checked on the real geometry: fingers near a table top are fine);
        `touch`: names the drive may ignore (callers pass none: drive() ignores nothing)."""
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        return bool(self._valid(geo, geo.grasp, touch)(np.r_[sol.base, arm]))

    def _refit(self, step: Step, sym: State, geo: GeoState):
        """Whole-body IK for a pick / press on more bases, keeping one the inflated world admits."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        cat, obj = self.scene.catalogue, step.args[0]
        st = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        pose = st.poses[obj]
        if family(step.action) == "pick":
            targets = gr.grasp_targets(cat[obj], pose)
        elif len(step.args) < 3:
            targets = gr.press_targets(cat[obj], pose, gr.room_centre(cat))
        else:
            return None
        world, ik = self.oracle.ik_world(st)
        lvl = self.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + tuple(st.carried_with(obj)) + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        rng = np.random.default_rng(self.seed + 1)
        found = None
        centre = np.mean([t.centre for t in targets], axis=0)
        for base in ik.base_ring(centre[:2], lvl.z, rng, count=20, allowed=self.oracle.base_region(lvl),
                                 radii=(0.45, 0.55, 0.65, 0.75, 0.85)):
            if time.perf_counter() > self.deadline:
                break
            sol = ik.reach(targets, lvl.z, seed=self.seed, ignore=ignore, bases=[base])
            if sol is not None and self._fits(geo, sol, ()):
                found = sol
                break
        self.stats.ik_s += time.perf_counter() - t0
        return found

    def _drop_answer(self, st: State, obj: str, near: str, level: str) -> ReachAnswer:
        """A floor spot beside `near` that IK reaches (the oracle's floor placement, spot given)."""
        from drake_scenes import grasps as gr
        cat = self.scene.catalogue
        lvl = self.oracle.level(st, level)
        world, ik = self.oracle.ik_world(st)
        np_ = st.poses[near] if near in st.poses else None
        o = cat[obj]
        rng = np.random.default_rng(self.seed)
        ignore = [g for n in (obj,) + tuple(st.carried_with(obj)) + lvl.ignore if n in world.geometry_ids
                  for g in world.geometry_ids[n]]
        base_z = st.poses["upper_floor"].z + cat["upper_floor"].size[2] if (
            level != "floor" and "upper_floor" in st.poses and level == "upper_floor") else 0.0
        if np_ is None:
            return ReachAnswer(False)
        ext = 0.5 * max(cat[near].size[0], cat[near].size[1]) + 0.5 * max(o.size[0], o.size[1]) + 0.15
        region = self.oracle.base_region(lvl)
        allowed = lambda x, y: region(x, y) and self.bounds.contains_base((x, y))
        for k in range(8):
            a = rng.uniform(0, 2 * math.pi)
            spot = Pose(np_.x + ext * math.cos(a), np_.y + ext * math.sin(a), base_z, np_.yaw)
            if not allowed(spot.x, spot.y):
                continue   # a spot behind the wall
            sol = ik.reach(gr.place_targets(o, spot), lvl.z, seed=self.seed + k, ignore=ignore, max_bases=3,
                           allowed=allowed)
            if sol is not None:   # a reachable spot; the held pose is solved by _place_ik
                return ReachAnswer(True, sol, spot)
        return ReachAnswer(False)

    # ---- the families -----------------------------------------------------------------
    def manip_solution(self, step: Step, sym: State, geo: GeoState,
                       answer: ReachAnswer | None = None) -> tuple[ReachAnswer, object]:
        """The oracle's answer and the IK solution a manipulation really starts from in `geo`
        (placed as actually held, refitted where the inflated world rejects the oracle's base);
        memoised so that the move before it drives to the very same base."""
        key = None
        if answer is None:
            arm = tuple(np.round(geo.arm, 4)) if geo.grasp is not None else ()
            key = (step.action, step.args, geo.env_key(), arm, sym.robot_on())
            hit = self._solutions.get(key)
            if hit is not None:
                return hit
        fam, name, a = family(step.action), step.action, step.args
        tip = fam == "operate" and geo.grasp is not None and name != "pull_with"
        if tip:
            # a held tool works with its far end (the mop's head on the spill), as it is really held
            sol = self._tip_ik(sym, geo, a[0])
            if sol is None:
                tool = geo.grasp.name
                raise _Fail(f"IK cannot bring the tip of the held {tool} to {a[0]} from level {sym.robot_on()}",
                            ("cannot_reach", a[0], sym.robot_on(), tool))
            ans = ReachAnswer(True, sol)
        else:
            ans = answer if answer is not None else self.solution(step, sym, geo)
        sol = ans.solution
        if fam == "place" and ans.place_pose is not None and geo.grasp is not None:
            # the oracle's IK may grasp differently: put the object down as it is actually held
            sol = self._place_ik(sym, geo, ans.place_pose)
            if sol is None:
                raise _Fail(f"IK cannot set {a[0]} down at its spot as it is held",
                            ("cannot_place", a[0], PLACES.get(name, ON), a[1], sym.robot_on()))
        if fam in ("pick", "press") and not tip and not self._fits(geo, sol, ()):
            # the oracle's base is fine on the real geometry but not on the planner's inflated copy
            sol = self._refit(step, sym, geo) or sol
        out = (ans, sol)
        if key is not None:
            self._solutions[key] = out
        return out

    def manipulate(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState,
                   answer: ReachAnswer | None = None) -> tuple[list, GeoState]:
        fam, name, a = family(step.action), step.action, step.args
        tip = fam == "operate" and geo.grasp is not None and name != "pull_with"
        ans, sol = self.manip_solution(step, sym, geo, answer)
        if abs(sol.level_z - geo.level_z) > 1e-6:
            raise _Fail(f"the IK solution stands at z={sol.level_z:.2f}, the robot at z={geo.level_z:.2f}",
                        ("level_mismatch", sym.robot_on()))
        q_sol = np.r_[sol.base, sol.arm_q]
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        if not tip and not self._fits(geo, sol, ()):
            raise _Fail(f"the base pose IK found for {name}({', '.join(a)}) collides as the robot drives there "
                        "(arm in its travel posture)", self._blocked(step, sym))
        segs, geo = self.drive(geo, q_sol[:3], step.args[0])
        obj = a[0]
        touch: tuple[str, ...] = (obj,)
        held = geo.grasp
        if held is not None and fam in ("press", "operate"):
            touch = touch + held.names
        X = self._tool_pose(q_sol, geo.level_z)
        back = -APPROACH * X.rotation().matrix()[:, 2]
        up = np.array([0.0, 0.0, LIFT])
        st_ik = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        pre = real_pre = None
        for frac in (1.0, 0.5, 0.25):   # a shorter back-off when the full one finds no IK
            off = frac * (up if fam == "place" or tip else back)
            cand = self.offset_config(st_ik, q_sol, geo.level_z, off, touch + (held.names if held else ()))
            if cand is None:
                continue
            if self._valid(geo, geo.grasp)(cand):
                pre = cand
                break
            if real_pre is None:
                self.val.sync(geo, geo.grasp)
                if self.val.free(cand, geo.level_z):
                    real_pre = cand   # only the real geometry admits it (a held box just above the floor)
        if pre is None:
            # else no separate approach: the arm motion itself ends at the solution; arm_to plans
            # a motion to a pose only the real geometry admits on the real geometry
            pre = real_pre if real_pre is not None else q_sol
        s, geo = self.arm_to(geo, pre[3:])
        segs += s
        if np.max(np.abs(pre - q_sol)) > 1e-9:
            s, geo = self.straight(geo, q_sol, "approach", geo.grasp, touch)
            segs += s
        if fam == "pick":
            grasp = self._grasp(geo, obj, sym)
            lift = self.offset_config(st_ik, q_sol, geo.level_z, up, grasp.names + touch)
            if lift is None:
                lift = self.offset_config(st_ik, q_sol, geo.level_z, 0.5 * up, grasp.names + touch)
            if lift is None:
                raise _Fail(f"IK found no lift pose for {obj}", ("no_retreat", obj))
            geo = geo.picked(grasp)
            s, geo = self.straight(geo, lift, "retreat", grasp, grasp.names, contact=LIFT_CONTACT)
            segs += s
        elif fam == "place":
            g = geo.grasp
            if g is None:
                raise _Fail(f"{step} needs {obj} in the hand", ("not_holding", obj))
            X_WO = self._gripper_pose(geo.q, geo.level_z) @ RigidTransform(np.reshape(g.X_GO, (4, 4)))
            rest = self._rest_poses(g, X_WO, ans.place_pose, consumed=name in FUELS)
            geo = geo.released(rest)
            back_q = self.offset_config(st_ik, q_sol, geo.level_z, back, g.names)
            if back_q is None:
                back_q = self.offset_config(st_ik, q_sol, geo.level_z, up, g.names)
            if back_q is None:
                raise _Fail(f"IK found no retreat pose after {step}", ("no_retreat", obj))
            s, geo = self.straight(geo, back_q, "retreat", None, g.names)
            segs += s
        else:
            s, geo = self.straight(geo, pre, "retreat", geo.grasp, touch)
            segs += s
            if fam == "operate":
                segs.append(self._hold(geo, OPERATE_SECONDS))
        s, geo = self.travel_arm(geo, st_ik)
        return segs + s, geo

    def push(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """Push `o` next to `y`: the gripper takes `o` by its rim, the base drives with it held
        (it collides on the way) and sets it down on the floor beside `y`."""
        o, y, f = step.args
        segs, geo = self.manipulate(i, Step("pick_up", (o, f), 0.0), sym, sym_after, geo)
        st = sym.replace(poses={**dict(sym.poses), **dict(geo.poses)})
        ans = self._drop_answer(st, o, y, f)
        if not ans.ok:
            raise _Fail(f"no free floor spot by {y} to push {o} to", ("cannot_drop", o, y))
        s, geo = self.manipulate(i, Step("drop", (o, y, f), 0.0), sym, sym_after, geo,
                                 answer=ReachAnswer(True, ans.solution, ans.place_pose))
        return segs + s, geo

    def _hold(self, geo: GeoState, seconds: float) -> Segment:
        return Segment("hold", Path(np.array([geo.q, geo.q])), float(seconds), geo.level_z, geo.grasp, geo.ignored,
                       "", (0.0, float(seconds)))

    def _grasp(self, geo: GeoState, obj: str, sym: State) -> Grasp:
        X_WG = self._gripper_pose(geo.q, geo.level_z)
        X_WO = pose_to_transform(geo.poses[obj])
        riders = [r for r in sym.carried_with(obj) if r in geo.poses]
        X_OW = X_WO.inverse()
        return Grasp(obj, to_matrix((X_WG.inverse() @ X_WO).GetAsMatrix4()),
                     tuple((r, to_matrix((X_OW @ pose_to_transform(geo.poses[r])).GetAsMatrix4())) for r in riders))

    def _rest_poses(self, g: Grasp, X_WO: RigidTransform, place_pose: Pose | None, consumed: bool) -> dict:
        """Where the released objects settle: upright at the oracle's spot (or under the gripper)."""
        if consumed:
            return {n: Pose(PARK.x, PARK.y, PARK.z - 2.0 * k, 0.0) for k, n in enumerate(g.names)}
        p = _pose_of(X_WO)
        rest = place_pose if place_pose is not None else p
        X_new = pose_to_transform(rest)
        out = {g.name: rest}
        for r, m in g.riders:
            out[r] = _pose_of(X_new @ RigidTransform(np.reshape(m, (4, 4))))
        return out

    def door(self, step: Step, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        x = step.args[0]
        value = step.action == "open"
        if (x, "open") not in geo.joints:
            raise _Fail(f"{x} has no door to {step.action}", ("unrefinable", step.action, x))
        new = geo.with_joint(x, "open", value)
        if not self._valid(new, new.grasp)(new.q):
            raise _Fail(f"the door of {x} hits the robot when it swings", ("door_blocked", x))
        return [self._hold(new, DOOR_SECONDS)], new

    def level(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        name = step.action
        new_level = sym_after.robot_on()
        lvl = self.oracle.level(sym_after.replace(poses={**dict(sym_after.poses), **dict(geo.poses)}), new_level)
        cat = self.scene.catalogue
        carrier = [n for n in (new_level, sym.robot_on()) if n in cat and (cat[n].has("climbable") or cat[n].has("liftable"))]
        ramp = [a for a in step.args if a in cat and cat[a].has("ramp")]
        ignored = tuple(dict.fromkeys(carrier + ramp))
        segs = []
        if name.startswith("board"):
            lift = step.args[0]
            p = geo.poses.get(lift) or self.scene.poses[lift]
            s, geo = self.drive(geo, (p.x, p.y, geo.base[2]), lift, ignored=ignored)
            segs += s
        if name.startswith("lift_"):
            geo = geo.with_joint(step.args[0], "up", name == "lift_up")
        stand = tuple(n for n in ignored if n == new_level or n in ramp) if not name.startswith("lift_") else ignored
        new = geo.with_level(new_level, lvl.z, stand)
        if not self._valid(new, new.grasp, ignored)(new.q):
            raise _Fail(f"the robot does not fit at level {new_level} (z={lvl.z:.2f})", ("cannot_stand", new_level))
        dz = abs(lvl.z - geo.level_z)
        seg = Segment("lift" if "lift" in name else "climb", Path(np.array([new.q, new.q])), dz / CLIMB_SPEED,
                      new.level_z, new.grasp, tuple(sorted(set(ignored))), "", (0.0, dz / CLIMB_SPEED))
        segs.append(seg)
        geo = new
        if name.startswith("leave"):
            s, geo = self.drive(geo, self._free_base(geo, step.args[0], ignored), step.args[0], ignored=ignored)
            segs += s
            geo = geo.with_level(new_level, lvl.z, ())
        return segs, geo

    def _free_base(self, geo: GeoState, place: str, ignored=(), also=()) -> tuple[float, float, float]:
        """A collision-free base pose facing `place`, on a ring around it (seeded order)."""
        cat = self.scene.catalogue
        p = geo.poses.get(place) or self.scene.poses.get(place)
        if p is None:
            raise _Fail(f"{place} has no pose to drive to", ("no_path", place))
        o = cat[place]
        half = 0.5 * math.hypot(o.size[0], o.size[1]) if o.shape != "switch" else 0.0
        rng = np.random.default_rng(self.seed)
        valid = self._valid(geo, geo.grasp, ignored)
        checks = [valid]
        for g2 in also:
            checks.append(self._valid(g2, g2.grasp, ignored))
            self.fast.sync(geo, geo.grasp, ignored)
        # the posture the base drives in: drive() tucks an empty hand first
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        start = rng.uniform(0, 2 * math.pi)
        for r in (0.75, 0.95, 1.2, 1.5):
            angles = [start + 2 * math.pi * ((k * 7) % 16) / 16 for k in range(16)]
            # the side facing the robot first: a pose beyond a closed door or a wall is seldom reachable
            angles.sort(key=lambda a: -math.cos(a - math.atan2(geo.base[1] - p.y, geo.base[0] - p.x)) // 0.5)
            for a in angles:
                x, y = p.x + (half * 0.7 + r) * math.cos(a), p.y + (half * 0.7 + r) * math.sin(a)
                yaw = a + math.pi
                q = np.r_[x, y, yaw, arm]
                if not (self.bounds.contains_base(q)):
                    continue
                ok = True
                for g2 in (geo,) + tuple(also):
                    self.fast.sync(g2, g2.grasp, ignored)
                    if not self.fast.fc.free(q, g2.level_z):
                        ok = False
                        break
                if ok:
                    return (x, y, yaw)
        raise _Fail(f"no collision-free base pose near {place}", ("no_base_pose", place))

    def move(self, i: int, steps: Sequence[Step], syms: Sequence[State], geo: GeoState) -> tuple[list, GeoState]:
        """Drive to the base of the next manipulation here, else to a free pose near the place."""
        step = steps[i]
        place = step.args[0]
        target = None
        doors = []
        for j in range(i + 1, len(steps)):
            fam = family(steps[j].action)
            if fam in ("pick", "place", "press", "operate", "push"):
                nxt = Step("pick_up", (steps[j].args[0], steps[j].args[2]), 0.0) if fam == "push" else steps[j]
                target = self._lookahead_base(nxt, syms[j], geo, doors)
                break
            if fam == "door":
                doors.append(steps[j].args[0])
                continue
            if steps[j].action == "climb_up":
                continue
            break
        if target is None:
            also = tuple(geo.with_joint(d, "open", not geo.joints.get((d, "open"), False)) for d in doors
                         if (d, "open") in geo.joints)
            target = np.array(self._free_base(geo, place, also=also))
        return self.drive(geo, target, place)

    def _lookahead_base(self, step: Step, sym: State, geo: GeoState, doors: Sequence[str]) -> np.ndarray | None:
        """The base the next manipulation starts from (as `manipulate` will solve it, after the
        doors in between swing), or None when there is none the robot can drive to and stand at."""
        after = geo
        for d in doors:
            if (d, "open") in after.joints:
                after = after.with_joint(d, "open", not after.joints[(d, "open")])
        try:
            _, sol = self.manip_solution(step, sym, after)
        except _Fail:
            return None
        if sol is None or abs(sol.level_z - geo.level_z) > 1e-6:
            return None
        tip = family(step.action) == "operate" and geo.grasp is not None and step.action != "pull_with"
        # the robot must fit there with the doors as they are now and as they will be (a held
        # tool's tip solution is checked with its own posture by _solve_tip)
        if not tip and not all(self._fits(g, sol, ()) for g in ((geo,) if after is geo else (geo, after))):
            return None
        return np.array(sol.base)

    # ---- dispatch ------------------------------------------------------------------
    def refine_step(self, i: int, steps: Sequence[Step], syms: Sequence[State], geo: GeoState) -> tuple[list, GeoState]:
        step = steps[i]
        fam = family(step.action)
        if fam == "move":
            return self.move(i, steps, syms, geo)
        if fam in ("pick", "place", "press", "operate"):
            return self.manipulate(i, step, syms[i], syms[i + 1], geo)
        if fam == "door":
            return self.door(step, syms[i + 1], geo)
        if fam == "push":
            return self.push(i, step, syms[i], syms[i + 1], geo)
        if fam == "level":
            return self.level(step, syms[i], syms[i + 1], geo)
        raise _Fail(f"no motion refiner for action {step.action} yet", ("unrefinable", step.action))


# ------------------------------------------------------------------------------- entry point


def _lookahead(steps: Sequence[Step], i: int) -> tuple:
    """The following steps a refinement of step i may depend on (up to the next manipulation)."""
    if family(steps[i].action) != "move":
        return ()
    out = []
    for s in steps[i + 1:]:
        out.append((s.action, s.args))
        if family(s.action) not in ("door",) and s.action != "climb_up":
            break
    return tuple(out)


def refine_plan(scene: Scene, plan: Plan, goal: Goal | None = None, seed: int = 0, time_limit: float = 30.0,
                cache: RefinementCache | None = None, oracle: DrakeOracle | None = None,
                simplify: bool = True, validate: bool = True, start: GeoState | None = None
                ) -> RefinedPlan | RefinementFailure:
    """Refine every step of `plan` into motions; validated on the real geometry when `validate`.

    Deterministic for a seed. `simplify`: full path simplification (the final plan);
    False gives the cheap in-search shortening. A plan that fails validation is
    returned as a RefinementFailure, never as a RefinedPlan.
    """
    if not (time_limit > 0):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    t0 = time.perf_counter()
    oracle = oracle or DrakeOracle(scene)
    syms = symbolic_states(scene, plan)
    ref = Refiner(scene, oracle, seed, t0 + time_limit, simplify, cache)
    geo = start or initial_geo(scene)
    initial = geo
    done: list[RefinedStep] = []
    clock = 0.0
    for i, step in enumerate(plan.steps):
        key = (step.action, step.args, geo.key(), _lookahead(plan.steps, i), seed, simplify)
        hit = cache.get(key) if cache is not None else None
        if hit is not None:
            segs, after = hit
            ref.stats.cache_hits += 1
        else:
            try:
                segs, after = ref.refine_step(i, plan.steps, syms, geo)
            except _Fail as f:
                return RefinementFailure(i, step, f.reason, f.blocked, tuple(done))
            if cache is not None:
                cache.put(key, (tuple(segs), after))
        rs = RefinedStep(step, tuple(segs), after, clock)
        clock += rs.duration
        done.append(rs)
        geo = after
        ref.stats.steps += 1
    stats = ref.stats.as_dict()
    stats["refine_s"] = round(time.perf_counter() - t0, 4)
    out = RefinedPlan(plan, tuple(done), initial, seed, stats)
    if validate:
        rep = validate_plan(scene, out, goal, syms[1:])
        stats["validation_s"] = round(rep.seconds, 4)
        if not rep.ok:
            last = len(plan.steps) - 1
            return RefinementFailure(max(last, 0), plan.steps[last] if plan.steps else Step("none", (), 0.0),
                                     "validation failed: " + "; ".join(rep.failures[:5]), ("invalid_plan",), tuple(done))
    return out
