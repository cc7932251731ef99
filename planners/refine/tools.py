"""Factory refiners for tools and heavy things: a board against a wall, fasteners, drive / drill,
fuel, the ramp set against the upper level, crates placed from a stand-off.

Built from the shared motions (drive, arm_to, straight, offset_config) and the manipulation
refiners (`ManipMixin.manipulate`, `_tip_ik`, `_grasp`): an insert is a place at a spot chosen
here (the fastener standing in the board's top edge: object poses carry only a yaw, so a
fastener cannot lie horizontal in the board's face); drive / drill are operate steps (the held
tool's far end at the target, held); a board, a crate and the fuel reach their spot with the
arm raised at a stand-off and the base driving straight in (the travel posture does not fit
beside a wall with a 1 m board held out); the ramp is taken by its slope, lifted just clear,
carried by the base against a side of the upper level and set down.
"""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes.grasps import ToolTarget
from drake_scenes.reach import ReachAnswer
from drake_scenes.world import pose_to_transform
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.refine.common import posed
from planners.refine.placing import rest_poses
from planners.refine.skills import skill_of
from planners.refine.motions import hold
from tamp.plan import Step
from tamp.footprint import Footprint
from tamp.ramps import ASIDE_MARGIN, RAMP_BEHIND, RAMP_GAP, aside_spots, ramp_spots, ramp_zone
from tamp.state import ON, Pose, State

__all__ = ["ToolMixin", "RAMP_GAP"]   # RAMP_GAP lives in tamp.ramps; the tests read it here

# m: a board set against a wall stops this short of its face: the gripper's fingers are fixed
# 0.13 m apart, so the one on the wall side stays between them (its outer face lies 0.085 m
# from the grip's middle); the smallest gap IK finds clear of the wall wins
WALL_GAPS = (0.07, 0.085, 0.1)
STANDOFFS = (0.35, 0.5, 0.7)   # m: how far behind a wall place's base the arm is raised
RAMP_HOLD = 0.3       # m: the gripper holds the ramp's slope this far up from its low end
# a ramp placed against the upper level drives to at most this many of its free spots, none within
# RAMP_RETRY_GAP of one whose drive failed (a side has ~30 spots; a path that fails to one fails to
# its neighbours too, at up to PER_MOTION_LIMIT s each)
RAMP_DRIVES = 4
RAMP_RETRY_GAP = 0.6  # m
MAX_ASIDE_SPOTS = 6   # floor spots tried for a thing moved aside (tamp.ramps.aside_spots)


def _face_normal(yaw: float, towards: Sequence[float], at: Sequence[float]) -> np.ndarray:
    """The unit horizontal normal of a slab (local y at `yaw`... its thin local axis) facing `towards`."""
    n = np.array([-math.sin(yaw), math.cos(yaw)])
    if float(np.dot(n, np.asarray(towards[:2]) - np.asarray(at[:2]))) < 0.0:
        n = -n
    return n


