"""Factory refiners for tools and heavy things: a board against a wall, fasteners, drive / drill,
fuel, crates placed from a stand-off (the ramp and things set aside: planners.refine.ramp).

Built from the shared motions (drive, arm_to, straight, offset_config), Held (`tip_ik`) and
Manip (`manipulate`, `solution`): an insert is a place at a spot chosen here (the fastener
standing in the board's top edge: object poses carry only a yaw, so a fastener cannot lie
horizontal in the board's face); drive / drill are operate steps (the held tool's far end at
the target, held); a board, a crate and the fuel reach their spot with the arm raised at a
stand-off and the base driving straight in (the travel posture does not fit beside a wall with
a 1 m board held out).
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
from planners.refine.context import StepContext
from planners.refine.manip import Manip
from planners.refine.motions import Motions, hold
from planners.refine.placing import rest_poses
from planners.refine.tip import Held
from planners.refine.skills import skill_of
from tamp.plan import Step
from tamp.state import Pose, State

__all__ = ["Tools"]

# m: a board set against a wall stops this short of its face: the gripper's fingers are fixed
# 0.13 m apart, so the one on the wall side stays between them (its outer face lies 0.085 m
# from the grip's middle); the smallest gap IK finds clear of the wall wins
WALL_GAPS = (0.07, 0.085, 0.1)
STANDOFFS = (0.35, 0.5, 0.7)   # m: how far behind a wall place's base the arm is raised


def _face_normal(yaw: float, towards: Sequence[float], at: Sequence[float]) -> np.ndarray:
    """The unit horizontal normal of a slab (local y at `yaw`... its thin local axis) facing `towards`."""
    n = np.array([-math.sin(yaw), math.cos(yaw)])
    if float(np.dot(n, np.asarray(towards[:2]) - np.asarray(at[:2]))) < 0.0:
        n = -n
    return n


class Tools:
    """hold_against, insert_*, drive, drill and fuel steps, and a heavy thing's place.
    Depends on the StepContext, the Motions, Held and Manip."""

    def __init__(self, cx: StepContext, motions: Motions, held: Held, manip: Manip):
        self.cx, self.motions, self.held, self.manip = cx, motions, held, manip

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
