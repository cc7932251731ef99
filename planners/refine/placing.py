"""Where a held thing goes and how it is put there: placement IK as the object is really held,
free spots on / in a support and on the floor, a sheet laid flat on a wall, where released
things come to rest."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RigidTransform, RotationMatrix

from drake_scenes.grasps import ToolTarget, frame_target
from drake_scenes.reach import ReachAnswer
from drake_scenes.world import pose_to_transform
from planners.door_sweep import swing_footprints
from planners.geo_state import GeoState, Grasp, to_matrix
from planners.refine.common import PARK, posed
from planners.refine.context import StepContext
from planners.refine.tip import Held
from planners.refine.worlds import pose_of
from planners.refine.skills import skill_of
from planners.validate import RELEASE_TOL
from tamp.plan import Step
from tamp.footprint import Footprint
from tamp.state import ON, Pose, State


MAX_DROP_SPOTS = 6   # floor spots a drop tries beyond the first, as the object is really held
PLACE_RADII = (0.45, 0.55, 0.65, 0.75, 0.85)   # m: rings of bases for setting a held thing down
WALL_POINTS = 3     # places along a wall a held sheet is tried at (the oracle's press point first)
STUCK_GAP = 0.001   # m: a stuck sheet's back rests this far off the wall's face (touching, not inside it)


def _tool_pose_target(name: str, X_WT: RigidTransform, tol: float = 0.004, angle: float = 0.02) -> ToolTarget:
    """The tool frame at X_WT: its origin within `tol`, its z and y axes within `angle` rad."""
    return frame_target(name, X_WT.translation(), X_WT.rotation().matrix(), tol, angle)


class Placing:
    """Where a held thing goes: placement IK as it is really held (on a spot, flat on a wall),
    free spots on / in a support, where a sheet let go on a wall comes to rest.
    Depends on the StepContext and Held (its ring solutions and carry postures)."""

    def __init__(self, cx: StepContext, held: Held):
        self.cx, self.held = cx, held

    def place_ik(self, sym: State, geo: GeoState, spot: Pose, exclude: Sequence = (), drop: float = 0.0):
        """Whole-body IK putting the held object at `spot` (yaw or yaw + pi), released just above it
        (`drop` m higher for a bin: let go above the rim, it falls to the spot)."""
        from drake_scenes import grasps as gr
        t0 = time.perf_counter()
        g = geo.grasp
        st = posed(sym, geo)
        world, ik = self.cx.oracle.ik_world(st)
        X_GT = self.cx.world.robot.tool_frame.GetFixedPoseInBodyFrame()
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
        lvl = self.cx.oracle.level(st, sym.robot_on())
        centre = np.mean([t.centre for t in targets], axis=0)
        rng = np.random.default_rng(self.cx.seed)
        found = fallback = None
        # IK checks the real geometry, planning the inflated one: take a base whose solution fits
        # both; more bases on wider rings than the oracle tries, and as the last resort a solution
        # that only the real geometry accepts (its arm motion is then planned on the real geometry)
        # a wide held thing (the 0.7 x 0.9 m ladder) overlaps the chassis from the inner rings:
        # its bases start a hand's width beyond its half-diagonal
        half = 0.5 * math.hypot(*self.cx.scene.catalogue[g.name].size[:2])
        radii = tuple(r for r in PLACE_RADII if half <= PLACE_RADII[0] or r >= half + 0.15) or PLACE_RADII[-1:]
        for sol in self.held.held_solutions(geo, st, ik, targets, lvl, ignore, centre, 20, radii, exclude, rng):
            if self.cx.valid(geo, None)(np.r_[sol.base, sol.arm_q]):
                found = sol
                break
            if fallback is None:
                fallback = sol
        self.cx.account("ik_s", t0)
        return found or fallback

    def wall_normal(self, wall: str) -> np.ndarray:
        """The horizontal unit normal of a wall's face towards the room's centre."""
        from drake_scenes import grasps as gr
        p = self.cx.scene.poses[wall]
        n = np.array([-math.sin(p.yaw), math.cos(p.yaw), 0.0])   # the wall's local y: its thickness
        cx, cy = gr.room_centre(self.cx.scene.catalogue)
        return n if n[0] * (cx - p.x) + n[1] * (cy - p.y) >= 0.0 else -n

    def wall_points(self, wall: str, point: np.ndarray) -> list[np.ndarray]:
        """Where along `wall` to lay a held sheet: the oracle's press point, then up to
        WALL_POINTS - 1 others about a metre apart, nearest first, off the ends and the doorway
        (the sheet as really held may not fit by the furniture where the fingertips did)."""
        from drake_scenes.reach import wall_offsets, wall_opening
        wp, w = self.cx.scene.poses[wall], self.cx.scene.catalogue[wall]
        t = np.array([math.cos(wp.yaw), math.sin(wp.yaw), 0.0])
        p = np.asarray(point, dtype=float)
        along = float(np.dot(p[:3] - np.array([wp.x, wp.y, 0.0]), t))
        offsets = wall_offsets(w.size[0], along, wall_opening(w), step=1.0, most=WALL_POINTS)
        return [p] + [p + (a - along) * t for a in offsets if abs(a - along) > 0.25]

    def wall_place_ik(self, sym: State, geo: GeoState, wall: str, point: np.ndarray, exclude: Sequence = ()):
        """Whole-body IK laying the held object flat against `wall` (its thinnest axis along the
        wall's normal) as it is really held, centred at the height and place along the wall of
        `point` (the oracle's press point), let go 1.5 cm off the face."""
        t0 = time.perf_counter()
        g = geo.grasp
        cat = self.cx.scene.catalogue
        st = posed(sym, geo)
        world, ik = self.cx.oracle.ik_world(st)
        size = np.asarray(cat[g.name].size, dtype=float)
        n = self.wall_normal(wall)
        wp, w = self.cx.scene.poses[wall], cat[wall]
        t = np.array([math.cos(wp.yaw), math.sin(wp.yaw), 0.0])
        u = np.array([0.0, 0.0, 1.0])
        # the point on the face nearest the oracle's press point
        face = np.array([wp.x, wp.y, 0.0]) + n * (0.5 * w.size[1])
        along = float(np.dot(np.asarray(point[:3]) - face, t))
        k = int(np.argmin(size))
        i, j = [a for a in range(3) if a != k]
        X_GT = self.cx.world.robot.tool_frame.GetFixedPoseInBodyFrame()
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
                # slab; it now rests flat on the face, see stuck_rest, and the order is kept)
                low = pt[2] < c[2] - 0.1 and abs(float(np.dot(R[:, 0], t))) > 0.99
                targets.append((0 if low else 1, len(targets), target))
        if not targets:
            return None
        best = min(t_[0] for t_ in targets)
        targets = [t_[2] for t_ in sorted(targets) if t_[0] == best]
        ignore = [gid for n_ in g.names if n_ in world.geometry_ids for gid in world.geometry_ids[n_]]
        lvl = self.cx.oracle.level(st, sym.robot_on())
        centre = np.mean([tt.centre for tt in targets], axis=0)
        rng = np.random.default_rng(self.cx.seed)
        found = next(self.held.held_solutions(geo, st, ik, targets, lvl, ignore, centre, 16, (0.5, 0.6, 0.7, 0.8),
                                          exclude, rng, away=n), None)
        self.cx.account("ik_s", t0)
        return found

    def held_place_answer(self, step: Step, sym: State, geo: GeoState, exclude: Sequence = ()) -> ReachAnswer | None:
        """A place on / in a support at a free spot that IK reaches as the object is held, or None."""
        sk = skill_of(step)
        a = sk.args(step)
        if sk.relation is None or geo.grasp is None or self.cx.scene.catalogue[a.support].has("wall"):
            return None
        st = posed(sym, geo)
        drop = 0.0
        for k, spot in enumerate(self.free_place_spots(st, geo, a.target, sk.relation, a.support, None)):
            if k >= MAX_DROP_SPOTS or time.perf_counter() > self.cx.deadline:
                break
            if sk.bin_drop:
                drop = self.bin_drop(a.target, a.support, spot)
            sol = self.place_ik(sym, geo, spot, exclude, drop)
            if sol is not None:
                return ReachAnswer(True, sol, spot)
        return None

    def bin_drop(self, obj: str, bin_: str, spot: Pose) -> float:
        """How far above its spot an object is let go into a bin: its bottom 5 cm above the rim
        (an arm cannot reach down into a deep dumpster; the object falls to the spot)."""
        cat = self.cx.scene.catalogue
        p = self.cx.scene.poses.get(bin_)
        rim = (p.z if p is not None else 0.0) + cat[bin_].size[2]
        return max(0.0, rim + 0.05 - spot.z)

    def _resting_footprints(self, st: State, geo: GeoState, obj: str, z: float, support: str) -> list[Footprint]:
        """Footprints of the objects (bar `obj`, what it carries and the support) resting at height z."""
        cat = self.cx.scene.catalogue
        skip = {obj, support, *st.carried_with(obj)} | (set(geo.grasp.names) if geo.grasp else set())
        return [Footprint(p.x, p.y, cat[n].size[0], cat[n].size[1], p.yaw) for n, p in geo.poses.items()
                if n not in skip and n in cat and abs(p.z - z) < 0.03 and cat[n].shape not in ("patch", "switch")]

    def spot_taken(self, st: State, geo: GeoState, obj: str, spot: Pose | None, support: str) -> bool:
        """Whether another object already stands where the oracle would put `obj`."""
        if spot is None:
            return False
        o = self.cx.scene.catalogue[obj]
        fp = Footprint(spot.x, spot.y, o.size[0] + 0.02, o.size[1] + 0.02, spot.yaw)
        return any(fp.overlaps(f) for f in self._resting_footprints(st, geo, obj, spot.z, support))

    def free_place_spots(self, st: State, geo: GeoState, obj: str, relation: str, support: str,
                          near: Pose | None) -> list[Pose]:
        """Free spots for `obj` on / inside `support` at the height of `near` (the oracle's spot),
        clear of what already rests there, nearest to `near` first (it lies by the open side)."""
        from drake_scenes import grasps as gr
        from tamp.scenes import support_surface
        cat = self.cx.scene.catalogue
        s = cat[support]
        states = {n: {"open": bool(geo.joints.get((n, "open"), False)), "up": bool(geo.joints.get((n, "up"), False))}
                  for n in st.poses}
        kind = "in" if relation != ON else "on"
        levels = list(range(len(s.levels))) if kind == "in" and len(s.levels) > 1 else [None]
        rng = np.random.default_rng(self.cx.seed + 11)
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



    def stuck_rest(self, g: Grasp, X_WO: RigidTransform, wall: str) -> tuple[dict, dict]:
        """Where a sheet let go at X_WO (about flat against `wall`, a little off it) stays stuck:
        turned about its centre until its thinnest axis lies along the wall's normal (IK leaves
        it ~1 degree off, 1 cm over a sheet's width), then pressed along the normal until its
        back lies STUCK_GAP off the face. The resting Poses (origin and heading) and the full
        transforms of it and its riders."""
        cat = self.cx.scene.catalogue
        n = self.wall_normal(wall)
        wp, w = self.cx.scene.poses[wall], cat[wall]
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


def drop_answer(cx: StepContext, st: State, obj: str, near: str, level: str) -> ReachAnswer:
    """The first floor spot beside `near` that IK reaches (see `drop_answers`)."""
    return next(drop_answers(cx, st, obj, near, level), ReachAnswer(False))


def drop_answers(cx: StepContext, st: State, obj: str, near: str, level: str, tries: int = 24):
    """Floor spots beside `near` that IK reaches (the oracle's floor placement, spot given),
    seeded; each spot keeps the object inside the room and off the furniture's footprints. A
    climbable that the plan then climbs goes where the steps from its top reach (climb_spots)."""
    from drake_scenes import grasps as gr
    from planners.refine.climb import climb_spots
    spots = climb_spots(cx, st, obj, near)
    if spots is not None:
        yield from spots
        return
    cat = cx.scene.catalogue
    lvl = cx.oracle.level(st, level)
    world, ik = cx.oracle.ik_world(st)
    np_ = st.poses[near] if near in st.poses else None
    o = cat[obj]
    rng = np.random.default_rng(cx.seed)
    ignore = [g for n in (obj,) + tuple(st.carried_with(obj)) + lvl.ignore if n in world.geometry_ids
              for g in world.geometry_ids[n]]
    base_z = st.poses["upper_floor"].z + cat["upper_floor"].size[2] if (
        level != "floor" and "upper_floor" in st.poses and level == "upper_floor") else 0.0
    if np_ is None:
        return
    region = cx.oracle.base_region(lvl)
    allowed = lambda x, y: region(x, y) and cx.bounds.contains_base((x, y))
    riders = set(st.carried_with(obj))
    others = [st.footprint(n) for n in st.poses if n in cat and n not in riders and n not in (obj, near)
              and cat[n].shape not in ("floor", "patch", "switch") and n != level
              and abs(st.poses[n].z - base_z) < 0.05]
    (x0, x1), (y0, y1) = cx.bounds.x, cx.bounds.y
    room = Footprint(0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0)
    base = 0.5 * max(cat[near].size[0], cat[near].size[1]) + 0.5 * max(o.size[0], o.size[1])
    # a thing set down where a door swings blocks the door (the fridge closed after climbing the
    # chair set down before it): such spots are tried only after every other one
    swings = swing_footprints(cx.scene) if base_z == 0.0 else []
    in_the_way = []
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
        if any(fp.overlaps(f) for f in swings):
            in_the_way.append((k, spot))
            continue
        sol = ik.reach(gr.place_targets(o, spot), lvl.z, seed=cx.seed + k, ignore=ignore, max_bases=3,
                       allowed=allowed)
        if sol is not None:   # a reachable spot; the held pose is solved by Placing.place_ik
            yield ReachAnswer(True, sol, spot)
    for k, spot in in_the_way:
        sol = ik.reach(gr.place_targets(o, spot), lvl.z, seed=cx.seed + k, ignore=ignore, max_bases=3,
                       allowed=allowed)
        if sol is not None:
            yield ReachAnswer(True, sol, spot)


def rest_poses(g: Grasp, X_WO: RigidTransform, place_pose: Pose | None, consumed: bool) -> dict:
    """Where the released objects settle: upright at the oracle's spot (or under the gripper);
    a stuck sheet settles by `Placing.stuck_rest` instead."""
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
