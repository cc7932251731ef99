"""A held thing's postures: the far end of a held tool at its target (whole-body IK from the
grasp actually used), and the carry posture the robot drives in (mixed into the Refiner)."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from planners.blocked import StepFailure
from planners.geo_state import GeoState, Grasp
from planners.motion import PlanStats, plan_whole_body
from planners.refine.common import LIFT, posed
from planners.refine.motions import segment
from tamp.state import State

STANDOFFS = (0.3, 0.45, 0.6)   # m straight behind a base where a held object's carry posture may change


class HeldMixin:
    """Tool-tip IK and carry postures (mixed into the Refiner)."""

    def _tip_ik(self, sym: State, geo: GeoState, obj: str, mode: str = "over", accept=None):
        """Whole-body IK putting the far end of the held tool just above `obj` (mode "over"), on
        the switch `obj` ("press") or level over `obj` to drag it ("pull"), as the tool is really
        held (base ring, seeded); `accept`: a further test of a posture q9 (a pull's landing
        spot, which the state and `obj` decide, so the memo's key leaves it out)."""
        key = (geo.env_key(), obj, sym.robot_on(), mode)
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
                    # (_carry_arm; a pull drives in with the arm as it is); then works there (a
                    # tip on a wall switch is inside the planner's inflated wall, a pulling stick
                    # lies on its inflated support: IK's real geometry answers for the posture,
                    # its arm motion is planned on the real one)
                    q = None if sol is None else np.r_[sol.base, sol.arm_q]
                    if (sol is not None and (mode != "over" or real_free(q))
                            and (self.cx.valid(geo, g, (obj,))(np.r_[sol.base, geo.arm]) if mode == "pull"
                                 else self._carry_arm(geo, sol, st) is not None)
                            and (accept is None or accept(q))):
                        found = sol
                        break
        finally:
            ik.detach()
        self.cx.account("ik_s", t0)
        return found

    def _held_hits_robot(self, geo: GeoState, g: Grasp, q9: np.ndarray, z: float) -> bool:
        """Whether an object held with `g` overlaps the robot's own links at q9 (planner's world)."""
        self.cx.fast.sync(geo, g)
        names = tuple(n + "/" for n in g.names)
        for a, b in self.cx.fast.fc.colliding_pairs(q9, z):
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
                if pre is not None and self.cx.valid(geo, g)(pre) and not self._held_hits_robot(geo, g, pre, sol.level_z):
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
