"""A held thing's postures: the far end of a held tool at its target (whole-body IK from the
grasp actually used), the carry posture the robot drives in, ring IK solutions for setting it
down, and the grasp of a just-taken object."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from planners.blocked import StepFailure
from drake_scenes.world import pose_to_transform
from planners.geo_state import GeoState, Grasp, to_matrix
from planners.motion import PlanStats, plan_whole_body
from planners.refine.common import LIFT, posed
from planners.refine.context import StepContext
from planners.refine.motions import Motions, segment
from tamp.state import State

STANDOFFS = (0.3, 0.45, 0.6)   # m straight behind a base where a held object's carry posture may change


def _excluded(base: Sequence[float], exclude: Sequence) -> bool:
    """Whether `base` is (within 5 cm) one of the bases already tried."""
    return any(math.hypot(base[0] - b[0], base[1] - b[1]) < 0.05 and abs(math.remainder(base[2] - b[2], 2 * math.pi)) < 0.1
               for b in exclude)


RING_SEEDS: int | None = 2   # arm seeds per ring base in the refiner's own IK (None: all; see Held.ring_solutions)


def ring_near_first(geo: GeoState, bases, centre) -> list:
    """Ring bases ring by ring (the inner rings reach best), the robot's side first on each: a
    short drive, and seldom one into a pocket between furniture the robot cannot drive into."""
    def key(b):
        ring = round(math.hypot(b[0] - centre[0], b[1] - centre[1]) / 0.1)
        return ring, math.hypot(b[0] - geo.base[0], b[1] - geo.base[1])
    return sorted(bases, key=key)


class Held:
    """What the robot does with what it holds or is about to take: a held tool's tip IK, the
    carry posture it drives in (and the change to it), ring IK solutions for setting a held
    thing down, whether a solution's base fits, the grasp of a just-taken object.
    Depends on the StepContext and the Motions."""

    def __init__(self, cx: StepContext, motions: Motions):
        self.cx, self.motions = cx, motions

    def tip_ik(self, sym: State, geo: GeoState, obj: str, mode: str = "over", accept=None, variant: str = ""):
        """Whole-body IK putting the far end of the held tool just above `obj` (mode "over"), on
        the switch `obj` ("press") or level over `obj` to drag it ("pull"), as the tool is really
        held (base ring, seeded); `accept`: a further test of a posture q9 (a pull's landing
        spot, which the state and `obj` decide, so the memo's key leaves it out; `variant` names
        a stricter test apart)."""
        key = (geo.env_key(), obj, sym.robot_on(), mode, variant)
        if key not in self.cx.memos.tips:
            self.cx.memos.tips[key] = self._solve_tip(sym, geo, obj, mode, accept)
        return self.cx.memos.tips[key]

    def _solve_tip(self, sym: State, geo: GeoState, obj: str, mode: str = "over", accept=None):
        from drake_scenes import grasps as gr
        from drake_scenes.ik import Attachment
        t0 = time.perf_counter()
        g = geo.grasp
        cat = self.cx.scene.catalogue
        st = posed(sym, geo)
        world, ik = self.cx.oracle.ik_world(st)
        X_TO = self.cx.held_in_tool(g)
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
        lvl = self.cx.oracle.level(st, sym.robot_on())
        ignore = [gid for n in (obj,) + g.names + lvl.ignore if n in world.geometry_ids
                  for gid in world.geometry_ids[n]]
        # the held tool collides in IK too (as a box in the gripper)
        box = RigidTransform(X_TO) @ RigidTransform([0.0, 0.0, 0.5 * size[2]])
        ik.attach([Attachment("box", tuple(float(v) for v in size), box)])

        def real_free(q9: np.ndarray) -> bool:
            # the posture on the real geometry, `obj` ignored: it is reached by the straight
            # approach, checked there (as a pick's grasp); the planner's 2 cm inflation of the
            # next part in a row rejected every welder posture over the middle one
            self.cx.real.sync(geo, g, (obj,))
            return self.cx.real.fc.free(q9, geo.level_z)

        rng = np.random.default_rng(self.cx.seed)
        found = None
        try:
            reach = float(np.linalg.norm(tip))
            # a wall switch has furniture before it more often than a spill has, and a pulled thing
            # lies far across its support (the stick reaches over it): farther rings too
            rings = (0.45, 0.6, 0.75, 0.9, 1.05) if mode != "over" else (0.45, 0.6, 0.75)
            radii = tuple(r + 0.6 * reach for r in rings)
            bases = ik.base_ring(targets[0].centre[:2], lvl.z, rng, count=12, radii=radii,
                                 allowed=self.cx.oracle.base_region(lvl))
            for base in bases:
                if time.perf_counter() > self.cx.deadline or found is not None:
                    break
                # one target at a time: the turned targets are the second chance from the same
                # base (a welder's broad side by the next part)
                for target in targets:
                    # (a ring: its other bases are the second chance; but a stick reaching up over
                    # a high top's edge touches it from every base, and the repair lifts it clear)
                    sol = ik.reach([target], lvl.z, seed=self.cx.seed, ignore=ignore, bases=[base],
                                   repair=mode == "pull", repairs=1)
                    # the robot drives to the base with the arm as it is or, where that arm hits
                    # what the target stands on, with the tool raised above its tip pose
                    # (carry_arm; a pull drives in with the arm as it is); then works there (a
                    # tip on a wall switch is inside the planner's inflated wall, a pulling stick
                    # lies on its inflated support: IK's real geometry answers for the posture,
                    # its arm motion is planned on the real one)
                    q = None if sol is None else np.r_[sol.base, sol.arm_q]
                    if (sol is not None and (mode != "over" or real_free(q))
                            and (self.cx.valid(geo, g, (obj,))(np.r_[sol.base, geo.arm]) if mode == "pull"
                                 else self.carry_arm(geo, sol, st) is not None)
                            and (accept is None or accept(q))):
                        found = sol
                        break
        finally:
            ik.detach()
        self.cx.account("ik_s", t0)
        return found

    def held_hits_robot(self, geo: GeoState, g: Grasp, q9: np.ndarray, z: float) -> bool:
        """Whether an object held with `g` overlaps the robot's own links at q9 (planner's world)."""
        self.cx.fast.sync(geo, g)
        names = tuple(n + "/" for n in g.names)
        for a, b in self.cx.fast.fc.colliding_pairs(q9, z):
            if (a.startswith(names) and b.startswith("mobile_ur5::")) or (
                    b.startswith(names) and a.startswith("mobile_ur5::")):
                return True
        return False

    def carry_arm(self, geo: GeoState, sol, sym: State | None = None, away=None) -> np.ndarray | None:
        """The arm posture the robot drives to `sol`'s base in, holding what it holds: the carry
        posture it has, else (a wide object held far out would hit what the spot stands by) the
        pre-place posture, the object lifted LIFT above its spot (moved `away` from a wall);
        None when neither fits there.
        Memoised per solution, so the move before a place drives in the same posture."""
        g = geo.grasp
        if g is None:
            return np.asarray(rm.Q_TUCKED)
        key = (tuple(sol.base), tuple(sol.arm_q), tuple(np.round(geo.arm, 6)), geo.env_key())
        if key in self.cx.memos.carry:
            return self.cx.memos.carry[key]
        out = None
        if self.cx.valid(geo, g)(np.r_[sol.base, geo.arm]):
            out = np.asarray(geo.arm, dtype=float)
        elif sym is not None:
            q = np.r_[sol.base, sol.arm_q]
            d = np.array([0.0, 0.0, 1.0]) if away is None else np.asarray(away, dtype=float)
            for dz in (LIFT, 2.0 * LIFT):
                pre = self.motions.offset_config(sym, q, sol.level_z, dz * d, g.names)
                if pre is not None and self.cx.valid(geo, g)(pre) and not self.held_hits_robot(geo, g, pre, sol.level_z):
                    out = pre[3:]
                    break
        self.cx.memos.carry[key] = out
        return out

    def to_carry(self, geo: GeoState, arm: np.ndarray, base: Sequence[float]) -> tuple[list, GeoState]:
        """Change the carry posture to `arm` before driving to `base`: here when it fits here,
        else one whole-body motion straight to (base, arm), else at a standoff behind `base`."""
        if np.max(np.abs(geo.arm - arm)) < 1e-9:
            return [], geo
        if self.cx.valid(geo, geo.grasp)(np.r_[geo.base, arm]):
            try:
                return self.motions.arm_to(geo, arm)
            except StepFailure:
                pass
        valid = self.cx.valid(geo, geo.grasp)
        goal = np.r_[np.asarray(base, dtype=float), arm]
        goal[2] = geo.base[2] + math.remainder(goal[2] - geo.base[2], 2 * math.pi)
        t0, st = time.perf_counter(), PlanStats("whole_body")
        path = plan_whole_body(geo.q, goal, valid, self.cx.bounds, seed=self.cx.next_seed(), time_limit=self.cx.limit(),
                               simplify_path=self.cx.simplify, stats=st)
        self.cx.count_motion(st, t0)
        if path is None:
            return self._carry_at_standoff(geo, arm, base)
        return [segment("whole_body", path, geo, geo.grasp, (), "whole_body:" + st.method)], geo.with_q(path.goal)

    def _carry_at_standoff(self, geo: GeoState, arm: np.ndarray, base: Sequence[float]) -> tuple[list, GeoState]:
        """Drive in the posture the robot has to a standoff straight behind `base` where both
        postures fit, and change to `arm` there (the milk held for the pick posture would hit the
        fridge's shelf at the place base; raised for the place it fits nowhere on the way).
        Nothing when no standoff works: the robot drives in the posture it has (the drive then
        names what fails)."""
        valid = self.cx.valid(geo, geo.grasp)
        b = np.asarray(base, dtype=float)
        u = np.array([math.cos(b[2]), math.sin(b[2])])
        for back in STANDOFFS:
            stand = np.r_[b[:2] - back * u, b[2]]
            if not (self.cx.bounds.contains_base(stand) and valid(np.r_[stand, geo.arm]) and valid(np.r_[stand, arm])):
                continue
            try:
                s1, g1 = self.motions.drive(geo, stand, "a standoff")
                s2, g2 = self.motions.arm_to(g1, arm)
            except StepFailure:
                continue
            return s1 + s2, g2
        return [], geo

    def ring_solutions(self, geo: GeoState, ik, targets, lvl, ignore, centre, count: int, radii, exclude, rng,
                        approach: float = 0.0, approach_ignore: Sequence = ()):
        """IK solutions for `targets` from seeded ring bases around `centre` (inner rings and the
        robot's side first), skipping the bases in `exclude`, until the refinement's deadline;
        `approach`: only grasps the tool can back off from by that much (ArmIK.approachable)."""
        region = self.cx.oracle.base_region(lvl)
        bases = [b for b in ring_near_first(geo, ik.base_ring(centre[:2], lvl.z, rng, count=count,
                                                                    allowed=region, radii=radii), centre)
                 if not _excluded(b, exclude)]
        # standing where the base cannot move (a climbable's top), its one base gets every arm
        # seed and IK's collision repair: there is no other base to try
        fixed = getattr(region, "bases", None) is not None
        # without IK's collision repair (a second solve under a minimum-distance constraint:
        # ~70 ms against ~5 ms, and 3 of 167 such solves succeeded over four plans): the ring's
        # other bases are the better second chance (home/1 cubes: IK 10.3 s -> 3.1 s). So are they
        # for the third and fourth arm seeds: in home/1 cubes they solved 2 of 47 (base, target)
        # pairs for half of the ~440 solves (RING_SEEDS)
        for base in bases:
            if time.perf_counter() > self.cx.deadline:
                return
            sol = ik.reach(targets, lvl.z, seed=self.cx.seed, ignore=ignore, bases=[base], repair=fixed,
                           seeds=None if fixed else RING_SEEDS, approach=approach, approach_ignore=approach_ignore)
            if sol is not None:
                yield sol

    def held_solutions(self, geo: GeoState, st: State, ik, targets, lvl, ignore, centre, count: int, radii,
                        exclude, rng, away=None):
        """Ring IK solutions for setting the held object down that the robot can use: the object
        clear of the robot's links (IK ignores it: a wide box by the chassis) and of everything at
        its spot on the real geometry (a chair against the wall), with a posture to drive in."""
        g = geo.grasp
        for sol in self.ring_solutions(geo, ik, targets, lvl, ignore, centre, count, radii, exclude, rng):
            q = np.r_[sol.base, sol.arm_q]
            if self.held_hits_robot(geo, g, q, lvl.z):
                continue
            self.cx.val.sync(geo, g)
            if not self.cx.val.free(q, lvl.z):
                continue
            if self.carry_arm(geo, sol, st, away=away) is None:
                continue
            yield sol


    def fits(self, geo: GeoState, sol, touch: Sequence[str]) -> bool:
        """Whether the planner's inflated world admits driving to `sol`'s base (the reach itself ends
        in a straight approach checked on the real geometry: fingers near a table top are fine);
        `touch`: names the drive may ignore (callers pass none: drive() ignores nothing)."""
        if geo.grasp is not None and not touch:
            key = (tuple(sol.base), tuple(sol.arm_q), tuple(np.round(geo.arm, 6)), geo.env_key())
            if key in self.cx.memos.carry:
                return self.cx.memos.carry[key] is not None
        arm = geo.arm if geo.grasp is not None else np.asarray(rm.Q_TUCKED)
        return bool(self.cx.valid(geo, geo.grasp, touch)(np.r_[sol.base, arm]))

    def pick_clips_arm(self, geo: GeoState, obj: str, sym: State, sol) -> bool:
        """Whether the object, taken as `sol` grasps it, overlaps the arm beyond the fingers
        (IK lets the robot touch the object it grasps: a forearm through a carton on a shelf)."""
        if obj not in geo.poses:
            return False
        q = np.r_[sol.base, sol.arm_q]
        return self.held_hits_robot(geo, self.grasp(geo, obj, sym, q), q, sol.level_z)

    def grasp(self, geo: GeoState, obj: str, sym: State, q9=None) -> Grasp:
        """The grasp of `obj` with the robot at q9 (default: where it is), the fingers closed on it."""
        X_WG = self.cx.gripper_pose(geo.q if q9 is None else q9, geo.level_z)
        X_WO = pose_to_transform(geo.poses[obj])
        riders = [r for r in sym.carried_with(obj) if r in geo.poses]
        X_OW = X_WO.inverse()
        X_GO = X_WG.inverse() @ X_WO
        return Grasp(obj, to_matrix(X_GO.GetAsMatrix4()),
                     tuple((r, to_matrix((X_OW @ pose_to_transform(geo.poses[r])).GetAsMatrix4())) for r in riders),
                     self.closed_opening(obj, X_GO))

    def closed_opening(self, obj: str, X_GO: RigidTransform) -> float:
        """Where the fingers stop closing on `obj` held at X_GO: the first pad's contact, when both
        fingers start outside it and it lies between them on both sides of the axis; else the open
        gripper (a grasp through solid geometry or by one side of a rim: docs/gripper.md)."""
        from drake_scenes.closing import close_on
        from drake_scenes.shapes import object_geometry

        key = (obj, tuple(np.round(X_GO.GetAsMatrix4()[:3].ravel(), 5)))
        memo = self.cx.memos.openings
        if key not in memo:
            c = close_on(object_geometry(self.cx.scene.catalogue[obj], 0.0).all_parts(), X_GO)
            memo[key] = c.opening if c.clear and min(c.stops) > 0.0 else rm.GRIPPER_OPENING
        return memo[key]
