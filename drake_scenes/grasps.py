"""Tool-frame targets: grasps by object shape, place spots on supports, press poses, stick reach.

Pure geometry (numpy only): a ToolTarget is a box the tool frame's point must lie in
plus angle constraints between tool-frame and world vectors; ik.ArmIK turns it into
Drake constraints. Tool frame (robot_model): z out of the gripper, fingers close along
y, fingers span tool z in [-0.05, +0.03].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tamp.catalogue import Catalogue, ObjectType
from tamp.footprint import Footprint
from tamp.state import Pose

GRIPPER_OPENING = 0.13  # robot_model.GRIPPER_OPENING (kept import-free of pydrake)
FINGERTIP = 0.03        # fingertips lie this far along tool z beyond the tool frame
PALM = 0.05             # the palm's face lies this far behind the tool frame
NARROW = GRIPPER_OPENING - 0.02  # widest part the fingers close around with clearance
TALL = 0.15             # taller than this: side grasps as well as top grasps
PLACE_LIFT = 0.015      # objects are released this far above their support
STICK_GRIP = 0.10       # the stick is held this far from its end
XY_TOL = 0.01
RAIL_MIN_HEIGHT = 1.2    # a wide object this tall (a ladder) is held by a side rail, not its top
RAIL_BAND = (0.65, 1.05)  # tool height above such an object's bottom: about the arm's shoulder
RAIL_DEPTH = 0.05        # how far the fingertips reach past the face the gripper points into
RAIL_SLACK = 0.02        # the fingers may straddle the edge this far off centre
ANGLE_TOL = 0.15
APPROACH = 0.08          # m: a grasp's pre-grasp posture backs the tool off this far along its axis
OFFSET_TOL = 0.01        # m and rad: a tool pose backed off or lifted (frame_target) holds to these
OFFSET_ANGLE = 0.05
# A slab pinched against one finger (pinch_targets): its face this far from that finger, the tool
# within PINCH_TOL of there across the slab and PINCH_ANGLE of upright, so that the other finger
# (2 cm thick) keeps ~5 mm off both faces of a gap 3 cm wide
PINCH_GAP = 0.005
PINCH_TOL = 0.004
PINCH_ANGLE = 0.05

_DOWN = (0.0, 0.0, -1.0)
_UP = (0.0, 0.0, 1.0)
_Z = (0.0, 0.0, 1.0)
_Y = (0.0, 1.0, 0.0)
_HALF_PI = math.pi / 2


@dataclass(frozen=True)
class ToolTarget:
    """The tool frame's point ``point_in_tool`` must lie in [lower, upper] (world), and
    each (v_tool, v_world, lo, hi) in ``align`` bounds the angle between two vectors."""

    label: str
    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    align: tuple[tuple[tuple[float, float, float], tuple[float, float, float], float, float], ...] = ()
    point_in_tool: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def centre(self) -> np.ndarray:
        return 0.5 * (np.array(self.lower) + np.array(self.upper))


def frame_target(label: str, position: Sequence[float], R: np.ndarray, tol: float, angle: float) -> ToolTarget:
    """The tool frame at a pose: its origin within `tol` of `position`, its z and y axes within
    `angle` rad of the columns 2 and 1 of the rotation matrix `R`."""
    p, R = np.asarray(position, dtype=float), np.asarray(R, dtype=float)
    return ToolTarget(label, tuple(p - tol), tuple(p + tol),
                      ((_Z, tuple(R[:, 2]), 0.0, angle), ((0.0, 1.0, 0.0), tuple(R[:, 1]), 0.0, angle)))


def _box_target(label: str, centre: Sequence[float], half: Sequence[float], align=(),
                point=(0.0, 0.0, 0.0)) -> ToolTarget:
    c, h = np.asarray(centre, float), np.abs(np.asarray(half, float))
    return ToolTarget(label, tuple(c - h), tuple(c + h), tuple(align), tuple(point))


def _axis(yaw: float, along: str) -> tuple[float, float, float]:
    if along == "x":
        return (math.cos(yaw), math.sin(yaw), 0.0)
    return (-math.sin(yaw), math.cos(yaw), 0.0)


def _slack(axis: Sequence[float], amount: float) -> np.ndarray:
    """Half-extents of a box elongated by ``amount`` along a horizontal axis."""
    a = np.abs(np.asarray(axis, float))
    return np.array([XY_TOL + amount * a[0], XY_TOL + amount * a[1], 0.0])


def _top_band(obj: ObjectType, pose: Pose) -> tuple[float, float]:
    """Tool z range for a grasp from above: palm above the top, fingertips above the support."""
    top = pose.z + obj.size[2]
    lo = max(top - PALM + 0.01, pose.z + FINGERTIP + 0.005)
    return lo, max(lo, top + 0.005)


def grasp_targets(obj: ObjectType, pose: Pose) -> list[ToolTarget]:
    """Grasp targets for ``obj`` standing at ``pose``, most natural first."""
    l, w, h = obj.size
    x, y, z, yaw = pose.x, pose.y, pose.z, pose.yaw
    down = ((_Z, _DOWN, 0.0, ANGLE_TOL),)
    horizontal = ((_Z, _Z, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),
                  (_Y, _Z, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL))
    out: list[ToolTarget] = []
    round_ = obj.shape in ("sphere", "cylinder")

    if obj.shape == "stick" and h > max(l, w):  # standing pole (mop): grasp the handle
        lo, hi = z + 0.45 * h, z + 0.7 * h
        out.append(_box_target("handle", (x, y, 0.5 * (lo + hi)), (XY_TOL, XY_TOL, 0.5 * (hi - lo)), horizontal))
        return out
    if obj.shape == "stick":  # lying pole: near either end, fingers across it
        ax = _axis(yaw, "x" if l >= w else "y")
        length = max(l, w)
        zl, zh = _top_band(obj, pose)
        for sign, tag in ((1.0, "end_a"), (-1.0, "end_b")):
            off = sign * (0.5 * length - 0.15)
            c = (x + off * ax[0], y + off * ax[1], 0.5 * (zl + zh))
            align = down + (((0.0, 1.0, 0.0), ax, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),)
            out.append(_box_target(f"handle_{tag}", c, _slack(ax, 0.06) + [0, 0, 0.5 * (zh - zl)], align))
        return out

    narrow = min(l, w)
    if narrow <= NARROW:
        zl, zh = _top_band(obj, pose)
        if h > TALL and max(l, w) <= NARROW + 0.02:
            # Tall and slim (milk, bottles): from the side, fingers closing horizontally.
            lo, hi = z + max(FINGERTIP, 0.015 + 0.02), z + h - 0.03
            for along in (("x", "y") if not round_ else ("x",)):
                align = horizontal
                if not round_:
                    # fingers along one face normal: tool y perpendicular to the other axis
                    other = _axis(yaw, "y" if along == "x" else "x")
                    align = align + (((0.0, 1.0, 0.0), other, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),)
                out.append(_box_target(f"side_{along}", (x, y, 0.5 * (lo + hi)),
                                       (XY_TOL, XY_TOL, 0.5 * (hi - lo)), align))
        if round_:
            out.append(_box_target("top", (x, y, 0.5 * (zl + zh)), (XY_TOL, XY_TOL, 0.5 * (zh - zl)), down))
        else:
            long_ax = _axis(yaw, "x" if l >= w else "y")
            align = down + (((0.0, 1.0, 0.0), long_ax, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),)
            slack = max(0.0, 0.5 * max(l, w) - 0.05)
            out.append(_box_target("top", (x, y, 0.5 * (zl + zh)), _slack(long_ax, slack) + [0, 0, 0.5 * (zh - zl)],
                                   align))
        return out

    if round_:  # a wide cylinder (vacuum, fuel can): the handle on its top
        top = z + h
        out.append(_box_target("top_handle", (x, y, top + 0.03), (0.03, 0.03, 0.015), down))
        return out

    if h >= RAIL_MIN_HEIGHT:  # a ladder: its top is out of reach, so a side rail at arm height
        return rail_grasp_targets(obj, pose)

    # Wide objects (trays, boxes, paper, chairs, crates): the rim or edge, from above.
    zl, zh = _top_band(obj, pose)
    for along, half_len, half_other in (("x", l / 2, w / 2), ("y", w / 2, l / 2)):
        normal = _axis(yaw, "y" if along == "x" else "x")
        edge = _axis(yaw, along)
        for sign in (1.0, -1.0):
            inset = half_other - 0.03
            c = (x + sign * inset * normal[0], y + sign * inset * normal[1], 0.5 * (zl + zh))
            align = down + (((0.0, 1.0, 0.0), edge, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),)
            slack = max(0.0, half_len - 0.08)
            out.append(_box_target(f"edge_{along}{'+' if sign > 0 else '-'}", c,
                                   _slack(edge, slack) + [0, 0, 0.5 * (zh - zl)], align))
    return out


def pinch_targets(obj: ObjectType, pose: Pose) -> list[ToolTarget]:
    """Top grasps of an upright slab (a board) resting against one finger, one per side: stood a
    finger's width from a wall, it is taken with the wall-side finger down the gap."""
    # The centred top grasp puts each finger 6.5 cm off the middle: inside the upper level's side
    # 3 cm behind factory/7's 4 cm board. Only slabs as thin as half the fingers' gap (the pinch is
    # then 4 cm off centre), tall, and too long to take from the side (their one grasp is the top).
    l, w, h = obj.size
    thin, long_ = min(l, w), max(l, w)
    if (obj.shape in ("sphere", "cylinder", "stick") or thin > 0.5 * GRIPPER_OPENING or h <= TALL
            or long_ <= NARROW + 0.02):
        return []
    across = _axis(pose.yaw, "x" if l <= w else "y")
    along = _axis(pose.yaw, "y" if l <= w else "x")
    shift = 0.5 * GRIPPER_OPENING - 0.5 * thin - PINCH_GAP
    zl, zh = _top_band(obj, pose)
    # anywhere along the top edge, as the centred grasp; the box is the world's, so a slab turned
    # off the axes gets no slack along it (it would be slack across it too)
    skew = min(abs(across[0]), abs(across[1])) > 1e-6
    slack = 0.0 if skew else max(0.0, 0.5 * long_ - 0.05)
    half = (PINCH_TOL + slack * abs(along[0]), PINCH_TOL + slack * abs(along[1]), 0.5 * (zh - zl))
    align = ((_Z, _DOWN, 0.0, PINCH_ANGLE),
             ((0.0, 1.0, 0.0), along, _HALF_PI - PINCH_ANGLE, _HALF_PI + PINCH_ANGLE))
    out = []
    for sign, tag in ((1.0, "+"), (-1.0, "-")):
        c = (pose.x + sign * shift * across[0], pose.y + sign * shift * across[1], 0.5 * (zl + zh))
        out.append(_box_target(f"pinch{tag}", c, half, align))
    return out


