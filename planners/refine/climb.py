"""Climbing: the robot drives onto a climbable's top and off it again, and the climbable is set
down where the steps taken from that top reach.

A climbable (chair, stool, ladder) holds the base on its top: centred on it, heading along the
climbable's x axis (tamp.stance.top_bases); up there the robot cannot drive or turn. Climbing up
drives to a foot pose beside the climbable on one of its axes (the base already heading as it will
on top), rises there to the top's height (checked at several heights) and drives
straight onto the top at that height, the climbable checked like anything else (the wheels clear
its top by their lift); climbing down reverses that. So a drop of a climbable that the plan then
climbs puts it under a raised base from which every step taken up there reaches (`climb_spots`).
"""

from __future__ import annotations

import math
from typing import Iterator, Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.world import pose_to_transform
from planners.door_sweep import swing_footprints
from planners.blocked import Blocked, Kind, StepFailure
from planners.geo_state import GeoState
from planners.refine.common import LIFT, posed
from planners.refine.context import StepContext
from planners.refine.motions import CARRY_TUCKS, Motions
from planners.refine.skills import skill_for, skill_of
from tamp.actions.library import DROPS
from tamp.footprint import Footprint
from tamp.plan import Step
from tamp.state import Pose, State

CLIMB_CLEAR = 0.05   # m: at a foot pose the base stands this far off the climbable's side
CLIMB_STAGES = 5     # the rise at the foot is checked at this many heights
SPOT_BASES = 16      # raised base poses a climbable's drop tries as spots (ring order)
SPOT_MARGIN = 0.02   # m: a climbable's spot keeps this far off other things' footprints
OFF_DIRECTIONS = 16  # directions a drive off a top is tried in (the top's axes among them)
DOWN_SHIFTS = (0.0, 0.1, 0.2)   # m: how much farther off (within CLIMB_NEAR) a held thing is taken down
BACK_OUT = (0.3, 0.45)   # m: a held thing comes off a top backed out this far first, then sideways
MAX_CLIMB_SPOTS = 4  # spots a climb span refines in turn (refine_plan): its climb and steps from the top
DOOR_AFTER = 3       # steps after a climb down a door step may follow in and join its span


def climb_after(steps: Sequence[Step], j: int) -> tuple[tuple[int, ...], ...] | None:
    """For a drop of a climbable at steps[j]: the steps taken from its top, one tuple of step
    indices per climb of it (climb_up ... climb_down) before it is next moved; None when the
    plan does not climb it from where this drop sets it."""
    c = steps[j].args[0]
    climbs: list[tuple[int, ...]] = []
    k = j + 1
    while k < len(steps):
        s = steps[k]
        if s.action == "climb_up" and s.args[0] == c:
            on_top = []
            k += 1
            while k < len(steps) and not (steps[k].action == "climb_down" and steps[k].args[0] == c):
                on_top.append(k)
                k += 1
            climbs.append(tuple(on_top))
        elif c in s.args:
            break      # picked up or moved again
        k += 1
    return tuple(climbs) if climbs else None


def drop_lookahead(steps: Sequence[Step], j: int) -> tuple:
    """The steps a drop at steps[j] depends on (those taken from the climbable's top), as a key."""
    if steps[j].action not in DROPS:
        return ()
    climbs = climb_after(steps, j)
    return () if climbs is None else tuple((steps[k].action, steps[k].args) for ks in climbs for k in ks)


def drop_index(cx: StepContext, obj: str, near: str) -> int | None:
    """The index of the plan's next drop of `obj` by `near` (this step or one a move leads to)."""
    for j in range(cx.index, len(cx.steps)):
        s = cx.steps[j]
        if s.action in DROPS and s.args[:2] == (obj, near):
            return j
    return None


