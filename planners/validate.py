"""Independent validation of a refined plan on the real (uninflated) geometry.

Replays every segment with Drake's SceneGraphCollisionChecker (ValidationChecker)
at 1 cm steps, in the world state the plan claims for it; checks that a held
object's pose follows the gripper (its grasp is where the gripper met it, and it
is released where the gripper leaves it), that every resting object stands where
the symbolic state says (Drake relations from the geometry), and that the goal's
constraints hold on the final geometric state. Shares no code with refinement
beyond the checker and the plan's data.

A segment whose base follows a ramp (`Segment.surface`) is replayed with each configuration's
height and pitch recomputed from the ramp's pose (planners.surface, tamp.stance), the ramp
checked like anything else, and every wheel within WHEEL_GAP_TOL of the support under it,
measured by Drake's signed distances (not by the stance's own arithmetic). A ramp or a lift is
never ignored while the base moves: only a hand at rest may touch a ramp (taking it, letting it
go), and a lift's platform only while it carries the robot up or down. A climbable the robot
stands on is never ignored: every wheel rests on its top, and the base does not move up there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform

from drake_scenes.collision import ValidationChecker, validation_checker
from drake_scenes.relations import relations
from drake_scenes.world import World, build_world
from planners.door_sweep import swing_errors
from planners.geo_drake import held_of, rest_transform  # noqa: F401  (re-exported: worlds, bench)
from planners.geo_state import GeoState, Grasp, as_matrix
from planners.pull_path import pull_errors
from planners.motion_plan import RefinedPlan
from planners.paths import Path
from planners.surface import moves_base, samples, seg_stance, stance_at, surface_of
from tamp.actions.grounding import make_operator
from tamp.actions.library import BY_NAME
from tamp.actions.model import ActionModel, op_applicable
from tamp.goals import Goal
from tamp.plan import Plan
from tamp.footprint import Footprint
from tamp.scenes import Scene, initial_state
from tamp.stance import climb_top_z, contacts_outside
from tamp.state import IN, NEAR, ON, State

GRASP_REACH = 0.12       # a grasped object's centre lies within this of the gripper body origin (plus half its size)
RELEASE_TOL = 0.03       # a released object rests within this (m) of where the gripper let it go
RELEASE_YAW_TOL = 0.2    # rad; and tilted / turned by at most this
BIN_DROP_MAX = 1.0       # m: a thing let go above a bin may fall this far to its rest in it
STUCK_PRESS_MAX = 0.045  # m: a sheet let go flat just off a wall is pressed this far onto it, along its normal
CONTINUITY_TOL = 1e-6    # consecutive segments must join (max-norm in q)
HEIGHT_TOL = 0.01        # m: ... and at the same base height, unless a climb or lift segment changes it
WHEEL_GAP_TOL = 0.01     # m: on a ramp's surface every wheel is within this of the support under it
_PARKED = ("parked",)    # a ValidationSync's record of an ignored object it parked


class ValidationSync:
    """A ValidationChecker kept in step with GeoStates (object poses, joints, held, ignored bodies)."""

    def __init__(self, scene: Scene, checker: ValidationChecker | None = None):
        self.scene = scene
        self.vc = checker or ValidationChecker(scene)
        self._poses: dict = {}
        self._joints: dict = {}
        self._held: Grasp | None = None
        self._ignored: tuple[str, ...] = ()
        self._robot_bodies = [self.vc.plant.get_body(b) for b in
                              self.vc.plant.GetBodyIndices(self.vc.world.robot.model_instance)]
        self._claim()

    def _claim(self) -> None:
        """Take the (possibly shared) checker over: as built, with this sync's record emptied
        (the refiner's sync and the validator's share one checker per scene)."""
        if self.vc.owner is not None:
            self.vc.reset()
        self.vc.set_filter(None)
        self._poses, self._joints, self._held, self._ignored = {}, {}, None, ()
        self.vc.owner = self

    def _owned(self) -> None:
        if self.vc.owner is not self:
            raise RuntimeError("ValidationSync queried before its sync(): another sync has changed the shared checker")

    def _bodies(self, name: str) -> list:
        plant = self.vc.plant
        out = []
        if name in self.vc.world.bodies and self.vc.world.is_movable(name):
            out.append(plant.GetBodyByName(name))
        for suffix in ("__up", "__open"):
            if plant.HasBodyNamed(name + suffix):
                out.append(plant.GetBodyByName(name + suffix))
        return out

    def sync(self, geo: GeoState, grasp: Grasp | None, ignored: Sequence[str] = ()) -> None:
        """Load the resting poses and joints of `geo`, carrying `grasp`, ignoring geo's and `ignored`."""
        if self.vc.owner is not self:
            self._claim()
        if grasp != self._held and self._held is not None:
            self.vc.set_held(None)
            self._held = None
        held = set(grasp.names) if grasp else set()
        ign = (set(geo.ignored) | set(ignored)) - held
        # an ignored movable is parked out of reach (a position change) rather than filtered (a
        # new filter matrix: ~7 ms, every context updated): only robot pairs are ever checked
        park = {n for n in ign if n in geo.poses and self.vc.world.is_movable(n)}
        for n in geo.poses:
            rest = _PARKED if n in park else geo.rest_key(n)
            if self._poses.get(n) != rest and n not in held:
                if n in park:
                    self.vc.park(n)
                elif self.vc.world.is_movable(n):
                    self.vc.set_object_pose(n, rest_transform(geo, n))
                self._poses[n] = rest
        for (n, k), v in geo.joints.items():
            if self._joints.get((n, k)) != v:
                self.vc.set_state(n, k, v)
                self._joints[(n, k)] = v
        if grasp != self._held:
            self.vc.set_held(held_of(grasp) if grasp else None)
            for n in held:
                self._poses.pop(n, None)
            self._held = grasp
        filtered = tuple(sorted(n for n in ign - park if self._bodies(n)))
        if filtered != self._ignored:
            self._filter(filtered)
            self._ignored = filtered

    def _filter(self, names: Sequence[str]) -> None:
        """Filter the robot against the bodies of `names` (and only those) on top of the checker's
        nominal filters: one whole matrix in one call (each SetCollisionFilteredBetween costs ~20 ms,
        as every context is updated)."""
        m = self.vc.nominal_filter.copy()
        for n in names:
            for b in self._bodies(n):
                for rb in self._robot_bodies:
                    i, j = int(rb.index()), int(b.index())
                    if m[i, j] == 0:
                        m[i, j] = m[j, i] = 1
        self.vc.set_filter(m if len(names) else None)

    def free(self, q9, level_z: float, pitch: float = 0.0) -> bool:
        self._owned()
        return self.vc.free(q9, level_z, pitch)

    def sync_riding(self, geo: GeoState, grasp: Grasp | None, touch: Sequence[str], kind: str,
                    level_z: float) -> tuple[str, float] | None:
        """`sync` for a segment of `kind` at `level_z` (ignoring `touch`, not geo's own), and when
        it carries the robot on a lift's platform (`riding`) that platform at the robot's height,
        checked instead of ignored, until the next sync puts it back; returns the ride, if any."""
        ride = riding(self.scene, kind, level_z, geo)
        if ride:
            touch = tuple(n for n in touch if n != ride[0])
        self.sync(geo.with_level(geo.level, geo.level_z, ()), grasp, touch)
        if ride:
            self.vc.set_travel(*ride)
            self._joints[(ride[0], "up")] = None
        return ride

    def first_collision_on(self, path: Path, surf) -> int | None:
        """Index of the first segment of `path` with a configuration that is not free, the base
        resting on `surf` (tamp.stance.RampSurface) at every one, sampled at 1 cm (N-1: the last
        waypoint)."""
        for i, q in samples(path.waypoints):
            st = stance_at(surf, q)
            if not self.free(q, st.z, st.pitch):
                return i
        return None

    def edge_free(self, qa, qb, level_z: float) -> bool:
        self._owned()
        return self.vc.edge_free(qa, qb, level_z)

    def first_collision(self, path: Path, level_z: float, contact: float = 0.0) -> int | None:
        """Index of the first segment of `path` that is not free at 1 cm steps (N-1: the last waypoint).

        `contact`: that fraction of the first segment is exempt (an object lifting off its support)."""
        w = path.waypoints
        if contact > 0.0 and len(w) > 1:
            w = w.copy()
            w[0] = w[0] + contact * (w[1] - w[0])
        if not self.free(w[0], level_z):
            return 0
        for i in range(len(w) - 1):
            if not self.edge_free(w[i], w[i + 1], level_z):
                return i
        return None