def grasp_target_sets(obj: ObjectType, pose: Pose) -> list[list[ToolTarget]]:
    """The grasp targets, then the pinches (`pinch_targets`) if any: a caller tries a set only
    when the ones before it found no grasp, so every grasp found without pinches stays as it was."""
    pinch = pinch_targets(obj, pose)
    return [grasp_targets(obj, pose)] + ([pinch] if pinch else [])


def rail_grasp_targets(obj: ObjectType, pose: Pose) -> list[ToolTarget]:
    """Side grasps of a tall, wide object (the factory's 1.5 m ladder) by a vertical corner rail.

    Its top is beyond the arm's reach from the floor, and a real ladder is carried by a side
    rail at about the height of the arm's shoulder: the gripper points horizontally into one
    face, its fingers closing across the face's edge (one finger outside the side, one inside
    the footprint, where the rail is), the palm just clear of the face. Each of the four
    vertical edges is offered from each of its two faces: eight targets, the narrower faces
    (a ladder's sides, by which one carries it) first."""
    l, w, h = obj.size
    lo = pose.z + RAIL_BAND[0]
    hi = pose.z + min(RAIL_BAND[1], h - 0.1)
    zc, zh = 0.5 * (lo + hi), 0.5 * (hi - lo)
    # the tool frame this far inside the face: the fingertips RAIL_DEPTH past it, the palm's
    # face PALM - inset (3 cm) outside it, so only the fingers overlap the rail
    inset = RAIL_DEPTH - FINGERTIP
    out: list[ToolTarget] = []
    faces = [("x", 0.5 * l, 0.5 * w), ("y", 0.5 * w, 0.5 * l)]
    faces.sort(key=lambda f: f[2])
    for normal_ax, half_n, half_t in faces:
        n = _axis(pose.yaw, normal_ax)
        t = _axis(pose.yaw, "y" if normal_ax == "x" else "x")
        for sn in (1.0, -1.0):
            for st in (1.0, -1.0):
                px = pose.x + sn * (half_n - inset) * n[0] + st * half_t * t[0]
                py = pose.y + sn * (half_n - inset) * n[1] + st * half_t * t[1]
                # tool z into the face, tool y (the fingers' closing axis) level, so along the face
                align = ((_Z, (-sn * n[0], -sn * n[1], 0.0), 0.0, ANGLE_TOL),
                         (_Y, _Z, _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL))
                half = (XY_TOL + RAIL_SLACK * abs(t[0]), XY_TOL + RAIL_SLACK * abs(t[1]), zh)
                tag = f"rail_{normal_ax}{'+' if sn > 0 else '-'}{'a' if st > 0 else 'b'}"
                out.append(_box_target(tag, (px, py, zc), half, align))
    return out


