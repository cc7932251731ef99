"""Where a ramp can stand: floor poses with its high end against a side of a raised level.

One list of candidate spots, shared by the geometric fact (the oracle checks each spot with the
ramp and the robot behind it) and the refiner (which carries the ramp to the first spot whose
motions refine), so that a fact and its refinement look at the same spots.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from tamp.catalogue import Catalogue
from tamp.footprint import Footprint
from tamp.state import Pose, State

# m: a placed ramp's high end stops this short of the upper level's side (the planner's copy
# grows both by 2 cm, and the carried ramp lands a few mm off its spot)
RAMP_GAP = 0.07
RAMP_BEHIND = 0.12    # m: clearance between the robot's base and the ramp's low end when it carries it
SPOT_STEP = 0.25      # m between spots along a side (the ramp is 2.3 m wide: a free stretch is never missed)
END_MARGIN = 0.05     # m: a ramp's side stays this far inside the side's ends
# a thing moved aside off a ramp's spot (or a grasp's stand): floor spots this far from where it
# stood, each clear of that spot (and the robot's stand behind it) by ASIDE_MARGIN
ASIDE_RADII = (0.9, 1.3, 1.8)
ASIDE_ANGLES = 12
ASIDE_MARGIN = 0.15


def ramp_spots(cat: Catalogue, poses: Mapping[str, Pose], ramp: str, upper: str,
               bounds: tuple[tuple[float, float], tuple[float, float]]) -> list[Pose]:
    """Poses of `ramp` on the floor, rising toward a side of `upper` that faces the ramp, inside
    `bounds` ((x0, x1), (y0, y1)): the side nearest the ramp first; along it, where the ramp already
    is first, then every SPOT_STEP m, nearest first."""
    r, u = cat[ramp], cat[upper]
    rp, up = poses[ramp], poses[upper]
    hx, hy = 0.5 * r.size[0], 0.5 * r.size[1]
    c, s = math.cos(up.yaw), math.sin(up.yaw)
    sides = []
    for lx, ly in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        n = (c * lx - s * ly, s * lx + c * ly)
        d, half_len = (0.5 * u.size[0], 0.5 * u.size[1]) if lx else (0.5 * u.size[1], 0.5 * u.size[0])
        mid = (up.x + d * n[0], up.y + d * n[1])
        dist = (rp.x - mid[0]) * n[0] + (rp.y - mid[1]) * n[1]
        if dist > 0:     # only a side the ramp stands in front of faces it
            sides.append((dist, mid, n, half_len))
    (x0, x1), (y0, y1) = bounds
    out: list[Pose] = []
    for _, mid, n, half_len in sorted(sides, key=lambda t: t[0]):
        t = (-n[1], n[0])
        lim = half_len - hy - END_MARGIN
        if lim < 0:
            continue
        own = max(-lim, min(lim, (rp.x - mid[0]) * t[0] + (rp.y - mid[1]) * t[1]))
        k = int(lim // SPOT_STEP)
        along = sorted({own, *(SPOT_STEP * i for i in range(-k, k + 1)), -lim, lim}, key=lambda a: (abs(a - own), a))
        for a in along:
            cx = mid[0] + a * t[0] + (hx + RAMP_GAP) * n[0]
            cy = mid[1] + a * t[1] + (hx + RAMP_GAP) * n[1]
            if not (x0 + hy < cx < x1 - hy and y0 + hy < cy < y1 - hy):
                continue
            pose = Pose(float(cx), float(cy), 0.0, math.atan2(-n[1], -n[0]))
            if pose not in out:
                out.append(pose)
    return out


def behind(cat: Catalogue, ramp: str, spot: Pose, base_length: float) -> tuple[float, float, float]:
    """The base pose (x, y, yaw) behind the low end of `ramp` at `spot`, facing up its slope, for a
    base `base_length` m long: where the robot stands while it carries the ramp there."""
    back = 0.5 * cat[ramp].size[0] + 0.5 * base_length + RAMP_BEHIND
    return spot.x - back * math.cos(spot.yaw), spot.y - back * math.sin(spot.yaw), spot.yaw


def ramp_zone(cat: Catalogue, ramp: str, spot: Pose, base: tuple[float, float]) -> list[Footprint]:
    """The footprints that must stay free for `ramp` at `spot`: the ramp's and that of the base
    (`base`: length, width) behind it, each grown by ASIDE_MARGIN."""
    r = cat[ramp]
    bx, by, yaw = behind(cat, ramp, spot, base[0])
    g = 2 * ASIDE_MARGIN
    return [Footprint(spot.x, spot.y, r.size[0] + g, r.size[1] + g, spot.yaw),
            Footprint(bx, by, base[0] + g, base[1] + g, yaw)]


def aside_spots(st: State, obj: str, zone: list[Footprint], away: Pose,
                bounds: tuple[tuple[float, float], tuple[float, float]]) -> list[Pose]:
    """Floor spots around `obj` inside `bounds`, off `zone` and off what stands at its height, in the
    refiner's order: the nearer ring first, in a ring the farthest from `away` first."""
    cat = st.catalogue
    op, ob = st.poses[obj], cat[obj]
    riders = set(st.carried_with(obj))
    others = [st.footprint(n) for n in st.poses if n in cat and n not in riders and n != obj
              and cat[n].shape not in ("floor", "patch", "switch") and abs(st.poses[n].z - op.z) < 0.05]
    (x0, x1), (y0, y1) = bounds
    room = Footprint(0.5 * (x0 + x1), 0.5 * (y0 + y1), x1 - x0, y1 - y0)
    out = []
    for r in ASIDE_RADII:
        ring = []
        for k in range(ASIDE_ANGLES):
            a = 2 * math.pi * k / ASIDE_ANGLES
            p = Pose(op.x + r * math.cos(a), op.y + r * math.sin(a), op.z, op.yaw)
            fp = Footprint(p.x, p.y, ob.size[0] + 0.04, ob.size[1] + 0.04, p.yaw)
            if room.contains(fp, margin=0.12) and not any(fp.overlaps(z) for z in list(zone) + others):
                ring.append(p)
        out += sorted(ring, key=lambda p: -math.hypot(p.x - away.x, p.y - away.y))
    return out