@dataclass
class ValidationReport:
    """What the validator found: `ok` only when `failures` is empty."""

    failures: list[str] = field(default_factory=list)
    timed_out: bool = False     # the deadline stopped it before every step was replayed (never ok)
    checked_segments: int = 0
    checked_edges: int = 0
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failures

    def __str__(self) -> str:
        return "valid" if self.ok else "invalid: " + "; ".join(self.failures)


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def _yaw_period(scene: Scene, name: str) -> float:
    """The turn that maps an object's shape onto itself (0: any): round things any, a square
    footprint a quarter turn, a rectangular one (boxes, crates, trays, sticks) a half turn; a
    ramp's wedge rises one way only."""
    o = scene.catalogue[name]
    if o.shape in ("cylinder", "sphere"):
        return 0.0
    if o.shape == "ramp":
        return 2 * math.pi
    l, w = o.size[0], o.size[1]
    return math.pi / 2 if abs(l - w) < 1e-6 else math.pi


def _release_error(world: World, ctx, q9, level_z: float, grasp: Grasp, after: GeoState, scene: Scene,
                   drop: float = 0.0) -> list[str]:
    """Compare each released object's resting pose with where the gripper let it go.

    An upright rest (a Pose) is compared by position, tilt and yaw; a tilted one (a sheet stuck
    flat on a wall: `after.tilted`) by position and full rotation. Either turn is compared up to
    the shape's own symmetry about its z axis (a crate turned half round is the same crate).
    `drop`: how far the step may let things fall (into a bin) straight down to their rest."""
    out = []
    world.set_robot(q9, level_z, ctx)
    X_WO = world.gripper_pose(ctx) @ RigidTransform(as_matrix(grasp.X_GO))
    for n, X in [(grasp.name, X_WO)] + [(r, X_WO @ RigidTransform(as_matrix(m))) for r, m in grasp.riders]:
        p = after.poses.get(n)
        if p is None:
            out.append(f"released '{n}' has no resting pose")
            continue
        tilted = after.tilt(n)
        rest = np.array([p.x, p.y, p.z]) if tilted is None else tilted[:3, 3]
        off = X.translation() - rest
        if 0.0 < off[2] <= drop:
            off[2] = 0.0        # let go above a bin: it falls straight down to where it rests
        if tilted is not None:
            # a stuck sheet is let go flat a little off the wall (2-3 cm: the gripper must not
            # touch the wall) and pressed onto it along its thinnest axis, the wall's normal
            normal = tilted[:3, int(np.argmin(scene.catalogue[n].size))]
            along = float(off @ normal)
            if abs(along) <= STUCK_PRESS_MAX:
                off = off - along * normal
        d = float(np.linalg.norm(off))
        R = X.rotation().matrix()
        period = _yaw_period(scene, n)
        if tilted is None:
            tilt = math.acos(max(-1.0, min(1.0, R[2, 2])))
            dyaw = abs((_yaw(R) - p.yaw + period / 2) % period - period / 2) if period > 0 else 0.0
        else:
            # the rotation from the rest to the release, in the rest's frame: its tilt moves the
            # object's z axis, its yaw turns the object about it
            D = tilted[:3, :3].T @ R
            tilt = math.acos(max(-1.0, min(1.0, D[2, 2])))
            dyaw = abs((_yaw(D) + period / 2) % period - period / 2) if period > 0 else 0.0
        if d > RELEASE_TOL or tilt > RELEASE_YAW_TOL or dyaw > RELEASE_YAW_TOL:
            out.append(f"'{n}' released {d * 100:.1f} cm / tilt {tilt:.2f} / yaw {dyaw:.2f} rad from its resting pose")
    return out