def place_targets(obj: ObjectType, pose: Pose) -> list[ToolTarget]:
    """Targets that put ``obj`` (held as it was grasped) at ``pose``, released just above it."""
    lifted = Pose(pose.x, pose.y, pose.z + PLACE_LIFT, pose.yaw)
    return [ToolTarget("place_" + t.label, t.lower, t.upper, t.align, t.point_in_tool)
            for t in grasp_targets(obj, lifted)]


def press_targets(switch: ObjectType, pose: Pose, room_centre: Sequence[float]) -> list[ToolTarget]:
    """Fingertips on the switch's face, the gripper pointing into the wall."""
    nx, ny, _ = _axis(pose.yaw, "x")
    if nx * (room_centre[0] - pose.x) + ny * (room_centre[1] - pose.y) < 0.0:
        nx, ny = -nx, -ny
    face = 0.5 * switch.size[0]
    # a switch's pose is its centre; a device's (a box: its bottom centre) has its controls on
    # its side at 60 % of its height
    if switch.shape == "switch":
        z, gap, depth, tilt = pose.z, FINGERTIP, 0.01, 0.3
    else:
        # fixed furniture cannot be filtered from the real geometry: the fingertips stop just short
        z, gap, depth, tilt = pose.z + 0.6 * switch.size[2], FINGERTIP + 0.02, -0.016, 0.12
    c = (pose.x + (face + gap) * nx, pose.y + (face + gap) * ny, z)
    half = (0.02 + depth * abs(nx), 0.02 + depth * abs(ny), 0.02)
    return [_box_target("press", c, half, ((_Z, (-nx, -ny, 0.0), 0.0, tilt),))]


