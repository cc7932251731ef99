"""The motions every family uses (arm, drive, straight, offsets, the travel posture, a free base pose,
holding still), over an explicit StepContext."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence

import numpy as np

from drake_scenes import robot_model as rm
from drake_scenes.grasps import OFFSET_ANGLE, OFFSET_TOL, frame_target
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState, Grasp
from planners.motion import BaseRoadmap, PlanStats, plan_arm, plan_base, plan_whole_body
from planners.motion_plan import Segment
from planners.paths import EdgeChecker, Path, shorten
from planners.refine.common import ROADMAP_AFTER, SPEEDS
from planners.refine.context import StepContext
from planners.surface import stance_at, surface_of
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


class Motions:
    """The motions every family uses: the arm with the base still, base drives (with the routes,
    docked lines and escapes that rescue a short search), straight approaches checked on the real
    geometry, tool-frame offsets by IK, the travel posture, a free base pose by a place.
    Depends on the StepContext only."""

    def __init__(self, cx: StepContext):
        self.cx = cx

    # ---- motions ------------------------------------------------------------------
    def arm_to(self, geo: GeoState, arm_goal: Sequence[float], kind: str = "arm", ignored=()) -> tuple[list, GeoState]:
        """Arm motion with the base fixed (straight, RRTConnect), whole body as the fallback."""
        goal = np.asarray(arm_goal, dtype=float)
        if np.max(np.abs(geo.arm - goal)) < 1e-9:
            return [], geo
        valid = self.cx.valid(geo, geo.grasp, ignored)
        t0, st = time.perf_counter(), PlanStats("arm")
        path = plan_arm(geo.base, geo.arm, goal, valid, seed=self.cx.next_seed(), time_limit=self.cx.limit(),
                        simplify_path=self.cx.simplify, stats=st, wrap_goal=False)
        method = st.method
        if path is None and "invalid" in st.reason:
            # the inflated copy rejects a start or goal that the real geometry allows (close
            # to a shelf board): plan this arm motion on the real geometry, densely re-checked
            path, method = self._arm_real(geo, goal, ignored)
        if path is None:
            st = PlanStats("whole_body")
            path = plan_whole_body(geo.q, np.r_[geo.base, goal], valid, self.cx.bounds, seed=self.cx.next_seed(),
                                   time_limit=self.cx.limit(), simplify_path=self.cx.simplify, stats=st)
            method, kind = "whole_body:" + st.method, "whole_body"
        self.cx.count_motion(st, t0)
        if path is None:
            raise StepFailure(f"no arm path within the time limit ({st.reason})", Blocked(Kind.NO_ARM_PATH))
        return [segment(kind, path, geo, geo.grasp, ignored, method)], geo.with_q(path.goal)

    def _arm_real(self, geo: GeoState, goal: np.ndarray, ignored=()) -> tuple[Path | None, str]:
        """An arm path planned against the real (uninflated) geometry, kept only if the validator's
        checker passes it at 1 cm."""
        z = geo.level_z
        self.cx.real.sync(geo, geo.grasp, ignored)
        fc = self.cx.real.fc
        st = PlanStats("arm")
        path = plan_arm(geo.base, geo.arm, goal, lambda q: fc.free(q, z), seed=self.cx.next_seed(),
                        time_limit=self.cx.limit(), simplify_path=self.cx.simplify, stats=st, wrap_goal=False)
        self.cx.stats.motions += 1     # (its time is in the calling arm_to's motion time)
        if path is not None:
            self.cx.val.sync(geo, geo.grasp, ignored)
        if path is None or self.cx.val.first_collision(path, z) is not None:
            return None, ""
        return path, "real:" + st.method

    def drive(self, geo: GeoState, base: Sequence[float], place: str, ignored=()) -> tuple[list, GeoState]:
        """Base motion with the arm as it is (tucked first when the hand is empty)."""
        segs = []
        if geo.grasp is None and np.max(np.abs(geo.arm - rm.Q_TUCKED)) > 1e-9:
            s, geo = self.arm_to(geo, rm.Q_TUCKED, ignored=ignored)
            segs += s
        b = np.asarray(base, dtype=float)
        if not self.cx.bounds.contains_base(b):
            # an IK base outside the room (behind a wall): a clean failure the search can replan around
            raise StepFailure(f"the base pose ({b[0]:.2f}, {b[1]:.2f}) by {place} lies outside the room "
                        f"x={self.cx.bounds.x}, y={self.cx.bounds.y}", Blocked(Kind.NO_BASE_POSE, obj=place))
        if np.hypot(*(geo.base[:2] - b[:2])) < 1e-4 and abs(math.remainder(geo.base[2] - b[2], 2 * math.pi)) < 1e-4:
            return segs, geo
        valid = self.cx.valid(geo, geo.grasp, ignored)
        if not valid(geo.q):
            # a start only the real geometry admits (just after a place by a wall): back out straight first
            s, geo = self._escape(geo, valid, ignored)
            segs += s
        reach = self.cx.fast.fc.reach_radius(geo.q, geo.level_z)
        key = geo.env_key() + repr(tuple(np.round(geo.arm, 6))) + repr(tuple(ignored))
        t0, st = time.perf_counter(), PlanStats("base")
        n = self.cx.memos.base_queries[key] = self.cx.memos.base_queries.get(key, 0) + 1
        rmap = self.cx.memos.roadmaps.get(key)
        if rmap is None and n >= ROADMAP_AFTER and geo.grasp is None:
            rmap = self.cx.memos.roadmaps[key] = BaseRoadmap(valid, self.cx.bounds, arm=geo.arm, seed=self.cx.seed,
                                                     grow_time_limit=self.cx.limit())
            self.cx.stats.roadmaps += 1
        if rmap is not None:
            rmap.is_valid = valid
            path = rmap.query(geo.q, b, time_limit=self.cx.limit(), seed=self.cx.next_seed(),
                              simplify_path=self.cx.simplify, stats=st)
        else:
            path = self.short_base_run(geo, b, valid, st, reach)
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
                path = self.short_base_run(geo, b, valid, st, reach)
        self.cx.count_motion(st, t0)
        if path is None:
            raise StepFailure(f"no base path to {place} within the time limit ({st.reason})", Blocked(Kind.NO_PATH, obj=place))
        if st.method != "straight":
            self.cx.routes.record(path.waypoints, geo.level_z)
        return segs + [segment("base", path, geo, geo.grasp, ignored, st.method)], geo.with_q(path.goal)

    def short_base_run(self, geo: GeoState, base: np.ndarray, valid: Callable, st: PlanStats,
                        reach: float | None = None) -> Path | None:
        """One RRTConnect base query of at most FIRST_BASE_SECONDS, with a fresh seed; `reach`: the
        robot's reach from its base's centre (edges stepped by how far they sweep it)."""
        return plan_base(geo.q, base, valid, self.cx.bounds, arm=geo.arm, seed=self.cx.next_seed(),
                         time_limit=min(FIRST_BASE_SECONDS, self.cx.limit()), simplify_path=self.cx.simplify, stats=st,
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
        for k, seg in enumerate(self.cx.routes.stretches(start, goal, geo.level_z)):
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
            return shorten(Path(w), ec, seed=self.cx.next_seed())
        return None

    def _route_leg(self, a: np.ndarray, z: np.ndarray, ec: EdgeChecker, valid: Callable, arm: np.ndarray,
                   reach: float | None, until: float) -> np.ndarray | None:
        """Waypoints from a to z: the straight line, else one short RRTConnect run ending by `until`
        (None if neither)."""
        if ec.edge(a, z):
            return np.array([a, z])
        left = min(ROUTE_LEG_SECONDS, until - time.perf_counter(), self.cx.limit())
        if left <= 0.01:
            return None
        p = plan_base(a, z[:3], valid, self.cx.bounds, arm=arm, seed=self.cx.next_seed(), time_limit=left, base_reach=reach)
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
            return p if self.cx.bounds.contains_base(p) and ec.state(p) and ec.edge(q, p) else None

        tries = 0
        for d in DOCK_LINES:
            for end in ("goal", "start"):
                pivot = line(goal if end == "goal" else start, d)
                if pivot is None or tries >= DOCK_TRIES:
                    continue
                tries += 1
                a, z = (start, pivot) if end == "goal" else (pivot, goal)
                mid = plan_base(a, z[:3], valid, self.cx.bounds, arm=start[3:], seed=self.cx.next_seed(),
                                time_limit=min(DOCK_SECONDS, self.cx.limit()), simplify_path=self.cx.simplify,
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
        self.cx.val.sync(geo, geo.grasp, ignored)
        if not self.cx.val.free(goal, geo.level_z):
            return None
        valid = self.cx.valid(geo, geo.grasp, ignored)
        head = np.array([math.cos(b[2]), math.sin(b[2])])
        for d in DOCK_STANDOFFS:
            for sign in (1.0, -1.0):
                off = goal.copy()
                off[:2] -= sign * d * head
                if not self.cx.bounds.contains_base(off) or not valid(off):
                    continue
                self.cx.val.sync(geo, geo.grasp, ignored)
                if not self.cx.val.edge_free(off, goal, geo.level_z):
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
                if valid(q) and self.cx.bounds.contains_base(q):
                    try:
                        return self.straight(geo, q, "base", geo.grasp, ignored)
                    except StepFailure:
                        continue
        return [], geo

    def straight(self, geo: GeoState, q_goal, kind: str, grasp: Grasp | None, ignored,
                 contact: float = 0.0, surface: str | None = None) -> tuple[list, GeoState]:
        """A straight approach / retreat, checked on the real geometry (it passes close to things);
        `contact`: the fraction at its start where a lifted object still touches its support;
        `surface`: the ramp the base drives on, its height and pitch following the ramp's surface at
        every configuration (planners.surface; the ramp is checked like anything else: only the
        wheels rest on it, and they stay clear of it by the wheels' lift)."""
        q_goal = np.asarray(q_goal, dtype=float)
        if surface is not None:
            return self._on_surface(geo, q_goal, kind, grasp, ignored, surface)
        self.cx.val.sync(geo, grasp, ignored)
        qa = geo.q + contact * (q_goal - geo.q)
        if not self.cx.val.edge_free(qa, q_goal, geo.level_z):
            raise StepFailure(f"the {kind} motion collides", Blocked(Kind(f"no_{kind}")))
        seg = segment(kind, Path(np.array([geo.q, q_goal])), geo, grasp, ignored, "straight")
        return [dataclasses.replace(seg, contact=contact)], geo.with_q(q_goal)

    def _on_surface(self, geo: GeoState, q_goal: np.ndarray, kind: str, grasp: Grasp | None, ignored,
                    ramp: str) -> tuple[list, GeoState]:
        """`straight` along the surface of `ramp` (see there)."""
        cat = self.cx.scene.catalogue
        keep = tuple(n for n in set(geo.ignored) | set(ignored) if not (n in cat.objects and cat[n].has("ramp")))
        g = geo.with_level(geo.level, geo.level_z, keep)
        path = Path(np.array([geo.q, q_goal]))
        try:
            surf = surface_of(self.cx.scene, geo, ramp)
            z0 = stance_at(surf, geo.q).z
            self.cx.val.sync(g, grasp)
            hit = self.cx.val.first_collision_on(path, surf)
        except ValueError as e:     # the base off the ramp's width, or across it
            raise StepFailure(f"the {kind} motion leaves the surface of {ramp}: {e}", Blocked(Kind(f"no_{kind}"))) from None
        if hit is not None:
            raise StepFailure(f"the {kind} motion collides", Blocked(Kind(f"no_{kind}")))
        seg = segment(kind, path, g, grasp, (), "straight")
        return [dataclasses.replace(seg, level_z=z0, surface=ramp)], geo.with_q(q_goal)

    def offset_config(self, sym: State, q9, z: float, offset: Sequence[float], ignore: Sequence[str],
                      origin: RigidTransform | None = None) -> np.ndarray | None:
        """Arm IK (base fixed) for the tool frame at q9 moved by `offset` (world), same orientation;
        or, given `origin` (a tool pose in the world), for `origin` moved by `offset` (a drag in
        pieces, each solved from where the last left the arm, holds to one line and one turn)."""
        t0 = time.perf_counter()
        X = origin if origin is not None else self.cx.tool_pose(q9, z)
        target = frame_target("offset", X.translation() + np.asarray(offset, dtype=float), X.rotation().matrix(),
                              OFFSET_TOL, OFFSET_ANGLE)
        world, ik = self.cx.oracle.ik_world(sym)
        ik.ignore([g for n in ignore if n in world.geometry_ids for g in world.geometry_ids[n]])
        try:
            sol = ik.solve_fixed_base(target, tuple(q9[:3]), z, seeds=[np.asarray(q9[3:], dtype=float)])
        finally:
            ik.ignore(())
        self.cx.account("ik_s", t0)
        if sol is None:
            return None
        arm = np.array(sol.arm_q)
        # the IK wraps to +-pi: take the equivalent nearest the solution it was seeded with
        arm = np.asarray(q9[3:]) + np.remainder(arm - np.asarray(q9[3:]) + math.pi, 2 * math.pi) - math.pi
        return np.r_[q9[:3], arm]

    def free_base(self, geo: GeoState, place: str, ignored=(), also=(), prefer=None) -> tuple[float, float, float]:
        """A collision-free base pose facing `place`, on a ring around it (seeded order; those where
        `prefer(x, y)` holds first), free in `geo` and in every state of `also`."""
        for b in self.free_bases(geo, place, ignored, also, prefer):
            return b
        raise StepFailure(f"no collision-free base pose near {place}", Blocked(Kind.NO_BASE_POSE, obj=place))

    def free_bases(self, geo: GeoState, place: str, ignored=(), also=(), prefer=None, accept=None,
                   nearest: bool = False):
        """Every base pose `free_base` would consider that is free, in its order (`nearest`: those
        where `prefer` holds, then nearest the robot's base first: a step aside), where
        `accept(q9)` holds too (a door's leaf clears it all along its swing)."""
        cat = self.cx.scene.catalogue
        p = geo.poses.get(place) or self.cx.scene.poses.get(place)
        if p is None:
            raise StepFailure(f"{place} has no pose to drive to", Blocked(Kind.NO_PATH, obj=place))
        o = cat[place]
        half = 0.5 * math.hypot(o.size[0], o.size[1]) if o.shape != "switch" else 0.0
        rng = np.random.default_rng(self.cx.seed)
        valid = self.cx.valid(geo, geo.grasp, ignored)
        checks = [valid]
        for g2 in also:
            checks.append(self.cx.valid(g2, g2.grasp, ignored))
            self.cx.fast.sync(geo, geo.grasp, ignored)
        # the posture the base drives in: drive() tucks an empty hand first
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        start = rng.uniform(0, 2 * math.pi)
        ring = []
        # a step aside need not face the place, and may go a little farther (a room door among
        # furniture: home/6's has no free base facing it outside its swing)
        turns = (math.pi, 0.5 * math.pi, -0.5 * math.pi) if nearest else (math.pi,)
        for r in (0.75, 0.95, 1.2, 1.5) + ((1.85, 2.2) if nearest else ()):
            angles = [start + 2 * math.pi * ((k * 7) % 16) / 16 for k in range(16)]
            # the side facing the robot first: a pose beyond a closed door or a wall is seldom reachable
            angles.sort(key=lambda a: -math.cos(a - math.atan2(geo.base[1] - p.y, geo.base[0] - p.x)) // 0.5)
            ring += [(p.x + (half * 0.7 + r) * math.cos(a), p.y + (half * 0.7 + r) * math.sin(a), a + t)
                     for a in angles for t in turns]
        if nearest:
            ring.sort(key=lambda b: math.hypot(b[0] - geo.base[0], b[1] - geo.base[1]))
        if prefer is not None:
            ring.sort(key=lambda b: not prefer(b[0], b[1]))
        for x, y, yaw in ring:
            q = np.r_[x, y, yaw, arm]
            if not self.cx.bounds.contains_base(q) or (geo.level == "floor" and not self.cx.oracle.on_floor(x, y)):
                continue
            ok = True
            for g2 in (geo,) + tuple(also):
                self.cx.fast.sync(g2, g2.grasp, ignored)
                if not self.cx.fast.fc.free(q, g2.level_z):
                    ok = False
                    break
            if ok and (accept is None or accept(q)):
                yield (x, y, yaw)

    def travel_arm(self, geo: GeoState, sym: State | None = None) -> tuple[list, GeoState]:
        """Back to the travel posture: tucked (holding something: tucked, else a carry tuck) if
        the robot and what it holds fit, else stay."""
        postures = (rm.Q_TUCKED,) if geo.grasp is None else (rm.Q_TUCKED,) + CARRY_TUCKS
        for arm in postures:
            if self.cx.valid(geo, geo.grasp)(np.r_[geo.base, arm]):
                try:
                    return self.arm_to(geo, arm)
                except StepFailure:
                    pass
        if sym is not None and geo.grasp is not None and not self.cx.valid(geo, geo.grasp)(geo.q):
            # a wide held object (paper, tray) just above its support: raise it clear of the
            # planner's inflated furniture before the base drives
            st = sym
            for off in self._clear_offsets(geo):
                q = self.offset_config(st, geo.q, geo.level_z, off, geo.grasp.names)
                if q is not None and self.cx.valid(geo, geo.grasp)(q):
                    try:
                        return self.arm_to(geo, q[3:])
                    except StepFailure:
                        continue
        return [], geo

    def _clear_offsets(self, geo: GeoState) -> list[np.ndarray]:
        """Moves of the held object that may clear it from the furniture it was just lifted off:
        straight up, then back towards the robot and up (an object taken from a high top or a
        shelf cannot rise much further)."""
        X = self.cx.tool_pose(geo.q, geo.level_z)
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


def segment(kind: str, path: Path, geo: GeoState, grasp: Grasp | None, ignored=(), method="") -> Segment:
    """A motion along `path` from `geo` (timed at the robot's speeds), holding `grasp`."""
    times = path.timestamps(*SPEEDS)
    return Segment(kind, path, float(times[-1]), geo.level_z, grasp, tuple(sorted(set(geo.ignored) | set(ignored))),
                   method, tuple(float(t) for t in times))


def hold(geo: GeoState, seconds: float) -> Segment:
    """The robot still at geo.q for `seconds` (a door's swing, a tool at work, a print)."""
    return Segment("hold", Path(np.array([geo.q, geo.q])), float(seconds), geo.level_z, geo.grasp, geo.ignored,
                   "", (0.0, float(seconds)))
