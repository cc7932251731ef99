"""Closing the gripper on what it grasps (drake_scenes.closing), on hand-made parts and on the
catalogue's own objects."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.geometry import Box, Cylinder
from pydrake.math import RigidTransform

from drake_scenes import robot_model as rm
from drake_scenes.closing import close_on
from drake_scenes.shapes import Part

pytestmark = pytest.mark.drake

# the middle of the fingers' span along the gripper's z axis
MID = rm.PALM_THICKNESS + 0.5 * rm.FINGER_LENGTH


def _box(size, at) -> Part:
    return Part("body", Box(*size), RigidTransform(list(at)))


def test_a_slim_box_between_the_fingers_is_gripped_by_both_pads():
    closing = close_on([_box((0.05, 0.06, 0.2), (0.0, 0.0, MID))], RigidTransform())
    assert closing.clear and closing.both_touch
    assert closing.opening == pytest.approx(0.06, abs=1e-6)
    assert closing.offset == pytest.approx(0.0, abs=1e-6)


def test_an_off_centre_wall_is_met_by_one_pad_first():
    # a 1.5 cm tray rim 2.25 cm off the axis: the left pad stops on its face, the right one meets nothing
    closing = close_on([_box((0.3, 0.015, 0.04), (0.0, 0.03, MID))], RigidTransform())
    assert closing.clear and not closing.both_touch
    assert closing.stops == pytest.approx((0.0375, 0.0), abs=1e-6)
    assert closing.opening == pytest.approx(0.075, abs=1e-6)


def test_a_finger_inside_a_solid_box_grasps_through_it():
    # the edge grasp of a wide solid box (a stool's top): one finger outside its edge, one 6.5 cm in
    edge = 0.5 * rm.GRIPPER_OPENING - 0.03
    closing = close_on([_box((0.6, 0.72, 0.4), (0.0, 0.36 - edge, MID - 0.2 + 0.03))], RigidTransform())
    assert not closing.clear
    assert closing.through[0] == pytest.approx(rm.FINGER_THICKNESS, abs=1e-6)   # the whole left finger
    assert closing.through[1] == 0.0


def test_parts_beside_the_fingers_are_not_in_their_way():
    # a cylinder 5 cm in front of the fingers' width and a box below their tips: nothing to close on
    parts = [Part("body", Cylinder(0.02, 0.2), RigidTransform([0.07, 0.0, MID])),
             _box((0.1, 0.1, 0.05), (0.0, 0.0, rm.PALM_THICKNESS + rm.FINGER_LENGTH + 0.03))]
    closing = close_on(parts, RigidTransform())
    assert closing.clear and closing.stops == (0.0, 0.0)


def test_the_object_pose_in_the_gripper_counts():
    # the same slim box, turned a quarter about the gripper's z: its 5 cm side now lies across
    from pydrake.math import RotationMatrix

    X = RigidTransform(RotationMatrix.MakeZRotation(np.pi / 2), [0.0, 0.01, 0.0])
    closing = close_on([_box((0.05, 0.06, 0.2), (0.0, 0.0, MID))], X)
    assert closing.stops == pytest.approx((0.035, 0.015), abs=1e-6)
    assert closing.offset == pytest.approx(0.01, abs=1e-6)