def stick_tip(length: float) -> float:
    """Tool-frame z of the tip of a stick held STICK_GRIP from its end along the tool axis."""
    return length - STICK_GRIP


def stick_targets(obj: ObjectType, pose: Pose, length: float) -> list[ToolTarget]:
    """The held stick's tip touching ``obj`` (to drag it), the stick near horizontal."""
    l, w, h = obj.size
    half = (max(0.5 * min(l, w), XY_TOL), max(0.5 * min(l, w), XY_TOL), 0.5 * min(h, 0.1))
    c = (pose.x, pose.y, pose.z + min(h, 0.1) * 0.5 + 0.01)
    align = ((_Z, _Z, _HALF_PI - 0.2, _HALF_PI + 0.6),)
    return [_box_target("stick_tip", c, half, align, point=(0.0, 0.0, stick_tip(length)))]


def stick_press_targets(switch: ObjectType, pose: Pose, room_centre: Sequence[float],
                        length: float) -> list[ToolTarget]:
    """The held stick's tip on the switch, the stick pointing at the wall within 0.5 rad."""
    (t,) = press_targets(switch, pose, room_centre)
    nx, ny = -t.align[0][1][0], -t.align[0][1][1]
    c = t.centre - np.array([FINGERTIP * nx, FINGERTIP * ny, 0.0])
    return [_box_target("stick_press", c, (0.02, 0.02, 0.02), ((_Z, (-nx, -ny, 0.0), 0.0, 0.6),),
                        point=(0.0, 0.0, stick_tip(length) + 0.01))]


