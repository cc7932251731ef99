"""The geometric-fact interface the symbolic layer asks, and a metric stand-in for it.

`GeometricOracle` is what the action model asks (the symbolic layer defines the interface,
a higher layer answers it); drake_scenes implements it with inverse kinematics and collision
checks. The facts asked through it are declared in tamp.actions.facts.
`MetricFactTable` is a metric stand-in (an ActionModel given no oracle: the symbolic
tests, `--fast-facts`, the guided planner's stand-in): it answers from the metric data
(heights, footprints, an arm reach band). The symbolic actions never look at a number
themselves.

Levels the robot can stand on: "floor", "upper_floor", "lift", or the name of a
climbable object (stool, chair, ladder) it has climbed. Tools: None (empty hand)
or the name of a held object.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from tamp.caches import IdentityCache
from tamp.catalogue import Catalogue
from tamp.footprint import Footprint
from tamp.ramps import aside_spots, behind, ramp_spots, ramp_zone
from tamp.scenes import support_surface
from tamp.stance import climb_top_z
from tamp.state import IN, ON, UP, Pose, State

FLOOR_LEVELS = ("floor", "upper_floor")


@runtime_checkable
class GeometricOracle(Protocol):
    """Geometric facts the symbolic layer needs; all answers come from the metric state."""

    def can_grasp(self, state: State, obj: str, level: str, tool: str | None) -> bool:
        """Whether the hand (or `tool` held) reaches `obj` where it is now, standing on `level`."""

    def can_place(self, state: State, obj: str, relation: str, support: str, level: str) -> bool:
        """Whether `obj`, held, fits and can be set at its placement spot on/in `support` from `level`."""

    def can_press(self, state: State, switch: str, level: str, tool: str | None) -> bool:
        """Whether the hand (or `tool`) reaches the switch (or device control) from `level`."""

    def fits(self, obj: str, relation: str, support: str) -> bool:
        """Whether `obj` is small enough to stand on / go inside `support` (sizes only)."""

    def can_hold(self, obj: str) -> bool:
        """Whether the gripper can pick `obj` up at all (its size)."""

    def door_to(self, state: State, place: str) -> str | None:
        """The door that must be open to drive to `place`, or None when it is inside the room."""

    def can_set_ramp(self, state: State, ramp: str, upper: str, aside: str | None = None) -> bool:
        """Whether `ramp` fits on the floor at one of its spots against `upper` (tamp.ramps), clear of
        everything where the state has it, with room for the robot behind its low end; with `aside`,
        at a spot free once `aside` is gone, `aside` having floor room off it (tamp.ramps.aside_spots)."""


# The questions of the protocol, by name: wrappers (the search's TimedOracle) forward exactly these.
ORACLE_QUESTIONS: tuple[str, ...] = tuple(n for n, v in vars(GeometricOracle).items()
                                          if not n.startswith("_") and callable(v))


@dataclass(frozen=True)
class ReachParams:
    """Numbers of the stand-in: the arm's reach band and horizontal reach (metres)."""

    low: float = -0.05          # lowest target, relative to the surface the robot stands on
    high: float = 1.55          # highest target (gripper fingertips), relative to it
    horizontal: float = 0.6     # into a surface from its nearest approachable edge
    stick_horizontal: float = 0.9
    stick_vertical: float = 0.3
    strip: float = 0.55         # free depth in front of an edge for the base to stand there
    max_grip: float = 0.75      # widest object the gripper (with both hands of a tray) holds
    grasp_dz: float = 0.1       # grasp point above an object's base (at most half its height)
    base: tuple[float, float] = (1.0, 0.7)   # the robot base's footprint (length, width)


def printed_pose(state: State, obj: str) -> Pose | None:
    """Where the 3-D printer makes `obj`: the action model's spot on the printer of `state`
    (None without a printer). Shared by the static facts' hypotheticals and the Drake oracle,
    so a question about a printed object and the print step see it at the same spot."""
    cat = state.catalogue
    printer = next((n for n in state.objects if cat[n].has("printer")), None)
    if printer is None:
        return None
    return placement_pose(state.replace(add=[(ON, obj, printer)]), obj, ON, printer)


