"""Door and level refiners: doors swing; lifts and ramps change the robot's level (climbing: planners.refine.climb)."""

from __future__ import annotations

import math
import time

import numpy as np

from drake_scenes import robot_model as rm
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.motion_plan import Segment
from planners.paths import Path
from planners.refine.common import CLIMB_SPEED, DOOR_SECONDS, posed
from planners.refine.context import StepContext
from planners.refine.motions import Motions, hold
from planners.surface import stance_at, surface_of
from tamp.plan import Step
from tamp.state import State

RAMP_CLEAR = 0.15     # m: the base stops this far beyond the ramp's ends (its foot, the upper level)
RAISE_HELD = (0.25, 0.4, 0.55)   # m: a carried object is raised by one of these to clear the slope
RAMP_LANES = (0.0, 0.35, -0.35, 0.65, -0.65)   # m: lateral offsets tried for the drive along a ramp
RAMP_EDGE = 0.05      # m: the base's side stays this far inside the ramp's side
STANCE_TOL = 0.01     # m: a ramp drive's ends lie on the levels it joins within this
LIFT_STAGES = 5      # a lift's travel is checked at this many heights
STEP_ASIDE_TRIES = 4  # base poses clear of a door's swing that a step aside tries to drive to


class Levels:
    """open / close and level changes (the lift, driving along the ramp; its checked rise also
    serves climbing).
    Depends on the StepContext and the Motions."""

    def __init__(self, cx: StepContext, motions: Motions):
        self.cx, self.motions = cx, motions

    def door(self, step: Step, geo: GeoState, value: bool) -> tuple[list, GeoState]:
        """open / close (`value`) the door of `step`'s first argument: the leaf swings with the robot
        clear of it, after stepping out of its swing to a base clear of it both ways."""
        x = step.args[0]
        if (x, "open") not in geo.joints:
            raise StepFailure(f"{x} has no door to {step.action}", Blocked(Kind.UNREFINABLE, action=step.action, obj=x))
        new = geo.with_joint(x, "open", value)
        segs = []
        things = self._swing_through(x, geo, new)
        if things:
            # something stands in the leaf's way: the search must clear the sweep first
            raise StepFailure(f"the door of {x} swings through {', '.join(things)}",
                              Blocked(Kind.DOOR_BLOCKED, obj=x, others=tuple(things)))
        if not self._clear_of(x, geo, new):
            # the robot stands in the door's swing (it took something from inside): step aside
            # to a base clear of the door both ways first (opening, on the opening's side of it)
            # (nearest first, a few of them: a base beyond the open leaf is sealed off by it)
            prefer = (self._before_leaf(geo, x) if value else None) or self._this_side(geo, x)
            bases = self.motions.free_bases(geo, x, also=(new,), prefer=prefer, nearest=True,
                                            accept=lambda q: self._swing_clears(x, geo, new.with_q(q)))
            for _, base in zip(range(STEP_ASIDE_TRIES), bases):
                try:
                    segs, geo = self.motions.drive(geo, base, x)
                    break
                except StepFailure as f:
                    if f.kind is Kind.TIMEOUT:
                        raise
            new = geo.with_joint(x, "open", value)
            if not self._clear_of(x, geo, new):
                raise StepFailure(f"the door of {x} hits the robot when it swings", Blocked(Kind.DOOR_BLOCKED, obj=x))
        return segs + [hold(new, DOOR_SECONDS)], new

    def _swing_through(self, x: str, geo: GeoState, new: GeoState) -> list[str]:
        """What other than the robot the leaf of `x` goes through on its way from `geo` to `new`."""
        from planners.door_sweep import swing_hits
        carried = set(new.grasp.names) if new.grasp else set()
        return sorted(n for n in swing_hits(self.cx.scene, x, geo, new, new.q, new.level_z)
                      if n != "robot" and n not in carried)

    def _clear_of(self, x: str, geo: GeoState, new: GeoState) -> bool:
        """Whether the robot at new.q is clear of the door of `x` swung (the planner's inflated
        world) and of its leaf all along the swing (the real geometry, as the validator sweeps it)."""
        return self.cx.valid(new, new.grasp)(new.q) and self._swing_clears(x, geo, new)

    def _swing_clears(self, x: str, geo: GeoState, new: GeoState) -> bool:
        """Whether the leaf of `x` going from its state in `geo` to that in `new` misses the robot
        at new.q and what it holds (these move with it: stepping aside clears them too)."""
        from planners.door_sweep import swing_hits
        robot = {"robot", *(new.grasp.names if new.grasp else ())}
        return not robot & set(swing_hits(self.cx.scene, x, geo, new, new.q, new.level_z))

    def _this_side(self, geo: GeoState, x: str):
        """For a door in a wall: whether a base (x, y) lies on the robot's side of it (a base beyond
        the shut door is seldom reachable), else None."""
        o = self.cx.scene.catalogue[x]
        p = geo.poses.get(x) or self.cx.scene.poses.get(x)
        if o.shape != "door" or p is None:
            return None
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        side = lambda bx, by: -s * (bx - p.x) + c * (by - p.y) > 0.0
        here = side(geo.base[0], geo.base[1])
        return lambda bx, by: side(bx, by) == here

    def _before_leaf(self, geo: GeoState, x: str):
        """For a cabinet being opened: whether a base (x, y) lies on the opening's side of its open door
        (which stands out from the front's right edge, shapes._cabinet), else None."""
        # behind the leaf the robot may be sealed off from the inside (home/4: the fridge's door,
        # the box and the couch)
        o = self.cx.scene.catalogue[x]
        p = geo.poses.get(x) or self.cx.scene.poses.get(x)
        if o.shape != "cabinet" or p is None:
            return None
        c, s, hy = math.cos(p.yaw), math.sin(p.yaw), 0.5 * o.size[1]
        return lambda bx, by: -s * (bx - p.x) + c * (by - p.y) > -hy

    # ---- the ramp ------------------------------------------------------------------
    def ramp_ends(self, ramp: str, geo: GeoState, lane: float = 0.0) -> tuple[np.ndarray, np.ndarray, float]:
        """(foot, top, ramp length): base poses facing up the slope just before its low end and on the
        upper level just beyond its high end (tamp.ramps.RAMP_GAP from the level's side), `lane` m
        to the left of the ramp's centre line."""
        from tamp.ramps import RAMP_GAP
        r = self.cx.scene.catalogue[ramp]
        rp = geo.poses[ramp]
        l = r.size[0]
        u = np.array([math.cos(rp.yaw), math.sin(rp.yaw)])
        c = np.array([rp.x, rp.y]) + lane * np.array([-u[1], u[0]])
        half_base = 0.5 * rm.BASE_FOOTPRINT[0]
        foot = np.r_[c - (0.5 * l + half_base + RAMP_CLEAR) * u, rp.yaw]
        top = np.r_[c + (0.5 * l + RAMP_GAP + half_base + RAMP_CLEAR) * u, rp.yaw]
        return foot, top, l

    def ramp_lanes(self, ramp: str) -> list[float]:
        """Lateral offsets of the drive along a ramp, its centre line first: the ramp is wider than
        the base, and what stands on the upper level by its high end (a drill) may block one lane."""
        width = self.cx.scene.catalogue[ramp].size[1]
        room = 0.5 * width - 0.5 * rm.BASE_FOOTPRINT[1] - RAMP_EDGE
        return [d for d in RAMP_LANES if abs(d) <= room + 1e-9]

    def ramp_top(self, ramp: str, geo: GeoState) -> tuple[list, GeoState]:
        """move_to_ramp_top: to the top of the placed ramp on the upper level, facing down it (the
        first lane whose top the robot fits at: the drive down starts there)."""
        if ramp not in geo.poses:
            raise StepFailure(f"{ramp} has no resting pose", Blocked(Kind.NO_PATH, obj=ramp))
        ends = [self.ramp_ends(ramp, geo, lane) for lane in self.ramp_lanes(ramp)]
        tops = [np.r_[top[:2], foot[2] + math.pi] for foot, top, _ in ends]
        fits = self.cx.valid(geo, geo.grasp)
        top = next((t for t in tops if fits(np.r_[t, geo.arm])), tops[0])
        return self.motions.drive(geo, tuple(top), ramp)

    def ramp_drive(self, step: Step, sym: State, sym_after: State, geo: GeoState, up: bool) -> tuple[list, GeoState]:
        """drive_up / drive_down (holding or not): the base drives along the placed ramp between its foot
        and the upper level, resting on its surface (the first lane that fits)."""
        ramp = step.args[0]
        if ramp not in geo.poses:
            raise StepFailure(f"{ramp} has no resting pose", Blocked(Kind.NO_PATH, obj=ramp))
        failure = None
        for lane in self.ramp_lanes(ramp):
            if failure is not None and time.perf_counter() > self.cx.deadline:
                break
            try:
                return self.ramp_lane(step, sym, sym_after, geo, lane, up)
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                failure = failure or f   # the centre line's reason, if no lane works
        raise failure

    def ramp_lane(self, step: Step, sym: State, sym_after: State, geo: GeoState, lane: float,
                   going_up: bool) -> tuple[list, GeoState]:
        """drive_up / drive_down along one lane of the ramp (see `ramp_drive`): one straight drive
        from the foot to the top (or back) whose base rests on the ramp's surface all along, its
        height and pitch following the slope, the foot and the crest (planners.surface)."""
        ramp = step.args[0]
        foot, top, _ = self.ramp_ends(ramp, geo, lane)
        down_yaw = foot[2] + math.pi
        upper = step.args[2]
        z_up = self.cx.oracle.level(sym_after if going_up else sym, upper).z
        if going_up:
            start, end, yaw, new_level, new_z = foot, top, foot[2], upper, z_up
        else:
            start, end, yaw, new_level, new_z = top, foot, down_yaw, step.args[1], 0.0
        segs = []
        if geo.grasp is not None:
            # what the robot carries ahead of it must clear the slope: raise it first
            s, geo = self._raise_held(geo, sym, np.r_[start[:2], yaw])
            segs += s
        s, geo = self.motions.drive(geo, (start[0], start[1], yaw), ramp)
        segs += s
        # the heading as the drive left it (unwrapped by turns of 2 pi): the base never turns on the ramp
        heading = geo.base[2] + math.remainder(yaw - geo.base[2], 2 * math.pi)
        s, g = self.motions.straight(geo, np.r_[end[:2], heading, geo.arm], "climb", geo.grasp, (), surface=ramp)
        surf = surface_of(self.cx.scene, geo, ramp)
        for q, z in ((geo.q, geo.level_z), (g.q, new_z)):
            # the drive starts and ends off the slope, level, at the heights of the levels it joins
            st = stance_at(surf, q)
            if abs(st.z - z) > STANCE_TOL or abs(st.pitch) > 1e-6:
                raise StepFailure(f"the drive along {ramp} does not join the level at z={z:.2f} "
                                  f"(its surface gives z={st.z:.2f}, pitch {st.pitch:.2f})",
                                  Blocked(Kind.CANNOT_STAND, level=new_level))
        segs += s
        geo = g.with_level(new_level, new_z, ())
        if not self.cx.valid(geo, geo.grasp)(geo.q):
            raise StepFailure(f"the robot does not fit at the end of {ramp} on {new_level}", Blocked(Kind.CANNOT_STAND, level=new_level))
        return segs, geo

    def _raise_held(self, geo: GeoState, sym: State, start) -> tuple[list, GeoState]:
        """The arm raised (held object and all) so that it fits at the ramp's start pose, if it does not."""
        q_start = np.r_[start, geo.arm]
        if self.cx.valid(geo, geo.grasp)(q_start):
            return [], geo
        for dz in RAISE_HELD:
            q = self.motions.offset_config(sym, geo.q, geo.level_z, (0.0, 0.0, dz), geo.grasp.names)
            if q is None or not self.cx.valid(geo, geo.grasp)(q) or not self.cx.valid(geo, geo.grasp)(np.r_[start, q[3:]]):
                continue
            try:
                return self.motions.arm_to(geo, q[3:])
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
        return [], geo

    # ---- the lift ------------------------------------------------------------------
    def lift_frame(self, lift: str, upper: str | None, geo: GeoState) -> tuple[np.ndarray, np.ndarray, float]:
        """(centre xy, unit axis of the lift toward the upper level, half length along it)."""
        cat = self.cx.scene.catalogue
        o, p = cat[lift], geo.poses.get(lift) or self.cx.scene.poses[lift]
        if upper is None:
            upper = next((n for n, x in cat.objects.items() if x.has("level") and n in self.cx.scene.poses), None)
        c = np.array([p.x, p.y])
        axes = [(np.array([math.cos(p.yaw), math.sin(p.yaw)]), 0.5 * o.size[0]),
                (np.array([-math.sin(p.yaw), math.cos(p.yaw)]), 0.5 * o.size[1])]
        up = self.cx.scene.poses[upper] if upper else None
        to = (np.array([up.x, up.y]) - c) if up is not None else axes[0][0]
        ax, half = max(((a * (1.0 if float(np.dot(a, to)) >= 0 else -1.0), h) for a, h in axes),
                       key=lambda t: float(np.dot(t[0], to)))
        return c, ax, half

    def _lift_z(self, lift: str, up: bool) -> float:
        cat = self.cx.scene.catalogue
        o, p = cat[lift], self.cx.scene.poses[lift]
        return p.z + o.size[2] + (float(o.get("lift_height", 1.0)) if up else 0.0)

    def _stand(self, geo: GeoState, level: str, z: float, ignored) -> GeoState:
        return geo.with_level(level, z, tuple(ignored))

    def rise(self, geo: GeoState, z: float, kind: str, ignored) -> tuple[list, GeoState]:
        """The base height changing in place, checked at LIFT_STAGES heights."""
        segs = []
        z0 = geo.level_z
        if abs(z - z0) < 1e-9:
            return segs, geo
        stage = abs(z - z0) / LIFT_STAGES / CLIMB_SPEED
        for k in range(1, LIFT_STAGES + 1):
            g = geo.with_level(geo.level, z0 + (z - z0) * k / LIFT_STAGES, tuple(ignored))
            if not self._stage_free(g, kind):
                raise StepFailure(f"the robot collides at height {g.level_z:.2f} on {geo.level}", Blocked(Kind.CANNOT_STAND, level=geo.level))
            segs.append(Segment(kind, Path(np.array([g.q, g.q])), stage, g.level_z, g.grasp,
                                tuple(sorted(set(g.ignored))), "", (0.0, stage)))
            geo = g
        return segs, geo

    def _stage_free(self, g: GeoState, kind: str) -> bool:
        """Whether the robot at g.q touches nothing on the real geometry, the platform of a lift
        it rides (a "lift" stage) at its height and checked, as the validator checks it."""
        self.cx.val.sync_riding(g, g.grasp, g.ignored, kind, g.level_z)
        return self.cx.val.free(g.q, g.level_z)

    def _lift_site(self, lift: str, upper: str | None, geo: GeoState):
        """(centre, axis toward the upper level, gate pose xy, yaw facing the lift from the gate)."""
        c, ax, half = self.lift_frame(lift, upper, geo)
        half_base = 0.5 * rm.BASE_FOOTPRINT[0]
        gate_xy = c + (half + half_base + RAMP_CLEAR) * ax
        return c, ax, gate_xy, math.atan2(-ax[1], -ax[0])

    def to_lift_gate(self, lift: str, upper: str, geo: GeoState) -> tuple[list, GeoState]:
        """move_to_lift_gate: to the lift's gate on the upper level, facing the lift."""
        _, _, gate_xy, toward = self._lift_site(lift, upper, geo)
        return self.motions.drive(geo, (gate_xy[0], gate_xy[1], toward), lift)

    def move_lift(self, lift: str, sym: State, geo: GeoState, up: bool) -> tuple[list, GeoState]:
        """lift_up / lift_down: the platform moves with the robot on it (the base height follows,
        checked at several heights), or on its own when called from beside it."""
        ign = (lift,)
        if sym.robot_on() != lift:
            # called from beside it: the platform moves on its own, clear of the robot
            g = geo.with_joint(lift, "up", up)
            segs = []
            if not self.cx.val_free(g) or not self.cx.valid(g, g.grasp)(g.q):
                # step back to a pose clear of the platform both up and down first
                target = self.motions.free_base(geo, lift, also=(g,))
                segs, geo = self.motions.drive(geo, target, lift)
                g = geo.with_joint(lift, "up", up)
                if not self.cx.val_free(g):
                    raise StepFailure(f"the {lift} platform hits the robot as it moves", Blocked(Kind.DOOR_BLOCKED, obj=lift))
            return segs + [hold(g, abs(self._lift_z(lift, True) - self._lift_z(lift, False)) / CLIMB_SPEED)], g
        z = self._lift_z(lift, up)
        segs, g = self.rise(geo, z, "lift", ign)
        return segs, g.with_joint(lift, "up", up)

    def _floor_edge(self, lift: str, geo: GeoState) -> tuple[np.ndarray, np.ndarray]:
        """(centre xy, floor-side edge xy): the base pose beside the lowered platform's end away from
        the upper level, clear of it by RAMP_CLEAR, where the robot steps up onto its top."""
        c, ax, half = self.lift_frame(lift, None, geo)
        return c, c - (half + 0.5 * rm.BASE_FOOTPRINT[0] + RAMP_CLEAR) * ax

    def _side_edges(self, lift: str, geo: GeoState) -> list[np.ndarray]:
        """The base poses beside the lowered platform's long sides, clear of it by RAMP_CLEAR with
        the base along its axis (the way it drives sideways onto the top)."""
        cat = self.cx.scene.catalogue
        c, ax, _ = self.lift_frame(lift, None, geo)
        side = np.array([-ax[1], ax[0]])
        o = cat[lift]
        half_w = 0.5 * min(o.size[0], o.size[1])
        d = half_w + 0.5 * rm.BASE_FOOTPRINT[1] + RAMP_CLEAR
        return [c + d * side, c - d * side]

    def board_lift(self, lift: str, geo: GeoState, sym: State | None = None) -> tuple[list, GeoState]:
        """board_lift: onto the lowered platform: to its floor-side end (else beside a long side,
        the base along its axis), up to its top there, then straight on at that height (the
        platform checked like anything else while the base moves: the wheels roll on its top,
        nothing goes through it). Facing the lift first, else backing on; a held object that meets
        the platform (or what lies behind) is raised first when `sym` is given."""
        ign = (lift,)
        c, ax, _, _ = self._lift_site(lift, None, geo)
        yaws = [math.atan2(ax[1], ax[0]), math.atan2(-ax[1], -ax[0])]
        yaws.sort(key=lambda y: -math.cos(y - geo.base[2]))
        segs = []
        fits = lambda g, y, edge: self.cx.valid(g, g.grasp)(np.r_[edge, y, g.arm]) and \
            self.cx.valid(g, g.grasp, ign)(np.r_[c, y, g.arm])
        # from its floor-side end, else from beside its long sides, sideways (a held crate reaches
        # ahead of the base: factory/4's peach crate fits neither way at the end)
        edges = [self._floor_edge(lift, geo)[1]] + self._side_edges(lift, geo)
        yaw, edge = next(((y, e) for e in edges for y in yaws if fits(geo, y, e)), (None, edges[0]))
        if yaw is None and geo.grasp is not None and sym is not None:
            for y in yaws:
                s, g = self._raise_held(geo, sym, np.r_[edge, y])
                if s and fits(g, y, edge):
                    segs, geo, yaw = s, g, y
                    break
        if yaw is None:
            raise StepFailure(f"the robot{' and what it holds' if geo.grasp else ''} fits at no end or side of "
                              f"{lift}'s platform to drive onto it", Blocked(Kind.CANNOT_STAND, level=lift))
        s, geo = self.motions.drive(geo, (edge[0], edge[1], yaw), lift)
        segs += s
        s, g = self.rise(self._stand(geo, geo.level, geo.level_z, ()), self._lift_z(lift, False), "climb", ())
        segs += s
        s, g = self.motions.straight(g, np.r_[c, g.base[2], g.arm], "climb", g.grasp, ())
        return segs + s, self._stand(g, lift, g.level_z, ign)

    def board_raised_lift(self, lift: str, upper: str, geo: GeoState) -> tuple[list, GeoState]:
        """board_raised_lift: from the gate on the upper level onto the raised platform (up to its
        top at the gate, then straight on at that height, the platform checked)."""
        ign = (lift,)
        c, _, gate_xy, toward = self._lift_site(lift, upper, geo)
        z = self._lift_z(lift, True)
        segs, geo = self.motions.drive(geo, (gate_xy[0], gate_xy[1], toward), lift)
        g = self._stand(geo, geo.level, geo.level_z, ())
        s, g = self.rise(g, z, "climb", ())
        segs += s
        s, g = self.motions.straight(g, np.r_[c, g.base[2], g.arm], "climb", g.grasp, ())
        return segs + s, self._stand(g, lift, z, ign)

    def leave_raised_lift(self, lift: str, upper: str, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """leave_raised_lift: off the raised platform through its gate onto the upper level (straight
        at the platform's height, the platform checked, then down to the level's height at the gate)."""
        c, ax, gate_xy, _ = self._lift_site(lift, upper, geo)
        z_up = self.cx.oracle.level(sym_after, upper).z
        yaw = math.atan2(ax[1], ax[0])
        g = self._stand(geo, lift, geo.level_z, ())
        segs = []
        if math.cos(yaw - g.base[2]) < 0.99 or np.linalg.norm(g.base[:2] - c) > 1e-6:
            # turn on the platform to face the gate (on the real geometry: the wheels clear its top by their lift)
            heading = g.base[2] + math.remainder(yaw - g.base[2], 2 * math.pi)
            s, g = self.motions.straight(g, np.r_[c, heading, g.arm], "climb", g.grasp, ())
            segs += s
        s, g = self.motions.straight(g, np.r_[gate_xy, g.base[2], g.arm], "climb", g.grasp, ())
        segs += s
        s, g = self.rise(g, z_up, "climb", ())
        return segs + s, self._stand(g, upper, z_up, ())

    def leave_lift(self, lift: str, geo: GeoState) -> tuple[list, GeoState]:
        """leave_lift: off the lowered platform along its axis to its floor-side end (straight, at the
        top's height, heading as it stands), down to the floor there, then to a free floor pose."""
        c, edge = self._floor_edge(lift, geo)
        g = self._stand(geo, lift, geo.level_z, ())
        s0, g = self.motions.straight(g, np.r_[edge, g.base[2], g.arm], "climb", g.grasp, ())
        s1, g = self.rise(g, 0.0, "climb", ())
        g = self._stand(g, "floor", 0.0, ())
        target = self.motions.free_base(g, lift, ())
        s, g = self.motions.drive(g, target, lift)
        return s0 + s1 + s, self._stand(g, "floor", 0.0, ())