def held_press_targets(switch: ObjectType, pose: Pose, room_centre: Sequence[float],
                       tip_in_tool: Sequence[float], axis_in_tool: Sequence[float]) -> list[ToolTarget]:
    """A held tool's far end (``held_tip``, as it is really held) on the switch, the tool's axis
    pointing at the wall within 0.6 rad (a stick picked up crosswise presses as well as one held
    along the gripper)."""
    (t,) = press_targets(switch, pose, room_centre)
    nx, ny = -t.align[0][1][0], -t.align[0][1][1]
    c = t.centre - np.array([FINGERTIP * nx, FINGERTIP * ny, 0.0])
    a = np.asarray(axis_in_tool, dtype=float)
    a = a / np.linalg.norm(a)
    point = np.asarray(tip_in_tool, dtype=float) + 0.01 * a   # the tip stops 1 cm short of the face
    return [_box_target("held_press", c, (0.02, 0.02, 0.02), ((tuple(a), (-nx, -ny, 0.0), 0.0, 0.6),),
                        point=tuple(float(v) for v in point))]


def held_pull_targets(obj: ObjectType, pose: Pose, tip_in_tool: Sequence[float], axis_in_tool: Sequence[float],
                      radius: float, approach: float, clearance: float = 0.01,
                      band: float = 0.03) -> list[ToolTarget]:
    """A held stick's far end (``held_tip``, as it is really held) on ``obj`` to drag it, the
    stick within 0.35 rad of level (up over a high top's edge, down onto a table): the tip as
    low as the object's middle, but its underside (``radius`` below the axis) ``clearance``
    above the support (a thin sheet is dragged by the tip pressed into it) and less than
    ``approach`` below the object's top (the tip comes down onto it from that far above and
    leaves it so: a drill is taller)."""
    l, w, h = obj.size
    half = max(0.5 * min(l, w) - 0.03, XY_TOL)   # on the thing, 3 cm inside its narrow sides
    lo = pose.z + max(0.5 * min(h, 0.1), radius + clearance, h + radius - approach + 0.005)
    c = (pose.x, pose.y, lo + 0.5 * band)
    a = np.asarray(axis_in_tool, dtype=float)
    a = tuple(float(v) for v in a / np.linalg.norm(a))
    align = ((a, _Z, _HALF_PI - 0.35, _HALF_PI + 0.35),)
    return [_box_target("held_pull", c, (half, half, 0.5 * band), align,
                        point=tuple(float(v) for v in tip_in_tool))]