def placement_pose(state: State, obj: str, relation: str, support: str, near: str | None = None) -> Pose:
    """The deterministic spot an object takes when set on/in `support` (on a floor: beside `near`).

    Shared by the action model (pose updates) and the stand-in (what to check), so a
    placement fact and the pose it leads to agree. Fixed furniture: the free side's
    spot nearest an approachable edge; a movable support: its centre.
    """
    cat = state.catalogue
    o = cat[obj]
    if support in FLOOR_LEVELS:
        z = state.poses[support].z + (cat[support].size[2] if support != "floor" else 0.0)
        if near is None or near not in state.poses:
            p = state.poses.get(obj, Pose(0.0, 0.0, z))
            return Pose(p.x, p.y, z, p.yaw)
        np_ = state.poses[near]
        fp = _fp(cat, state.poses, near)
        edges = _edges_for(cat, near, "on") if cat[near].fixed else _all_edges(fp)
        (ax, ay), (bx, by), (nx, ny) = edges[0] if edges else _all_edges(fp)[0]
        off = max(o.size[0], o.size[1]) / 2 + 0.15
        return Pose((ax + bx) / 2 + nx * off, (ay + by) / 2 + ny * off, z, np_.yaw)
    sp = cat[support]
    kind = "in" if relation == IN else "on"
    states = {support: {"up": state.holds(UP, support)}}
    surf = support_surface(cat, dict(state.poses), states, support, kind, None)
    r = surf.rect
    if sp.fixed:
        edges = _edges_for(cat, support, kind)
        if edges:
            (ax, ay), (bx, by), (nx, ny) = edges[0]
            depth = min(o.size[0], o.size[1]) / 2 + 0.05
            half = min(r.l, r.w) / 2
            inset = min(depth, half)
            return Pose((ax + bx) / 2 - nx * inset, (ay + by) / 2 - ny * inset, surf.z, r.yaw)
    return Pose(r.x, r.y, surf.z, r.yaw)


# --- per-catalogue static geometry (cached): approachable edges of fixed furniture ---------

def _fp(cat: Catalogue, poses, name: str) -> Footprint:
    p, o = poses[name], cat[name]
    return Footprint(p.x, p.y, o.size[0], o.size[1], p.yaw)


def _all_edges(fp: Footprint):
    """Edges as ((a), (b), outward unit normal), +x face first."""
    c = fp.corners()   # (+,+) (-,+) (-,-) (+,-)
    cx, cy = fp.x, fp.y
    out = []
    for a, b in ((c[3], c[0]), (c[0], c[1]), (c[1], c[2]), (c[2], c[3])):
        mx, my = (a[0] + b[0]) / 2 - cx, (a[1] + b[1]) / 2 - cy
        n = math.hypot(mx, my) or 1.0
        out.append((a, b, (mx / n, my / n)))
    return out


# Owned by this module's layout helpers: a catalogue's fixed layout poses, and per fixed object
# its approachable edges and wall windows, keyed by the Catalogue object itself (IdentityCache: a
# catalogue is not hashable, and a new one at a freed one's id() must not read its entries).
# Bounded: a domain has one catalogue (a few with user objects added), ~60 fixed objects, 3 kinds.
_LAYOUT: IdentityCache[dict] = IdentityCache(32, "tamp.geometry_oracle._layout_poses", "layout Poses per Catalogue")
_EDGES: IdentityCache[list] = IdentityCache(4096, "tamp.geometry_oracle._edges_for / _wall_window",
                                            "approachable edges per (Catalogue, object, kind)")


def _layout_poses(cat: Catalogue) -> dict[str, Pose]:
    def make() -> dict[str, Pose]:
        poses = {}
        for n, lp in cat.layout.items():
            base = 0.0
            if lp.on != "floor" and lp.on in cat.layout:
                base = cat[lp.on].size[2]
            poses[n] = Pose(lp.at[0], lp.at[1], base if cat[n].shape != "switch" else (lp.height or 1.0),
                            math.radians(lp.yaw))
        return poses
    return _LAYOUT.get_or_make(cat, "poses", make)


def _edges_for(cat: Catalogue, name: str, kind: str) -> list:
    """Approachable edges of a fixed object: the strip in front is inside the room (or the
    outside yard) and clear of other fixed furniture on the same level. A cabinet's inside
    is approached only through its door (+x face)."""
    return _EDGES.get_or_make(cat, (name, kind), lambda: _find_edges(cat, name, kind))


