"""The ramp and things set aside: the ramp taken by its slope, lifted just clear, carried by the
base against a side of the upper level (place_ramp) or beside a thing (push_to) and set down;
a thing standing on the ramp's spots (move_aside) or where a floor grasp must stand
(push_aside) taken as a push takes it and set down clear of them."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes.grasps import ToolTarget
from drake_scenes.reach import ReachAnswer
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.refine.common import posed
from planners.refine.context import StepContext
from planners.refine.manip import Manip
from planners.refine.motions import Motions
from planners.refine.placing import rest_poses
from planners.refine.tip import Held
from tamp.footprint import Footprint
from tamp.plan import Step
from tamp.ramps import ASIDE_MARGIN, RAMP_BEHIND, aside_spots, ramp_spots, ramp_zone
from tamp.state import ON, Pose, State

__all__ = ["Ramps"]

SET_DOWN_CLEAR = 0.004   # m: the set-down leaves the ramp's lowest corner this far above the floor
SET_DOWN_TRIES = 3
RAMP_HOLD = 0.3       # m: the gripper holds the ramp's slope this far up from its low end
# a ramp placed against the upper level drives to at most this many of its free spots, none within
# RAMP_RETRY_GAP of one whose drive failed (a side has ~30 spots; a path that fails to one fails to
# its neighbours too, at up to PER_MOTION_LIMIT s each)
RAMP_DRIVES = 4
RAMP_RETRY_GAP = 0.6  # m
MAX_ASIDE_SPOTS = 6   # floor spots tried for a thing moved aside (tamp.ramps.aside_spots)


class Ramps:
    """place_ramp / place_ramp_clear, push_to of the ramp, move_aside and push_aside steps.
    Depends on the StepContext, the Motions, Held and Manip."""

    def __init__(self, cx: StepContext, motions: Motions, held: Held, manip: Manip):
        self.cx, self.motions, self.held, self.manip = cx, motions, held, manip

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
        return self._set_down_at(step, sym, st, geo, grasp, X_RB, spots, blocked, toward, drives, segs)

    def _set_down_at(self, step: Step, sym: State, st: State, geo: GeoState, grasp, X_RB: np.ndarray,
                     spots: Sequence[Pose], blocked: Blocked, toward: str, drives: int | None,
                     segs: list) -> tuple[list, GeoState]:
        """The lifted ramp carried (the base keeping its offset X_RB to the ramp) to the first spot
        whose drive, set-down and retreat refine, and set down there (driving to at most `drives`
        spots, none near one whose drive failed); `segs`: the motions so far."""
        from drake_scenes import grasps as gr
        from planners.refine.common import APPROACH, LIFT
        ramp = step.args[0]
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
                down = self._set_down_pose(st.replace(poses={ramp: spot}), g1, grasp, spot, LIFT - gr.PLACE_LIFT)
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


    def _set_down_pose(self, st: State, g: GeoState, grasp, spot: Pose, drop: float) -> np.ndarray | None:
        """The arm lowered by about `drop` to set the carried ramp down at `spot`, its lowest bottom
        corner at least SET_DOWN_CLEAR above the floor: the slope grasp holds the 2.3 m wedge a few
        mrad off level (within the IK's tolerances), so its far end dips ~1 cm lower than its centre."""
        ramp = grasp.name
        l, w = self.cx.scene.catalogue[ramp].size[:2]
        corners = [np.array([sx * 0.5 * l, sy * 0.5 * w, 0.0]) for sx in (-1, 1) for sy in (-1, 1)]
        down = None
        for _ in range(SET_DOWN_TRIES):
            down = self.motions.offset_config(st, g.q, g.level_z, (0.0, 0.0, -drop), (ramp,))
            if down is None:
                return None
            X_WO = self.cx.gripper_pose(down, g.level_z) @ RigidTransform(np.reshape(grasp.X_GO, (4, 4)))
            low = min(float(X_WO.multiply(c)[2]) for c in corners) - spot.z
            if low >= SET_DOWN_CLEAR:
                return down
            drop -= SET_DOWN_CLEAR - low + 0.002
        return down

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

    def clear_swing(self, i: int, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """clear_swing(c, x, f): the climbable `c`, stood on to reach `x`, taken as a push takes it and
        set down on the floor nearby, off the swing of x's door (where it stands, it blocks it); by
        furniture without a door, off the floor in front of x that a climb from c's spot needs (where
        the next climbable goes, and the robot backs out of it)."""
        from planners.door_sweep import swing_footprint
        from planners.refine.climb import climb_front
        c, x, f = step.args
        blocked = Blocked(Kind.CANNOT_DROP, obj=c, support=x)
        p = geo.poses.get(x) or self.cx.scene.poses.get(x)
        zone = [fp for fp in (swing_footprint(self.cx.scene, x, p) if p is not None else None,) if fp is not None]
        here = geo.poses[c]
        if zone or p is None:
            return self._set_aside(i, step, sym, sym_after, geo, zone, here, x, f"the swing of {x}'s door", blocked)
        # (and half a base's width off the things still to be fetched off the floor, the next
        # climbable among them: picked up right beside it, one was not carried off)
        from drake_scenes import robot_model as rm
        st = posed(sym, geo)
        cat = self.cx.scene.catalogue
        w = 0.5 * rm.BASE_FOOTPRINT[1]
        movers = [Footprint(q.x, q.y, cat[n].size[0] + 2 * w, cat[n].size[1] + 2 * w, q.yaw)
                  for n, q in st.poses.items() if n != c and n in cat.objects and not cat[n].fixed
                  and cat[n].shape not in ("floor", "patch", "switch") and st.support_of(n) == ("on", f)]
        front = climb_front(cat, c, here, x, p)
        return self._set_aside(i, step, sym, sym_after, geo, [front] + movers, p, x, f"the front of {x}", blocked)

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
