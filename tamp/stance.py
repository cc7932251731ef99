"""How the wheeled base rests on a ramp: its height and pitch from the ramp's pose and size alone.

The base is rigid with two axles; each axle's wheels rest on the support under them (the floor
before the ramp's foot, the ramp's slope, its high end's edge, the upper level's top beyond it),
so the base's height and pitch follow from where its two wheel circles touch that profile. The
refiner plans ramp drives with it and the validator recomputes it from the ramp's pose, so a plan
file stores only which ramp a segment follows, never the heights.

No Drake here: the robot model builds its wheels from `WHEELS`, so both use one geometry.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from tamp.catalogue import Catalogue, ObjectType
from tamp.footprint import Footprint
from tamp.state import Pose

ALIGN_TOL = 1e-3      # rad: a base on a ramp heads straight up or down it (no roll is modelled)
FIXED_POINT_TOL = 1e-10
FIXED_POINT_ITERS = 60
UPPER_REACH = 0.3     # m: a level whose side lies within this beyond the ramp's high end is its upper level


@dataclass(frozen=True)
class Wheels:
    """The base's wheels in its frame (x ahead, z up, origin on the floor under the base's centre,
    which is also the pitch joint's pivot): axles at +-`axle_x`, wheel centres `centre_z` up,
    `radius`, `width`, their outer faces at +-`half_track`; `lift`: the gap under a wheel at rest
    (a flat floor never touches the robot)."""

    axle_x: float = 0.256
    radius: float = 0.16
    width: float = 0.10
    half_track: float = 0.335
    lift: float = 0.005

    @property
    def centre_z(self) -> float:
        return self.radius + self.lift


WHEELS = Wheels()


@dataclass(frozen=True)
class Stance:
    """The base's height (its frame's origin above the floor) and pitch (rad, nose up positive)."""

    z: float
    pitch: float


@dataclass(frozen=True)
class RampSurface:
    """The support profile along a placed ramp's axis (the ramp rising along its +x): the floor at
    `floor_z`, the slope over [-l/2, l/2] up to `height`, and, when the ramp stands against an upper
    level, that level's top `upper_z` from `upper_s` (m along the axis from the ramp's centre) on."""

    ramp: str
    x: float
    y: float
    yaw: float
    length: float
    width: float
    height: float
    floor_z: float = 0.0
    upper: str | None = None
    upper_z: float = 0.0
    upper_s: float = math.inf

    def along(self, px: float, py: float) -> tuple[float, float]:
        """(s, lateral) of a floor point in the ramp's frame: s up the slope from its centre."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = px - self.x, py - self.y
        return c * dx + s * dy, -s * dx + c * dy

    def pieces(self) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """The profile's non-vertical pieces ((s0, z0), (s1, z1)), s0 < s1, in the world's z."""
        hl, f = 0.5 * self.length, self.floor_z
        big = 1e3
        out = [((-big, f), (-hl, f)), ((-hl, f), (hl, f + self.height))]
        if self.upper is None:
            out.append(((hl, f), (big, f)))
        else:
            out.append(((self.upper_s, self.upper_z), (big, self.upper_z)))
        return out

    def corners(self) -> list[tuple[float, float]]:
        """The profile's convex corners a wheel may rest on: the slope's high edge, the level's edge."""
        out = [(0.5 * self.length, self.floor_z + self.height)]
        if self.upper is not None:
            out.append((self.upper_s, self.upper_z))
        return out

    def height_at(self, s: float) -> float:
        """The highest support at s along the axis (a point's view: what a wheel's bottom meets)."""
        z = self.floor_z
        for (s0, z0), (s1, z1) in self.pieces():
            if s0 <= s <= s1:
                z = max(z, z0 + (z1 - z0) * (s - s0) / (s1 - s0))
        return z

    def centre_height(self, s: float, r: float) -> float:
        """The lowest height of a wheel circle's centre (radius `r`) at s along the axis at which
        it clears every piece and corner of the profile by r: where the wheel rests."""
        best = -math.inf
        for (s0, z0), (s1, z1) in self.pieces():
            ds, dz = s1 - s0, z1 - z0
            n = math.hypot(ds, dz)
            ns, nz = -dz / n, ds / n          # the piece's upward normal
            foot = s - r * ns                 # the piece's point whose normal passes through s
            if s0 <= foot <= s1:
                best = max(best, z0 + dz * (foot - s0) / ds + r * nz)
            for ps, pz in ((s0, z0), (s1, z1)):
                if abs(s - ps) <= r:
                    best = max(best, pz + math.sqrt(r * r - (s - ps) ** 2))
        for ps, pz in self.corners():
            if abs(s - ps) <= r:
                best = max(best, pz + math.sqrt(r * r - (s - ps) ** 2))
        return best


def ramp_surface(cat: Catalogue, poses: Mapping[str, Pose], ramp: str) -> RampSurface:
    """The support profile of `ramp` where it rests in `poses`, with the level (an object with the
    'level' property) whose side faces its high end within UPPER_REACH, if one does."""
    if ramp not in cat.objects or not cat[ramp].has("ramp"):
        raise ValueError(f"'{ramp}' is not a ramp")
    if ramp not in poses:
        raise ValueError(f"ramp '{ramp}' has no resting pose")
    r, p = cat[ramp], poses[ramp]
    l, w, h = (float(v) for v in r.size)
    surf = RampSurface(ramp, p.x, p.y, p.yaw, l, w, h, p.z)
    best = None
    for n, o in cat.objects.items():
        if not o.has("level") or n not in poses:
            continue
        s = _entry(surf, poses[n], o.size)
        if s is not None and 0.5 * l - 1e-6 <= s <= 0.5 * l + UPPER_REACH and (best is None or s < best[0]):
            best = (s, n, poses[n].z + float(o.size[2]))
    if best is None:
        return surf
    return RampSurface(ramp, p.x, p.y, p.yaw, l, w, h, p.z, best[1], best[2], best[0])