def free_spots(obj: ObjectType, rect: Footprint, z: float, others: Sequence[Footprint],
               rng: np.random.Generator, count: int = 6, tries: int = 200, gap: float = 0.06) -> list[Pose]:
    """Up to ``count`` seeded poses where ``obj`` fits on ``rect`` clear of ``others`` by ``gap``."""
    out: list[Pose] = []
    l, w = obj.size[0], obj.size[1]
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    for _ in range(tries):
        turn = rng.choice([0.0, _HALF_PI])
        ol, ow = (l, w) if turn == 0.0 else (w, l)
        hx, hy = 0.5 * rect.l - 0.5 * ol - 0.01, 0.5 * rect.w - 0.5 * ow - 0.01
        if hx < 0.0 or hy < 0.0:
            continue
        dx, dy = rng.uniform(-hx, hx), rng.uniform(-hy, hy)
        px, py = rect.x + c * dx - s * dy, rect.y + s * dx + c * dy
        fp = Footprint(px, py, l + gap, w + gap, rect.yaw + turn)
        if any(fp.overlaps(o) for o in others):
            continue
        out.append(Pose(px, py, z, rect.yaw + turn))
        if len(out) >= count:
            break
    return out


# m: a snug spot stands this far inside its support's edge and this far clear of its neighbours (the
# planner inflates every object by 2 cm; the validator checks the real, uninflated geometry)
SNUG_EDGE, SNUG_CLEARANCE = 0.005, 0.015


def corner_spots(obj: ObjectType, rect: Footprint, z: float, others: Sequence[Footprint],
                 edge: float = SNUG_EDGE, clearance: float = SNUG_CLEARANCE) -> list[Pose]:
    """Poses with ``obj`` packed into a corner of ``rect`` (both turns), clear of ``others`` by
    ``clearance``: where the free room is a strip barely wider than the object (a crate beside one in
    the middle of the platform), a random spot almost never lands in it, a corner does."""
    out: list[Pose] = []
    l, w = obj.size[0], obj.size[1]
    c, s = math.cos(rect.yaw), math.sin(rect.yaw)
    for turn in (0.0, _HALF_PI):
        ol, ow = (l, w) if turn == 0.0 else (w, l)
        hx, hy = 0.5 * rect.l - 0.5 * ol - edge, 0.5 * rect.w - 0.5 * ow - edge
        if hx < 0.0 or hy < 0.0:
            continue
        for dx, dy in ((-hx, -hy), (hx, -hy), (-hx, hy), (hx, hy)):
            px, py = rect.x + c * dx - s * dy, rect.y + s * dx + c * dy
            fp = Footprint(px, py, l + 2 * clearance, w + 2 * clearance, rect.yaw + turn)
            if not any(fp.overlaps(o) for o in others):
                out.append(Pose(px, py, z, rect.yaw + turn))
    return out


def fits_footprint(obj: ObjectType, rect: Footprint) -> bool:
    """Whether the object's footprint fits the rectangle in either orientation."""
    l, w = obj.size[0], obj.size[1]
    return (l <= rect.l + 1e-9 and w <= rect.w + 1e-9) or (w <= rect.l + 1e-9 and l <= rect.w + 1e-9)


def room_centre(cat: Catalogue) -> tuple[float, float]:
    size = cat.room.get("size", [0.0, 0.0])
    return 0.5 * float(size[0]), 0.5 * float(size[1])