def _find_edges(cat: Catalogue, name: str, kind: str) -> list:
    poses = _layout_poses(cat)
    o = cat[name]
    fp = _fp(cat, poses, name)
    level = cat.layout[name].on if name in cat.layout else "floor"
    room = cat.room.get("size", [100.0, 100.0])
    regions = [Footprint(room[0] / 2, room[1] / 2, room[0], room[1])]
    for (x0, y0), (x1, y1) in ([cat.room["outside"]] if cat.room.get("outside") else []):
        regions.append(Footprint((x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0))
    if level != "floor" and level in poses:
        regions = [_fp(cat, poses, level)]
    blockers = []
    for n, lp in cat.layout.items():
        ob = cat[n]
        if n == name or ob.shape in ("wall", "door", "switch", "floor", "patch"):
            continue
        if lp.on == level or (level == "floor" and n == "upper_floor"):
            if n == level:
                continue
            blockers.append(_fp(cat, poses, n))
    out = []
    edges = _all_edges(fp)
    if kind == "in" and o.shape == "cabinet":
        edges = edges[:1]
    strip = ReachParams.strip
    for a, b, (nx, ny) in edges:
        ln = math.hypot(b[0] - a[0], b[1] - a[1])
        mx, my = (a[0] + b[0]) / 2 + nx * strip / 2, (a[1] + b[1]) / 2 + ny * strip / 2
        s = Footprint(mx, my, strip, max(ln - 0.02, 0.05), math.atan2(ny, nx))
        inside = any(r.contains(s, -1e-6) for r in regions)
        if inside and not any(s.overlaps(bk) for bk in blockers):
            out.append((a, b, (nx, ny)))
    return out


def _wall_window(cat: Catalogue, wall: str) -> bool:
    """Whether some 1 m stretch of the wall has free floor in front of it (to stick things on)."""
    return bool(_EDGES.get_or_make(cat, (wall, "window"), lambda: [_find_window(cat, wall)])[0])


def _find_window(cat: Catalogue, wall: str) -> bool:
    poses = _layout_poses(cat)
    fp = _fp(cat, poses, wall)
    room = cat.room.get("size", [100.0, 100.0])
    region = Footprint(room[0] / 2, room[1] / 2, room[0], room[1])
    blockers = [_fp(cat, poses, n) for n, lp in cat.layout.items()
                if lp.on == "floor" and cat[n].shape not in ("wall", "door", "switch", "floor", "patch")]
    c, s = math.cos(fp.yaw), math.sin(fp.yaw)
    found = False
    for side in (1.0, -1.0):
        nx, ny = -s * side, c * side
        for k in range(int(fp.l)):
            t = -fp.l / 2 + 0.5 + k
            px, py = fp.x + c * t, fp.y + s * t
            win = Footprint(px + nx * (fp.w / 2 + 0.3), py + ny * (fp.w / 2 + 0.3), 1.0, 0.55, fp.yaw)
            if region.contains(win, -1e-6) and not any(win.overlaps(b) for b in blockers):
                found = True
                break
        if found:
            break
    return found


def _seg_dist(px: float, py: float, a, b) -> float:
    vx, vy = b[0] - a[0], b[1] - a[1]
    n = vx * vx + vy * vy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((px - a[0]) * vx + (py - a[1]) * vy) / n))
    return math.hypot(px - (a[0] + t * vx), py - (a[1] + t * vy))