def _entry(surf: RampSurface, p: Pose, size) -> float | None:
    """Where (s along the ramp's axis) the axis ray from the ramp's centre enters the box footprint
    (centre p, size[:2], p.yaw); None if it misses (the slab method in the box's frame)."""
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    ox, oy = surf.x - p.x, surf.y - p.y
    o = (c * ox + s * oy, -s * ox + c * oy)
    d = (math.cos(surf.yaw - p.yaw), math.sin(surf.yaw - p.yaw))
    lo, hi = -math.inf, math.inf
    for k, half in ((0, 0.5 * size[0]), (1, 0.5 * size[1])):
        if abs(d[k]) < 1e-12:
            if abs(o[k]) > half:
                return None
            continue
        t0, t1 = (-half - o[k]) / d[k], (half - o[k]) / d[k]
        lo, hi = max(lo, min(t0, t1)), min(hi, max(t0, t1))
    return lo if lo <= hi and hi > 0 else None


def ramp_stance(surf: RampSurface, x: float, y: float, yaw: float, wheels: Wheels = WHEELS) -> Stance:
    """The base's height and pitch at (x, y, yaw) on `surf`: both axles' wheels resting on the
    profile under them. The base must head straight up or down the ramp (within ALIGN_TOL) and,
    while a wheel is over the slope, lie within the ramp's width; else ValueError."""
    c = math.cos(yaw - surf.yaw)
    if math.sqrt(max(0.0, 1.0 - c * c)) > math.sin(ALIGN_TOL):
        raise ValueError(f"the base's heading {yaw:.3f} is not along ramp '{surf.ramp}' "
                         f"(yaw {surf.yaw:.3f}, up or down): a base across a ramp would roll")
    sign = 1.0 if c > 0 else -1.0
    s0, lat = surf.along(x, y)
    a, zc, r = wheels.axle_x, wheels.centre_z, wheels.radius + wheels.lift
    hl = 0.5 * surf.length
    pitch = 0.0
    for _ in range(FIXED_POINT_ITERS):
        cp, sp = math.cos(pitch), math.sin(pitch)
        s_front = s0 + sign * (a * cp - zc * sp)
        s_rear = s0 + sign * (-a * cp - zc * sp)
        h_front, h_rear = surf.centre_height(s_front, r), surf.centre_height(s_rear, r)
        new = math.asin(max(-1.0, min(1.0, (h_front - h_rear) / (2.0 * a))))
        done = abs(new - pitch) < FIXED_POINT_TOL
        pitch = new
        if done:
            break
    else:
        raise ValueError(f"no stance found on ramp '{surf.ramp}' at ({x:.3f}, {y:.3f})")
    if any(-hl - r < s < hl + r for s in (s_front, s_rear)) and abs(lat) + wheels.half_track > 0.5 * surf.width + 1e-6:
        raise ValueError(f"the base at ({x:.3f}, {y:.3f}) overhangs ramp '{surf.ramp}''s side "
                         f"({abs(lat):.2f} m off its centre line, the ramp {surf.width:.2f} m wide)")
    cp, sp = math.cos(pitch), math.sin(pitch)
    z = 0.5 * (h_front + h_rear) - zc * cp      # the mid-axle point sits zc above the pivot
    return Stance(z, pitch)


# ---- standing on a climbable's top -----------------------------------------------------------

def wheel_contacts(x: float, y: float, yaw: float, wheels: Wheels = WHEELS) -> list[tuple[float, float]]:
    """The ends of the four wheels' contact lines on a flat support (world x, y) for a base at
    (x, y, yaw): each wheel touches along its width, under its axle."""
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for lx in (wheels.axle_x, -wheels.axle_x):
        for ly in (wheels.half_track, wheels.half_track - wheels.width, -wheels.half_track + wheels.width,
                   -wheels.half_track):
            out.append((x + c * lx - s * ly, y + s * lx + c * ly))
    return out


def contacts_outside(top_x: float, top_y: float, top_yaw: float, size, base, wheels: Wheels = WHEELS) -> float:
    """How far (m) the wheel contact point farthest off a top (centre, yaw, size[:2]) lies outside
    it for `base` (x, y, yaw); 0 when every wheel rests on it."""
    top = Footprint(top_x, top_y, float(size[0]), float(size[1]), top_yaw)
    worst = 0.0
    for px, py in wheel_contacts(float(base[0]), float(base[1]), float(base[2]), wheels):
        lx, ly = top.to_local(px, py)
        worst = max(worst, math.hypot(max(abs(lx) - 0.5 * top.l, 0.0), max(abs(ly) - 0.5 * top.w, 0.0)))
    return worst


def top_bases(size, p: Pose, wheels: Wheels = WHEELS) -> list[tuple[float, float, float]]:
    """The base pose on a climbable's top (`size`, resting at `p`), if the top holds the wheels:
    centred on it, heading along its x axis. The robot cannot turn up there, so a climbable is
    set down turned the way the robot must face on it (planners.refine.climb)."""
    return [(float(p.x), float(p.y), float(p.yaw))] if holds_base(size, wheels) else []


def holds_base(size, wheels: Wheels = WHEELS) -> bool:
    """Whether a top of `size` (x along the heading, y across) holds the base centred on it."""
    return contacts_outside(0.0, 0.0, 0.0, size, (0.0, 0.0, 0.0), wheels) <= 1e-9


def climb_top_z(o: ObjectType, p: Pose) -> float:
    """The height of climbable `o`'s top (its climb_height, else its height) resting at `p`."""
    return p.z + float(o.get("climb_height", o.size[2]))