def held_tip(size: Sequence[float], X_TO: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The far end of a held object, in the tool frame: (tip point, unit axis from the grip to it).

    ``size``: the object's (l, w, h) box, its frame at the bottom centre; ``X_TO``: its 4x4
    pose in the tool frame. The tip is the end-face centre, along the longest side, farthest
    from the tool frame's origin (a held mop's head, a glue stick's nozzle)."""
    l, w, h = (float(v) for v in size)
    X = np.asarray(X_TO, dtype=float).reshape(4, 4)
    k = int(np.argmax([l, w, h]))
    centre = np.array([0.0, 0.0, 0.5 * h])
    half = 0.5 * np.array([l, w, h])[k]
    ends = []
    for sign in (1.0, -1.0):
        p = centre.copy()
        p[k] += sign * half
        ends.append(X[:3, :3] @ p + X[:3, 3])
    tip = max(ends, key=lambda p: float(np.linalg.norm(p)))
    other = min(ends, key=lambda p: float(np.linalg.norm(p)))
    axis = tip - other
    n = float(np.linalg.norm(axis))
    return tip, (axis / n if n > 1e-9 else np.array([0.0, 0.0, 1.0]))


def held_wide_axis(size: Sequence[float], X_TO: np.ndarray, ratio: float = 1.5) -> np.ndarray | None:
    """The held box's wider cross-section axis (unit, tool frame), None for a squarish section.

    Of the two sides other than the longest (which points at the tip, see ``held_tip``), the
    wider one, when it is at least ``ratio`` times the narrower (a welder's 0.2 m against 0.1 m)."""
    dims = [float(v) for v in size]
    k = int(np.argmax(dims))
    i, j = [a for a in range(3) if a != k]
    if max(dims[i], dims[j]) < ratio * min(dims[i], dims[j]):
        return None
    wide = i if dims[i] >= dims[j] else j
    R = np.asarray(X_TO, dtype=float).reshape(4, 4)[:3, :3]
    return R[:, wide] / np.linalg.norm(R[:, wide])


def tool_tip_targets(obj: ObjectType, pose: Pose, tip_in_tool: Sequence[float],
                     axis_in_tool: Sequence[float] | None = None, clearance: float = 0.025,
                     band: float = 0.04, max_tilt: float = 0.6,
                     wide_in_tool: Sequence[float] | None = None) -> list[ToolTarget]:
    """A held tool's far end just above the top of ``obj`` (a mop on a spill, glue on paper),
    the tool pointing down within ``max_tilt`` rad; ``clearance`` keeps the tip clear of the
    planner's inflated surfaces (it works from ``clearance`` to ``clearance + band`` above).

    ``wide_in_tool``: the held tool's wider cross-section axis (``held_wide_axis``); then two
    more targets follow the free one, that axis along the object's x, then along its y (a
    welder's broad side turned away from the next part in a row, which it would touch)."""
    l, w, h = obj.size
    if obj.shape == "patch":   # a spill: anywhere well inside it
        hx, hy = max(0.5 * l - 0.15, XY_TOL), max(0.5 * w - 0.15, XY_TOL)
    else:
        hx = hy = max(0.5 * min(l, w) - 0.03, XY_TOL)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    half = (abs(c) * hx + abs(s) * hy, abs(s) * hx + abs(c) * hy, 0.5 * band)
    centre = (pose.x, pose.y, pose.z + h + clearance + 0.5 * band)
    align = ()
    if axis_in_tool is not None:
        a = np.asarray(axis_in_tool, dtype=float)
        align = ((tuple(a / np.linalg.norm(a)), _DOWN, 0.0, max_tilt),)
    point = tuple(float(v) for v in tip_in_tool)
    out = [_box_target("tool_tip", centre, half, align, point=point)]
    if wide_in_tool is not None:
        wide = np.asarray(wide_in_tool, dtype=float)
        wide = tuple(wide / np.linalg.norm(wide))
        for along, across in (("x", "y"), ("y", "x")):
            # perpendicular to the object's other horizontal axis: (near) along this one
            turn = ((wide, _axis(pose.yaw, across), _HALF_PI - ANGLE_TOL, _HALF_PI + ANGLE_TOL),)
            out.append(_box_target(f"tool_tip_wide_{along}", centre, half, align + turn, point=point))
    return out
