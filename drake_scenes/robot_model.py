"""Mobile manipulator model: Husky-sized wheeled base, UR5-kinematics arm, parallel gripper.

The URDF is generated here (numbers written with ``repr`` at full precision) and
parsed into a MultibodyPlant; Drake's own downloadable models are never used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Frame,
    Joint,
    ModelInstanceIndex,
    RigidBody,
)

from tamp.stance import WHEELS

ROBOT_URDF_NAME = "mobile_ur5"

BASE_JOINTS = ("base_x", "base_y", "base_yaw")
LEVEL_JOINT = "base_z"
# The base's pitch about its own y axis (nose up positive), pivoting on the floor under the base's
# centre (the middle of the axles' contact line): a stance value like the level height, set from a
# ramp's surface (tamp.stance) and 0 everywhere else.
PITCH_JOINT = "base_pitch"
PITCH_LIMITS = (-0.5, 0.5)
HEADING_LINK = "base_heading_link"
ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")

BASE_LINK = "base_link"
ARM_BASE_LINK = "ur_base_link"
ARM_LINKS = (
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
GRIPPER_LINK = "gripper_link"
# Two prismatic fingers on the gripper, each joint's value the distance of its pad's face from the
# tool axis (half the opening): 0 closed, GRIPPER_MAX_OPENING / 2 wide open.
FINGER_JOINTS = ("finger_left", "finger_right")
FINGER_LINKS = ("finger_left_link", "finger_right_link")
FLANGE_LINK = "wrist_3_link"
TOOL_FRAME_NAME = "tool_frame"

# UR5 DH parameters (Universal Robots' published values).
UR5_DH_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
UR5_DH_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
UR5_DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)

# Base (Husky A200 outer dimensions) and mast.
BASE_FOOTPRINT = (0.99, 0.67)
BASE_HEIGHT = 0.39
ARM_MOUNT_X = 0.30
ARM_MOUNT_HEIGHT = 0.50
# UR5 reach from the shoulder axis (|a2| + |a3| + wrist offsets), flange centre.
ARM_MAX_REACH = 0.85

# Gripper: palm on the flange, two prismatic fingers (Robotiq 2F-140-like: 0-14 cm between the
# pads), tool frame between the fingertips. GRIPPER_OPENING is the open gripper's: how far apart the
# pads stand while nothing is held (and, until grasps close them, while something is).
GRIPPER_OPENING = 0.13
GRIPPER_MAX_OPENING = 0.14
PALM_THICKNESS = 0.03
FINGER_LENGTH = 0.08
FINGER_THICKNESS = 0.02
FINGER_WIDTH = 0.03    # along the gripper's x
_FINGER_SIZE = (FINGER_WIDTH, FINGER_THICKNESS, FINGER_LENGTH)
_FINGER_Z = PALM_THICKNESS + 0.5 * FINGER_LENGTH   # a finger box's centre on the gripper's z
FINGER_PAD = 0.005     # the inner 5 mm of each finger, its pad: the only part that may touch what it holds
TOOL_OFFSET = 0.08  # tool frame origin along the flange z axis

BASE_MAX_SPEED = 1.0
BASE_MAX_YAW_RATE = 2.0
ARM_MAX_JOINT_SPEED = math.pi  # UR5 rating: 180 deg/s on every joint

BASE_XY_LIMIT = 100.0
BASE_YAW_LIMIT = 4.0 * math.pi
LEVEL_Z_LIMITS = (0.0, 2.5)
ARM_JOINT_LIMIT = 2.0 * math.pi

# Arm driving pose: upper arm pointing back just above level, forearm folded forward
# beside it, gripper lying back along them; all of it over the base, below 0.9 m.
Q_TUCKED = np.array([0.0, -3.0, 2.8, -3.1, math.pi / 2, 0.0])
# Arm forward: tool frame at (0.85, 0, 0.80) in the base frame, gripper pointing ahead,
# fingers closing along the base's y axis (an IK solution, rounded to 1e-4).
Q_READY = np.array([-0.2854, -1.5745, 1.8841, -0.3096, 1.2854, -math.pi / 2])

_DUMMY_MASS = 1e-3
_DUMMY_INERTIA = 1e-6

_COLOURS = {
    "chassis": (0.95, 0.75, 0.1, 1.0),
    "wheel": (0.1, 0.1, 0.1, 1.0),
    "mast": (0.35, 0.35, 0.38, 1.0),
    "arm": (0.72, 0.78, 0.85, 1.0),
    "joint": (0.2, 0.4, 0.65, 1.0),
    "gripper": (0.25, 0.25, 0.28, 1.0),
}


def _num(value: float) -> str:
    # Near-zero products like cos(pi/2) * d would only add noise to the file.
    value = float(value)
    return "0.0" if abs(value) < 1e-15 else repr(value)


def _vec(values: Sequence[float]) -> str:
    return " ".join(_num(v) for v in values)


def _origin(xyz: Sequence[float] = (0.0, 0.0, 0.0), rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> str:
    return f'<origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>'


# rpy that turns a shape's z axis onto the link's x or y axis.
_ALONG = {"x": (0.0, math.pi / 2, 0.0), "y": (math.pi / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}


@dataclass(frozen=True)
class _Shape:
    name: str
    kind: str  # "box" | "cylinder" | "sphere"
    size: tuple[float, ...]  # box (x, y, z); cylinder (radius, length); sphere (radius,)
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    colour: str

    def geometry_xml(self) -> str:
        if self.kind == "box":
            return f'<box size="{_vec(self.size)}"/>'
        if self.kind == "cylinder":
            return f'<cylinder radius="{_num(self.size[0])}" length="{_num(self.size[1])}"/>'
        return f'<sphere radius="{_num(self.size[0])}"/>'


def _cyl(name: str, radius: float, axis: str, centre: Sequence[float], lo: float, hi: float, colour: str) -> _Shape:
    """Cylinder along a link axis spanning [lo, hi] on that axis, through ``centre`` elsewhere."""
    i = "xyz".index(axis)
    xyz = list(centre)
    xyz[i] = 0.5 * (lo + hi)
    return _Shape(name, "cylinder", (radius, hi - lo), tuple(xyz), _ALONG[axis], colour)


def _box(name: str, size: Sequence[float], xyz: Sequence[float], colour: str) -> _Shape:
    return _Shape(name, "box", tuple(size), tuple(xyz), (0.0, 0.0, 0.0), colour)


def _inertial(mass: float, ixx: float, iyy: float, izz: float, com: Sequence[float] = (0.0, 0.0, 0.0)) -> str:
    return (
        f"<inertial>{_origin(com)}<mass value=\"{_num(mass)}\"/>"
        f'<inertia ixx="{_num(ixx)}" ixy="0" ixz="0" iyy="{_num(iyy)}" iyz="0" izz="{_num(izz)}"/></inertial>'
    )


def _box_inertial(mass: float, size: Sequence[float], com: Sequence[float] = (0.0, 0.0, 0.0)) -> str:
    x, y, z = size
    k = mass / 12.0
    return _inertial(mass, k * (y * y + z * z), k * (x * x + z * z), k * (x * x + y * y), com)


def _link(name: str, inertial: str, shapes: Sequence[_Shape] = ()) -> str:
    parts = [f'  <link name="{name}">', f"    {inertial}"]
    for s in shapes:
        parts.append(
            f'    <visual name="{s.name}">{_origin(s.xyz, s.rpy)}<geometry>{s.geometry_xml()}</geometry>'
            f'<material name="{s.colour}"/></visual>'
        )
        parts.append(
            f'    <collision name="{s.name}">{_origin(s.xyz, s.rpy)}<geometry>{s.geometry_xml()}</geometry></collision>'
        )
    parts.append("  </link>")
    return "\n".join(parts)


def _dummy_link(name: str) -> str:
    return _link(name, _inertial(_DUMMY_MASS, _DUMMY_INERTIA, _DUMMY_INERTIA, _DUMMY_INERTIA))


def _joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: Sequence[float] = (0.0, 0.0, 0.0),
    rpy: Sequence[float] = (0.0, 0.0, 0.0),
    axis: Sequence[float] = (0.0, 0.0, 1.0),
    limits: tuple[float, float] | None = None,
    velocity: float | None = None,
    effort: float = 1000.0,
) -> str:
    parts = [f'  <joint name="{name}" type="{kind}">', f'    <parent link="{parent}"/><child link="{child}"/>']
    parts.append(f"    {_origin(xyz, rpy)}")
    if kind != "fixed":
        parts.append(f'    <axis xyz="{_vec(axis)}"/>')
        lo, hi = limits if limits is not None else (-1e6, 1e6)
        vel = velocity if velocity is not None else 10.0
        parts.append(f'    <limit lower="{_num(lo)}" upper="{_num(hi)}" velocity="{_num(vel)}" effort="{_num(effort)}"/>')
    parts.append("  </joint>")
    return "\n".join(parts)


def _filter_group(name: str, links: Sequence[str]) -> str:
    members = "".join(f'<drake:member link="{link}"/>' for link in links)
    return (
        f'  <drake:collision_filter_group name="{name}">{members}'
        f'<drake:ignored_collision_filter_group name="{name}"/></drake:collision_filter_group>'
    )


def _base_shapes() -> list[_Shape]:
    length, width = BASE_FOOTPRINT
    wheel_r, wheel_w, axle = WHEELS.radius, WHEELS.width, WHEELS.axle_x
    # Chassis between the wheels, 10 cm ground clearance; wheels float WHEELS.lift (5 mm) above
    # z = 0 so that a floor at z = 0 never touches the robot.
    chassis_w = width - 2.0 * wheel_w
    chassis_lo = 0.10
    shapes = [
        _box("chassis", (length, chassis_w, BASE_HEIGHT - chassis_lo), (0.0, 0.0, 0.5 * (BASE_HEIGHT + chassis_lo)), "chassis"),
    ]
    for sx, tag_x in ((1.0, "front"), (-1.0, "rear")):
        for sy, tag_y in ((1.0, "left"), (-1.0, "right")):
            y = sy * (0.5 * width - 0.5 * wheel_w)
            shapes.append(
                _cyl(f"wheel_{tag_x}_{tag_y}", wheel_r, "y", (sx * axle, 0.0, WHEELS.centre_z), y - 0.5 * wheel_w, y + 0.5 * wheel_w, "wheel")
            )
    mast = 0.16
    shapes.append(
        _box("mast", (mast, mast, ARM_MOUNT_HEIGHT - BASE_HEIGHT), (ARM_MOUNT_X, 0.0, 0.5 * (ARM_MOUNT_HEIGHT + BASE_HEIGHT)), "mast")
    )
    return shapes


def _arm_shapes() -> dict[str, list[_Shape]]:
    """Primitive geometry per arm link, in the link frames described in ``robot_urdf``."""
    a2, a3 = UR5_DH_A[1], UR5_DH_A[2]
    d4 = UR5_DH_D[3]
    # Physical lateral offsets along the (parallel) shoulder/elbow/wrist_1 axes of a
    # real UR5; DH folds them into d4 = 0.13585 - 0.1197 + 0.093.
    upper_plane = 0.13585
    fore_plane = upper_plane - 0.1197
    r_upper, r_fore, r_wrist = 0.06, 0.04, 0.04
    return {
        ARM_BASE_LINK: [_cyl("ur_base", 0.075, "z", (0, 0, 0), 0.0, 0.025, "joint")],
        "shoulder_link": [_cyl("shoulder", 0.06, "z", (0, 0, 0), -0.075, 0.07, "joint")],
        "upper_arm_link": [
            _cyl("shoulder_housing", r_upper, "z", (0, 0, 0), 0.06, upper_plane + 0.06, "joint"),
            _cyl("upper_arm", r_upper, "x", (0, 0, upper_plane), a2, 0.0, "arm"),
            _cyl("elbow_housing_upper", r_upper, "z", (a2, 0, 0), 0.075, upper_plane + 0.06, "joint"),
        ],
        "forearm_link": [
            _cyl("elbow_housing_fore", 0.05, "z", (0, 0, 0), fore_plane - 0.05, 0.075, "joint"),
            _cyl("forearm", r_fore, "x", (0, 0, fore_plane), a3, 0.0, "arm"),
            _cyl("forearm_end", r_wrist, "z", (a3, 0, 0), fore_plane - 0.045, d4 - 0.06, "joint"),
        ],
        "wrist_1_link": [_cyl("wrist_1", r_wrist, "z", (0, 0, 0), -0.055, 0.05, "joint")],
        "wrist_2_link": [_cyl("wrist_2", r_wrist, "z", (0, 0, 0), -0.06, 0.045, "joint")],
        "wrist_3_link": [_cyl("wrist_3", r_wrist, "z", (0, 0, 0), -0.045, 0.0, "arm")],
    }


def _gripper_shapes() -> list[_Shape]:
    palm_w = GRIPPER_OPENING + 2.0 * FINGER_THICKNESS
    return [_box("palm", (0.05, palm_w, PALM_THICKNESS), (0.0, 0.0, 0.5 * PALM_THICKNESS), "gripper")]


def _finger_shapes(side: str) -> list[_Shape]:
    """One finger in its link's frame, whose origin is on the pad's face (the link's y axis points
    out, away from the other finger). One box: its inner FINGER_PAD of thickness is the pad
    (`closing`, the audit: a contact there is the grip, anywhere else it is not)."""
    return [_box(f"finger_{side}", _FINGER_SIZE, (0.0, 0.5 * FINGER_THICKNESS, _FINGER_Z), "gripper")]


def robot_urdf(pitch: bool = True, fingers: bool = True) -> str:
    """Return the URDF text of the mobile manipulator (`pitch`: with the base's pitch joint;
    without it the yaw joint carries the base link itself, as before the ramp's surface was
    followed: the IK and the planner's level-ground checker, whose numerics stay as they were;
    `fingers`: the fingers on their prismatic joints, else welded at the open gripper, for the
    same reason: two more decision variables, even fixed ones, move IK's solutions).

    Arm link i's frame is DH frame i times (Tx(a_i) Rx(alpha_i))^-1, i.e. its z axis is
    joint i's axis, so ``wrist_3_link`` is exactly DH frame 6 (the tool flange) and
    ``ur_base_link`` is DH frame 0, yawed by pi on the base so that q = 0 points forward.
    """
    lines = ['<?xml version="1.0"?>', f'<robot name="{ROBOT_URDF_NAME}" xmlns:drake="http://drake.mit.edu">']
    for name, rgba in _COLOURS.items():
        lines.append(f'  <material name="{name}"><color rgba="{_vec(rgba)}"/></material>')

    lines.append('  <link name="world"/>')
    for link in ("base_x_link", "base_y_link", "base_z_link"):
        lines.append(_dummy_link(link))
    lines.append(_joint("base_x", "prismatic", "world", "base_x_link", axis=(1, 0, 0),
                        limits=(-BASE_XY_LIMIT, BASE_XY_LIMIT), velocity=BASE_MAX_SPEED))
    lines.append(_joint("base_y", "prismatic", "base_x_link", "base_y_link", axis=(0, 1, 0),
                        limits=(-BASE_XY_LIMIT, BASE_XY_LIMIT), velocity=BASE_MAX_SPEED))
    lines.append(_joint(LEVEL_JOINT, "prismatic", "base_y_link", "base_z_link", axis=(0, 0, 1),
                        limits=LEVEL_Z_LIMITS, velocity=0.5))
    if pitch:
        lines.append(_dummy_link(HEADING_LINK))
    lines.append(_joint("base_yaw", "revolute", "base_z_link", HEADING_LINK if pitch else BASE_LINK,
                        axis=(0, 0, 1), limits=(-BASE_YAW_LIMIT, BASE_YAW_LIMIT), velocity=BASE_MAX_YAW_RATE))
    if pitch:
        # about -y: a positive angle lifts the nose
        lines.append(_joint(PITCH_JOINT, "revolute", HEADING_LINK, BASE_LINK, axis=(0, -1, 0),
                            limits=PITCH_LIMITS, velocity=1.0))

    length, width = BASE_FOOTPRINT
    lines.append(_link(BASE_LINK, _box_inertial(50.0, (length, width, BASE_HEIGHT), (0, 0, 0.5 * BASE_HEIGHT)), _base_shapes()))
    lines.append(_joint("arm_mount", "fixed", BASE_LINK, ARM_BASE_LINK,
                        xyz=(ARM_MOUNT_X, 0.0, ARM_MOUNT_HEIGHT), rpy=(0.0, 0.0, math.pi)))

    shapes = _arm_shapes()
    lines.append(_link(ARM_BASE_LINK, _inertial(4.0, 0.0072, 0.0072, 0.0113), shapes[ARM_BASE_LINK]))
    masses = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879)
    parent = ARM_BASE_LINK
    for i, (joint, link, mass) in enumerate(zip(ARM_JOINTS, ARM_LINKS, masses)):
        # Joint i+1 origin in link i's frame: Tx(a_i) Rx(alpha_i) Tz(d_{i+1}) (link 0 = DH 0).
        a_prev = UR5_DH_A[i - 1] if i > 0 else 0.0
        alpha_prev = UR5_DH_ALPHA[i - 1] if i > 0 else 0.0
        d = UR5_DH_D[i]
        xyz = (a_prev, -math.sin(alpha_prev) * d, math.cos(alpha_prev) * d)
        inertia = 0.01 * mass
        lines.append(_link(link, _inertial(mass, inertia, inertia, inertia), shapes[link]))
        lines.append(_joint(joint, "revolute", parent, link, xyz=xyz, rpy=(alpha_prev, 0.0, 0.0),
                            limits=(-ARM_JOINT_LIMIT, ARM_JOINT_LIMIT), velocity=ARM_MAX_JOINT_SPEED, effort=150.0))
        parent = link

    gripper = _gripper_shapes()
    lines.append(_link(GRIPPER_LINK, _inertial(0.6, 0.001, 0.001, 0.001, (0, 0, 0.04)), gripper))
    lines.append(_joint("gripper_mount", "fixed", FLANGE_LINK, GRIPPER_LINK))
    for joint, link, side, sign in zip(FINGER_JOINTS, FINGER_LINKS, ("left", "right"), (1.0, -1.0)):
        # the right finger's link is turned half a turn about z, so that both open along their +y
        lines.append(_link(link, _box_inertial(0.05, _FINGER_SIZE), _finger_shapes(side)))
        rpy = (0.0, 0.0, 0.0 if sign > 0 else math.pi)
        if fingers:
            lines.append(_joint(joint, "prismatic", GRIPPER_LINK, link, rpy=rpy, axis=(0, 1, 0),
                                limits=(0.0, 0.5 * GRIPPER_MAX_OPENING), velocity=0.15, effort=100.0))
        else:
            lines.append(_joint(joint, "fixed", GRIPPER_LINK, link, xyz=(0.0, sign * finger_q(GRIPPER_OPENING), 0.0),
                                rpy=rpy))

    # Pairs that touch (or sit a few mm apart) by construction; anything else
    # the arm can hit, including the base, stays checked.
    lines.append(_filter_group("mount", (BASE_LINK, ARM_BASE_LINK, "shoulder_link")))
    lines.append(_filter_group("shoulder", (ARM_BASE_LINK, "shoulder_link", "upper_arm_link")))
    lines.append(_filter_group("elbow", ("upper_arm_link", "forearm_link")))
    # wrist_2 circles the forearm's end at >= 13 mm whatever q4 is, so filtering it costs nothing.
    lines.append(_filter_group("wrist", ("forearm_link", "wrist_1_link", "wrist_2_link")))
    lines.append(_filter_group("hand", ("wrist_1_link", "wrist_2_link", "wrist_3_link", GRIPPER_LINK) + FINGER_LINKS))
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


@dataclass
class RobotHandles:
    """Handles to the robot inside a plant; q indices are valid once the plant is finalized."""

    plant: MultibodyPlant
    model_instance: ModelInstanceIndex
    base_body: RigidBody
    gripper_body: RigidBody
    flange_frame: Frame
    tool_frame: Frame
    base_joints: tuple[Joint, Joint, Joint]
    level_joint: Joint
    arm_joints: tuple[Joint, ...]
    pitch_joint: Joint | None          # None: a model without the pitch joint (robot_urdf(pitch=False))
    finger_joints: tuple[Joint, ...] = ()   # left, right (FINGER_JOINTS); () when welded open

    def _require_finalized(self) -> None:
        if not self.plant.is_finalized():
            raise RuntimeError("RobotHandles: q indices need a finalized plant; call plant.Finalize() first")

    @property
    def base_q_indices(self) -> tuple[int, int, int]:
        """Indices of (x, y, yaw) in the plant's q."""
        self._require_finalized()
        return tuple(j.position_start() for j in self.base_joints)  # type: ignore[return-value]

    @property
    def level_q_index(self) -> int:
        """Index of the level joint base_z in the plant's q."""
        self._require_finalized()
        return self.level_joint.position_start()

    @property
    def pitch_q_index(self) -> int | None:
        """Index of the base's pitch joint in the plant's q (None without one)."""
        self._require_finalized()
        return None if self.pitch_joint is None else self.pitch_joint.position_start()

    @property
    def arm_q_indices(self) -> tuple[int, ...]:
        """Indices of the six arm joints in the plant's q."""
        self._require_finalized()
        return tuple(j.position_start() for j in self.arm_joints)

    @property
    def finger_q_indices(self) -> tuple[int, ...]:
        """Indices of the two finger joints in the plant's q."""
        self._require_finalized()
        return tuple(j.position_start() for j in self.finger_joints)

    @property
    def base_arm_q_indices(self) -> tuple[int, ...]:
        """Indices of the 9 planning coordinates (x, y, yaw, arm) in the plant's q."""
        return self.base_q_indices + self.arm_q_indices

    def full_q(self, q_base_arm: Sequence[float], level_z: float, q_others: Sequence[float] | None = None,
               pitch: float = 0.0, opening: float = GRIPPER_OPENING) -> np.ndarray:
        """Plant q from (x, y, yaw, 6 arm joints), level_z, the base's pitch (0: level ground) and
        the gripper's opening (the distance between the pads); other entries from q_others or plant
        defaults."""
        q_base_arm = np.asarray(q_base_arm, dtype=float).reshape(-1)
        if q_base_arm.shape != (9,):
            raise ValueError(f"q_base_arm must have 9 entries (x, y, yaw, 6 arm joints), got {q_base_arm.shape[0]}")
        self._require_finalized()
        n = self.plant.num_positions()
        if q_others is None:
            q = np.array(self.plant.GetDefaultPositions(), dtype=float)
        else:
            q = np.array(q_others, dtype=float).reshape(-1)
            if q.shape != (n,):
                raise ValueError(f"q_others must have the plant's {n} positions, got {q.shape[0]}")
        q[list(self.base_arm_q_indices)] = q_base_arm
        q[self.level_q_index] = float(level_z)
        if self.pitch_joint is not None:
            q[self.pitch_q_index] = _pitch(pitch)
        elif pitch != 0.0:
            raise ValueError(f"base pitch {float(pitch):.3f} rad on a model without the pitch joint")
        if self.finger_joints:
            q[list(self.finger_q_indices)] = finger_q(opening)
        elif is_closed(opening):
            raise ValueError(f"gripper opening {float(opening):.3f} m on a model whose fingers are welded open")
        return q

    def split_q(self, q: Sequence[float], with_pitch: bool = False) -> tuple:
        """Inverse of full_q: (x, y, yaw, 6 arm joints) and level_z from a plant q (and the pitch,
        `with_pitch`)."""
        q = np.asarray(q, dtype=float).reshape(-1)
        self._require_finalized()
        if q.shape != (self.plant.num_positions(),):
            raise ValueError(f"q must have the plant's {self.plant.num_positions()} positions, got {q.shape[0]}")
        out = q[list(self.base_arm_q_indices)].copy(), float(q[self.level_q_index])
        if not with_pitch:
            return out
        return out + (0.0 if self.pitch_joint is None else float(q[self.pitch_q_index]),)


def is_closed(opening: float) -> bool:
    """Whether the pads stand closer than the open gripper's GRIPPER_OPENING."""
    return abs(float(opening) - GRIPPER_OPENING) > 1e-9


def finger_q(opening: float) -> float:
    """Each finger joint's value for an opening (m between the pads)."""
    o = float(opening)
    if not -1e-9 <= o <= GRIPPER_MAX_OPENING + 1e-9:
        raise ValueError(f"gripper opening {o:.3f} m outside 0..{GRIPPER_MAX_OPENING} m")
    return 0.5 * min(max(o, 0.0), GRIPPER_MAX_OPENING)


def finger_boxes(opening: float) -> list[tuple[tuple[float, float, float], RigidTransform]]:
    """Each finger (left, right) as a box: its size and its pose in the gripper body's frame, the
    pads `opening` apart (what the finger joints put there)."""
    half = finger_q(opening) + 0.5 * FINGER_THICKNESS
    return [(_FINGER_SIZE, RigidTransform([0.0, sign * half, _FINGER_Z])) for sign in (1.0, -1.0)]


def _pitch(pitch: float) -> float:
    """A pitch the joint takes (a stance off a ramp's surface past the limits is a caller's bug)."""
    p = float(pitch)
    if not PITCH_LIMITS[0] - 1e-9 <= p <= PITCH_LIMITS[1] + 1e-9:
        raise ValueError(f"base pitch {p:.3f} rad outside the joint's limits {PITCH_LIMITS}")
    return p


def add_mobile_ur5(plant: MultibodyPlant, pitch: bool = True, fingers: bool = True) -> RobotHandles:
    """Parse the robot (`pitch`: with the base's pitch joint; `fingers`: with the fingers' joints,
    robot_urdf) into an unfinalized plant and return its handles."""
    (model,) = Parser(plant).AddModelsFromString(robot_urdf(pitch, fingers), "urdf")
    gripper_body = plant.GetBodyByName(GRIPPER_LINK, model)
    tool_frame = plant.AddFrame(
        FixedOffsetFrame(TOOL_FRAME_NAME, gripper_body.body_frame(), RigidTransform([0.0, 0.0, TOOL_OFFSET]), model)
    )
    finger_joints = tuple(plant.GetJointByName(n, model) for n in FINGER_JOINTS) if fingers else ()
    for j in finger_joints:
        j.set_default_positions([finger_q(GRIPPER_OPENING)])
    return RobotHandles(
        plant=plant,
        model_instance=model,
        base_body=plant.GetBodyByName(BASE_LINK, model),
        gripper_body=gripper_body,
        flange_frame=plant.GetFrameByName(FLANGE_LINK, model),
        tool_frame=tool_frame,
        base_joints=tuple(plant.GetJointByName(n, model) for n in BASE_JOINTS),  # type: ignore[arg-type]
        level_joint=plant.GetJointByName(LEVEL_JOINT, model),
        arm_joints=tuple(plant.GetJointByName(n, model) for n in ARM_JOINTS),
        pitch_joint=plant.GetJointByName(PITCH_JOINT, model) if pitch else None,
        finger_joints=finger_joints,
    )