SUPPORT_TOL = 0.12       # m: a raised robot stands within this of the top of something under its base


DRIVEN_ON = ("ramp", "liftable")   # what the base drives onto: never ignored while it moves


def _may_touch(scene: Scene, seg, geo: GeoState) -> tuple[str, ...]:
    """What the robot may touch during `seg` in `geo`: what the state and the segment ignore, less
    any ramp or lift while the base moves (it drives on a ramp's surface and onto a lift's
    platform, never through them; standing still on a lift, its platform may move with it)."""
    names = (set(geo.ignored) | set(seg.ignored)) - set(_stood_on(scene, geo))
    if moves_base(seg.path.waypoints):
        cat = scene.catalogue
        names = {n for n in names if not (n in cat.objects and any(cat[n].has(p) for p in DRIVEN_ON))}
    return tuple(sorted(names))


def _stood_on(scene: Scene, geo: GeoState) -> tuple[str, ...]:
    """The climbable the robot stands on in `geo`, if any: checked like anything else (the wheels
    clear its top by their lift), never ignored."""
    cat = scene.catalogue
    return (geo.level,) if geo.level in cat.objects and cat[geo.level].has("climbable") else ()


def _checked(scene: Scene, geo: GeoState) -> GeoState:
    """`geo` with the climbable it stands on no longer ignored."""
    stood = _stood_on(scene, geo)
    return geo if not stood else geo.with_level(geo.level, geo.level_z, tuple(n for n in geo.ignored if n not in stood))


