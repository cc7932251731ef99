"""Robot model: UR5 kinematics against DH, self-collision at named poses, reach, q packing."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.geometry import SceneGraph
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import MinimumDistanceLowerBoundConstraint
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder

from drake_scenes import robot_model as rm

pytestmark = pytest.mark.drake

# Standard UR5 DH table, written out independently of the model module.
DH_D = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]
DH_A = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0]
DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]


class Robot:
    """A robot-only diagram (plant + scene graph) with a live plant context."""

    def __init__(self) -> None:
        builder = DiagramBuilder()
        self.plant: MultibodyPlant
        self.scene_graph: SceneGraph
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        self.handles = rm.add_mobile_ur5(self.plant)
        self.plant.Finalize()
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context: Context = self.plant.GetMyContextFromRoot(self.context)

    def set(self, q_arm, base=(0.0, 0.0, 0.0), level_z: float = 0.0) -> None:
        self.plant.SetPositions(self.plant_context, self.handles.full_q(np.r_[base, q_arm], level_z))

    def pose(self, frame) -> RigidTransform:
        return frame.CalcPoseInWorld(self.plant_context)

    def query(self):
        return self.plant.get_geometry_query_input_port().Eval(self.plant_context)

    def body_of(self, geometry_id) -> str:
        frame_id = self.scene_graph.model_inspector().GetFrameId(geometry_id)
        return self.plant.GetBodyFromFrameId(frame_id).name()


@pytest.fixture(scope="module")
def robot() -> Robot:
    return Robot()


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def expected_flange(base_xyz_yaw, level_z: float, q_arm) -> np.ndarray:
    """World pose of the flange: base pose, mast mount (yawed by pi), then UR5 DH."""
    x, y, yaw = base_xyz_yaw
    T = RigidTransform(RotationMatrix.MakeZRotation(yaw), [x, y, level_z]).GetAsMatrix4()
    T = T @ RigidTransform(RotationMatrix.MakeZRotation(math.pi), [rm.ARM_MOUNT_X, 0.0, rm.ARM_MOUNT_HEIGHT]).GetAsMatrix4()
    for theta, d, a, alpha in zip(q_arm, DH_D, DH_A, DH_ALPHA):
        T = T @ dh_transform(theta, d, a, alpha)
    return T


def rotation_error(R_a: np.ndarray, R_b: np.ndarray) -> float:
    cos_angle = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return math.acos(max(-1.0, min(1.0, cos_angle)))


def test_flange_and_tool_match_ur5_dh(robot: Robot) -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        base = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-2 * math.pi, 2 * math.pi))
        level_z = rng.uniform(0.0, 1.0)
        q_arm = rng.uniform(-2 * math.pi, 2 * math.pi, 6)
        robot.set(q_arm, base, level_z)
        T_expected = expected_flange(base, level_z, q_arm)

        X_flange = robot.pose(robot.handles.flange_frame)
        assert np.linalg.norm(X_flange.translation() - T_expected[:3, 3]) < 1e-6
        assert rotation_error(X_flange.rotation().matrix(), T_expected[:3, :3]) < 1e-6

        # Tool frame: same orientation as the flange, TOOL_OFFSET out along its z.
        X_tool = robot.pose(robot.handles.tool_frame)
        p_tool = T_expected[:3, 3] + rm.TOOL_OFFSET * T_expected[:3, 2]
        assert np.linalg.norm(X_tool.translation() - p_tool) < 1e-6
        assert rotation_error(X_tool.rotation().matrix(), T_expected[:3, :3]) < 1e-6


def test_urdf_writes_angles_at_full_precision() -> None:
    text = rm.robot_urdf()
    assert repr(math.pi / 2) in text and repr(math.pi) in text
    assert "1.5708 " not in text and '1.5708"' not in text


def colliding_pairs(robot: Robot) -> set[tuple[str, str]]:
    pairs = robot.query().ComputePointPairPenetration()
    return {tuple(sorted((robot.body_of(p.id_A), robot.body_of(p.id_B)))) for p in pairs}


@pytest.mark.parametrize("name", ["Q_TUCKED", "Q_READY"])
def test_named_poses_are_free_of_self_collision(robot: Robot, name: str) -> None:
    robot.set(getattr(rm, name))
    assert colliding_pairs(robot) == set()
    assert not robot.query().HasCollisions()
    # Usable as an IK constraint: 1 cm between every unfiltered pair of robot links.
    constraint = MinimumDistanceLowerBoundConstraint(robot.plant, 0.01, robot.plant_context)
    q = robot.plant.GetPositions(robot.plant_context)
    assert constraint.CheckSatisfied(q)


def test_arm_folded_into_base_collides(robot: Robot) -> None:
    # shoulder_lift = +pi/2 swings the upper arm straight down into the mast and chassis.
    robot.set([0.0, math.pi / 2, 0.0, 0.0, 0.0, 0.0])
    assert robot.query().HasCollisions()
    assert any(rm.BASE_LINK in pair for pair in colliding_pairs(robot))


def test_tucked_arm_stays_over_the_base(robot: Robot) -> None:
    robot.set(rm.Q_TUCKED)
    half_length, half_width = rm.BASE_FOOTPRINT[0] / 2, rm.BASE_FOOTPRINT[1] / 2
    for body_name in rm.ARM_LINKS + (rm.GRIPPER_LINK,):
        p = robot.pose(robot.plant.GetBodyByName(body_name).body_frame()).translation()
        assert abs(p[0]) < half_length and abs(p[1]) < half_width, body_name
        assert rm.BASE_HEIGHT < p[2] < 1.0, body_name


def test_ready_pose_is_in_front_at_grasp_height(robot: Robot) -> None:
    robot.set(rm.Q_READY)
    X = robot.pose(robot.handles.tool_frame)
    assert X.translation()[0] > rm.BASE_FOOTPRINT[0] / 2
    assert abs(X.translation()[2] - 0.8) < 0.05
    assert X.rotation().matrix()[:, 2] @ np.array([1.0, 0.0, 0.0]) > 0.99  # gripper points ahead


def test_reach_envelope(robot: Robot) -> None:
    # Highest tool point: shoulder + straight upper arm and forearm + the best tilt of the
    # two wrist offsets (d5 and d6 + tool offset, at right angles).
    z_shoulder = rm.ARM_MOUNT_HEIGHT + DH_D[0]
    z_bound = z_shoulder + abs(DH_A[1]) + abs(DH_A[2]) + math.hypot(DH_D[4], DH_D[5] + rm.TOOL_OFFSET)
    assert z_bound < 1.65  # the top of a fridge (~1.8 m) must stay out of reach from the floor

    rng = np.random.default_rng(3)
    heights = []
    for _ in range(2000):
        robot.set(rng.uniform(-2 * math.pi, 2 * math.pi, 6))
        heights.append(robot.pose(robot.handles.tool_frame).translation()[2])
    assert max(heights) <= z_bound + 1e-9
    assert max(heights) > 1.4  # ...while 1.4 m shelves are reachable

    # Arm straight up, wrist_1 tilted so that d5 and the tool offset share the climb.
    tilt = math.atan2(DH_D[5] + rm.TOOL_OFFSET, DH_D[4])
    robot.set([0.0, -math.pi / 2, 0.0, tilt - math.pi / 2, math.pi / 2, 0.0])
    assert robot.pose(robot.handles.tool_frame).translation()[2] == pytest.approx(z_bound, abs=1e-9)


def test_level_joint_lifts_the_tool_rigidly(robot: Robot) -> None:
    rng = np.random.default_rng(11)
    for _ in range(5):
        q_arm = rng.uniform(-math.pi, math.pi, 6)
        base = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-math.pi, math.pi))
        robot.set(q_arm, base, 0.0)
        X0 = robot.pose(robot.handles.tool_frame)
        robot.set(q_arm, base, 0.4)
        X1 = robot.pose(robot.handles.tool_frame)
        assert np.allclose(X1.translation() - X0.translation(), [0.0, 0.0, 0.4], atol=1e-12)
        assert rotation_error(X0.rotation().matrix(), X1.rotation().matrix()) < 1e-12


def test_full_q_split_q_round_trip(robot: Robot) -> None:
    h = robot.handles
    q_base_arm = np.array([1.5, -2.0, 0.7, 0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
    q = h.full_q(q_base_arm, 0.45)
    assert q.shape == (robot.plant.num_positions(),)
    assert q[h.level_q_index] == 0.45
    assert list(q[list(h.base_q_indices)]) == [1.5, -2.0, 0.7]
    back, level_z = h.split_q(q)
    np.testing.assert_array_equal(back, q_base_arm)
    assert level_z == 0.45

    # The joint objects agree with the indices the handles report.
    robot.plant.SetPositions(robot.plant_context, q)
    assert h.arm_joints[2].GetOnePosition(robot.plant_context) == 0.3
    assert h.base_joints[2].GetOnePosition(robot.plant_context) == 0.7
    assert h.level_joint.GetOnePosition(robot.plant_context) == 0.45

    others = np.arange(robot.plant.num_positions(), dtype=float) + 100.0
    q2 = h.full_q(q_base_arm, 0.45, q_others=others)
    np.testing.assert_array_equal(h.split_q(q2)[0], q_base_arm)
    with pytest.raises(ValueError):
        h.full_q(q_base_arm[:6], 0.0)


def test_handles_need_a_finalized_plant() -> None:
    plant = MultibodyPlant(0.0)
    handles = rm.add_mobile_ur5(plant)
    assert handles.tool_frame.name() == rm.TOOL_FRAME_NAME
    with pytest.raises(RuntimeError, match="Finalize"):
        _ = handles.arm_q_indices


def _pad_faces(robot: Robot) -> list[float]:
    """Each pad's inner face, as its offset along the tool frame's y axis."""
    X_WT = robot.pose(robot.handles.tool_frame)
    faces = []
    for link in rm.FINGER_LINKS:
        X_WF = robot.pose(robot.plant.GetBodyByName(link).body_frame())
        faces.append(float((X_WT.inverse() @ X_WF).translation()[1]))
    return faces


def test_fingers_open_and_close_on_their_joints(robot: Robot) -> None:
    assert [j.name() for j in robot.handles.finger_joints] == list(rm.FINGER_JOINTS)
    # by default the pads stand GRIPPER_OPENING apart, symmetric about the tool axis
    robot.set(rm.Q_READY)
    left, right = _pad_faces(robot)
    assert left == pytest.approx(0.5 * rm.GRIPPER_OPENING, abs=1e-9)
    assert right == pytest.approx(-0.5 * rm.GRIPPER_OPENING, abs=1e-9)
    for opening in (0.0, 0.052, rm.GRIPPER_MAX_OPENING):
        robot.plant.SetPositions(robot.plant_context, robot.handles.full_q(np.r_[0.0, 0.0, 0.0, rm.Q_READY], 0.0,
                                                                            opening=opening))
        left, right = _pad_faces(robot)
        assert left - right == pytest.approx(opening, abs=1e-9)
        assert left == pytest.approx(-right, abs=1e-9)
    with pytest.raises(ValueError, match="opening"):
        robot.handles.full_q(np.r_[0.0, 0.0, 0.0, rm.Q_READY], 0.0, opening=0.2)


def test_each_finger_is_one_box_outside_the_opening(robot: Robot) -> None:
    # one 2 cm box a finger, its inner face on the joint's frame: closed, the two meet on the tool
    # axis, and nothing of the hand reports a collision (the fingers share the hand's filter group)
    inspector = robot.scene_graph.model_inspector()
    for link, side in zip(rm.FINGER_LINKS, ("left", "right")):
        (g,) = robot.plant.GetCollisionGeometriesForBody(robot.plant.GetBodyByName(link))
        assert inspector.GetName(g).split("::")[-1] == f"finger_{side}"
        assert inspector.GetShape(g).depth() == pytest.approx(rm.FINGER_THICKNESS)
    robot.plant.SetPositions(robot.plant_context, robot.handles.full_q(np.r_[0.0, 0.0, 0.0, rm.Q_READY], 0.0,
                                                                        opening=0.0))
    assert colliding_pairs(robot) == set()
