"""Manipulation refiners: pick, place, press, operate (held tools), fetch, push; their IK solutions."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix

from drake_scenes import robot_model as rm
from drake_scenes.grasps import ToolTarget, frame_target
from drake_scenes.reach import ReachAnswer
from drake_scenes.world import pose_to_transform
from planners.blocked import Blocked, Kind, RETRY_KINDS, StepFailure
from planners.geo_state import GeoState, Grasp, to_matrix
from planners.motion import PlanStats, plan_whole_body
from planners.refine.common import (
    APPROACH,
    LIFT,
    LIFT_CONTACT,
    OPERATE_SECONDS,
    PARK,
    posed,
)
from planners.refine.worlds import pose_of
from planners.refine.skills import skill_of
from planners.validate import RELEASE_TOL
from tamp.plan import Step
from tamp.footprint import Footprint
from tamp.state import ON, Pose, State


MAX_DROP_SPOTS = 6   # floor spots a drop tries beyond the first, as the object is really held
MAX_BASE_RETRIES = 2  # other bases a pick / place tries when its approach or retreat fails
PLACE_RADII = (0.45, 0.55, 0.65, 0.75, 0.85)   # m: rings of bases for setting a held thing down
STANDOFFS = (0.3, 0.45, 0.6)   # m straight behind a base where a held object's carry posture may change
WALL_POINTS = 3     # places along a wall a held sheet is tried at (the oracle's press point first)
STUCK_GAP = 0.001   # m: a stuck sheet's back rests this far off the wall's face (touching, not inside it)


def _tool_pose_target(name: str, X_WT: RigidTransform, tol: float = 0.004, angle: float = 0.02) -> ToolTarget:
    """The tool frame at X_WT: its origin within `tol`, its z and y axes within `angle` rad."""
    return frame_target(name, X_WT.translation(), X_WT.rotation().matrix(), tol, angle)


def _excluded(base: Sequence[float], exclude: Sequence) -> bool:
    """Whether `base` is (within 5 cm) one of the bases already tried."""
    return any(math.hypot(base[0] - b[0], base[1] - b[1]) < 0.05 and abs(math.remainder(base[2] - b[2], 2 * math.pi)) < 0.1
               for b in exclude)



RING_SEEDS: int | None = 2   # arm seeds per ring base in the refiner's own IK (None: all; see _ring_solutions)


class ManipMixin:
    """Pick / place / press / operate / push steps (mixed into the Refiner)."""

    # ---- oracle ---------------------------------------------------------------------
    def solution(self, step: Step, sym: State, geo: GeoState) -> ReachAnswer:
        """The oracle's concrete answer (IK solution) for a manipulation step in state `sym` (the
        step's skill says which question it asks and what its failure blocks)."""
        t0 = time.perf_counter()
        try:
            return skill_of(step).answer(self, posed(sym, geo), step, sym.robot_on())
        finally:
            self._account("oracle_s", t0)

    @staticmethod
    def _blocked(step: Step, sym: State) -> Blocked:
        """The fact a manipulation's IK failure blocks (as `solution` names it)."""
        return skill_of(step).blocked(step, sym.robot_on())

    def _held_in_tool(self, g: Grasp) -> np.ndarray:
        """The held object's pose in the tool frame (4x4)."""
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        return (X_GT.inverse() @ RigidTransform(np.reshape(g.X_GO, (4, 4)))).GetAsMatrix4()

    def _tip_ik(self, sym: State, geo: GeoState, obj: str, mode: str = "over", accept=None):
        """Whole-body IK putting the far end of the held tool just above `obj` (mode "over"), on
        the switch `obj` ("press") or level over `obj` to drag it ("pull"), as the tool is really
        held (base ring, seeded); `accept`: a further test of a posture q9 (a pull's landing
        spot, which the state and `obj` decide, so the memo's key leaves it out)."""
        key = (geo.env_key(), obj, sym.robot_on(), mode)
        if key not in self._tips:
            self._tips[key] = self._solve_tip(sym, geo, obj, mode, accept)
        return self._tips[key]

    def _solve_tip(self, sym: State, geo: GeoState, obj: str, mode: str = "over", accept=None):
        from drake_scenes import grasps as gr
        from drake_scenes.ik import Attachment
        t0 = time.perf_counter()
        g = geo.grasp
        cat = self.scene.catalogue
        st = posed(sym, geo)
        world, ik = self.oracle.ik_world(st)
        X_TO = self._held_in_tool(g)
        size = cat[g.name].size
        tip, axis = gr.held_tip(size, X_TO)
        pose = geo.poses.get(obj) or st.poses[obj]
        if mode == "press":
            targets = gr.held_press_targets(cat[obj], pose, gr.room_centre(cat), tip, axis)
        elif mode == "pull":
            targets = gr.held_pull_targets(cat[obj], pose, tip, axis, radius=0.5 * sorted(size)[1], approach=LIFT)
        else:
            targets = gr.tool_tip_targets(cat[obj], pose, tip, axis, clearance=0.035, max_tilt=0.35,
                                          wide_in_tool=gr.held_wide_axis(size, X_TO))
        lvl = self.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + g.names + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        # the held tool collides in IK too (as a box in the gripper)
        box = RigidTransform(X_TO) @ RigidTransform([0.0, 0.0, 0.5 * size[2]])
        ik.attach([Attachment("box", tuple(float(v) for v in size), box)])

        def real_free(q9: np.ndarray) -> bool:
            # the posture on the real geometry, `obj` ignored: it is reached by the straight
            # approach, checked there (as a pick's grasp); the planner's 2 cm inflation of the
            # next part in a row rejected every welder posture over the middle one
            self.real.sync(geo, g, (obj,))
            return self.real.fc.free(q9, geo.level_z)

        rng = np.random.default_rng(self.seed)
        found = None
        try:
            reach = float(np.linalg.norm(tip))
            # a wall switch has furniture before it more often than a spill has, and a pulled thing
            # lies far across its support (the stick reaches over it): farther rings too
            rings = (0.45, 0.6, 0.75, 0.9, 1.05) if mode != "over" else (0.45, 0.6, 0.75)
            radii = tuple(r + 0.6 * reach for r in rings)
            bases = ik.base_ring(targets[0].centre[:2], lvl.z, rng, count=12, radii=radii,
                                 allowed=self.oracle.base_region(lvl))
            for base in bases:
                if time.perf_counter() > self.deadline or found is not None:
                    break
                # one target at a time: the turned targets are the second chance from the same
                # base (a welder's broad side by the next part)
                for target in targets:
                    # (a ring: its other bases are the second chance; but a stick reaching up over
                    # a high top's edge touches it from every base, and the repair lifts it clear)
                    sol = ik.reach([target], lvl.z, seed=self.seed, ignore=ignore, bases=[base],
                                   repair=mode == "pull", repairs=1)
                    # the robot drives to the base with the arm as it is or, where that arm hits
                    # what the target stands on, with the tool raised above its tip pose
                    # (_carry_arm; a pull drives in with the arm as it is); then works there (a
                    # tip on a wall switch is inside the planner's inflated wall, a pulling stick
                    # lies on its inflated support: IK's real geometry answers for the posture,
                    # its arm motion is planned on the real one)
                    q = None if sol is None else np.r_[sol.base, sol.arm_q]
                    if (sol is not None and (mode != "over" or real_free(q))
                            and (self._valid(geo, g, (obj,))(np.r_[sol.base, geo.arm]) if mode == "pull"
                                 else self._carry_arm(geo, sol, st) is not None)
                            and (accept is None or accept(q))):
                        found = sol
                        break
        finally:
            ik.detach()
        self._account("ik_s", t0)
        return found

    def _place_ik(self, sym: State, geo: GeoState, spot: Pose, exclude: Sequence = (), drop: float = 0.0):
        """Whole-body IK putting the held object at `spot` (yaw or yaw + pi), released just above it
        (`drop` m higher for a bin: let go above the rim, it falls to the spot)."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        g = geo.grasp
        st = posed(sym, geo)
        world, ik = self.oracle.ik_world(st)
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        X_OG = RigidTransform(np.reshape(g.X_GO, (4, 4))).inverse()
        # the tool's tilt swings the object's origin by its lever: a ladder held by its rail 1 m from
        # its foot, tilted 0.03 rad, is let go 3.5 cm off its spot (the validator allows RELEASE_TOL)
        lever = float(np.linalg.norm((X_OG @ X_GT).translation()))
        angle = min(0.02, 0.5 * RELEASE_TOL / (math.sqrt(2.0) * max(lever, 1e-6)))
        targets = []
        # a carrier with things in it only as the oracle turns it: turned, its riders would rest
        # across it from where the facts about them were asked (the nail by the toolbox's near side)
        for turn in ((0.0,) if g.riders else (0.0, math.pi)):
            X_WO = pose_to_transform(Pose(spot.x, spot.y, spot.z + gr.PLACE_LIFT + drop, spot.yaw + turn))
            targets.append(_tool_pose_target(f"place_held{'_turned' if turn else ''}", X_WO @ X_OG @ X_GT,
                                             angle=angle))
        ignore = [gid for n in g.names if n in world.geometry_ids for gid in world.geometry_ids[n]]
        lvl = self.oracle.level(st, sym.robot_on())
        centre = np.mean([t.centre for t in targets], axis=0)
        rng = np.random.default_rng(self.seed)
        found = fallback = None
        # IK checks the real geometry, planning the inflated one: take a base whose solution fits
        # both; more bases on wider rings than the oracle tries, and as the last resort a solution
        # that only the real geometry accepts (its arm motion is then planned on the real geometry)
        # a wide held thing (the 0.7 x 0.9 m ladder) overlaps the chassis from the inner rings:
        # its bases start a hand's width beyond its half-diagonal
        half = 0.5 * math.hypot(*self.scene.catalogue[g.name].size[:2])
        radii = tuple(r for r in PLACE_RADII if half <= PLACE_RADII[0] or r >= half + 0.15) or PLACE_RADII[-1:]
        for sol in self._held_solutions(geo, st, ik, targets, lvl, ignore, centre, 20, radii, exclude, rng):
            if self._valid(geo, None)(np.r_[sol.base, sol.arm_q]):
                found = sol
                break
            if fallback is None:
                fallback = sol
        self._account("ik_s", t0)
        return found or fallback

    def _ring_solutions(self, geo: GeoState, ik, targets, lvl, ignore, centre, count: int, radii, exclude, rng,
                        approach: float = 0.0, approach_ignore: Sequence = ()):
        """IK solutions for `targets` from seeded ring bases around `centre` (inner rings and the
        robot's side first), skipping the bases in `exclude`, until the refinement's deadline;
        `approach`: only grasps the tool can back off from by that much (ArmIK.approachable)."""
        bases = [b for b in self._ring_near_first(geo, ik.base_ring(centre[:2], lvl.z, rng, count=count,
                                                                    allowed=self.oracle.base_region(lvl),
                                                                    radii=radii), centre)
                 if not _excluded(b, exclude)]
        # without IK's collision repair (a second solve under a minimum-distance constraint:
        # ~70 ms against ~5 ms, and 3 of 167 such solves succeeded over four plans): the ring's
        # other bases are the better second chance (home/1 cubes: IK 10.3 s -> 3.1 s). So are they
        # for the third and fourth arm seeds: in home/1 cubes they solved 2 of 47 (base, target)
        # pairs for half of the ~440 solves (RING_SEEDS)
        for base in bases:
            if time.perf_counter() > self.deadline:
                return
            sol = ik.reach(targets, lvl.z, seed=self.seed, ignore=ignore, bases=[base], repair=False,
                           seeds=RING_SEEDS, approach=approach, approach_ignore=approach_ignore)
            if sol is not None:
                yield sol

    def _held_solutions(self, geo: GeoState, st: State, ik, targets, lvl, ignore, centre, count: int, radii,
                        exclude, rng, away=None):
        """Ring IK solutions for setting the held object down that the robot can use: the object
        clear of the robot's links (IK ignores it: a wide box by the chassis) and of everything at
        its spot on the real geometry (a chair against the wall), with a posture to drive in."""
        g = geo.grasp
        for sol in self._ring_solutions(geo, ik, targets, lvl, ignore, centre, count, radii, exclude, rng):
            q = np.r_[sol.base, sol.arm_q]
            if self._held_hits_robot(geo, g, q, lvl.z):
                continue
            self.val.sync(geo, g)
            if not self.val.free(q, lvl.z):
                continue
            if self._carry_arm(geo, sol, st, away=away) is None:
                continue
            yield sol

    @staticmethod
    def _ring_near_first(geo: GeoState, bases, centre) -> list:
        """Ring bases ring by ring (the inner rings reach best), the robot's side first on each: a
        short drive, and seldom one into a pocket between furniture the robot cannot drive into."""
        def key(b):
            ring = round(math.hypot(b[0] - centre[0], b[1] - centre[1]) / 0.1)
            return ring, math.hypot(b[0] - geo.base[0], b[1] - geo.base[1])
        return sorted(bases, key=key)

    def wall_normal(self, wall: str) -> np.ndarray:
        """The horizontal unit normal of a wall's face towards the room's centre."""
        from drake_scenes import grasps as gr
        p = self.scene.poses[wall]
        n = np.array([-math.sin(p.yaw), math.cos(p.yaw), 0.0])   # the wall's local y: its thickness
        cx, cy = gr.room_centre(self.scene.catalogue)
        return n if n[0] * (cx - p.x) + n[1] * (cy - p.y) >= 0.0 else -n

    def _wall_points(self, wall: str, point: np.ndarray) -> list[np.ndarray]:
        """Where along `wall` to lay a held sheet: the oracle's press point, then up to
        WALL_POINTS - 1 others about a metre apart, nearest first, off the ends and the doorway
        (the sheet as really held may not fit by the furniture where the fingertips did)."""
        from drake_scenes.reach import wall_offsets, wall_opening
        wp, w = self.scene.poses[wall], self.scene.catalogue[wall]
        t = np.array([math.cos(wp.yaw), math.sin(wp.yaw), 0.0])
        p = np.asarray(point, dtype=float)
        along = float(np.dot(p[:3] - np.array([wp.x, wp.y, 0.0]), t))
        offsets = wall_offsets(w.size[0], along, wall_opening(w), step=1.0, most=WALL_POINTS)
        return [p] + [p + (a - along) * t for a in offsets if abs(a - along) > 0.25]

    def _wall_place_ik(self, sym: State, geo: GeoState, wall: str, point: np.ndarray, exclude: Sequence = ()):
        """Whole-body IK laying the held object flat against `wall` (its thinnest axis along the
        wall's normal) as it is really held, centred at the height and place along the wall of
        `point` (the oracle's press point), let go 1.5 cm off the face."""
        t0 = time.perf_counter()
        g = geo.grasp
        cat = self.scene.catalogue
        st = posed(sym, geo)
        world, ik = self.oracle.ik_world(st)
        size = np.asarray(cat[g.name].size, dtype=float)
        n = self.wall_normal(wall)
        wp, w = self.scene.poses[wall], cat[wall]
        t = np.array([math.cos(wp.yaw), math.sin(wp.yaw), 0.0])
        u = np.array([0.0, 0.0, 1.0])
        # the point on the face nearest the oracle's press point
        face = np.array([wp.x, wp.y, 0.0]) + n * (0.5 * w.size[1])
        along = float(np.dot(np.asarray(point[:3]) - face, t))
        k = int(np.argmin(size))
        i, j = [a for a in range(3) if a != k]
        X_GT = self.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        X_OG = RigidTransform(np.reshape(g.X_GO, (4, 4))).inverse()
        targets = []
        for sk in (1.0, -1.0):
            for ai in (t, -t, u, -u):
                R = np.zeros((3, 3))
                R[:, k], R[:, i] = sk * n, ai
                R[:, j] = np.cross(R[:, k], R[:, i]) if (i, j, k) in ((0, 1, 2), (1, 2, 0), (2, 0, 1)) else np.cross(R[:, i], R[:, k])
                if np.linalg.det(R) < 0:
                    R[:, j] = -R[:, j]
                vertical = abs(np.dot(R[:, i], u)) * size[i] + abs(np.dot(R[:, j], u)) * size[j]
                h = max(float(point[2]), 0.5 * vertical + 0.15)
                c = face + t * along + n * (0.5 * size[k] + 0.015)
                c[2] = h
                X_WO = RigidTransform(RotationMatrix(R), c)
                X_WT = X_WO @ X_OG @ X_GT
                Rt, pt = X_WT.rotation().matrix(), X_WT.translation()
                # the gripper faces the wall (the robot stands in the room), never up
                if np.dot(Rt[:, 2], -n) < -0.2 or Rt[2, 2] > 0.5:
                    continue
                target = _tool_pose_target("wall_held", X_WT)
                # x along the wall and the hand at the lower edge first: the hand backs off the
                # wall below the stuck sheet (chosen when the sheet still rested as a horizontal
                # slab; it now rests flat on the face, see _stuck_rest, and the order is kept)
                low = pt[2] < c[2] - 0.1 and abs(float(np.dot(R[:, 0], t))) > 0.99
                targets.append((0 if low else 1, len(targets), target))
        if not targets:
            return None
        best = min(t_[0] for t_ in targets)
        targets = [t_[2] for t_ in sorted(targets) if t_[0] == best]
        ignore = [gid for n_ in g.names if n_ in world.geometry_ids for gid in world.geometry_ids[n_]]
        lvl = self.oracle.level(st, sym.robot_on())
        centre = np.mean([tt.centre for tt in targets], axis=0)
        rng = np.random.default_rng(self.seed)
        found = next(self._held_solutions(geo, st, ik, targets, lvl, ignore, centre, 16, (0.5, 0.6, 0.7, 0.8),
                                          exclude, rng, away=n), None)
        self._account("ik_s", t0)
        return found

    def _held_hits_robot(self, geo: GeoState, g: Grasp, q9: np.ndarray, z: float) -> bool:
        """Whether an object held with `g` overlaps the robot's own links at q9 (planner's world)."""
        self.fast.sync(geo, g)
        names = tuple(n + "/" for n in g.names)
        for a, b in self.fast.fc.colliding_pairs(q9, z):
            if (a.startswith(names) and b.startswith("mobile_ur5::")) or (
                    b.startswith(names) and a.startswith("mobile_ur5::")):
                return True
        return False

    def _carry_arm(self, geo: GeoState, sol, sym: State | None = None, away=None) -> np.ndarray | None:
        """The arm posture the robot drives to `sol`'s base in, holding what it holds: the carry
        posture it has, else (a wide object held far out would hit what the spot stands by) the
        pre-place posture, the object lifted LIFT above its spot (moved `away` from a wall);
        None when neither fits there.
        Memoised per solution, so the move before a place drives in the same posture."""
        g = geo.grasp
        if g is None:
            return np.asarray(rm.Q_TUCKED)
        key = (tuple(sol.base), tuple(sol.arm_q), tuple(np.round(geo.arm, 6)), geo.env_key())
        if key in self._carry:
            return self._carry[key]
        out = None
        if self._valid(geo, g)(np.r_[sol.base, geo.arm]):
            out = np.asarray(geo.arm, dtype=float)
        elif sym is not None:
            q = np.r_[sol.base, sol.arm_q]
            d = np.array([0.0, 0.0, 1.0]) if away is None else np.asarray(away, dtype=float)
            for dz in (LIFT, 2.0 * LIFT):
                pre = self.offset_config(sym, q, sol.level_z, dz * d, g.names)
                if pre is not None and self._valid(geo, g)(pre) and not self._held_hits_robot(geo, g, pre, sol.level_z):
                    out = pre[3:]
                    break
        self._carry[key] = out
        return out

    def to_carry(self, geo: GeoState, arm: np.ndarray, base: Sequence[float]) -> tuple[list, GeoState]:
        """Change the carry posture to `arm` before driving to `base`: here when it fits here,
        else one whole-body motion straight to (base, arm), else at a standoff behind `base`."""
        if np.max(np.abs(geo.arm - arm)) < 1e-9:
            return [], geo
        if self._valid(geo, geo.grasp)(np.r_[geo.base, arm]):
            try:
                return self.arm_to(geo, arm)
            except StepFailure:
                pass
        valid = self._valid(geo, geo.grasp)
        goal = np.r_[np.asarray(base, dtype=float), arm]
        goal[2] = geo.base[2] + math.remainder(goal[2] - geo.base[2], 2 * math.pi)
        t0, st = time.perf_counter(), PlanStats("whole_body")
        path = plan_whole_body(geo.q, goal, valid, self.bounds, seed=self._seed(), time_limit=self._limit(),
                               simplify_path=self.simplify, stats=st)
        self._plan_stats(st, t0)
        if path is None:
            return self._carry_at_standoff(geo, arm, base)
        return [self._segment("whole_body", path, geo, geo.grasp, (), "whole_body:" + st.method)], geo.with_q(path.goal)

    def _carry_at_standoff(self, geo: GeoState, arm: np.ndarray, base: Sequence[float]) -> tuple[list, GeoState]:
        """Drive in the posture the robot has to a standoff straight behind `base` where both
        postures fit, and change to `arm` there (the milk held for the pick posture would hit the
        fridge's shelf at the place base; raised for the place it fits nowhere on the way).
        Nothing when no standoff works: the robot drives in the posture it has (the drive then
        names what fails)."""
        valid = self._valid(geo, geo.grasp)
        b = np.asarray(base, dtype=float)
        u = np.array([math.cos(b[2]), math.sin(b[2])])
        for back in STANDOFFS:
            stand = np.r_[b[:2] - back * u, b[2]]
            if not (self.bounds.contains_base(stand) and valid(np.r_[stand, geo.arm]) and valid(np.r_[stand, arm])):
                continue
            try:
                s1, g1 = self.drive(geo, stand, "a standoff")
                s2, g2 = self.arm_to(g1, arm)
            except StepFailure:
                continue
            return s1 + s2, g2
        return [], geo

    def _fits(self, geo: GeoState, sol, touch: Sequence[str]) -> bool:
        """Whether the planner's inflated world admits driving to `sol`'s base (the reach itself ends
        in a straight approach checked on the real geometry: fingers near a table top are fine);
        `touch`: names the drive may ignore (callers pass none: drive() ignores nothing)."""
        if geo.grasp is not None and not touch:
            key = (tuple(sol.base), tuple(sol.arm_q), tuple(np.round(geo.arm, 6)), geo.env_key())
            if key in self._carry:
                return self._carry[key] is not None
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        return bool(self._valid(geo, geo.grasp, touch)(np.r_[sol.base, arm]))

    def _pick_clips_arm(self, geo: GeoState, obj: str, sym: State, sol) -> bool:
        """Whether the object, taken as `sol` grasps it, overlaps the arm beyond the fingers
        (IK lets the robot touch the object it grasps: a forearm through a carton on a shelf)."""
        if obj not in geo.poses:
            return False
        q = np.r_[sol.base, sol.arm_q]
        return self._held_hits_robot(geo, self._grasp(geo, obj, sym, q), q, sol.level_z)

    def _refit(self, step: Step, sym: State, geo: GeoState, exclude: Sequence = ()):
        """Whole-body IK for a pick / press on more bases, keeping one the inflated world admits."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        cat, obj = self.scene.catalogue, step.args[0]
        sk = skill_of(step)
        picks = sk.family == "pick"
        st = posed(sym, geo)
        pose = st.poses[obj]
        if picks:
            # the pinches of a slab (a board by a wall) only where no centred grasp is found
            sets = gr.grasp_target_sets(cat[obj], pose)
        elif sk.args(step).tool is None:
            sets = [gr.press_targets(cat[obj], pose, gr.room_centre(cat))]
        else:
            return None
        world, ik = self.oracle.ik_world(st)
        lvl = self.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + tuple(st.carried_with(obj)) + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        found = None
        # a pick's fingers must come onto the object from outside it, as the oracle's grasp does
        approach = APPROACH if picks else 0.0
        keep = [gid for n in lvl.ignore if n in world.geometry_ids for gid in world.geometry_ids[n]]
        for targets in sets:
            rng = np.random.default_rng(self.seed + 1)
            centre = np.mean([t.centre for t in targets], axis=0)
            for sol in self._ring_solutions(geo, ik, targets, lvl, ignore, centre, 20,
                                            (0.45, 0.55, 0.65, 0.75, 0.85), exclude, rng, approach, keep):
                if self._fits(geo, sol, ()) and not (
                        picks and self._pick_clips_arm(geo, obj, sym, sol)):
                    found = sol
                    break
            if found is not None:
                break
        self._account("ik_s", t0)
        return found

    def _held_place_answer(self, step: Step, sym: State, geo: GeoState, exclude: Sequence = ()) -> ReachAnswer | None:
        """A place on / in a support at a free spot that IK reaches as the object is held, or None."""
        sk = skill_of(step)
        a = sk.args(step)
        if sk.relation is None or geo.grasp is None or self.scene.catalogue[a.support].has("wall"):
            return None
        st = posed(sym, geo)
        drop = 0.0
        for k, spot in enumerate(self._free_place_spots(st, geo, a.target, sk.relation, a.support, None)):
            if k >= MAX_DROP_SPOTS or time.perf_counter() > self.deadline:
                break
            if sk.bin_drop:
                drop = self._bin_drop(a.target, a.support, spot)
            sol = self._place_ik(sym, geo, spot, exclude, drop)
            if sol is not None:
                return ReachAnswer(True, sol, spot)
        return None

    def _bin_drop(self, obj: str, bin_: str, spot: Pose) -> float:
        """How far above its spot an object is let go into a bin: its bottom 5 cm above the rim
        (an arm cannot reach down into a deep dumpster; the object falls to the spot)."""
        cat = self.scene.catalogue
        p = self.scene.poses.get(bin_)
        rim = (p.z if p is not None else 0.0) + cat[bin_].size[2]
        return max(0.0, rim + 0.05 - spot.z)

    def _resting_footprints(self, st: State, geo: GeoState, obj: str, z: float, support: str) -> list[Footprint]:
        """Footprints of the objects (bar `obj`, what it carries and the support) resting at height z."""
        cat = self.scene.catalogue
        skip = {obj, support, *st.carried_with(obj)} | (set(geo.grasp.names) if geo.grasp else set())
        return [Footprint(p.x, p.y, cat[n].size[0], cat[n].size[1], p.yaw) for n, p in geo.poses.items()
                if n not in skip and n in cat and abs(p.z - z) < 0.03 and cat[n].shape not in ("patch", "switch")]

    def _spot_taken(self, st: State, geo: GeoState, obj: str, spot: Pose | None, support: str) -> bool:
        """Whether another object already stands where the oracle would put `obj`."""
        if spot is None:
            return False
        o = self.scene.catalogue[obj]
        fp = Footprint(spot.x, spot.y, o.size[0] + 0.02, o.size[1] + 0.02, spot.yaw)
        return any(fp.overlaps(f) for f in self._resting_footprints(st, geo, obj, spot.z, support))

    def _free_place_spots(self, st: State, geo: GeoState, obj: str, relation: str, support: str,
                          near: Pose | None) -> list[Pose]:
        """Free spots for `obj` on / inside `support` at the height of `near` (the oracle's spot),
        clear of what already rests there, nearest to `near` first (it lies by the open side)."""
        from drake_scenes import grasps as gr
        from tamp.scenes import support_surface
        cat = self.scene.catalogue
        s = cat[support]
        states = {n: {"open": bool(geo.joints.get((n, "open"), False)), "up": bool(geo.joints.get((n, "up"), False))}
                  for n in st.poses}
        kind = "in" if relation != ON else "on"
        levels = list(range(len(s.levels))) if kind == "in" and len(s.levels) > 1 else [None]
        rng = np.random.default_rng(self.seed + 11)
        nearest = lambda p: 0.0 if near is None else math.hypot(p.x - near.x, p.y - near.y)  # noqa: E731
        out: list[Pose] = []
        for lv in levels:
            try:
                surf = support_surface(cat, dict(st.poses), states, support, kind, lv)
            except (ValueError, KeyError, IndexError):
                continue
            if near is not None and abs(surf.z - near.z) > 0.03:
                continue
            others = self._resting_footprints(st, geo, obj, surf.z, support)
            # wide gaps first: the fingers open beside the object and the planner's copy of
            # every object is inflated (2 cm each), so a snug spot is seldom reachable
            for gap in (0.14, 0.04):
                out += sorted(gr.free_spots(cat[obj], surf.rect, surf.z, others, rng, count=12, gap=gap), key=nearest)
            # then the snug corners (the oracle's last resort too): on a crowded top the random
            # spots are few, and where none is reached a corner may be
            out += sorted(gr.corner_spots(cat[obj], surf.rect, surf.z, others), key=nearest)
        return out

    def drop_answer(self, st: State, obj: str, near: str, level: str) -> ReachAnswer:
        """The first floor spot beside `near` that IK reaches (see `_drop_answers`)."""
        return next(self._drop_answers(st, obj, near, level), ReachAnswer(False))

    def _drop_answers(self, st: State, obj: str, near: str, level: str, tries: int = 24):
        """Floor spots beside `near` that IK reaches (the oracle's floor placement, spot given),
        seeded; each spot keeps the object inside the room and off the furniture's footprints."""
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
            return
        region = self.oracle.base_region(lvl)
        allowed = lambda x, y: region(x, y) and self.bounds.contains_base((x, y))
        riders = set(st.carried_with(obj))
        others = [st.footprint(n) for n in st.poses if n in cat and n not in riders and n not in (obj, near)
                  and cat[n].shape not in ("floor", "patch", "switch") and n != level
                  and abs(st.poses[n].z - base_z) < 0.05]
        (x0, x1), (y0, y1) = self.bounds.x, self.bounds.y
        room = Footprint(0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0)
        base = 0.5 * max(cat[near].size[0], cat[near].size[1]) + 0.5 * max(o.size[0], o.size[1])
        # seeded angles around the target, a little farther out after every 8 tries
        for k in range(tries):
            ext = base + (0.15, 0.25, 0.4)[min(k // 8, 2)]
            a = rng.uniform(0, 2 * math.pi)
            spot = Pose(np_.x + ext * math.cos(a), np_.y + ext * math.sin(a), base_z, np_.yaw)
            if not allowed(spot.x, spot.y):
                continue   # a spot behind the wall
            fp = Footprint(spot.x, spot.y, o.size[0] + 0.04, o.size[1] + 0.04, spot.yaw)
            if not room.contains(fp, margin=0.12) or any(fp.overlaps(f) for f in others):
                continue   # the object itself would stand in a wall or on furniture
            sol = ik.reach(gr.place_targets(o, spot), lvl.z, seed=self.seed + k, ignore=ignore, max_bases=3,
                           allowed=allowed)
            if sol is not None:   # a reachable spot; the held pose is solved by _place_ik
                yield ReachAnswer(True, sol, spot)

    # ---- the families -----------------------------------------------------------------
    def manip_solution(self, step: Step, sym: State, geo: GeoState,
                       answer: ReachAnswer | None = None, exclude: Sequence = ()) -> tuple[ReachAnswer, object]:
        """The oracle's answer and the IK solution a manipulation really starts from in `geo`
        (placed as actually held, refitted where the inflated world rejects the oracle's base);
        memoised so that the move before it drives to the very same base."""
        key = None
        exclude = tuple(exclude) + tuple(self._unreachable.get(geo.env_key(), ()))
        if answer is None:
            arm = tuple(np.round(geo.arm, 4)) if geo.grasp is not None else ()
            key = (step.action, step.args, geo.env_key(), arm, sym.robot_on(), tuple(exclude))
            hit = self._solutions.get(key)
            if hit is not None:
                return hit
        sk = skill_of(step)
        fam, a = sk.family, sk.args(step)
        tip = sk.works_with_tip(geo.grasp is not None)
        if tip:
            # a held tool works with its far end (the mop's head on the spill, a stick picked up
            # crosswise on the switch), as it is really held
            if sk.pulls:
                sol = self._tip_ik(sym, geo, a.target, "pull", self.pull_lands(step, sym, geo))
            else:
                sol = self._tip_ik(sym, geo, a.target, "press" if fam == "press" else "over")
            if sol is None:
                tool = geo.grasp.name
                raise StepFailure(f"IK cannot bring the tip of the held {tool} to {a.target} from level {sym.robot_on()}",
                                  self._blocked(step, sym))
            ans = ReachAnswer(True, sol)
        elif answer is not None:
            ans = answer
        else:
            try:
                ans = self.solution(step, sym, geo)
            except StepFailure:
                # the oracle reaches no spot with its own grasp (the spots it tries are taken):
                # free spots on / in the support, as the object is really held
                ans = self._held_place_answer(step, sym, geo, exclude)
                if ans is None:
                    raise
        sol = ans.solution
        if sk.wall and geo.grasp is not None:
            # the oracle presses the fingertips to the wall: lay the object itself flat on it
            X = self._tool_pose(np.r_[sol.base, sol.arm_q], sol.level_z)
            sol = None
            for point in self._wall_points(a.support, X.translation()):
                sol = self._wall_place_ik(sym, geo, a.support, point, exclude)
                if sol is not None or time.perf_counter() > self.deadline:
                    break
            if sol is None:
                raise StepFailure(f"IK cannot lay {a.target} flat on {a.support} as it is held",
                                  Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=ON, support=a.support,
                                          level=sym.robot_on()))
        elif fam == "place" and ans.place_pose is not None and geo.grasp is not None:
            # the oracle's IK may grasp differently: put the object down as it is actually held
            st = posed(sym, geo)
            drop = self._bin_drop(a.target, a.support, ans.place_pose) if sk.bin_drop else 0.0
            sol = None
            on_support = sk.relation is not None
            if not on_support or not self._spot_taken(st, geo, a.target, ans.place_pose, a.support):
                sol = self._place_ik(sym, geo, ans.place_pose, exclude, drop)
            if sol is None and on_support and not self.scene.catalogue[a.support].has("wall"):
                # the oracle's spot is taken (by the fruit placed before) or cannot be reached as
                # the object is really held: other free spots on / in the support, nearest first
                for k, spot in enumerate(self._free_place_spots(st, geo, a.target, sk.relation, a.support,
                                                                ans.place_pose)):
                    if k >= MAX_DROP_SPOTS or time.perf_counter() > self.deadline:
                        break
                    sol = self._place_ik(sym, geo, spot, exclude, drop)
                    if sol is not None:
                        ans = ReachAnswer(True, ans.solution, spot)
                        break
            if sol is None and sk.floor_spot:
                # the floor has other spots: try a few more as the object is really held
                st = posed(sym, geo)
                for k, alt in enumerate(self._drop_answers(st, a.target, a.support, sym.robot_on())):
                    if k == 0:
                        continue   # the spot just tried
                    if k > MAX_DROP_SPOTS or time.perf_counter() > self.deadline:
                        break
                    sol = self._place_ik(sym, geo, alt.place_pose, exclude, drop)
                    if sol is not None:
                        ans = alt
                        break
            if sol is None:
                raise StepFailure(f"IK cannot set {a.target} down at its spot as it is held",
                                  Blocked(Kind.CANNOT_PLACE, obj=a.target, relation=sk.relation or ON,
                                          support=a.support, level=sym.robot_on()))
        clips = fam == "pick" and not tip and self._pick_clips_arm(geo, a.target, sym, sol)
        if fam in ("pick", "press") and not tip and (exclude or clips or not self._fits(geo, sol, ())):
            # the oracle's base is fine on the real geometry but not on the planner's inflated
            # copy, or its approach / retreat failed (exclude): another base
            sol = self._refit(step, sym, geo, exclude) or (None if exclude or clips else sol)
            if sol is None:
                raise StepFailure(f"IK found no other grasp base for {a.target} from level {sym.robot_on()}",
                                  self._blocked(step, sym))
        out = (ans, sol)
        if key is not None:
            self._solutions[key] = out
        return out

    def manipulate(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState,
                   answer: ReachAnswer | None = None) -> tuple[list, GeoState]:
        """A pick / place / press / operate from the base of its IK solution; a pick or place
        whose approach, retreat or arm motion fails there is retried from other bases."""
        exclude: list = []
        for attempt in range(MAX_BASE_RETRIES + 1):
            ans, sol = self.manip_solution(step, sym, geo, answer, tuple(exclude))
            try:
                return self._manipulate_at(step, sym, geo, ans, sol)
            except StepFailure as f:
                retry = f.kind in RETRY_KINDS
                if (not retry or attempt == MAX_BASE_RETRIES or skill_of(step).family not in ("pick", "place")
                        or answer is not None or time.perf_counter() > self.deadline):
                    raise
                exclude.append(tuple(sol.base))
        raise AssertionError("unreachable")

    def _manipulate_at(self, step: Step, sym: State, geo: GeoState, ans: ReachAnswer, sol) -> tuple[list, GeoState]:
        sk = skill_of(step)
        fam, a = sk.family, sk.args(step)
        tip = sk.works_with_tip(geo.grasp is not None)
        if abs(sol.level_z - geo.level_z) > 1e-6:
            raise StepFailure(f"the IK solution stands at z={sol.level_z:.2f}, the robot at z={geo.level_z:.2f}",
                        Blocked(Kind.LEVEL_MISMATCH, level=sym.robot_on()))
        q_sol = np.r_[sol.base, sol.arm_q]
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        fits = tip or self._fits(geo, sol, ())
        segs = []
        if geo.grasp is not None:
            # a held tool's tip pose may need the tool raised to drive in (as _solve_tip found it)
            st_tip = posed(sym, geo) if tip else None
            arm = self._carry_arm(geo, sol, st_tip)
            if arm is not None:
                segs, geo = self.to_carry(geo, arm, q_sol[:3])
        if fits:
            s, geo = self.drive(geo, q_sol[:3], a.target)
        else:
            # the planner's inflated world rejects the base the real geometry admits: dock on the real one
            docked = self.dock_real(geo, q_sol[:3], a.target)
            if docked is None:
                raise StepFailure(f"the base pose IK found for {step.action}({', '.join(step.args)}) collides as the robot drives "
                                  "there (arm in its travel posture)", self._blocked(step, sym))
            s, geo = docked
            q_sol[:3] = geo.base
        segs += s
        # a drive may end a turn away from the target's yaw (an unwrapped path); the approach and
        # the back-off poses keep the base still, not spinning it a full turn with the arm out
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        obj = a.target
        touch: tuple[str, ...] = (obj,)
        held = geo.grasp
        if held is not None and fam in ("press", "operate"):
            touch = touch + held.names
        X = self._tool_pose(q_sol, geo.level_z)
        back = -APPROACH * X.rotation().matrix()[:, 2]
        if tip and fam == "press":
            # off the switch along the held tool's axis
            from drake_scenes import grasps as gr
            _, axis = gr.held_tip(self.scene.catalogue[held.name].size, self._held_in_tool(held))
            back = -APPROACH * (X.rotation().matrix() @ axis)
        up = np.array([0.0, 0.0, LIFT])
        if sk.wall:
            # onto the wall and off it again along its normal
            back = APPROACH * self.wall_normal(a.support)
            up = LIFT * self.wall_normal(a.support)
        st_ik = posed(sym, geo)
        held_names = held.names if held else ()
        # a shorter back-off when the full one finds no IK
        offs = [frac * (up if fam == "place" or (tip and fam != "press") else back) for frac in (1.0, 0.5, 0.25)]
        if tip and sk.pulls:
            # at the top of its reach (a high top) the arm cannot lower the stick's tip onto the
            # object: it slides the tip onto it along the stick
            offs = offs[:1] + [self.pull_back(geo, q_sol, obj)]
        pre, real_pre = self._back_off(geo, st_ik, q_sol, offs, touch + held_names)
        if pre is None and real_pre is None and fam == "pick":
            # a pick's fingers start outside the object, as the oracle's approach check has them:
            # solved again counting it (ignored, a part's edge grasp backed off with a fingertip
            # still in the part's top, and no pre-grasp posture was free)
            pre, real_pre = self._back_off(geo, st_ik, q_sol, offs, held_names)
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
            geo = geo.picked(grasp)
            s, geo = self._lift_off(geo, st_ik, q_sol, up, back, grasp, touch, obj)
            segs += s
        elif fam == "place":
            g = geo.grasp
            if g is None:
                raise StepFailure(f"{step} needs {obj} in the hand", Blocked(Kind.NOT_HOLDING, obj=obj))
            X_WO = self._gripper_pose(geo.q, geo.level_z) @ RigidTransform(np.reshape(g.X_GO, (4, 4)))
            if sk.wall:
                # glued flat on the wall where the hand lets go: its geometry rests tilted there
                geo = geo.released(*self._stuck_rest(g, X_WO, a.support))
            else:
                geo = geo.released(self._rest_poses(g, X_WO, ans.place_pose, consumed=False))
            back_q = self._retreat_pose(sym, st_ik, geo, q_sol, (back, up), g.names)
            if back_q is None:
                raise StepFailure(f"IK found no retreat pose after {step}", Blocked(Kind.NO_RETREAT, obj=obj))
            s, geo = self.straight(geo, back_q, "retreat", None, g.names)
            segs += s
        elif sk.pulls and tip:
            # the stick's tip drags the object off its support: it now rests on the floor below
            s, geo = self.pull(step, sym, st_ik, geo, q_sol, touch)
            segs += s
        else:
            s, geo = self.straight(geo, pre, "retreat", geo.grasp, touch)
            segs += s
            if fam == "operate":
                segs.append(self._hold(geo, OPERATE_SECONDS))
        s, geo = self.travel_arm(geo, st_ik)
        self._clear_at_end(step, geo)
        return segs + s, geo

    def _retreat_pose(self, sym: State, st_ik: State, geo: GeoState, q_sol: np.ndarray, offsets,
                      names: Sequence[str]) -> np.ndarray | None:
        """The hand backed off what it let go (`names`) by the first of `offsets` IK reaches, solved
        again counting it where it rests when that pose touches something on the real geometry."""
        first = None
        st_rest = posed(sym, geo)
        self.val.sync(geo, None)      # (offset IK leaves the real-geometry checker as it is)
        for off in offsets:
            q = self.offset_config(st_ik, q_sol, geo.level_z, off, names)
            if q is None:
                continue
            if first is None:
                first = q
            if self.val.free(q, geo.level_z):
                return q
            q = self.offset_config(st_rest, q_sol, geo.level_z, off, ())
            if q is not None and self.val.free(q, geo.level_z):
                return q
        return first

    def _back_off(self, geo: GeoState, st_ik: State, q_sol: np.ndarray, offsets, ignore: Sequence[str]):
        """(pre, real): the first tool move of `offsets` from q_sol whose posture the planner's world
        admits, and the first only the real geometry admits (a held box just above the floor)."""
        real = None
        for off in offsets:
            cand = self.offset_config(st_ik, q_sol, geo.level_z, off, ignore)
            if cand is None:
                continue
            if self._valid(geo, geo.grasp)(cand):
                return cand, real
            if real is None:
                self.val.sync(geo, geo.grasp)
                if self.val.free(cand, geo.level_z):
                    real = cand
        return None, real

    def _clear_at_end(self, step: Step, geo: GeoState) -> None:
        """The robot must end a manipulation touching nothing on the real geometry (what the
        validator checks after every step): a retreat that ends inside what was just put down
        fails here, and `manipulate` tries another base, instead of the whole plan failing
        validation after it was refined."""
        self.val.sync(geo, geo.grasp)
        if not self.val.free(geo.q, geo.level_z):
            raise StepFailure(f"the robot still touches something at the end of {step} (real geometry)",
                              Blocked(Kind.NO_RETREAT, obj=step.args[0]))

    def _lift_off(self, geo: GeoState, st_ik: State, q_sol: np.ndarray, up: np.ndarray, back: np.ndarray,
                  grasp: Grasp, touch: Sequence[str], obj: str) -> tuple[list, GeoState]:
        """Lift a just-grasped object off its support: straight up, else (a tall carton under
        the next shelf board) a little up and then back out along the approach."""
        names = grasp.names + tuple(touch)
        failure = StepFailure(f"IK found no lift pose for {obj}", Blocked(Kind.NO_RETREAT, obj=obj))
        # out of a shelf compartment: horizontally towards the arm's mount (checked on the real
        # geometry; the planner's inflated copy seldom admits a carton between two boards)
        p = self._tool_pose(q_sol, geo.level_z).translation()
        mount = np.array([q_sol[0] + rm.ARM_MOUNT_X * math.cos(q_sol[2]), q_sol[1] + rm.ARM_MOUNT_X * math.sin(q_sol[2]), p[2]])
        out = mount - p
        out = out / max(float(np.linalg.norm(out)), 1e-6)
        candidates = [(up,), (0.5 * up,), (0.3 * up, 0.3 * up + back)]
        candidates += [(0.3 * up, 0.3 * up + d * out) for d in (0.3, 0.2)]
        fallback = None
        for moves in candidates:
            start, out, ok = geo, [], True
            for k, off in enumerate(moves):
                q = self.offset_config(st_ik, q_sol, geo.level_z, off, names)
                if q is None:
                    ok = False
                    break
                try:
                    s, start = self.straight(start, q, "retreat", grasp, grasp.names,
                                             contact=LIFT_CONTACT if k == 0 else 0.0)
                except StepFailure as f:
                    failure, ok = f, False
                    break
                out += s
            if ok:
                # the drive that follows plans on the inflated copy: prefer an end it admits
                if self._valid(start, grasp)(start.q):
                    return out, start
                if fallback is None:
                    fallback = (out, start)
        if fallback is not None:
            return fallback
        raise failure

    def push(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """Push `o` next to `y`: the gripper takes `o` by its rim, the base drives with it held
        (it collides on the way) and sets it down on the floor beside `y`."""
        o, y, f = step.args
        segs, geo = self.manipulate(i, Step("pick_up", (o, f), 0.0), sym, sym_after, geo)
        s, geo = self.manipulate(i, Step("drop", (o, y, f), 0.0), sym, sym_after, geo)
        return segs + s, geo


    def _grasp(self, geo: GeoState, obj: str, sym: State, q9=None) -> Grasp:
        X_WG = self._gripper_pose(geo.q if q9 is None else q9, geo.level_z)
        X_WO = pose_to_transform(geo.poses[obj])
        riders = [r for r in sym.carried_with(obj) if r in geo.poses]
        X_OW = X_WO.inverse()
        return Grasp(obj, to_matrix((X_WG.inverse() @ X_WO).GetAsMatrix4()),
                     tuple((r, to_matrix((X_OW @ pose_to_transform(geo.poses[r])).GetAsMatrix4())) for r in riders))

    def _stuck_rest(self, g: Grasp, X_WO: RigidTransform, wall: str) -> tuple[dict, dict]:
        """Where a sheet let go at X_WO (about flat against `wall`, a little off it) stays stuck:
        turned about its centre until its thinnest axis lies along the wall's normal (IK leaves
        it ~1 degree off, 1 cm over a sheet's width), then pressed along the normal until its
        back lies STUCK_GAP off the face. The resting Poses (origin and heading) and the full
        transforms of it and its riders."""
        cat = self.scene.catalogue
        n = self.wall_normal(wall)
        wp, w = self.scene.poses[wall], cat[wall]
        face = np.array([wp.x, wp.y, 0.0]) + n * (0.5 * w.size[1])
        size = np.asarray(cat[g.name].size, dtype=float)
        a = X_WO.rotation().matrix()[:, int(np.argmin(size))]
        # the smallest turn taking the thin axis onto the normal (about a x n), about the centre
        axis = np.cross(a, np.sign(a @ n) * n)
        angle = math.asin(min(1.0, float(np.linalg.norm(axis))))
        turn = RotationMatrix(AngleAxis(angle, axis / np.linalg.norm(axis))) if angle > 1e-9 else RotationMatrix()
        mid = np.array([0.0, 0.0, 0.5 * size[2]])       # the box's centre in its own frame
        R = (turn @ X_WO.rotation()).matrix()
        p = X_WO.multiply(mid) - R @ mid
        l, wd, h = size
        corners = np.array([[sx * 0.5 * l, sy * 0.5 * wd, z] for sx in (-1, 1) for sy in (-1, 1) for z in (0.0, h)])
        gap = float(np.min((corners @ R.T + p - face) @ n))
        X_rest = RigidTransform(RotationMatrix(R), p - (gap - STUCK_GAP) * n)
        out = {g.name: X_rest}
        for r, m in g.riders:
            out[r] = X_rest @ RigidTransform(np.reshape(m, (4, 4)))
        return ({k: pose_of(X_k) for k, X_k in out.items()},
                {k: to_matrix(X_k.GetAsMatrix4()) for k, X_k in out.items()})

    def _rest_poses(self, g: Grasp, X_WO: RigidTransform, place_pose: Pose | None, consumed: bool) -> dict:
        """Where the released objects settle: upright at the oracle's spot (or under the gripper);
        a stuck sheet settles by `_stuck_rest` instead."""
        if consumed:
            return {n: Pose(PARK.x, PARK.y, PARK.z - 2.0 * k, 0.0) for k, n in enumerate(g.names)}
        p = pose_of(X_WO)
        rest = place_pose if place_pose is not None else p
        # the riders go where the hand really turned the carrier (a box set down a half turn from
        # the oracle's spot is the same box, but the brick inside it is across it)
        X_new = pose_to_transform(Pose(rest.x, rest.y, rest.z, p.yaw))
        out = {g.name: rest}
        for r, m in g.riders:
            out[r] = pose_of(X_new @ RigidTransform(np.reshape(m, (4, 4))))
        return out