def riding(scene: Scene, kind: str, level_z: float, geo: GeoState) -> tuple[str, float] | None:
    """(lift, travel) when a segment of `kind` at `level_z` carries the robot, standing on a lift
    in `geo`, on the lift's platform between its states ("lift" segments): the platform then
    stands at the robot's height, `travel` m up its slide, and is checked against the robot
    instead of ignored (the state's platform is down or up, never in between)."""
    cat = scene.catalogue
    lift = geo.level
    if kind != "lift" or lift not in cat.objects or not cat[lift].has("liftable"):
        return None
    o, p = cat[lift], geo.poses.get(lift) or scene.poses[lift]
    top = float(o.get("lift_height", 1.0))
    travel = level_z - (p.z + o.size[2])
    if not -1e-6 <= travel <= top + 1e-6:
        return None
    return lift, min(max(travel, 0.0), top)


def _wheel_errors(world: World, ctx, scene: Scene, geo: GeoState, seg, surf) -> list[str]:
    """Every wheel within WHEEL_GAP_TOL of the support under it (the ramp, the floor, the level
    beyond) all along `seg` (1 cm steps), the base at the stance recomputed from the ramp's pose."""
    qo = world.query_object(ctx)
    insp = qo.inspector()
    wheels = [g for g in world.robot_geometry_ids if "wheel" in insp.GetName(g)]
    cat = scene.catalogue
    support = [g for n in world.geometry_ids if n == surf.ramp or n == surf.upper or cat[n].shape == "floor"
               for g in world.geometry_ids[n]]
    world.set_object_pose(surf.ramp, rest_transform(geo, surf.ramp), ctx)
    worst, at = 0.0, None
    for _, q in samples(seg.path.waypoints):
        st = stance_at(surf, q)
        world.set_robot(q, st.z, ctx, pitch=st.pitch)
        qo = world.query_object(ctx)
        for g in wheels:
            d = min(qo.ComputeSignedDistancePairClosestPoints(g, h).distance for h in support)
            if abs(d) > abs(worst):
                worst, at = d, (q, insp.GetName(g).split("::")[-1])
    if abs(worst) > WHEEL_GAP_TOL:
        q, wheel = at
        return [f"{seg.kind} segment on {surf.ramp}: {wheel} {'above' if worst > 0 else 'inside'} its support "
                f"by {abs(worst) * 100:.1f} cm (tolerance {WHEEL_GAP_TOL * 100:.0f} cm) near ({q[0]:.2f}, {q[1]:.2f})"]
    return []


def _height_error(scene: Scene, geo: GeoState, seg, z_prev: float) -> tuple[float, str | None]:
    """(the base height where `seg` ends, why it does not start where the last segment ended): the
    height changes only along a ramp's surface, or in place by a climb or lift segment."""
    w = seg.path.waypoints
    try:
        z0, z1 = seg_stance(scene, geo, seg, w[0]).z, seg_stance(scene, geo, seg, w[-1]).z
    except ValueError:     # off its ramp's surface: reported with the segment
        return seg.level_z, None
    if abs(z0 - z_prev) <= HEIGHT_TOL or (seg.kind in ("climb", "lift") and not moves_base(w)):
        return z1, None
    return z1, (f"starts at base height {z0:.3f} m where the robot stands at {z_prev:.3f} m (the height "
                "changes in place, by a climb or lift segment, or along a ramp's surface)")


