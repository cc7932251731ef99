"""The refiner's core: seeds, time limits, validity checks and the motions every family uses (arm, drive, straight, hold)."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.grasps import OFFSET_ANGLE, OFFSET_TOL, frame_target
from drake_scenes.reach import DrakeOracle
from drake_scenes.world import build_world
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState, Grasp
from planners.motion import BaseRoadmap, PlanStats, plan_arm, plan_base, plan_whole_body
from planners.motion_plan import Segment
from planners.paths import EdgeChecker, Path, shorten
from planners.refine.common import (
    PER_MOTION_LIMIT,
    ROADMAP_AFTER,
    SPEEDS,
    RefinementCache,
    RefineStats,
)
from planners.refine.worlds import fast_sync, room_bounds, val_sync
from planners.routes import RouteBook
from tamp.scenes import Scene
from tamp.state import State

DOCK_LINES = (0.6, 1.0)   # m of straight approach / departure tried when a base query fails (_docked)
DOCK_TRIES = 3            # at most this many extra RRTConnect queries, each at most DOCK_SECONDS
DOCK_SECONDS = 1.0
# The first RRTConnect run of a base query: 1 s solves nearly every base query of real plans that
# 2 s solves (bench/rrt_range.py logs); a miss tries the docked lines first, then one more run.
FIRST_BASE_SECONDS = 1.0
DOCK_STANDOFFS = (0.15, 0.3, 0.45)   # m straight behind a base only the real geometry admits (dock_real)
# m of the straight base move out of a start only the real geometry admits (_escape): a crate
# just lifted off a shelf board at arm's length clears the board's inflated front only 0.6-0.8 m out
ESCAPES = (0.1, 0.2, 0.3, 0.45, 0.6, 0.8)
ESCAPE_TURNS = (math.pi - 0.3, math.pi + 0.3, math.pi - 0.6, math.pi + 0.6)   # rad from the heading
ROUTE_TRIES = 3          # earlier routes tried when a base query fails (_via_route)
ROUTE_LEG_SECONDS = 0.5  # an RRTConnect run joining a route's end to the query's start or goal
ROUTE_SECONDS = 1.0      # all of one query's route tries (a goal in a pocket no route reaches)

# A held bottle or fruit hits the forearm in the tucked posture: these fold the arm a little
# less (the hand above the chassis, 0.95 m up), compact enough to drive through a doorway.
CARRY_TUCKS = (np.array([0.0, -2.6, 2.5, -3.0, math.pi / 2, 0.0]),
               np.array([0.0, -2.6, 2.5, -3.0, math.pi / 2, math.pi / 2]))


class RefinerBase:
    """Refines the steps of one plan in one scene (state carried in GeoStates)."""

    def __init__(self, scene: Scene, oracle: DrakeOracle, seed: int, deadline: float, simplify: bool,
                 cache: RefinementCache | None):
        self.scene, self.oracle, self.seed, self.deadline, self.simplify = scene, oracle, seed, deadline, simplify
        self.cache = cache
        self.fast = fast_sync(scene)
        self.real = fast_sync(scene, 0.0)   # boolean checks on the real geometry, 4-5x faster than `val`
        self.val = val_sync(scene)
        self.world = build_world(scene)
        self.ctx = self.world.new_context()
        self.bounds = room_bounds(scene)
        self.stats = RefineStats()
        self._n = 0
        self._base_queries: dict[str, int] = {}
        self._roadmaps: dict[str, BaseRoadmap] = {}
        self._tips: dict = {}
        self._solutions: dict = {}
        self._carry: dict = {}
        self._unreachable: dict = {}   # env key -> bases no base path reached (pockets between furniture)
        self.routes = cache.routes if cache is not None else RouteBook()
        self._spans: list[tuple[float, float]] = []   # timed spans already counted (_account)

    # ---- helpers ------------------------------------------------------------------
    def _seed(self) -> int:
        self._n += 1
        return (self.seed * 7919 + self._n) % (2**31 - 2)

    def _limit(self) -> float:
        left = self.deadline - time.perf_counter()
        if left <= 0.01:
            raise StepFailure("no time left within the refinement time limit", Blocked(Kind.TIMEOUT))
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

    def _account(self, kind: str, t0: float) -> None:
        """Add the time since `t0` to the statistic `kind` (ik_s, oracle_s, motion_s), less what
        calls within it already counted: a place's IK loop checks carry postures with IK of
        their own, an arm motion falls back to one on the real geometry (each second counted once)."""
        now = time.perf_counter()
        inner = sum(e - s for s, e in self._spans if s >= t0)
        self._spans = [sp for sp in self._spans if sp[0] < t0] + [(t0, now)]
        setattr(self.stats, kind, getattr(self.stats, kind) + max(0.0, now - t0 - inner))

    def _plan_stats(self, st: PlanStats, t0: float) -> None:
        self.stats.motions += 1
        self._account("motion_s", t0)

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
            raise StepFailure(f"no arm path within the time limit ({st.reason})", Blocked(Kind.NO_ARM_PATH))
        return [self._segment(kind, path, geo, geo.grasp, ignored, method)], geo.with_q(path.goal)

    def _arm_real(self, geo: GeoState, goal: np.ndarray, ignored=()) -> tuple[Path | None, str]:
        """An arm path planned against the real (uninflated) geometry, kept only if the validator's
        checker passes it at 1 cm."""
        z = geo.level_z
        self.real.sync(geo, geo.grasp, ignored)
        fc = self.real.fc
        st = PlanStats("arm")
        path = plan_arm(geo.base, geo.arm, goal, lambda q: fc.free(q, z), seed=self._seed(),
                        time_limit=self._limit(), simplify_path=self.simplify, stats=st, wrap_goal=False)
        self.stats.motions += 1     # (its time is in the calling arm_to's motion time)
        if path is not None:
            self.val.sync(geo, geo.grasp, ignored)
        if path is None or self.val.first_collision(path, z) is not None:
            return None, ""
        return path, "real:" + st.method

    def drive(self, geo: GeoState, base: Sequence[float], place: str, ignored=()) -> tuple[list, GeoState]:
        """Base motion with the arm as it is (tucked first when the hand is empty)."""
        segs = []
        if geo.grasp is None and np.max(np.abs(geo.arm - rm.Q_TUCKED)) > 1e-9:
            s, geo = self.arm_to(geo, rm.Q_TUCKED, ignored=ignored)
            segs += s
        b = np.asarray(base, dtype=float)
        if not self.bounds.contains_base(b):
            # an IK base outside the room (behind a wall): a clean failure the search can replan around
            raise StepFailure(f"the base pose ({b[0]:.2f}, {b[1]:.2f}) by {place} lies outside the room "
                        f"x={self.bounds.x}, y={self.bounds.y}", Blocked(Kind.NO_BASE_POSE, obj=place))
        if np.hypot(*(geo.base[:2] - b[:2])) < 1e-4 and abs(math.remainder(geo.base[2] - b[2], 2 * math.pi)) < 1e-4:
            return segs, geo
        valid = self._valid(geo, geo.grasp, ignored)
        if not valid(geo.q):
            # a start only the real geometry admits (just after a place by a wall): back out straight first
            s, geo = self._escape(geo, valid, ignored)
            segs += s
        reach = self.fast.fc.reach_radius(geo.q, geo.level_z)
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
            path = self._short_base_run(geo, b, valid, st, reach)
        if path is None and "found no path" in st.reason:
            path = self._via_route(geo, b, valid, reach)
            if path is not None:
                st.method = "route"
        if path is None and "found no path" in st.reason:
            path = self._docked(geo.q, b, valid, reach)
            if path is not None:
                st.method = "docked:RRTConnect"
            elif rmap is None:
                # a doorway is a narrow passage that one short run misses now and then
                st = PlanStats("base")
                path = self._short_base_run(geo, b, valid, st, reach)
        self._plan_stats(st, t0)
        if path is None:
            raise StepFailure(f"no base path to {place} within the time limit ({st.reason})", Blocked(Kind.NO_PATH, obj=place))
        if st.method != "straight":
            self.routes.record(path.waypoints, geo.level_z)
        return segs + [self._segment("base", path, geo, geo.grasp, ignored, st.method)], geo.with_q(path.goal)

    def _short_base_run(self, geo: GeoState, base: np.ndarray, valid: Callable, st: PlanStats,
                        reach: float | None = None) -> Path | None:
        """One RRTConnect base query of at most FIRST_BASE_SECONDS, with a fresh seed; `reach`: the
        robot's reach from its base's centre (edges stepped by how far they sweep it)."""
        return plan_base(geo.q, base, valid, self.bounds, arm=geo.arm, seed=self._seed(),
                         time_limit=min(FIRST_BASE_SECONDS, self._limit()), simplify_path=self.simplify, stats=st,
                         base_reach=reach)

    def _via_route(self, geo: GeoState, goal_base: np.ndarray, valid: Callable,
                   reach: float | None = None) -> Path | None:
        """A base path along a stretch of a route driven earlier (`RouteBook`), joined to the start
        and the goal by a straight line, else a short RRTConnect run; every edge checked for the
        robot as it is now (what it holds included). None when no stretch of ROUTE_TRIES routes fits."""
        ec = EdgeChecker(valid, 0.02, reach)
        arm = geo.arm
        start, goal = geo.q, np.r_[goal_base, arm]
        until = time.perf_counter() + ROUTE_SECONDS
        for k, seg in enumerate(self.routes.stretches(start, goal, geo.level_z)):
            if k >= ROUTE_TRIES or time.perf_counter() > until:
                break
            mid = np.hstack([seg, np.tile(arm, (len(seg), 1))])
            mid[:, 2] += 2 * math.pi * round((start[2] - mid[0, 2]) / (2 * math.pi))
            if not ec.state(mid[0]) or not all(ec.edge(a, z) for a, z in zip(mid, mid[1:])):
                continue
            end = goal.copy()   # the goal's heading nearest the stretch's end: the turn checked is the one driven
            end[2] = mid[-1, 2] + math.remainder(goal[2] - mid[-1, 2], 2 * math.pi)
            head = self._route_leg(start, mid[0], ec, valid, arm, reach, until)
            tail = None if head is None else self._route_leg(mid[-1], end, ec, valid, arm, reach, until)
            if tail is None:
                continue
            w = np.vstack([head[:-1], mid, tail[1:]])
            for i in range(1, len(w)):   # each edge the shortest turn, as it was checked
                w[i, 2] = w[i - 1, 2] + math.remainder(w[i, 2] - w[i - 1, 2], 2 * math.pi)
            return shorten(Path(w), ec, seed=self._seed())
        return None

    def _route_leg(self, a: np.ndarray, z: np.ndarray, ec: EdgeChecker, valid: Callable, arm: np.ndarray,
                   reach: float | None, until: float) -> np.ndarray | None:
        """Waypoints from a to z: the straight line, else one short RRTConnect run ending by `until`
        (None if neither)."""
        if ec.edge(a, z):
            return np.array([a, z])
        left = min(ROUTE_LEG_SECONDS, until - time.perf_counter(), self._limit())
        if left <= 0.01:
            return None
        p = plan_base(a, z[:3], valid, self.bounds, arm=arm, seed=self._seed(), time_limit=left, base_reach=reach)
        return None if p is None else p.waypoints

    def _docked(self, start: np.ndarray, goal_base: np.ndarray, valid: Callable,
                reach: float | None = None) -> Path | None:
        """A base path whose last (or first) stretch is straight along the goal's (start's) heading:
        a base pose in a narrow place (straddling a doorway, by the dumpster outside it) is left
        by reversing and reached by driving in head first, where one RRTConnect run of
        PER_MOTION_LIMIT seldom threads the gap. Tries the goal's approach line, then the start's."""
        ec = EdgeChecker(valid, 0.02, reach)
        goal = np.r_[goal_base, start[3:]]
        goal[2] = start[2] + math.remainder(goal[2] - start[2], 2 * math.pi)

        def line(q: np.ndarray, d: float) -> np.ndarray | None:
            """The pose `d` m behind q along its heading, if the straight line to it is free."""
            p = q.copy()
            p[:2] -= d * np.array([math.cos(q[2]), math.sin(q[2])])
            return p if self.bounds.contains_base(p) and ec.state(p) and ec.edge(q, p) else None

        tries = 0
        for d in DOCK_LINES:
            for end in ("goal", "start"):
                pivot = line(goal if end == "goal" else start, d)
                if pivot is None or tries >= DOCK_TRIES:
                    continue
                tries += 1
                a, z = (start, pivot) if end == "goal" else (pivot, goal)
                mid = plan_base(a, z[:3], valid, self.bounds, arm=start[3:], seed=self._seed(),
                                time_limit=min(DOCK_SECONDS, self._limit()), simplify_path=self.simplify,
                                base_reach=reach)
                if mid is None:
                    continue
                w = mid.waypoints.copy()
                if end == "goal":      # drive in head first along the goal's heading
                    last = goal.copy()
                    last[2] = w[-1, 2]
                    return Path(np.vstack([w, last[None, :]]))
                first = start.copy()   # reverse out along the start's heading, then on
                return Path(np.vstack([first[None, :], w]))
        return None

    def dock_real(self, geo: GeoState, base: Sequence[float], place: str, ignored=()) -> tuple[list, GeoState] | None:
        """Drive to a base only the real geometry admits (the chassis 1-2 cm from a table leg, under
        the planner's 2 cm inflation): on the inflated world to a standoff straight behind (else
        ahead of) it, then straight in, checked on the real geometry at 1 cm; None if no standoff works."""
        b = np.asarray(base, dtype=float)
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        goal = np.r_[b, arm]
        self.val.sync(geo, geo.grasp, ignored)
        if not self.val.free(goal, geo.level_z):
            return None
        valid = self._valid(geo, geo.grasp, ignored)
        head = np.array([math.cos(b[2]), math.sin(b[2])])
        for d in DOCK_STANDOFFS:
            for sign in (1.0, -1.0):
                off = goal.copy()
                off[:2] -= sign * d * head
                if not self.bounds.contains_base(off) or not valid(off):
                    continue
                self.val.sync(geo, geo.grasp, ignored)
                if not self.val.edge_free(off, goal, geo.level_z):
                    continue
                try:
                    segs, g = self.drive(geo, off[:3], place, ignored)
                except StepFailure as f:
                    if f.kind is Kind.TIMEOUT:
                        raise
                    continue
                end = goal.copy()
                end[2] = g.base[2] + math.remainder(b[2] - g.base[2], 2 * math.pi)
                s, g = self.straight(g, end, "base", g.grasp, ignored)
                return segs + s, g
        return None

    def _escape(self, geo: GeoState, valid: Callable, ignored=()) -> tuple[list, GeoState]:
        """A short straight base move (back, ahead, back at an angle) to a pose the planner's inflated
        world admits."""
        yaw = geo.base[2]
        # back, ahead, then back at an angle: a robot that took a crate turned to its shelf pulls it
        # out along the shelf's normal, not its own heading (straight back drags it along a side)
        dirs = [np.array([math.cos(yaw + a), math.sin(yaw + a), 0.0]) for a in (math.pi, 0.0) + ESCAPE_TURNS]
        for d in ESCAPES:
            for u in dirs:
                q = geo.q.copy()
                q[:3] += d * u
                if valid(q) and self.bounds.contains_base(q):
                    try:
                        return self.straight(geo, q, "base", geo.grasp, ignored)
                    except StepFailure:
                        continue
        return [], geo

    def straight(self, geo: GeoState, q_goal, kind: str, grasp: Grasp | None, ignored,
                 contact: float = 0.0) -> tuple[list, GeoState]:
        """A straight approach / retreat, checked on the real geometry (it passes close to things);
        `contact`: the fraction at its start where a lifted object still touches its support."""
        q_goal = np.asarray(q_goal, dtype=float)
        self.val.sync(geo, grasp, ignored)
        qa = geo.q + contact * (q_goal - geo.q)
        if not self.val.edge_free(qa, q_goal, geo.level_z):
            raise StepFailure(f"the {kind} motion collides", Blocked(Kind(f"no_{kind}")))
        seg = self._segment(kind, Path(np.array([geo.q, q_goal])), geo, grasp, ignored, "straight")
        return [dataclasses.replace(seg, contact=contact)], geo.with_q(q_goal)

    def offset_config(self, sym: State, q9, z: float, offset: Sequence[float], ignore: Sequence[str]) -> np.ndarray | None:
        """Arm IK (base fixed) for the tool frame at q9 moved by `offset` (world), same orientation."""
        t0 = time.perf_counter()
        X = self._tool_pose(q9, z)
        target = frame_target("offset", X.translation() + np.asarray(offset, dtype=float), X.rotation().matrix(),
                              OFFSET_TOL, OFFSET_ANGLE)
        world, ik = self.oracle.ik_world(sym)
        ik.ignore([g for n in ignore if n in world.geometry_ids for g in world.geometry_ids[n]])
        try:
            sol = ik.solve_fixed_base(target, tuple(q9[:3]), z, seeds=[np.asarray(q9[3:], dtype=float)])
        finally:
            ik.ignore(())
        self._account("ik_s", t0)
        if sol is None:
            return None
        arm = np.array(sol.arm_q)
        # the IK wraps to +-pi: take the equivalent nearest the solution it was seeded with
        arm = np.asarray(q9[3:]) + np.remainder(arm - np.asarray(q9[3:]) + math.pi, 2 * math.pi) - math.pi
        return np.r_[q9[:3], arm]

    def travel_arm(self, geo: GeoState, sym: State | None = None) -> tuple[list, GeoState]:
        """Back to the travel posture: tucked (holding something: tucked, else a carry tuck) if
        the robot and what it holds fit, else stay."""
        postures = (rm.Q_TUCKED,) if geo.grasp is None else (rm.Q_TUCKED,) + CARRY_TUCKS
        for arm in postures:
            if self._valid(geo, geo.grasp)(np.r_[geo.base, arm]):
                try:
                    return self.arm_to(geo, arm)
                except StepFailure:
                    pass
        if sym is not None and geo.grasp is not None and not self._valid(geo, geo.grasp)(geo.q):
            # a wide held object (paper, tray) just above its support: raise it clear of the
            # planner's inflated furniture before the base drives
            st = sym
            for off in self._clear_offsets(geo):
                q = self.offset_config(st, geo.q, geo.level_z, off, geo.grasp.names)
                if q is not None and self._valid(geo, geo.grasp)(q):
                    try:
                        return self.arm_to(geo, q[3:])
                    except StepFailure:
                        continue
        return [], geo

    def _clear_offsets(self, geo: GeoState) -> list[np.ndarray]:
        """Moves of the held object that may clear it from the furniture it was just lifted off:
        straight up, then back towards the robot and up (an object taken from a high top or a
        shelf cannot rise much further)."""
        X = self._tool_pose(geo.q, geo.level_z)
        p = X.translation()
        mount = np.array([geo.base[0] + rm.ARM_MOUNT_X * math.cos(geo.base[2]),
                          geo.base[1] + rm.ARM_MOUNT_X * math.sin(geo.base[2])])
        back = mount - p[:2]
        n = float(np.linalg.norm(back))
        back = back / n if n > 1e-6 else np.zeros(2)
        out = [np.array([0.0, 0.0, dz]) for dz in (0.12, 0.25)]
        for d in (0.12, 0.25, 0.4):
            for dz in (0.0, 0.04, 0.12):
                out.append(np.array([d * back[0], d * back[1], dz]))
        return out

    def _hold(self, geo: GeoState, seconds: float) -> Segment:
        return Segment("hold", Path(np.array([geo.q, geo.q])), float(seconds), geo.level_z, geo.grasp, geo.ignored,
                       "", (0.0, float(seconds)))