class Climbing:
    """climb_up / climb_down: onto a climbable's top from a foot pose beside it, and off again.
    Depends on the StepContext, the Motions and the lift's checked rise (Levels.rise)."""

    def __init__(self, cx: StepContext, motions: Motions, rise):
        self.cx, self.motions, self.rise = cx, motions, rise

    def _top(self, c: str, sym_on_top: State, geo: GeoState):
        """(the level on c's top, the climbable's pose): a StepFailure when c cannot be climbed."""
        o = self.cx.scene.catalogue[c]
        p = geo.poses.get(c)
        if p is None:
            raise StepFailure(f"{c} does not stand anywhere the robot could climb it", Blocked(Kind.CANNOT_STAND, level=c))
        lvl = self.cx.oracle.level(posed(sym_on_top, geo), c)
        if not lvl.bases:
            raise StepFailure(f"the top of {c} ({o.size[0]:.2f} x {o.size[1]:.2f} m) cannot hold the robot's base "
                              "(its wheels need 0.52 x 0.67 m)", Blocked(Kind.CANNOT_STAND, level=c))
        return lvl, p

    def foot_poses(self, c: str, p: Pose, top: Sequence[float], extra: float = 0.0) -> list[np.ndarray]:
        """Base poses beside c where the climb onto `top` starts: behind the top (driving on
        forward), ahead (backing on), then to either side, all heading as on the top, `extra` m
        farther out than the base needs."""
        o = self.cx.scene.catalogue[c]
        yaw = float(top[2])
        u = np.array([math.cos(yaw), math.sin(yaw)])
        v = np.array([-u[1], u[0]])
        hl, hw = 0.5 * o.size[0], 0.5 * o.size[1]     # (the top base heads along c's x axis)
        along = hl + 0.5 * rm.BASE_FOOTPRINT[0] + CLIMB_CLEAR + extra
        across = hw + 0.5 * rm.BASE_FOOTPRINT[1] + CLIMB_CLEAR + extra
        xy = np.asarray(top[:2], dtype=float)
        return [np.r_[xy + off, yaw] for off in (-along * u, along * u, across * v, -across * v)]

    def off_poses(self, c: str, p: Pose, top: Sequence[float], extra: float = 0.0) -> list[np.ndarray]:
        """Base poses a straight drive off c's top may end at: the foot poses, then in OFF_DIRECTIONS
        directions around it, behind first (a held crate comes out of the shelf it came off along
        the shelf's normal, not the base's heading), each where the base clears c by CLIMB_CLEAR
        (+ `extra`), heading as on the top."""
        o = self.cx.scene.catalogue[c]
        out = self.foot_poses(c, p, top, extra)
        c_fp = Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)
        yaw = float(top[2])
        # (the furniture nearby's axes too: a crate in a shelf comes out square to its front)
        near = [q.yaw + k * 0.5 * math.pi for n, q in self.cx.scene.poses.items()
                if n in self.cx.scene.catalogue.objects and self.cx.scene.catalogue[n].fixed
                and math.hypot(q.x - top[0], q.y - top[1]) < 2.5 for k in range(4)]
        turns = [2 * math.pi * k / OFF_DIRECTIONS for k in range(1, OFF_DIRECTIONS) if k % (OFF_DIRECTIONS // 4)]
        turns = sorted(turns + [math.remainder(a - yaw - math.pi, 2 * math.pi) for a in near],
                       key=lambda a: abs(math.remainder(a, 2 * math.pi)))
        for a in turns:
            u = np.array([math.cos(yaw + math.pi + a), math.sin(yaw + math.pi + a)])
            d = 0.5 * rm.BASE_FOOTPRINT[1]
            while d < 2.0:
                xy = np.asarray(top[:2], dtype=float) + d * u
                if c_fp.gap(Footprint(xy[0], xy[1], *rm.BASE_FOOTPRINT, yaw)) >= CLIMB_CLEAR:
                    break
                d += 0.02
            out.append(np.r_[np.asarray(top[:2], dtype=float) + (d + extra) * u, yaw])
        return out

    def up(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """climb_up(c, x, f): to a foot pose beside c, up to its top's height there, then straight
        onto the top (the first foot pose with a way up and on that the robot can drive to)."""
        c = step.args[0]
        lvl, p = self._top(c, sym_after, geo)
        top = np.asarray(lvl.bases[0])
        # holding something: as it is held, else in a carry tuck (a long tool held out would sweep
        # through the furniture as the robot rises beside it)
        arms = [np.asarray(rm.Q_TUCKED)] if geo.grasp is None else [geo.arm] + [np.asarray(a) for a in CARRY_TUCKS]
        last = None
        for foot, arm in ((f, a) for f in self.foot_poses(c, p, top) for a in arms):
            if not self._climbable_from(geo, foot, top, arm, lvl.z):
                continue
            try:
                segs, g = self.motions.drive(geo, foot, c)
                if np.max(np.abs(g.arm - arm)) > 1e-9:
                    s0, g = self.motions.arm_to(g, arm)
                    segs += s0
                s1, g = self.rise(g.with_level(g.level, g.level_z, ()), lvl.z, "climb", ())
                # (a drive may end its yaw a turn unwrapped: the drive on does not spin)
                yaw = g.base[2] + math.remainder(top[2] - g.base[2], 2 * math.pi)
                s2, g = self.motions.straight(g, np.r_[top[:2], yaw, g.arm], "climb", g.grasp, ())
                return segs + s1 + s2, g.with_level(c, lvl.z, (c,))
            except StepFailure as f:
                if f.kind is Kind.TIMEOUT:
                    raise
                last = f
        why = f": {last.reason}" if last is not None else " (each side is blocked at the floor or at the top's height)"
        raise StepFailure(f"the robot finds no side of {c} to climb onto its top from{why}",
                          Blocked(Kind.CANNOT_STAND, level=c))

    def _climbable_from(self, geo: GeoState, foot, top, arm, z: float) -> bool:
        """Whether the robot (arm `arm`) fits at `foot` on the floor (the planner's world) and, on
        the real geometry, rises there to `z` and drives straight from it onto `top`."""
        q_foot, q_top = np.r_[foot, arm], np.r_[top, arm]
        if not self.cx.bounds.contains_base(q_foot) or not self.cx.valid(geo, geo.grasp)(q_foot):
            return False
        g = geo.with_level(geo.level, geo.level_z, ())
        self.cx.val.sync(g, g.grasp)
        for k in range(1, CLIMB_STAGES + 1):
            if not self.cx.val.free(q_foot, geo.level_z + (z - geo.level_z) * k / CLIMB_STAGES):
                return False
        return self.cx.val.edge_free(q_foot, q_top, z)

    def down(self, step: Step, sym: State, sym_after: State, geo: GeoState) -> tuple[list, GeoState]:
        """climb_down(c, f): off c's top to a base pose beside it at the top's height, then down to
        the floor there. Off the top is one straight drive, or with a held thing also back out first
        and then sideways (a crate taken off a shelf board comes out along the shelf's normal, and
        goes down beside the ladder, not into it). The arm is tucked first when the hand is empty;
        a held thing is first brought in on the top (as held, tucked, else drawn back towards the
        robot and up) to a posture in which it comes off clear of everything, and goes down in it
        or in another taken at the foot."""
        c = step.args[0]
        new_level = sym_after.robot_on()
        z = self.cx.oracle.level(posed(sym_after, geo), new_level).z
        p = geo.poses.get(c)
        segs = []
        g = geo.with_level(geo.level, geo.level_z, ())
        if g.grasp is None and np.max(np.abs(g.arm - rm.Q_TUCKED)) > 1e-9:
            segs, g = self.motions.arm_to(geo, rm.Q_TUCKED)
            g = g.with_level(g.level, g.level_z, ())
        arms = [g.arm] if g.grasp is None else self._held_postures(sym, g)
        routes = [r for r in self._routes(c, p, g.base, g.grasp is not None)
                  if all(self.cx.bounds.contains_base(b) for b in r)]
        last = None
        for arm in arms:
            moved = None      # the arm motion to this posture, planned once (it does not depend on the route)
            for route in routes:
                qs = [np.r_[b, arm] for b in (g.base,) + route]
                if not all(self._off(g, a, b) for a, b in zip(qs, qs[1:])):
                    continue
                foot = route[-1]
                # down in the posture it came off in, else (the crate that cleared the shelf board
                # held out would go down into the ladder) in another, taken at the foot first
                downs = [arm] if self._lowers(g, qs[-1], z) else \
                    [a for a in arms if a is not arm and self._hover_lowers(g, foot, a, z)]
                for arm_dn in downs:
                    try:
                        if moved is None:
                            moved = self.motions.arm_to(g, arm) if np.max(np.abs(g.arm - arm)) > 1e-9 else ([], g)
                        s0, g1 = moved
                        s1 = []
                        for q in qs[1:]:
                            s, g1 = self.motions.straight(g1.with_level(g1.level, g1.level_z, ()), q, "climb",
                                                          g1.grasp, ())
                            s1 += s
                        s3, g1 = self.motions.arm_to(g1, arm_dn, kind="climb") if arm_dn is not arm else ([], g1)
                        s2, g1 = self.rise(g1, z, "climb", ())
                        if not self.cx.valid(g1.with_level(new_level, z, ()), g1.grasp)(g1.q):
                            continue    # a foot only the real geometry admits: the next drive could not start
                        return segs + s0 + s1 + s3 + s2, g1.with_level(new_level, z, ())
                    except StepFailure as f:
                        if f.kind is Kind.TIMEOUT:
                            raise
                        last = f
                        if moved is None:
                            break
                if downs and moved is None:
                    break      # no arm motion to this posture (tried above): the next one
        why = f": {last.reason}" if last is not None else " (off every side, or down beside it, something is hit)"
        raise StepFailure(f"the robot finds no side of {c} to climb down to{why}", Blocked(Kind.CANNOT_STAND, level=c))

    def _routes(self, c: str, p: Pose, top: Sequence[float], held: bool) -> list[tuple[np.ndarray, ...]]:
        """Base poses off c's top, each route ending at the foot the robot goes down at: straight
        off (`off_poses`; with a held thing, DOWN_SHIFTS farther too), then with a held thing back
        out BACK_OUT m along the top's heading and from there sideways to either side of c."""
        shifts = DOWN_SHIFTS if held else (0.0,)
        out = [(f,) for d in shifts for f in self.off_poses(c, p, top, d)]
        if held:
            yaw = float(top[2])
            back = -np.array([math.cos(yaw), math.sin(yaw), 0.0])
            sides = self.foot_poses(c, p, top)[2:]
            out += [(np.asarray(top, dtype=float) + d * back, f + d * back) for d in BACK_OUT for f in sides]
        return out

    def _held_postures(self, sym: State, g: GeoState) -> list[np.ndarray]:
        """Arm postures to take a held thing down in: as held, the carry tucks, then the held thing
        drawn back towards the robot and up (Motions._clear_offsets), each free on the real geometry."""
        st = posed(sym, g)
        out = [g.arm] + [np.asarray(a) for a in CARRY_TUCKS]
        for off in self.motions._clear_offsets(g):
            q = self.motions.offset_config(st, g.q, g.level_z, off, g.grasp.names)
            if q is not None:
                out.append(q[3:])
        # (on the real geometry: arm_to plans a motion to a posture only it admits on it)
        self.cx.val.sync(g, g.grasp)
        return [a for k, a in enumerate(out) if k == 0 or self.cx.val.free(np.r_[g.base, a], g.level_z)]

    def _off(self, g: GeoState, q_top, q_foot) -> bool:
        """Whether, on the real geometry, the robot goes straight from q_top to q_foot at g's height
        touching nothing."""
        self.cx.val.sync(g, g.grasp)
        return self.cx.val.edge_free(q_top, q_foot, g.level_z)

    def _hover_lowers(self, g: GeoState, foot, arm, z: float) -> bool:
        """Whether the robot at `foot`, still at g's height, is free with its arm at `arm` and goes
        down from there to `z` touching nothing (real geometry)."""
        q = np.r_[foot, arm]
        self.cx.val.sync(g.with_level(g.level, g.level_z, ()), g.grasp)
        return self.cx.val.free(q, g.level_z) and self._lowers(g, q, z)

    def _lowers(self, g: GeoState, q, z: float) -> bool:
        """Whether the robot at q goes down from g's height to `z` touching nothing (real geometry)."""
        self.cx.val.sync(g.with_level(g.level, g.level_z, ()), g.grasp)
        return all(self.cx.val.free(q, g.level_z + (z - g.level_z) * k / CLIMB_STAGES) for k in range(1, CLIMB_STAGES + 1))


def climb_front(cat, c: str, at: Pose, x: str, x_pose: Pose) -> Footprint:
    """The floor in front of the side of furniture `x` that climbable `c` (standing at `at`) stands
    by, that a climb there needs: along the whole side and a climbable's width past either end
    (where the next climbable may go), and out from x past c by a base length and DOWN_SHIFTS (what
    the robot backs out over when it climbs down holding what it took from x)."""
    fx = Footprint(x_pose.x, x_pose.y, *cat[x].size[:2], x_pose.yaw)
    lx, ly = fx.to_local(at.x, at.y)
    # the side c stands by: its outward normal (yaw), x's half-depth and side length along it
    if abs(lx) / max(fx.l, 1e-9) >= abs(ly) / max(fx.w, 1e-9):
        yaw, face, side, off = x_pose.yaw + (0.0 if lx >= 0 else math.pi), 0.5 * fx.l, fx.w, abs(lx)
    else:
        yaw, face, side, off = x_pose.yaw + (0.5 * math.pi if ly >= 0 else -0.5 * math.pi), 0.5 * fx.w, fx.l, abs(ly)
    ext = max(cat[c].size[:2])
    depth = off - face + 0.5 * ext + rm.BASE_FOOTPRINT[0] + CLIMB_CLEAR + max(DOWN_SHIFTS) + SPOT_MARGIN
    width = side + 2 * ext + 2 * CLIMB_CLEAR
    mid = face + 0.5 * depth
    return Footprint(x_pose.x + mid * math.cos(yaw), x_pose.y + mid * math.sin(yaw), depth, width, yaw)


def climb_span(steps: Sequence[Step], i: int) -> int | None:
    """For a drop of a climbable at steps[i] that the plan then climbs: the index of the step that
    ends its first climb (its climb_down, else the plan's last step; a door step within
    DOOR_AFTER steps after it); None otherwise."""
    if steps[i].action not in DROPS or climb_after(steps, i) is None:
        return None
    c = steps[i].args[0]
    up = next(k for k in range(i + 1, len(steps)) if steps[k].action == "climb_up" and steps[k].args[0] == c)
    down = next((k for k in range(up + 1, len(steps)) if steps[k].action == "climb_down" and steps[k].args[0] == c),
                len(steps) - 1)
    # a door shut (or opened) just after the climb swings where the climbable may stand: its spot
    # must let the door by too (the fridge closed once the milk is in)
    doors = [k for k in range(down + 1, min(down + 1 + DOOR_AFTER, len(steps)))
             if skill_for(steps[k].action) is not None and skill_for(steps[k].action).family == "door"]
    return doors[-1] if doors else down


def climb_spot_list(cx: StepContext, steps: Sequence[Step], syms: Sequence[State], i: int, geo: GeoState,
                    most: int = MAX_CLIMB_SPOTS) -> list[Pose]:
    """The first `most` distinct spots `climb_spots` offers the climbable dropped at steps[i] in `geo`."""
    cx.steps, cx.syms, cx.index = tuple(steps), tuple(syms), i
    step = steps[i]
    out: list[Pose] = []
    swings = swing_footprints(cx.scene)
    o = cx.scene.catalogue[step.args[0]]
    for ans in climb_spots(cx, posed(syms[i], geo), step.args[0], step.args[1]) or ():
        if ans.place_pose not in out:
            out.append(ans.place_pose)
        if len(out) >= 2 * most:
            break
    # those clear of every door's swing first (of any pass: a door shut later must get by)
    out.sort(key=lambda p: _in_swing(p, o.size, swings))
    return out[:most]


def _in_swing(p: Pose, size, swings) -> bool:
    """Whether a climbable of `size` at `p` stands where a door swings."""
    fp = Footprint(p.x, p.y, size[0], size[1], p.yaw)
    return any(fp.overlaps(f) for f in swings)


def climb_spots(cx: StepContext, st: State, obj: str, near: str, tries: int = SPOT_BASES) -> Iterator | None:
    """For the drop of a climbable the plan then climbs: ReachAnswers putting it down under a raised
    base from which every step taken from its top reaches (the oracle's answers), turned the way
    that base heads, with the floor IK that sets it there; None when no climb follows."""
    j = drop_index(cx, obj, near)
    climbs = climb_after(cx.steps, j) if j is not None else None
    if climbs is None:
        return None
    if cx.forced_spot is not None:
        return _forced(cx, st, obj, cx.forced_spot)
    return _spots(cx, st, obj, near, climbs, tries)


def _forced(cx: StepContext, st: State, obj: str, spot: Pose):
    """The floor IK answer that sets `obj` at `spot` (the one spot a climb span tries now)."""
    ans = _set_down(cx, st, obj, spot, cx.seed)
    if ans is not None:
        yield ans


def _set_down(cx: StepContext, st: State, obj: str, spot: Pose, seed: int):
    """The ReachAnswer of the floor IK that sets held `obj` down at `spot`, or None."""
    from drake_scenes import grasps as gr
    from drake_scenes.reach import ReachAnswer
    world, ik = cx.oracle.ik_world(st)
    floor = cx.oracle.level(st, st.robot_on())
    region = cx.oracle.base_region(floor)
    ignore = [g for n in (obj,) + tuple(st.carried_with(obj)) if n in world.geometry_ids for g in world.geometry_ids[n]]
    sol = ik.reach(gr.place_targets(cx.scene.catalogue[obj], spot), floor.z, seed=seed, ignore=ignore, max_bases=3,
                   allowed=lambda x, y: region(x, y) and cx.bounds.contains_base((x, y)))
    return None if sol is None else ReachAnswer(True, sol, spot)


def _spots(cx: StepContext, st: State, obj: str, near: str, climbs, tries: int):
    cat = cx.scene.catalogue
    o = cat[obj]
    steps, syms = cx.steps, cx.syms
    asked = [k for ks in climbs for k in ks if skill_of(steps[k]).ask is not None]
    # the ring faces what the first step from the top works on (else what the climbable goes by)
    names = (near,)
    if asked:
        fa = skill_of(steps[asked[0]]).args(steps[asked[0]])
        names = (fa.target, fa.support, near)
    centre = next((st.poses[n] for n in names if n and n in st.poses), None)
    if centre is None:
        return
    _, ik = cx.oracle.ik_world(st)
    floor = cx.oracle.level(st, st.robot_on())
    raised = cx.oracle.level(st, obj)          # robot on the floor: the climb's height, any floor spot
    region = cx.oracle.base_region(raised)
    others = [st.footprint(n) for n in st.poses if n in cat and n != obj
              and cat[n].shape not in ("floor", "patch", "switch") and abs(st.poses[n].z - floor.z) < 0.05]
    (x0, x1), (y0, y1) = cx.bounds.x, cx.bounds.y
    room = Footprint(0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0)

    def fits(x: float, y: float, yaw: float) -> bool:
        fp = Footprint(x, y, o.size[0] + 2 * SPOT_MARGIN, o.size[1] + 2 * SPOT_MARGIN, yaw)
        return room.contains(fp, margin=0.1) and not any(fp.overlaps(f) for f in others)

    rng = np.random.default_rng(cx.seed)
    allowed = lambda x, y: region(x, y) and cx.bounds.contains_base((x, y))  # noqa: E731
    # a thing set down where a door swings blocks the door (closed after the climb): such spots last
    swings = swing_footprints(cx.scene) if floor.z == 0.0 else []
    spots = [Pose(b[0], b[1], floor.z, b[2]) for b in
             ik.base_ring((centre.x, centre.y), raised.z, rng, count=tries, allowed=allowed) if fits(*b)]
    # spots from which every climb's steps reach first, then those that serve the first climb, then
    # those that serve its first step: the search replans what the top does not reach (climbing
    # down to set the milk in the fridge from the floor; moving the chair for the next fruit)
    order = sorted(enumerate(spots), key=lambda ks: _in_swing(ks[1], o.size, swings))
    needs = [tuple(asked), tuple(k for k in asked if k in climbs[0]), tuple(asked[:1])]
    for n, ks in enumerate(needs):
        if (not ks and n) or ks in needs[:n]:
            continue
        for k, spot in order:
            if not _reaches_from_top(cx, {**st.poses, obj: spot}, climbs, ks):
                continue
            ans = _set_down(cx, st, obj, spot, cx.seed + k)
            if ans is not None:
                yield ans


def _reaches_from_top(cx: StepContext, poses: dict, climbs, asked: Sequence[int]) -> bool:
    """Whether every step of `climbs` that asks the oracle reaches from the climbable's top with
    things resting at `poses`; a place of something picked up there, with the hand where that
    pick took it (the base cannot move between them)."""
    for ks in climbs:
        taken: dict[str, RigidTransform] = {}    # tool frame in the object's, per thing picked up there
        for k in (k for k in ks if k in asked):
            step, sym = cx.steps[k], cx.syms[k]
            sk = skill_of(step)
            st = sym.replace(poses=poses)
            try:
                ans = sk.answer(cx, st, step, sym.robot_on())
            except StepFailure:
                return False
            a = sk.args(step)
            sol = ans.solution
            if sk.family == "pick" and a.target in st.poses:
                X_WT = cx.tool_pose(np.r_[sol.base, sol.arm_q], sol.level_z)
                taken[a.target] = pose_to_transform(st.poses[a.target]).inverse() @ X_WT
            elif sk.family == "place" and a.target in taken and ans.place_pose is not None:
                if not _places_as_taken(cx, st, a.target, ans, taken[a.target]):
                    return False
    return True


def _places_as_taken(cx: StepContext, st: State, obj: str, ans, X_OT: RigidTransform) -> bool:
    """Whether IK sets `obj`, held with the tool at X_OT in it, at the oracle's spot `ans.place_pose`
    from the oracle's base (the climbable's top), the object turned either way, with a pre-place
    posture (the object LIFT higher, or a half or quarter of that) that the planner's inflated world admits: the
    arm must get there from this one base."""
    from drake_scenes import grasps as gr
    from planners.geo_state import Grasp, to_matrix
    from planners.refine.placing import _tool_pose_target
    spot, base, z = ans.place_pose, tuple(ans.solution.base), ans.solution.level_z
    world, ik = cx.oracle.ik_world(st)
    ignore = list(world.geometry_ids.get(obj, ()))
    X_GT = cx.world.robot.tool_frame.GetFixedPoseInBodyFrame()
    grasp = Grasp(obj, to_matrix((X_GT @ X_OT.inverse()).GetAsMatrix4()))
    cat = cx.scene.catalogue
    joints = {(n, k): st.holds(k, n) for n, states in cx.scene.states.items() for k in ("open", "up")
              if k in states and cat[n].fixed}
    poses = {n: p for n, p in st.poses.items() if n != obj and n in cat.objects and not cat[n].fixed}
    geo = GeoState(np.r_[base, rm.Q_TUCKED], st.robot_on(), z, grasp, poses, joints, (st.robot_on(),))
    valid = cx.valid(geo, grasp)
    for turn in (0.0, math.pi):
        at = lambda dz: _tool_pose_target("place_taken", pose_to_transform(  # noqa: E731
            Pose(spot.x, spot.y, spot.z + gr.PLACE_LIFT + dz, spot.yaw + turn)) @ X_OT)
        if ik.reach([at(0.0)], z, seed=cx.seed, ignore=ignore, bases=[base]) is None:
            continue
        for dz in (LIFT, 0.5 * LIFT, 0.25 * LIFT):
            pre = ik.reach([at(dz)], z, seed=cx.seed, ignore=ignore, bases=[base])
            if pre is not None and valid(np.r_[base, pre.arm_q]):
                return True
    return False