CLIMB_TOL = 0.01      # m: on a climbable, every wheel rests on its top (contact points within this of it)
CLIMB_NEAR = 0.3      # m: a climb segment (rising beside a climbable, driving onto it) keeps within this of it


def _climbable_tops(scene: Scene, geo: GeoState, z: float, rising: bool = False) -> list[tuple[str, Footprint, float]]:
    """(name, footprint, top height) of the climbables resting in `geo` whose top is near height `z`
    (`rising`: at or above it, the robot on its way up or down beside it)."""
    cat = scene.catalogue
    out = []
    for n, o in cat.objects.items():
        p = geo.poses.get(n)
        if not o.has("climbable") or p is None:
            continue
        top = climb_top_z(o, p)
        if abs(top - z) <= SUPPORT_TOL or (rising and top >= z - SUPPORT_TOL):
            out.append((n, Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw), top))
    return out


def _support_error(scene: Scene, seg, geo: GeoState, ignored: Sequence[str] | None = None) -> str | None:
    """A robot above the floor must stand on something: its base over a thing whose top is at its
    height, or over a thing it stands on (`ignored`, by default the segment's: the lift it stands
    on). On a climbable every wheel rests on its top, the base at the top's height, and the base
    does not move (it cannot drive or turn up there); a climb segment (rising beside a climbable,
    driving onto or off it at its top's height) keeps within CLIMB_NEAR of it."""
    from drake_scenes.robot_model import BASE_FOOTPRINT
    cat = scene.catalogue
    ignored = seg.ignored if ignored is None else ignored
    if seg.level_z <= SUPPORT_TOL:
        return None
    w = seg.path.waypoints
    tops = _climbable_tops(scene, geo, seg.level_z)
    beside = _climbable_tops(scene, geo, seg.level_z, rising=True) if seg.kind == "climb" else []
    for q in (w[0], w[-1]):
        base = Footprint(float(q[0]), float(q[1]), BASE_FOOTPRINT[0], BASE_FOOTPRINT[1], float(q[2]))
        if any(Footprint(fp.x, fp.y, fp.l + 2 * CLIMB_NEAR, fp.w + 2 * CLIMB_NEAR, fp.yaw).overlaps(base)
               for _, fp, _ in beside):
            continue
        on = next(((n, fp, top) for n, fp, top in tops if fp.overlaps(base)), None)
        if on is not None:
            n, fp, top = on
            off = contacts_outside(fp.x, fp.y, fp.yaw, (fp.l, fp.w), q[:3])
            if off > CLIMB_TOL:
                return (f"{seg.kind} segment: standing on {n}, a wheel rests {off * 100:.1f} cm off its top "
                        f"(tolerance {CLIMB_TOL * 100:.0f} cm) near ({q[0]:.2f}, {q[1]:.2f})")
            if abs(top - seg.level_z) > HEIGHT_TOL:
                return (f"{seg.kind} segment: the base stands at z={seg.level_z:.3f} on {n}, whose top is at "
                        f"z={top:.3f}")
            if float(np.max(np.abs(w[:, :3] - w[0, :3]))) > 1e-6:
                return f"{seg.kind} segment: the base drives on the top of {n} (it cannot drive or turn up there)"
            continue
        ok = False
        for n, o in cat.objects.items():
            p = geo.poses.get(n) or (scene.poses.get(n) if o.fixed else None)
            if p is None or o.shape in ("floor", "wall", "patch", "switch", "door") or o.has("climbable"):
                continue
            if not Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw).overlaps(base):
                continue
            top = p.z + o.size[2] + (float(o.get("lift_height", 1.0)) if geo.joints.get((n, "up")) else 0.0)
            if n in ignored or abs(top - seg.level_z) <= SUPPORT_TOL:
                ok = True
                break
        if not ok:
            return (f"{seg.kind} segment: the robot stands at z={seg.level_z:.2f} over nothing at that height near "
                    f"({q[0]:.2f}, {q[1]:.2f})")
    return None