class MetricFactTable:
    """STAND-IN geometric oracle from metric scene data, used until drake_scenes replaces it.

    Reach band: targets between `low` and `high` above the surface the robot stands on
    (floor 0, upper floor 1.0, a climbable's climb height, the lift); horizontally within
    `horizontal` of an approachable edge of the furniture the target sits on (+`stick_*`
    with a reach extender held). Sizes decide `fits` and `can_hold`.
    """

    def __init__(self, catalogue: Catalogue, params: ReachParams | None = None):
        self.cat = catalogue
        self.p = params or ReachParams()

    # -- helpers ------------------------------------------------------------------------
    def standing_height(self, state: State, level: str) -> float | None:
        """Height of the surface the robot stands on at `level`, or None if it cannot stand there."""
        if level == "floor":
            return 0.0
        if level not in self.cat or level not in state.poses:
            return None
        o, pz = self.cat[level], state.poses[level].z
        if level == "upper_floor" or o.has("level"):
            return pz + o.size[2]
        if o.has("liftable"):
            return pz + o.size[2] + (float(o.get("lift_height", 1.0)) if state.holds(UP, level) else 0.0)
        if o.has("climbable"):
            return climb_top_z(o, state.poses[level])
        return None

    def _extension(self, tool: str | None) -> tuple[float, float]:
        if tool and tool in self.cat and self.cat[tool].has("reach_extender"):
            return self.p.stick_horizontal, self.p.stick_vertical
        return 0.0, 0.0

    def _horizontal(self, x: float, y: float, root: str, kind: str) -> float:
        """Distance from (x, y) to the nearest approachable edge of `root` (0 on a floor level)."""
        if root in FLOOR_LEVELS:
            return 0.0
        if not self.cat[root].fixed:
            return 0.0     # a movable root stands on a floor level: approach it from any side
        edges = _edges_for(self.cat, root, kind)
        if not edges:
            return math.inf
        return min(_seg_dist(x, y, a, b) for a, b, _ in edges)

    def _chain(self, state: State, obj: str) -> tuple[str, str, str | None] | None:
        """(relation, support, carrier) of obj; carrier set when the support is movable."""
        sup = state.support_of(obj)
        if sup is None:
            return None
        rel, s = sup
        if s in FLOOR_LEVELS or self.cat[s].fixed:
            return rel, s, None
        outer = state.support_of(s)
        if outer is None:
            return None
        return outer[0], outer[1], s

    def floor_of(self, state: State, name: str) -> str:
        """The floor level (floor / upper_floor) an object or standing level is on."""
        for _ in range(6):
            if name in FLOOR_LEVELS:
                return name
            if name in self.cat and self.cat[name].fixed:
                lp = self.cat.layout.get(name)
                return lp.on if lp is not None and lp.on in FLOOR_LEVELS else "floor"
            sup = state.support_of(name)
            if sup is None:
                return "floor"
            name = sup[1]
        return "floor"

    def _reach(self, state: State, x: float, y: float, z: float, root: str, kind: str,
               level: str, tool: str | None) -> bool:
        h = self.standing_height(state, level)
        if h is None:
            return False
        if self.cat[level].has("liftable") or self.floor_of(state, level) != self.floor_of(state, root):
            return False     # on the lift, or on another floor level than the target: out of reach
        dh, dv = self._extension(tool)
        if not (h + self.p.low <= z <= h + self.p.high + dv):
            return False
        return self._horizontal(x, y, root, kind) <= self.p.horizontal + dh + 1e-9

    # -- the interface ------------------------------------------------------------------
    def can_grasp(self, state: State, obj: str, level: str, tool: str | None) -> bool:
        ch = self._chain(state, obj)
        if ch is None or obj not in state.poses:
            return False
        rel, root, carrier = ch
        if carrier is not None:   # contents of a carrier are reached where the carrier is
            cp, co = state.poses[carrier], self.cat[carrier]
            top = cp.z + (co.levels[0] if co.levels else co.size[2])
            z = top + self.p.grasp_dz
            return self._reach(state, cp.x, cp.y, z, root, "in" if rel == IN else "on", level, tool)
        p, o = state.poses[obj], self.cat[obj]
        z = p.z + min(o.size[2] / 2, self.p.grasp_dz)
        return self._reach(state, p.x, p.y, z, root, "in" if rel == IN else "on", level, tool)

    def can_place(self, state: State, obj: str, relation: str, support: str, level: str) -> bool:
        if not self.fits(obj, relation, support):
            return False
        o = self.cat[obj]
        if self.cat[support].has("wall"):
            h = self.standing_height(state, level)
            return h is not None and _wall_window(self.cat, support) and h + self.p.low <= 1.0 <= h + self.p.high
        spot = placement_pose(state, obj, relation, support)
        z = spot.z + min(o.size[2] / 2, self.p.grasp_dz)
        if support in FLOOR_LEVELS or self.cat[support].fixed:
            return self._reach(state, spot.x, spot.y, z, support, "in" if relation == IN else "on", level, None)
        outer = state.support_of(support)
        if outer is None:
            return False
        return self._reach(state, spot.x, spot.y, z, outer[1], "in" if outer[0] == IN else "on", level, None)

    def can_press(self, state: State, switch: str, level: str, tool: str | None) -> bool:
        if switch not in state.poses:
            return False
        p, o = state.poses[switch], self.cat[switch]
        if o.shape == "switch":
            # a wall switch: reachable when the wall in front of it is free of furniture
            z = p.z
            dist = self._switch_clearance(switch)
            h = self.standing_height(state, level)
            if h is None:
                return False
            dh, dv = self._extension(tool)
            return h + self.p.low <= z <= h + self.p.high + dv and dist <= self.p.horizontal + dh
        z = p.z + o.size[2] * 0.75
        return self._reach(state, p.x, p.y, z, switch, "on", level, tool)

    # bounded (the cache is the class's, keyed by table and switch: a few switches per domain)
    @functools.lru_cache(maxsize=256)
    def _switch_clearance(self, switch: str) -> float:
        poses = _layout_poses(self.cat)
        p = poses[switch]
        nx, ny = math.cos(p.yaw), math.sin(p.yaw)    # the switch faces along its yaw into the room
        blocked = 0.0
        for n, lp in self.cat.layout.items():
            ob = self.cat[n]
            if n == switch or ob.shape in ("wall", "door", "switch", "floor", "patch") or lp.on != "floor":
                continue
            fp = _fp(self.cat, poses, n)
            for d in (0.1, 0.3, 0.5):
                probe = Footprint(p.x + nx * d, p.y + ny * d, 0.1, 0.1)
                if probe.overlaps(fp):   # reach over the furniture's depth
                    blocked = max(blocked, d + min(ob.size[0], ob.size[1]))
        return blocked

    def fits(self, obj: str, relation: str, support: str) -> bool:
        o, s = self.cat[obj], self.cat[support]
        if support in FLOOR_LEVELS:
            return relation == ON
        if s.has("wall"):
            return relation == ON and min(o.size) <= 0.05
        if relation == IN:
            if not s.has("container"):
                return False
            inner = (s.size[0] - 0.06, s.size[1] - 0.06)
            lv = list(s.levels) or [0.02]
            idx = 1 if len(lv) > 1 else 0
            top = lv[idx + 1] if idx + 1 < len(lv) else s.size[2]
            if o.size[2] > top - lv[idx] + 0.25:      # may stick out of an open box a little
                return False
        else:
            if not s.has("surface"):
                return False
            inner = (s.size[0], s.size[1])
        a, b = sorted(o.size[:2]), sorted(inner)
        return a[0] <= b[0] + 1e-9 and a[1] <= b[1] + 1e-9

    def can_hold(self, obj: str) -> bool:
        o = self.cat[obj]
        return min(o.size[0], o.size[1]) <= self.p.max_grip and o.has("movable")

    def can_set_ramp(self, state: State, ramp: str, upper: str, aside: str | None = None) -> bool:
        """Some ramp spot whose footprint, and the base's behind it, overlap nothing standing on the
        floor and stay inside the room (with `aside`: once it is gone, with floor room for it off them)."""
        if ramp not in state.poses or upper not in state.poses:
            return False
        w, h = self.cat.room.get("size", [100.0, 100.0])
        gone = {ramp, upper} | ({aside, *state.carried_with(aside)} if aside else set())
        spot = self._ramp_spot(state, ramp, upper, gone, w, h)
        if spot is None or aside is None:
            return spot is not None
        zone = ramp_zone(self.cat, ramp, spot, self.p.base)
        return bool(aside_spots(state, aside, zone, spot, ((0.0, w), (0.0, h))))

    def _ramp_spot(self, state: State, ramp: str, upper: str, gone: set, w: float, h: float) -> Pose | None:
        room = Footprint(w / 2, h / 2, w, h)
        others = [state.footprint(n) for n in state.poses if n not in gone
                  and self.cat[n].shape not in ("floor", "patch", "wall", "door", "switch")
                  and self.floor_of(state, n) == "floor"]
        r, (bl, bw) = self.cat[ramp], self.p.base
        for s in ramp_spots(self.cat, state.poses, ramp, upper, ((0.0, w), (0.0, h))):
            bx, by, _ = behind(self.cat, ramp, s, bl)
            fps = (Footprint(s.x, s.y, r.size[0], r.size[1], s.yaw), Footprint(bx, by, bl, bw, s.yaw))
            if all(room.contains(f) for f in fps) and not any(f.overlaps(o) for f in fps for o in others):
                return s
        return None

    def door_to(self, state: State, place: str) -> str | None:
        out = self.cat.room.get("outside")
        if not out or place not in state.poses or self.cat[place].shape == "door":
            return None
        (x0, y0), (x1, y1) = out
        p = state.poses[place]
        if x0 <= p.x <= x1 and y0 <= p.y <= y1:
            doors = [n for n, o in self.cat.objects.items() if o.shape == "door"]
            return doors[0] if doors else None
        return None