class ToolMixin:
    """hold_against, insert_*, drive and drill steps (mixed into the Refiner)."""

    def heavy_place(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """A heavy object (a crate) put on / in its support: the plain place first; where the travel
        posture cannot reach the place base with the crate held out, the arm is raised into the
        release posture at a stand-off and the base drives straight in (`place_by_approach`)."""
        try:
            return self.manip.manipulate(i, step, sym, sym_after, geo)
        except StepFailure as f:
            if f.kind is Kind.TIMEOUT:
                raise
            first = f
        try:
            ans = self.manip.solution(step, sym, geo)
        except StepFailure:
            raise first from None
        if ans.place_pose is None:
            raise first
        try:
            return self.place_by_approach(step, sym, geo, [ans.place_pose] + self._free_spots(step, sym, geo),
                                           first.blocked)
        except StepFailure as f:
            if f.kind is Kind.TIMEOUT:
                raise
            sp = ans.place_pose
            raise StepFailure(f"{first.reason}; from a stand-off to ({sp.x:.2f}, {sp.y:.2f}, {sp.z:.2f}): {f.reason}",
                              first.blocked) from None

    def _free_spots(self, step: Step, sym: State, geo: GeoState, count: int = 6) -> list[Pose]:
        """Seeded free spots for the held object on its support, nearest the robot first."""
        from drake_scenes import grasps as gr
        from tamp.scenes import support_surface
        obj, support = step.args[0], step.args[1]
        cat = self.cx.scene.catalogue
        st = posed(sym, geo)
        states = {n: {"open": bool(geo.joints.get((n, "open"), False)), "up": bool(geo.joints.get((n, "up"), False))}
                  for n in st.poses}
        rel = "in" if skill_of(step).relation == "in" else "on"
        surf = support_surface(cat, st.poses, states, support, rel, None)
        others = [st.footprint(n) for n in st.supported_by(support) if n != obj and n in geo.poses]
        spots = gr.free_spots(cat[obj], surf.rect, surf.z, others, np.random.default_rng(self.cx.seed), count=count)
        return sorted(spots, key=lambda p: float(np.hypot(p.x - geo.base[0], p.y - geo.base[1])))

    # ---- places at chosen spots ----------------------------------------------------
    def place_at_spots(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState,
                        spots: Sequence[Pose], blocked: Blocked) -> tuple[list, GeoState]:
        """A place of the held object at the first spot whose whole motion refines."""
        if geo.grasp is None or geo.grasp.name != step.args[0]:
            raise StepFailure(f"{step} needs {step.args[0]} in the hand", Blocked(Kind.NOT_HOLDING, obj=step.args[0]))
        why = "no spot"
        for spot in spots:
            try:
                return self.manip.manipulate(i, step, sym, sym_after, geo, answer=ReachAnswer(True, None, spot))
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                why = f.reason
        raise StepFailure(f"{step}: no spot refines ({why})", blocked)

    def place_by_approach(self, step: Step, sym: State, geo: GeoState, spots: Sequence[Pose],
                           blocked: Blocked) -> tuple[list, GeoState]:
        """Put a wide held object (a board) at a spot by a wall: IK for the release pose, the arm
        raised into that posture at a stand-off behind its base, the base straight in, release,
        straight back out. (The travel posture cannot reach a wall base with a 1 m board held out.)"""
        from drake_scenes import grasps as gr
        g = geo.grasp
        if g is None or g.name != step.args[0]:
            raise StepFailure(f"{step} needs {step.args[0]} in the hand", Blocked(Kind.NOT_HOLDING, obj=step.args[0]))
        t0 = time.perf_counter()
        st = posed(sym, geo)
        world, ik = self.cx.oracle.ik_world(st)
        lvl = self.cx.oracle.level(st, sym.robot_on())
        X_GT = self.cx.world.robot.tool_frame.GetFixedPoseInBodyFrame()
        X_OG = RigidTransform(np.reshape(g.X_GO, (4, 4))).inverse()
        ignore = [gid for n in g.names if n in world.geometry_ids for gid in world.geometry_ids[n]]
        # the release pose holds the board just above the floor: only the real geometry admits it
        self.cx.val.sync(geo, g)
        z_lvl = geo.level_z
        held_valid = lambda q: self.cx.val.free(q, z_lvl)
        rng = np.random.default_rng(self.cx.seed)
        why = "IK found no release pose"
        for spot in spots:
            targets = []
            for turn in (0.0, math.pi):
                X_WT = pose_to_transform(Pose(spot.x, spot.y, spot.z + gr.PLACE_LIFT, spot.yaw + turn)) @ X_OG @ X_GT
                p, R = X_WT.translation(), X_WT.rotation().matrix()
                targets.append(ToolTarget("place_held", tuple(p - 0.004), tuple(p + 0.004),
                                          (((0.0, 0.0, 1.0), tuple(R[:, 2]), 0.0, 0.02),
                                           ((0.0, 1.0, 0.0), tuple(R[:, 1]), 0.0, 0.02))))
            for base in ik.base_ring(targets[0].centre[:2], lvl.z, rng, count=14, allowed=self.cx.oracle.base_region(lvl),
                                     radii=(0.45, 0.55, 0.65, 0.75, 0.9)):
                if time.perf_counter() > self.cx.deadline:
                    raise StepFailure("no time left within the refinement time limit", Blocked(Kind.TIMEOUT))
                sol = ik.reach(targets, lvl.z, seed=self.cx.seed, ignore=ignore, bases=[base], repair=False)
                if sol is None:
                    continue
                q_sol = np.r_[sol.base, sol.arm_q]
                q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
                self.cx.val.sync(geo, g)
                if not held_valid(q_sol) or self.held.held_hits_robot(geo, g, q_sol, lvl.z):
                    why = "the release pose collides"
                    continue
                head = np.array([math.cos(q_sol[2]), math.sin(q_sol[2])])
                for d in STANDOFFS:
                    q_off = q_sol.copy()
                    q_off[:2] -= d * head
                    self.cx.val.sync(geo, g)
                    if not held_valid(q_off) or not self.cx.bounds.contains_base(q_off):
                        continue
                    self.cx.account("ik_s", t0)
                    try:
                        return self._approach_release(step, sym, geo, q_off, q_sol, spot)
                    except StepFailure as f:
                        if f.kind is Kind.TIMEOUT:
                            raise
                        why = f.reason
                    t0 = time.perf_counter()
        self.cx.account("ik_s", t0)
        raise StepFailure(f"{step}: no spot refines ({why})", blocked)

    def _approach_release(self, step: Step, sym: State, geo: GeoState, q_off: np.ndarray, q_sol: np.ndarray,
                          spot: Pose) -> tuple[list, GeoState]:
        g = geo.grasp
        segs, geo = self.motions.drive(geo, q_off[:3], step.args[1])
        s, geo = self.motions.arm_to(geo, q_off[3:])
        segs += s
        s, geo = self.motions.straight(geo, q_sol, "approach", g, ())
        segs += s
        rest = rest_poses(g, RigidTransform(), spot, consumed=False)
        geo = geo.released(rest)
        s, geo = self.motions.straight(geo, q_off, "retreat", None, g.names)
        segs += s
        s, geo = self.motions.travel_arm(geo, sym)
        return segs + s, geo

    def wall_spots(self, step: Step, sym: State, geo: GeoState) -> list[Pose]:
        """Poses of the held board upright on the floor level, flat against the wall's room face."""
        obj, wall = step.args[0], step.args[1]
        cat = self.cx.scene.catalogue
        w, wp = cat[wall], geo.poses.get(wall) or self.cx.scene.poses[wall]
        o = cat[obj]
        room = (0.5 * self.cx.bounds.x[0] + 0.5 * self.cx.bounds.x[1], 0.5 * self.cx.bounds.y[0] + 0.5 * self.cx.bounds.y[1])
        n = _face_normal(wp.yaw, room, (wp.x, wp.y))
        t = np.array([math.cos(wp.yaw), math.sin(wp.yaw)])
        thin = int(np.argmin(o.size[:2]))
        # the board's thin side along the wall's normal
        yaw = math.atan2(n[1], n[0]) - (0.0 if thin == 0 else 0.5 * math.pi)
        half_len = 0.5 * w.size[0] - 0.5 * max(o.size[:2]) - 0.3
        # along the wall: where the board was, where the robot is, then spread out
        cands = []
        src = sym.poses.get(obj) or self.cx.scene.poses.get(obj)
        for p in ([src.x, src.y] if src else [], list(geo.base[:2])):
            if p:
                cands.append(float(np.dot(np.asarray(p) - (wp.x, wp.y), t)))
        cands += [c + d for c in cands[:1] for d in (0.8, -0.8, 1.6, -1.6)]
        z = geo.level_z if sym.robot_on() in ("floor",) else 0.0
        out = []
        for gap in WALL_GAPS:
            off = 0.5 * w.size[1] + 0.5 * o.size[thin] + gap
            for s in cands:
                s = max(-half_len, min(half_len, s))
                c = np.array([wp.x, wp.y]) + s * t + off * n
                out.append(Pose(float(c[0]), float(c[1]), float(z), yaw))
        return out

    def insert_spots(self, step: Step, geo: GeoState) -> list[Pose]:
        """Upright poses of the held fastener standing in the board's top edge (its hole there,
        along the board's length): object poses carry only a yaw, and a fastener against the
        board's face would put the palm into the board."""
        x, board = step.args[0], step.args[1]
        cat = self.cx.scene.catalogue
        bp = geo.poses.get(board)
        if bp is None:
            raise StepFailure(f"{board} has no resting pose to insert {x} into", Blocked(Kind.CANNOT_INSERT, obj=x, support=board))
        b = cat[board]
        thin = int(np.argmin(b.size[:2]))
        along = np.array([-math.sin(bp.yaw), math.cos(bp.yaw)]) if thin == 0 else np.array([math.cos(bp.yaw), math.sin(bp.yaw)])
        half = 0.5 * max(b.size[:2])
        # nearest the robot first
        offs = sorted((0.0, 0.25 * half, -0.25 * half, 0.6 * half, -0.6 * half),
                      key=lambda d: float(np.linalg.norm(np.array([bp.x, bp.y]) + d * along - geo.base[:2])))
        out = []
        for d in offs:
            c = np.array([bp.x, bp.y]) + d * along
            out.append(Pose(float(c[0]), float(c[1]), float(bp.z + b.size[2]), bp.yaw))
        return out

    # ---- a held tool at work ------------------------------------------------------
    def tool_at(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState, target: str,
                tool: str) -> tuple[list, GeoState]:
        """drive(x, b, w, t): the hammer / brick / screwdriver's far end at the fastener's head, held;
        drill(b, w, t): the drill's far end at the board, held (`target`, `tool`: x or b, and t)."""
        if geo.grasp is None or geo.grasp.name != tool:
            raise StepFailure(f"{step} needs {tool} in the hand", Blocked(Kind.NOT_HOLDING, obj=tool))
        if target not in geo.poses:
            raise StepFailure(f"{target} has no resting pose to {step.action}", Blocked(Kind.CANNOT_REACH, obj=target, tool=tool))
        try:
            return self.manip.manipulate(i, step, sym, sym_after, geo)
        except StepFailure as f:
            if f.kind in (Kind.TIMEOUT, Kind.NO_PATH):
                raise
            raise StepFailure(f.reason, Blocked(Kind.CANNOT_REACH, obj=target, level=sym.robot_on(), tool=tool)) from None

    # ---- fuel ---------------------------------------------------------------------------
    def fuel(self, step: Step, sym: State, geo: GeoState) -> tuple[list, GeoState]:
        """fuel(g, x): the held fuel's far end brought over the generator's top (whole-body IK from
        the grasp actually used), poured for a while, and the fuel is consumed (it leaves the
        world: PARK); the arm backs off and returns to its travel posture."""
        from planners.refine.common import OPERATE_SECONDS
        gen, x = step.args
        blocked = Blocked(Kind.CANNOT_REACH, obj=gen, level=sym.robot_on(), tool=x)
        if geo.grasp is None or geo.grasp.name != x:
            raise StepFailure(f"{step} needs {x} in the hand", Blocked(Kind.NOT_HOLDING, obj=x))
        sol = self.held.tip_ik(sym, geo, gen)
        if sol is None:
            raise StepFailure(f"IK cannot bring the held {x} over {gen} from level {sym.robot_on()}", blocked)
        q_sol = np.r_[sol.base, sol.arm_q]
        q_sol[2] = geo.base[2] + math.remainder(q_sol[2] - geo.base[2], 2 * math.pi)
        st = posed(sym, geo)
        g = geo.grasp
        valid = self.cx.valid(geo, g)
        pre = None
        for dz in (0.06, 0.03):
            cand = self.motions.offset_config(st, q_sol, geo.level_z, (0.0, 0.0, dz), (gen,) + g.names)
            if cand is not None and valid(cand):
                pre = cand
                break
        if pre is None:
            raise StepFailure(f"no pose just above {gen} to pour {x} from", blocked)
        # the pour posture is raised at a stand-off behind the base (the travel posture may not fit
        # by the generator), then the base drives straight in
        head = np.array([math.cos(q_sol[2]), math.sin(q_sol[2])])
        why = "no stand-off"
        for d in (0.0,) + STANDOFFS:
            q_off = pre.copy()
            q_off[:2] -= d * head
            if d > 0 and (not valid(q_off) or not self.cx.bounds.contains_base(q_off)):
                continue
            if d == 0 and not self.held.fits(geo, sol, ()):
                continue
            try:
                segs, g1 = self.motions.drive(geo, q_off[:3], gen)
                s, g1 = self.motions.arm_to(g1, q_off[3:])
                segs += s
                if d > 0:
                    s, g1 = self.motions.straight(g1, pre, "approach", g, (gen,))
                    segs += s
                s, g1 = self.motions.straight(g1, q_sol, "approach", g, (gen,))
                segs += s
                geo = g1
                break
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                why = f.reason
        else:
            raise StepFailure(f"{step}: the robot cannot bring {x} over {gen} ({why})", blocked)
        segs.append(hold(geo, OPERATE_SECONDS))
        geo = geo.released(rest_poses(g, RigidTransform(), None, consumed=True))
        s, geo = self.motions.straight(geo, pre, "retreat", None, (gen,))
        segs += s
        s, geo = self.motions.travel_arm(geo, sym)
        return segs + s, geo

    # ---- the ramp --------------------------------------------------------------------
    def ramp_spots(self, ramp: str, upper: str, geo: GeoState) -> list[Pose]:
        """Poses of `ramp` on the floor with its high end against a side of `upper` that faces the
        room (tamp.ramps: the side nearest the ramp first, along it where the ramp already is first)."""
        poses = {**dict(self.cx.scene.poses), **dict(geo.poses)}
        return ramp_spots(self.cx.scene.catalogue, poses, ramp, upper, (tuple(self.cx.bounds.x), tuple(self.cx.bounds.y)))

    def place_ramp(self, step: Step, sym: State, geo: GeoState) -> tuple[list, GeoState]:
        """place_ramp(r, f, u) / place_ramp_clear(r, f, u, b): the robot stands behind the ramp's low
        end, takes its slope with the gripper, lifts it just clear of the floor, drives it (base path,
        the ramp carried rigidly) until its high end meets a side of the upper level, and sets it down
        there: at the first spot along that side that the real geometry finds free (for the second,
        the one `b` stood on before an earlier step moved it)."""
        ramp, _, upper = step.args[:3]
        blocked = Blocked(Kind.CANNOT_PLACE, obj=ramp, relation=ON, support="floor", level=upper)
        spots = self.ramp_spots(ramp, upper, geo)
        if not spots:
            raise StepFailure(f"no side of {upper} facing the room takes {ramp}", blocked)
        return self.carry_ramp(step, sym, geo, spots, blocked, upper, drives=RAMP_DRIVES)

    def push_ramp(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """push_to(ramp, y, f): the ramp carried as for place_ramp, set down on the floor beside `y`
        (the action model's spot there first, then others around it)."""
        from tamp.geometry_oracle import placement_pose
        ramp, y, f = step.args
        blocked = Blocked(Kind.CANNOT_DROP, obj=ramp, support=y)
        st = posed(sym_after, geo)
        try:
            first = placement_pose(st, ramp, "on", f, near=y)
        except (ValueError, KeyError, IndexError):
            raise StepFailure(f"no floor spot by {y} for {ramp}", blocked) from None
        rp = geo.poses[ramp]
        spots = [Pose(first.x, first.y, first.z, rp.yaw)]
        yp = geo.poses.get(y) or self.cx.scene.poses[y]
        r = math.hypot(first.x - yp.x, first.y - yp.y)
        for k in range(1, 8):
            a = math.atan2(first.y - yp.y, first.x - yp.x) + k * math.pi / 4
            spots.append(Pose(yp.x + r * math.cos(a), yp.y + r * math.sin(a), first.z, rp.yaw))
        return self.carry_ramp(step, sym, geo, spots, blocked, y)

    def carry_ramp(self, step: Step, sym: State, geo: GeoState, spots: Sequence[Pose], blocked: Blocked,
                   toward: str, drives: int | None = None) -> tuple[list, GeoState]:
        """Take the ramp by its slope from behind its low end, lift it just clear of the floor, carry it
        with the base to the first spot that refines and set it down there (driving to at most
        `drives` free spots, none near one whose drive failed)."""
        from drake_scenes import grasps as gr
        from drake_scenes import robot_model as rm
        from planners.refine.common import APPROACH, LIFT, LIFT_CONTACT
        ramp = step.args[0]
        if geo.grasp is not None:
            raise StepFailure(f"{step} needs an empty hand", Blocked(Kind.NOT_EMPTY, obj=ramp))
        cat = self.cx.scene.catalogue
        r = cat[ramp]
        rp = geo.poses[ramp]
        l, h = r.size[0], r.size[2]
        ux, uy = math.cos(rp.yaw), math.sin(rp.yaw)
        # the base behind the low end, facing up the slope
        back = 0.5 * l + 0.5 * rm.BASE_FOOTPRINT[0] + RAMP_BEHIND
        q_b = np.r_[rp.x - back * ux, rp.y - back * uy, rp.yaw, rm.Q_TUCKED]
        if not self.cx.bounds.contains_base(q_b) or not self.cx.valid(geo, None)(q_b):
            raise StepFailure(f"no room behind {ramp} to push it", blocked)
        # the gripper on the slope near the low end, pointing down
        st = posed(sym, geo)
        world, ik = self.cx.oracle.ik_world(st)
        t0 = time.perf_counter()
        px, pz = -0.5 * l + RAMP_HOLD, h * RAMP_HOLD / l
        centre = (rp.x + px * ux, rp.y + px * uy, pz + gr.FINGERTIP + 0.015)
        target = ToolTarget("ramp_hold", (centre[0] - 0.04, centre[1] - 0.04, centre[2]),
                            (centre[0] + 0.04, centre[1] + 0.04, centre[2] + 0.02),
                            (((0.0, 0.0, 1.0), (0.0, 0.0, -1.0), 0.0, 0.3),))
        ignore = [g for g in world.geometry_ids.get(ramp, ())]
        sol = ik.reach([target], geo.level_z, seed=self.cx.seed, ignore=ignore, bases=[tuple(q_b[:3])])
        self.cx.account("ik_s", t0)
        if sol is None:
            raise StepFailure(f"IK cannot reach the slope of {ramp} from behind it", blocked)
        segs, geo = self.motions.drive(geo, q_b[:3], ramp)
        q_hold = np.r_[geo.base, sol.arm_q]
        pre = self.motions.offset_config(st, q_hold, geo.level_z, (0.0, 0.0, APPROACH), (ramp,))
        if pre is None or not self.cx.valid(geo, None)(pre):
            raise StepFailure(f"no pre-pose above the slope of {ramp}", blocked)
        s, geo = self.motions.arm_to(geo, pre[3:])
        segs += s
        s, geo = self.motions.straight(geo, q_hold, "approach", None, (ramp,))
        segs += s
        grasp = self.held.grasp(geo, ramp, sym)
        lift = self.motions.offset_config(st, q_hold, geo.level_z, (0.0, 0.0, LIFT), (ramp,) + grasp.names)
        if lift is None:
            raise StepFailure(f"IK found no lift pose for {ramp}", blocked)
        geo = geo.picked(grasp)
        s, geo = self.motions.straight(geo, lift, "retreat", grasp, grasp.names, contact=LIFT_CONTACT)
        segs += s
        # the base pose that puts the ramp at a spot: the ramp-to-base offset stays as it is
        X_RB = np.linalg.inv(_se2(rp.x, rp.y, rp.yaw)) @ _se2(*geo.base)
        why = "no spot"
        failed: list[Pose] = []
        for spot in spots:
            if drives is not None and (len(failed) >= drives or any(
                    math.hypot(spot.x - f.x, spot.y - f.y) < RAMP_RETRY_GAP for f in failed)):
                continue
            X_B = _se2(spot.x, spot.y, spot.yaw) @ X_RB
            base = (float(X_B[0, 2]), float(X_B[1, 2]), math.atan2(X_B[1, 0], X_B[0, 0]))
            q_goal = np.r_[base, geo.arm]
            if not self.cx.bounds.contains_base(q_goal) or not self.cx.valid(geo, grasp)(q_goal):
                pairs = sorted({tuple(sorted((a.split("/")[0], b.split("/")[0])))
                                for a, b in self.cx.fast.fc.colliding_pairs(q_goal, geo.level_z)})
                why = f"the ramp collides at {spot.x:.2f}, {spot.y:.2f} ({pairs[:3]})"
                continue
            try:
                s1, g1 = self.motions.drive(geo, base, toward)
                down = self.motions.offset_config(st.replace(poses={ramp: spot}), g1.q, g1.level_z,
                                          (0.0, 0.0, -(LIFT - gr.PLACE_LIFT)), (ramp,))
                if down is None:
                    raise StepFailure(f"IK found no pose to set {ramp} down", blocked)
                s2, g1 = self.motions.straight(g1, down, "approach", grasp, grasp.names)
                X_WO = self.cx.gripper_pose(g1.q, g1.level_z) @ RigidTransform(np.reshape(grasp.X_GO, (4, 4)))
                g1 = g1.released(rest_poses(grasp, X_WO, spot, consumed=False))
                up = self.motions.offset_config(st, g1.q, g1.level_z, (0.0, 0.0, APPROACH), (ramp,))
                if up is None:
                    raise StepFailure(f"IK found no retreat pose above {ramp}", blocked)
                s3, g1 = self.motions.straight(g1, up, "retreat", None, (ramp,))
                s4, g1 = self.motions.travel_arm(g1, sym)
                return segs + s1 + s2 + s3 + s4, g1
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                why = f.reason
                failed.append(spot)
        raise StepFailure(f"{step}: the ramp reaches no spot by {toward} ({why})", blocked)


    def move_aside(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """move_aside(o, r, f, u): `o`, standing on the spots of ramp `r` against `u`, is taken as a
        push takes it and set down on the floor nearby, clear of the spot that the oracle finds for
        `r` with `o` gone (in the world as it is now) and of the robot's stand behind that spot."""
        o, ramp, f, upper = step.args
        blocked = Blocked(Kind.CANNOT_DROP, obj=o, support=ramp)
        st = posed(sym, geo)
        ans = self.cx.oracle.ramp_spot(st.without_bodies(o, riders=True), ramp, upper)
        if not ans.ok:
            raise StepFailure(f"no spot for {ramp} by {upper} even with {o} away", blocked)
        return self._set_aside(i, step, sym, sym_after, geo, self._ramp_zone(ramp, ans.place_pose),
                               ans.place_pose, ramp, "the ramp's spot", blocked)

    def push_aside(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """push_aside(b, o, f): `b` taken as a push takes it and set down nearby, clear of the base of
        the grasp of `o` that the oracle finds with `b` gone (in the world as it is now)."""
        from drake_scenes import robot_model as rm
        b, o, f = step.args
        blocked = Blocked(Kind.CANNOT_DROP, obj=b, support=o)
        st = posed(sym, geo)
        ans = self.cx.oracle.grasp(st.without_bodies(b, riders=True), o, f, None)
        if not ans.ok or ans.solution is None:
            raise StepFailure(f"no grasp for {o} from {f} even with {b} away", blocked)
        x, y, yaw = (float(v) for v in ans.solution.base[:3])
        g = 2 * ASIDE_MARGIN
        zone = [Footprint(x, y, rm.BASE_FOOTPRINT[0] + g, rm.BASE_FOOTPRINT[1] + g, yaw)]
        return self._set_aside(i, step, sym, sym_after, geo, zone, Pose(x, y, 0.0, yaw), o,
                               f"the stand for grasping {o}", blocked)

    def _set_aside(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState, zone: Sequence[Footprint],
                   away: Pose, near: str, what: str, blocked: Blocked) -> tuple[list, GeoState]:
        """Take `step`'s first argument (standing on floor `step.args[2]`) as a push takes it and set it
        down at the first floor spot around it (`_aside_spots`) where it comes to rest off `zone`."""
        o, f = step.args[0], step.args[2]
        st = posed(sym, geo)
        spots = self._aside_spots(st, o, zone, away)
        segs, g1 = self.manip.manipulate(i, Step("pick_up", (o, f), 0.0), sym, sym_after, geo)
        cat = self.cx.scene.catalogue
        why = "no free floor spot nearby"
        for spot in spots[:MAX_ASIDE_SPOTS]:
            try:
                s, g2 = self.manip.manipulate(i, Step("drop", (o, near, f), 0.0), sym, sym_after, g1,
                                        answer=ReachAnswer(True, None, spot))
            except StepFailure as e:
                if e.kind is Kind.TIMEOUT:
                    raise
                why = e.reason
                continue
            p = g2.poses[o]
            if any(z.overlaps(Footprint(p.x, p.y, cat[o].size[0], cat[o].size[1], p.yaw)) for z in zone):
                why = f"{o} came to rest on {what}"   # the drop's own fallback spot
                continue
            return segs + s, g2
        raise StepFailure(f"{step}: {o} cannot be set down clear of {what} ({why})", blocked)

    def _ramp_zone(self, ramp: str, spot: Pose) -> list[Footprint]:
        """tamp.ramps.ramp_zone for this robot's base."""
        from drake_scenes import robot_model as rm
        return ramp_zone(self.cx.scene.catalogue, ramp, spot, rm.BASE_FOOTPRINT)

    def _aside_spots(self, st: State, o: str, zone: Sequence[Footprint], spot: Pose) -> list[Pose]:
        """tamp.ramps.aside_spots inside this room."""
        return aside_spots(st, o, list(zone), spot, (tuple(self.cx.bounds.x), tuple(self.cx.bounds.y)))


def _se2(x: float, y: float, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])