# a pulled object's path is checked on every plan (the refiner's pull fails as path_blocked
# when all of them go through something, and the search clears it first)
PULL_PATHS_CHECKED = True


CONSUME_REACH = 0.25     # m: a consumed object (fuel) is let go within this of the thing it goes into


def _consume_error(world: World, ctx, q9, level_z: float, grasp: Grasp, rs, scene: Scene, consumed: set) -> list[str]:
    """A consumed object (fuel poured into the generator) leaves the world where it is let go: it
    must be let go at the consumer (another argument of the step), not anywhere."""
    world.set_robot(q9, level_z, ctx)
    X_WO = world.gripper_pose(ctx) @ RigidTransform(as_matrix(grasp.X_GO))
    size = scene.catalogue[grasp.name].size
    points = [X_WO.multiply(np.array([sx * 0.5 * size[0], sy * 0.5 * size[1], sz * size[2]]))
              for sx in (-1, 1) for sy in (-1, 1) for sz in (0, 1)]
    cat = scene.catalogue
    best = math.inf
    for n in rs.step.args:
        if n in consumed or n not in scene.poses:
            continue
        p, o = rs.after.poses.get(n) or scene.poses[n], cat[n]
        c, s_ = math.cos(p.yaw), math.sin(p.yaw)
        for pt in points:
            dx, dy = pt[0] - p.x, pt[1] - p.y
            lx, ly = c * dx + s_ * dy, -s_ * dx + c * dy
            gx = max(0.0, abs(lx) - 0.5 * o.size[0])
            gy = max(0.0, abs(ly) - 0.5 * o.size[1])
            gz = max(0.0, p.z - pt[2], pt[2] - (p.z + o.size[2]))
            best = min(best, math.sqrt(gx * gx + gy * gy + gz * gz))
    if best > CONSUME_REACH:
        return [f"consumed {sorted(consumed)} let go {best:.2f} m from what consumes it (reach {CONSUME_REACH} m)"]
    return []


def _grasp_error(world: World, ctx, q9, level_z: float, grasp: Grasp, before: GeoState, scene: Scene) -> list[str]:
    """At the grasp, the object's recorded offset must match where it rested, within the gripper's reach."""
    p = before.poses.get(grasp.name)
    if p is None:
        return [f"grasped '{grasp.name}' was not resting anywhere"]
    world.set_robot(q9, level_z, ctx)
    X_WO = world.gripper_pose(ctx) @ RigidTransform(as_matrix(grasp.X_GO))
    d = float(np.linalg.norm(X_WO.translation() - np.array([p.x, p.y, p.z])))
    if d > RELEASE_TOL:
        return [f"'{grasp.name}' grasped {d * 100:.1f} cm away from where it rested"]
    size = scene.catalogue[grasp.name].size
    reach = GRASP_REACH + 0.5 * float(np.linalg.norm(size))
    centre = X_WO.translation() + np.array([0.0, 0.0, 0.5 * size[2]])
    gap = float(np.linalg.norm(centre - world.gripper_pose(ctx).translation()))
    if gap > reach:
        return [f"the gripper is {gap:.2f} m from '{grasp.name}' when grasping it (reach {reach:.2f} m)"]
    return []


def geometric_state(scene: Scene, geo: GeoState, symbolic: State) -> tuple[State, frozenset]:
    """The symbolic state with its on/in/near facts replaced by the relations Drake finds in `geo`."""
    world = build_world(scene)
    ctx = world.new_context()
    world.set_robot(geo.q9, geo.level_z, ctx)
    for n in geo.poses:
        if n in world.bodies and world.is_movable(n):
            world.set_object_pose(n, rest_transform(geo, n), ctx)
    for (n, k), v in geo.joints.items():
        world.set_state(n, k, v, ctx)
    held = set(geo.grasp.names) if geo.grasp else set()
    if held:  # park held objects far below, out of every relation
        for k, n in enumerate(sorted(held)):
            world.set_object_pose(n, RigidTransform([0.0, 0.0, -50.0 - 3 * k]), ctx)
    geo_facts = frozenset(f for f in relations(world, ctx) if not (set(f[1:]) & held))
    keep = frozenset(f for f in symbolic.facts if f[0] not in (ON, IN, NEAR))
    return symbolic.replace(remove=symbolic.facts, add=keep | geo_facts), geo_facts


