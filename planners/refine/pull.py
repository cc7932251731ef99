"""The stick's pull (pull_with): where the pulled object lands on the floor, and the drag itself.

The held stick's far end is brought level over the object as the stick is really held
(`Held.tip_ik`, mode "pull"), from a base where the object, dragged off its support
towards the robot, has a free floor spot to land on, with a free path to it where one has
(planners.pull_path: slid level past the support's edge, then down); the tip then drags it
until its centre is past the edge, for as far as that is.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from drake_scenes import robot_model as rm
from drake_scenes.collision import DEFAULT_INFLATE
from drake_scenes.world import pose_to_transform
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.pull_path import path_hits
from planners.refine.common import APPROACH, LIFT, OPERATE_SECONDS, posed
from planners.refine.worlds import pose_of
from planners.refine.context import StepContext
from planners.refine.motions import Motions, hold
from planners.refine.skills import blocked_by
from tamp.footprint import Footprint
from tamp.plan import Step
from tamp.state import Pose, State

# m: landing spots beside the pull's line along the edge (the far ones clear of the chassis)
SIDE_SHIFTS = (0.0, 0.12, -0.12, 0.24, -0.24, 0.4, -0.4, 0.55, -0.55, 0.7, -0.7, 0.85, -0.85, 1.0, -1.0)
# m: a landed object keeps this far off the robot's chassis: the planner's copy of it is inflated
# by DEFAULT_INFLATE, and the robot must drive off afterwards (a sheet by the wheel blocked it)
CHASSIS_GAP = DEFAULT_INFLATE + 0.02
DRAG_PAST = 0.02     # m: the drag takes the object's centre this far past the support's edge
DRAG_PIECE = 0.05    # m: the drag's straight pieces are at most this long
DRAG_TOL = 0.02      # m: a drag ending shorter than this before its reach fails (on the floor)
PULL_RETRY_GAP = 0.25  # m: a pull retried after a short drag stands at least this far from that base


class Pull:
    """Where a stick's pull lands the pulled thing, and the drag itself.
    Depends on the StepContext and the Motions."""

    def __init__(self, cx: StepContext, motions: Motions):
        self.cx, self.motions = cx, motions

    def pull_landing(self, step: Step, sym: State, geo: GeoState, q_sol: np.ndarray,
                     clear_path: bool = False) -> dict[str, Pose] | None:
        """`_landing`'s spot whose path goes through nothing, else (unless `clear_path`) its first
        free one; None when there is neither."""
        clear, blocked, _ = self._landing(step, sym, geo, q_sol)
        return clear if clear is not None or clear_path else blocked

    def _landing(self, step: Step, sym: State, geo: GeoState, q_sol: np.ndarray
                 ) -> tuple[dict[str, Pose] | None, dict[str, Pose] | None, dict[str, float]]:
        """(clear, blocked, hits): where a stick pulling `obj` off support `s` towards the robot (at `q_sol`) leaves it and
        what rests on it, the robot as in `geo`: on floor level `f` beyond the support's edge where
        the pull crosses it, else beside that spot along the edge (the robot drags it aslant);
        each spot must be free of the floor's other objects and furniture, CHASSIS_GAP off the
        robot's chassis and free of the rest of the robot (real geometry). `clear`: the first whose
        path there (planners.pull_path) goes through nothing; `blocked`: the first free one before
        it whose path does not, with `hits`, what that path goes through (each None / {} if none)."""
        obj, support, floor = step.args[0], step.args[1], step.args[4]
        cat = self.cx.scene.catalogue
        st = posed(sym, geo)
        p, o = st.poses[obj], cat[obj]
        fp = st.footprint(support)
        z = st.poses[floor].z + (cat[floor].size[2] if floor != "floor" else 0.0)
        d = pull_direction(st, obj, q_sol)
        t_exit = edge_distance(fp, p, d)
        radius = 0.5 * math.hypot(o.size[0], o.size[1])
        side = np.array([-d[1], d[0]])
        riders = [r for r in st.carried_with(obj) if r in geo.poses]
        skip = {obj, floor, *riders} | (set(geo.grasp.names) if geo.grasp else set())
        others = [st.footprint(n) for n in st.poses if n in cat and n not in skip
                  and cat[n].shape not in ("floor", "patch", "switch")
                  and st.poses[n].z < z + 0.05 and (cat[n].fixed or abs(st.poses[n].z - z) < 0.03)]
        X_old_inv = pose_to_transform(p).inverse()
        b = geo.base
        others.append(Footprint(b[0], b[1], rm.BASE_FOOTPRINT[0] + 2.0 * CHASSIS_GAP,
                                rm.BASE_FOOTPRINT[1] + 2.0 * CHASSIS_GAP, b[2]))
        blocked, hits = None, {}       # the first free spot whose path goes through something
        for out in (0.04, 0.12):
            for shift in SIDE_SHIFTS:
                xy = np.array([p.x, p.y]) + d * (t_exit + radius + out) + side * shift
                spot = Pose(float(xy[0]), float(xy[1]), z, p.yaw)
                if not self.cx.bounds.contains_base((spot.x, spot.y)):
                    continue
                if any(Footprint(spot.x, spot.y, o.size[0] + 0.03, o.size[1] + 0.03, spot.yaw).overlaps(f)
                       for f in others):
                    continue
                moved = {obj: spot}
                for r in riders:
                    moved[r] = pose_of(pose_to_transform(spot) @ X_old_inv @ pose_to_transform(geo.poses[r]))
                after = geo.with_poses(moved)
                self.cx.val.sync(after, after.grasp)
                if not self.cx.val.free(after.q, after.level_z):
                    continue
                # the object slides there (over the support, past its edge) and falls: through
                # nothing (home/9's paper has a book and a tape before it whichever way the tip can
                # drag it: the first free spot then names them in the failure, `_pulled`)
                through = path_hits(self.cx.scene, obj, p, spot, after, after.q, after.level_z, skip=riders)
                if through:
                    if blocked is None:
                        blocked, hits = moved, through
                    continue
                return moved, blocked, hits
        return None, blocked, hits


    def _pulled(self, step: Step, sym: State, geo: GeoState, q_sol: np.ndarray) -> dict[str, Pose]:
        """Where the pull leaves the object (`_landing`'s spot with a clear path, the robot as in
        `geo`), else a failure: `path_blocked` naming what the path goes through when a spot is
        free but no path to one is (the search clears those first), else no free spot."""
        moved, blocked, hits = self._landing(step, sym, geo, q_sol)
        if moved is not None:
            return moved
        obj, support = step.args[0], step.args[1]
        if blocked is None:
            raise StepFailure(f"no free floor spot below {support} for the pulled {obj}", blocked_by(step, sym))
        raise StepFailure(f"the pulled {obj} would go through {', '.join(sorted(hits))} on its way off {support}",
                          Blocked(Kind.PATH_BLOCKED, obj=obj, support=support, others=tuple(sorted(hits))))

    def pull_lands(self, step: Step, sym: State, geo: GeoState, clear_path: bool = False, exclude: Sequence = ()):
        """A predicate on a pull posture q9: the pulled object finds a floor spot with the robot
        standing there (from the tip IK's bases in front of the support the straight pull would
        drop it under the chassis), the tip can come onto the object (`pull_starts`), and its
        base is PULL_RETRY_GAP away from each base in `exclude` (where a drag fell short)."""
        def accept(q9) -> bool:
            q9 = np.asarray(q9, dtype=float)
            if any(math.hypot(q9[0] - b[0], q9[1] - b[1]) < PULL_RETRY_GAP for b in exclude):
                return False
            at = geo.with_q(q9)
            return (self.pull_landing(step, sym, at, q9, clear_path) is not None
                    and self.pull_starts(sym, at, step.args[0]))
        return accept

    def drag_reach(self, step: Step, sym: State, geo: GeoState, spot: Pose) -> tuple[np.ndarray, float]:
        """(horizontal unit d, length): how the tip drags the pulled object towards `spot` until
        its centre is DRAG_PAST beyond its support's edge."""
        st = posed(sym, geo)
        p = st.poses[step.args[0]]
        d = np.array([spot.x - p.x, spot.y - p.y])
        d = d / max(float(np.linalg.norm(d)), 1e-9)
        return d, edge_distance(st.footprint(step.args[1]), p, d) + DRAG_PAST

    def _base_fixed(self, geo: GeoState) -> bool:
        """Whether the robot stands on a climbable or the lift (its base cannot back away)."""
        cat = self.cx.scene.catalogue
        lvl = cat[geo.level] if geo.level in cat.objects else None
        return lvl is not None and (lvl.has("climbable") or lvl.has("liftable"))

    def pull_starts(self, sym: State, geo: GeoState, obj: str) -> bool:
        """Whether the held stick at geo.q can start LIFT above its posture or back along the stick
        (`pull_back`), touching nothing on the real geometry (the arm stretched out full from a
        chair can do neither)."""
        st = posed(sym, geo)
        names = (obj,) + geo.grasp.names
        self.cx.val.sync(geo, geo.grasp)
        for off in (np.array([0.0, 0.0, LIFT]), self.pull_back(geo, geo.q, obj)):
            q = self.motions.offset_config(st, geo.q, geo.level_z, off, names)
            if q is not None and self.cx.val.free(q, geo.level_z):
                return True
        return False

    def pull_back(self, geo: GeoState, q9: np.ndarray, obj: str) -> np.ndarray:
        """The held stick's tip at `q9` moved back along the stick, towards the hand, APPROACH
        beyond the half length of `obj` (off a banana lying along the stick; world)."""
        from drake_scenes import grasps as gr
        _, axis = gr.held_tip(self.cx.scene.catalogue[geo.grasp.name].size, self.cx.held_in_tool(geo.grasp))
        away = APPROACH + 0.5 * max(self.cx.scene.catalogue[obj].size[:2])
        return -away * (self.cx.tool_pose(q9, geo.level_z).rotation().matrix() @ axis)

    def pull(self, step: Step, sym: State, st_ik: State, geo: GeoState, q_sol: np.ndarray,
             touch) -> tuple[list, GeoState]:
        """At `q_sol` (the held stick's tip on the object): drag the object towards where it will
        land until its centre is past the support's edge (`_drag`), lift LIFT off it, else back
        along the stick (each straight on the real geometry, left out when the arm cannot), until
        the robot touches nothing; hold, and leave the object (and what rests on it) on the floor
        there."""
        obj = step.args[0]
        moved = self._pulled(step, sym, geo, q_sol)
        names = tuple(touch) + geo.grasp.names
        # the tip drags the object until its centre is past the support's edge (there it tips
        # over and falls onto the landing spot): as far as that needs, in short straight pieces
        # so that the tip stays level (a joint-space line over the whole drag would dip it)
        d, reach = self.drag_reach(step, sym, geo, moved[obj])
        X0 = self.cx.tool_pose(geo.q, geo.level_z).translation()
        segs, geo = self._drag(step, st_ik, geo, d, reach, names, touch)
        short = reach - float(np.dot(self.cx.tool_pose(geo.q, geo.level_z).translation()[:2] - X0[:2], d))
        if short > DRAG_TOL and not self._base_fixed(geo):
            raise StepFailure(f"the stick's drag of {obj} ends {short * 100:.0f} cm short of the edge of {step.args[1]}",
                              Blocked(Kind.NO_RETREAT, obj=obj))
        # off the object (the tip worked no deeper than LIFT below its top): the hold and the arm's
        # motion back to its travel posture touch nothing, the object still where it lay
        up = self.motions.offset_config(st_ik, geo.q, geo.level_z, np.array([0.0, 0.0, LIFT]), names)
        s, geo = self._try_straight(geo, up, touch)
        segs += s
        self.cx.val.sync(geo, geo.grasp)
        if not self.cx.val.free(geo.q, geo.level_z):
            # (no lift at the top of the arm's reach, or not clear yet): back along the stick
            back = self.motions.offset_config(st_ik, geo.q, geo.level_z, self.pull_back(geo, geo.q, obj), names)
            s, geo = self._try_straight(geo, back, touch)
            segs += s
        self.cx.val.sync(geo, geo.grasp)
        if not self.cx.val.free(geo.q, geo.level_z):
            raise StepFailure(f"the held {geo.grasp.name} cannot lift off {obj} after {step}", Blocked(Kind.NO_RETREAT, obj=obj))
        segs.append(hold(geo, OPERATE_SECONDS))
        return segs, geo.with_poses(moved)

    def _drag(self, step: Step, st_ik: State, geo: GeoState, d: np.ndarray, reach: float, names,
              touch) -> tuple[list, GeoState]:
        """The held stick's tip moved `reach` m along horizontal `d` from geo.q, piece by piece, each
        piece straight and free (the dragged object ignored): by the arm while its IK reaches, the
        rest by the base backing away along `d` (the arm still: the tip moves with it), else the
        whole drag by the base from where it started. Where none can go on, the drag ends short:
        `pull` fails it on the floor; on a stool or the lift (the arm at the end of its reach, the
        base fixed) it is let through, as the 8 cm drag before issue 20 was:
        bench/fidelity_audit.py reports the shortfall."""
        pieces = max(1, int(math.ceil(reach / DRAG_PIECE)))
        piece = reach / pieces
        segs = []
        start = geo
        X0 = self.cx.tool_pose(geo.q, geo.level_z)
        for k in range(pieces):
            q = self.motions.offset_config(st_ik, geo.q, geo.level_z, np.r_[(k + 1) * piece * d, 0.0], names,
                                           origin=X0)
            if q is not None:
                try:
                    s, geo = self.motions.straight(geo, q, "retreat", geo.grasp, touch)
                    segs += s
                    continue
                except StepFailure as f:
                    if f.kind is Kind.TIMEOUT:
                        raise
            if self._base_fixed(geo):
                return segs, geo      # standing on a stool or the lift, the base cannot back away
            # the rest of the way from where the arm's pieces left the tool
            X = self.cx.tool_pose(geo.q, geo.level_z)
            rest = max(0.0, float(np.dot(X0.translation()[:2] + reach * d - X.translation()[:2], d)))
            q = np.r_[geo.q[:2] + rest * d, geo.q[2:]]
            try:
                s, geo = self.motions.straight(geo, q, "base", geo.grasp, touch)
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                # from where the arm left it the base cannot back away (the stick swung over the
                # table's far edge): the whole drag by the base, the arm as it started, where free
                q = np.r_[start.q[:2] + reach * d, start.q[2:]]
                try:
                    return self.motions.straight(start, q, "base", start.grasp, touch)
                except StepFailure as f:
                    if f.kind is Kind.TIMEOUT:
                        raise
                return segs, geo
            return segs + s, geo
        return segs, geo

    def _try_straight(self, geo: GeoState, q: np.ndarray | None, touch: Sequence[str]) -> tuple[list, GeoState]:
        """A straight move of the held stick to `q` when there is one and it is free, else nothing."""
        if q is None:
            return [], geo
        try:
            return self.motions.straight(geo, q, "retreat", geo.grasp, touch)
        except StepFailure:
            return [], geo


def edge_distance(fp: Footprint, p: Pose, d: np.ndarray) -> float:
    """How far the ray from `p` along horizontal unit `d` runs inside footprint `fp` (0 outside)."""
    lx, ly = fp.to_local(p.x, p.y)
    c, s_ = math.cos(fp.yaw), math.sin(fp.yaw)
    dl = (c * d[0] + s_ * d[1], -s_ * d[0] + c * d[1])
    exits = [(math.copysign(0.5 * half, v) - u) / v for u, v, half in ((lx, dl[0], fp.l), (ly, dl[1], fp.w))
             if abs(v) > 1e-9]
    return max(0.0, min(exits)) if exits else 0.0


def pull_direction(st: State, obj: str, q_sol: np.ndarray) -> np.ndarray:
    """The horizontal unit vector from `obj` towards the arm's mount at `q_sol` (the pull)."""
    p = st.poses[obj]
    mount = np.array([q_sol[0] + rm.ARM_MOUNT_X * math.cos(q_sol[2]), q_sol[1] + rm.ARM_MOUNT_X * math.sin(q_sol[2])])
    d = mount - np.array([p.x, p.y])
    return d / max(float(np.linalg.norm(d)), 1e-9)