def symbolic_states(scene: Scene, plan: Plan, start: State | None = None) -> list[State]:
    """States before each step and after the last (facts from the action schemas; poses untouched)."""
    state = start or initial_state(scene)
    out = [state]
    for k, s in enumerate(plan.steps):
        schema = BY_NAME.get(s.action)
        if schema is None:
            from tamp.errors import TampError, suggest
            raise TampError(f"plan step {k + 1}: unknown action '{s.action}'" + suggest(s.action, BY_NAME))
        if len(s.args) != len(schema.params):
            from tamp.errors import TampError
            raise TampError(f"plan step {k + 1}: {s.action} takes {len(schema.params)} arguments, got {len(s.args)}")
        op = make_operator(schema, dict(zip(schema.params, s.args)))
        if op is None or not op_applicable(state.facts, op):
            from tamp.errors import TampError
            raise TampError(f"plan step {k + 1} {s} is not applicable in the symbolic state")
        state = State(facts=ActionModel.successor(state.facts, op), domain=state.domain, scene=state.scene,
                      objects=state.objects, poses=state.poses, catalogue=state.catalogue)
        out.append(state)
    return out


def validate_plan(scene: Scene, refined: RefinedPlan, goal: Goal | None,
                  symbolic_states: Sequence[State] | None = None, checker: ValidationChecker | None = None,
                  deadline: float = float("inf"), pull_paths: bool = PULL_PATHS_CHECKED) -> ValidationReport:
    """Replay `refined` on the real geometry; a report listing every failure (empty: valid).

    `pull_paths`: also check the path of every object a stick pulls (planners.pull_path.pull_errors).

    Past `deadline` (a `time.perf_counter()` reading) it stops before the next step, and the
    report is a failure with `timed_out` set: a plan is valid only when every step was replayed.

    `symbolic_states`: the state after each step; by default replayed from the plan's
    steps with the action schemas (the relation checks and the goal need them).
    """
    import time
    t0 = time.perf_counter()
    rep = ValidationReport()
    if symbolic_states is None:
        try:
            symbolic_states = _replay(scene, refined.plan)[1:]
        except Exception as e:  # noqa: BLE001 - an invalid plan is a failure to report, not a crash
            rep.failures.append(f"the symbolic plan does not replay: {e}")
            return rep
    sync = ValidationSync(scene, checker or validation_checker(scene))
    world = build_world(scene)
    ctx = world.new_context()
    before = refined.initial
    q_prev = np.array(before.q9)
    z_prev = before.level_z
    for i, rs in enumerate(refined.steps):
        tag = f"step {i + 1} {rs.step}"
        if time.perf_counter() > deadline:
            rep.timed_out = True
            rep.failures.append(f"validation stopped at the time limit before {tag}")
            break
        grasp_prev = before.grasp
        let_go = None       # (grasp, configuration, level) where the hand last opened in this step
        changed = False
        for k, seg in enumerate(rs.segments):
            w = seg.path.waypoints
            if np.max(np.abs(w[0] - q_prev)) > CONTINUITY_TOL:
                rep.failures.append(f"{tag}: segment {k + 1} ({seg.kind}) starts "
                                    f"{np.max(np.abs(w[0] - q_prev)):.3g} away from where the robot is")
            if seg.grasp != grasp_prev:
                if seg.grasp is not None and (grasp_prev is None or grasp_prev.name != seg.grasp.name):
                    rep.failures += [f"{tag}: {e}" for e in
                                     _grasp_error(world, ctx, w[0], seg.level_z, seg.grasp, before, scene)]
                if grasp_prev is not None and seg.grasp is None:
                    let_go = (grasp_prev, w[0], seg.level_z)
                grasp_prev = seg.grasp
            # the world before the step until the hand changes, after it from then on (a push or a
            # ramp placed: taken, moved and released within one step)
            changed = changed or seg.grasp != before.grasp
            mid = rs.after if changed else before
            z_prev, why = _height_error(scene, mid, seg, z_prev)
            if why:
                rep.failures.append(f"{tag}: segment {k + 1} ({seg.kind}) {why}")
            touch = _may_touch(scene, seg, mid)
            ride = sync.sync_riding(mid, seg.grasp, touch, seg.kind, seg.level_z)
            if seg.surface:
                try:
                    surf = surface_of(scene, mid, seg.surface)
                    bad = sync.first_collision_on(seg.path, surf)
                    rep.failures += [f"{tag}: {e}" for e in _wheel_errors(world, ctx, scene, mid, seg, surf)]
                except ValueError as e:     # no such ramp resting, or a base across / off it
                    rep.failures.append(f"{tag}: {seg.kind} segment {k + 1} on {seg.surface}: {e}")
                    bad = None
            else:
                bad = sync.first_collision(seg.path, seg.level_z, seg.contact)
                # (a ridden platform carries the robot at its height: it is what it stands on)
                why = _support_error(scene, seg, mid, touch + ((ride[0],) if ride else ()))
                if why:
                    rep.failures.append(f"{tag}: {why}")
            rep.checked_segments += 1
            rep.checked_edges += len(w) - 1
            if bad is not None:
                q = w[min(bad, len(w) - 1)]
                rep.failures.append(f"{tag}: {seg.kind} segment {k + 1} collides on the real geometry near "
                                    f"q=({', '.join(f'{v:.2f}' for v in q[:3])}, ...) at waypoint {bad}")
            q_prev = w[-1]
        if rs.segments:
            # what moves besides the robot: a door's leaf, a pulled object (the robot where it ends)
            z_end = z_prev      # where the last segment left the base (_height_error)
            rep.failures += [f"{tag}: {e}" for e in swing_errors(scene, before, rs.after, z_end, q_prev)]
            if pull_paths:
                rep.failures += [f"{tag}: {e}" for e in pull_errors(scene, rs.step, before, rs.after, z_end, q_prev)]
        if let_go is not None and rs.after.grasp is None:
            # (the check of where released objects rest: the hand opened at let_go)
            released, q_rel, z = let_go
            sym_after = symbolic_states[i] if symbolic_states is not None else None
            consumed = {n for n in released.names if sym_after is not None and sym_after.holds("consumed", n)}
            if consumed:
                rep.failures += [f"{tag}: {e}" for e in
                                 _consume_error(world, ctx, q_rel, z, released, rs, scene, consumed)]
            else:
                drop = BIN_DROP_MAX if rs.step.action == "place_in_bin" else 0.0
                rep.failures += [f"{tag}: {e}" for e in _release_error(world, ctx, q_rel, z, released, rs.after,
                                                                       scene, drop)]
        if (rs.after.grasp is None) != (grasp_prev is None):
            rep.failures.append(f"{tag}: the last segment's grasp disagrees with the state after the step")
        if np.max(np.abs(np.array(rs.after.q9) - q_prev)) > CONTINUITY_TOL:
            rep.failures.append(f"{tag}: the robot ends {np.max(np.abs(np.array(rs.after.q9) - q_prev)):.3g} "
                                "away from the state after the step")
        if abs(rs.after.level_z - z_prev) > HEIGHT_TOL:
            rep.failures.append(f"{tag}: the robot ends at base height {z_prev:.3f} m, the state after the step "
                                f"has {rs.after.level_z:.3f} m")
        z_prev = rs.after.level_z
        sync.sync(_checked(scene, rs.after), rs.after.grasp)
        if not sync.free(rs.after.q9, rs.after.level_z):
            rep.failures.append(f"{tag}: the robot collides at the end of the step (real geometry)")
        if symbolic_states is not None:
            sym = symbolic_states[i]
            geo_state, geo_facts = geometric_state(scene, rs.after, sym)
            for f in sym.facts:
                if f[0] in (ON, IN) and f[1] in rs.after.poses and f not in geo_facts:
                    rep.failures.append(f"{tag}: the geometry does not show {f[0]}({f[1]}, {f[2]})")
        before = rs.after
    if goal is not None and not rep.timed_out:
        final_sym = symbolic_states[-1] if len(symbolic_states) else initial_state(scene)
        geo_state, _ = geometric_state(scene, refined.final, final_sym)
        for c in goal.unsatisfied(geo_state):
            rep.failures.append(f"goal constraint {c} does not hold on the final geometric state")
    rep.seconds = time.perf_counter() - t0
    return rep


_replay = symbolic_states
