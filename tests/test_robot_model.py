"""Tests of ssmcheck.robot.model: loading URDFs and named robots, limits, frames, errors."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from ssmcheck.errors import RobotModelError
from ssmcheck.robot import JointLimit, load_robot
from ssmcheck.robot.catalog import named_robot_urdf


def urdf_joints(urdf: Path) -> dict[str, ET.Element]:
    """The <joint> elements of a URDF by name, read with ElementTree."""
    return {j.get("name"): j for j in ET.parse(urdf).getroot().findall("joint")}


def rz(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` [rad], written out."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


CHAIN = """<robot name="{name}">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="{j1_type}"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>{j1_extra}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="2" effort="1"/>{j2_extra}</joint>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="0.1 0 0"/></joint>
</robot>
"""
LIMIT = '<limit lower="-2" upper="2" velocity="1" effort="1"/>'


def chain_urdf(tmp_path: Path, **fields: str) -> Path:
    """A two-joint arm; ``fields`` override the joint-1 type and extra tags."""
    values = {"name": "chain", "j1_type": "revolute", "j1_extra": LIMIT, "j2_extra": ""}
    values.update(fields)
    path = tmp_path / "chain.urdf"
    path.write_text(CHAIN.format(**values))
    return path


# --------------------------------------------------------------------------------------------
# Named robots
# --------------------------------------------------------------------------------------------


def test_panda_has_seven_joints_with_urdf_limits_and_locked_fingers() -> None:
    """Panda: joints 1..7 in order, fingers locked, limits equal to the URDF's <limit> tags."""
    robot = load_robot("panda", capsules=None)
    _, urdf = named_robot_urdf("panda")
    joints = urdf_joints(urdf)
    names = tuple(f"panda_joint{i}" for i in range(1, 8))
    assert robot.joint_names == names
    assert robot.nq == 7
    assert set(robot.locked_joints) == {"panda_finger_joint1", "panda_finger_joint2"}
    for i, name in enumerate(names):
        limit = joints[name].find("limit")
        assert robot.q_min[i] == float(limit.get("lower")), name
        assert robot.q_max[i] == float(limit.get("upper")), name
        assert robot.qdot_max[i] == float(limit.get("velocity")), name
    with pytest.raises(ValueError, match="read-only"):
        robot.q_min[0] = 0.0


def test_panda_tcp_and_flange_frames_differ_by_the_urdf_offsets() -> None:
    """panda_hand_tcp = panda_link8 * Rz(hand yaw) * (0, 0, tcp z), numbers read from the URDF."""
    tcp = load_robot("panda", capsules=None)
    flange = load_robot("panda", task_frame="panda_link8", capsules=None)
    assert (tcp.task_frame, flange.task_frame) == ("panda_hand_tcp", "panda_link8")
    joints = urdf_joints(tcp.urdf_path)
    yaw = float(joints["panda_hand_joint"].find("origin").get("rpy").split()[2])
    dz = float(joints["panda_hand_tcp_joint"].find("origin").get("xyz").split()[2])
    q = np.array([0.1, -0.5, 0.3, -2.0, 0.2, 1.5, 0.4])
    M8, Mt = flange.task_pose(q), tcp.task_pose(q)
    np.testing.assert_allclose(Mt.rotation, M8.rotation @ rz(yaw), atol=1e-12)
    np.testing.assert_allclose(
        Mt.translation, M8.translation + M8.rotation @ rz(yaw) @ [0, 0, dz], atol=1e-12
    )


@pytest.mark.parametrize("name", ["ur5", "ur10"])
def test_ur_robots_load_with_six_joints(name: str) -> None:
    """UR5 and UR10: the six arm joints with the URDF limits, task frame tool0."""
    robot = load_robot(name, capsules=None)
    joints = urdf_joints(robot.urdf_path)
    assert robot.nq == 6 and robot.task_frame == "tool0"
    for i, joint in enumerate(robot.joint_names):
        limit = joints[joint].find("limit")
        assert (robot.q_min[i], robot.q_max[i]) == (
            float(limit.get("lower")),
            float(limit.get("upper")),
        )


def test_kinova_continuous_joints_stay_one_dimensional_and_unbounded() -> None:
    """Kinova: q is 6-D; continuous joints have infinite position but URDF speed limits."""
    robot = load_robot("kinova", capsules=None)
    joints = urdf_joints(robot.urdf_path)
    continuous = {n for n, j in joints.items() if j.get("type") == "continuous"}
    assert len(continuous) == 3
    assert robot.nq == 6 and robot.model.nv == 6
    for i, name in enumerate(robot.joint_names):
        velocity = float(joints[name].find("limit").get("velocity"))
        assert robot.qdot_max[i] == pytest.approx(velocity, rel=1e-15)
        if name in continuous:
            assert robot.q_min[i] == -np.inf and robot.q_max[i] == np.inf
        else:
            assert np.isfinite(robot.q_min[i]) and np.isfinite(robot.q_max[i])
    # a continuous joint turned past 2 pi is the same pose as the wrapped angle
    q = np.array([7.0, 3.0, 2.0, 5.0, 1.0, -8.0])
    wrapped = q.copy()
    for i, name in enumerate(robot.joint_names):
        if name in continuous:
            wrapped[i] = math.remainder(q[i], 2 * math.pi)
    np.testing.assert_allclose(
        robot.task_pose(q).homogeneous, robot.task_pose(wrapped).homogeneous, atol=1e-12
    )


def test_base_pose_moves_the_task_pose_by_exactly_that_transform() -> None:
    """With base pose T, the task pose is T times the task pose of the identity-base robot."""
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(0.2, -0.1, 2.5)
    T[:3, 3] = [1.5, -0.3, 0.9]
    plain = load_robot("panda", capsules=None)
    moved = load_robot("panda", base_pose=T, capsules=None)
    rng = np.random.default_rng(11)
    for q in rng.uniform(plain.q_min, plain.q_max, size=(20, 7)):
        np.testing.assert_allclose(
            moved.task_pose(q).homogeneous, T @ plain.task_pose(q).homogeneous, atol=1e-12
        )
    np.testing.assert_array_equal(moved.base_pose, T)


def test_limit_overrides_replace_the_urdf_values() -> None:
    """JointLimit overrides set lower, upper and speed of the named joint only."""
    robot = load_robot(
        "panda",
        limits={"panda_joint2": JointLimit(lower=-1.0, upper=1.2, velocity=0.5)},
        capsules=None,
    )
    plain = load_robot("panda", capsules=None)
    assert (robot.q_min[1], robot.q_max[1], robot.qdot_max[1]) == (-1.0, 1.2, 0.5)
    np.testing.assert_array_equal(np.delete(robot.q_min, 1), np.delete(plain.q_min, 1))
    np.testing.assert_array_equal(np.delete(robot.qdot_max, 1), np.delete(plain.qdot_max, 1))


def test_continuous_joint_without_limit_needs_a_speed_override(tmp_path: Path) -> None:
    """A continuous joint without <limit> is refused for lack of a speed; an override fixes it."""
    urdf = chain_urdf(tmp_path, j1_type="continuous", j1_extra="")
    with pytest.raises(RobotModelError, match="joint 'j1' has no usable velocity limit"):
        load_robot(urdf, task_frame="tip", capsules=None)
    robot = load_robot(
        urdf, task_frame="tip", limits={"j1": JointLimit(velocity=1.5)}, capsules=None
    )
    assert robot.qdot_max[0] == 1.5 and robot.q_min[0] == -np.inf


def test_small_urdf_chain_pose_by_hand(tmp_path: Path) -> None:
    """The two-joint chain: tip = Rz(q1) [0, 0, 0.3] + Rz(q1) Ry(q2) ([0, 0, 0.4] + [0.1, 0, 0])."""
    robot = load_robot(chain_urdf(tmp_path), task_frame="tip", capsules=None)
    q1, q2 = 0.7, -0.4
    c, s = math.cos(q2), math.sin(q2)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    expected = rz(q1) @ ([0, 0, 0.3] + np.array([0, 0, 0.4]) + Ry @ [0.1, 0, 0])
    np.testing.assert_allclose(robot.task_pose([q1, q2]).translation, expected, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------------


def assert_one_line(error: pytest.ExceptionInfo[RobotModelError], *parts: str) -> None:
    """The message is one line and contains every part."""
    message = str(error.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, message


def test_wrong_path_is_refused(tmp_path: Path) -> None:
    """A URDF path that does not exist: 'URDF file not found' naming the path."""
    path = tmp_path / "missing.urdf"
    with pytest.raises(RobotModelError) as error:
        load_robot(path)
    assert_one_line(error, str(path), "URDF file not found")


def test_unknown_robot_name_lists_the_known_ones() -> None:
    """An unknown name lists the catalog."""
    with pytest.raises(RobotModelError) as error:
        load_robot("pandaa")
    assert_one_line(error, "unknown robot name 'pandaa'", "kinova, panda, ur10")


def test_xml_typo_is_refused(tmp_path: Path) -> None:
    """A URDF with a broken tag: 'not valid XML' with the line."""
    path = chain_urdf(tmp_path)
    path.write_text(path.read_text().replace('<link name="l1"/>', '<link name="l1">'))
    with pytest.raises(RobotModelError) as error:
        load_robot(path)
    assert_one_line(error, str(path), "not valid XML (mismatched tag: line")


def test_unknown_joint_type_is_refused(tmp_path: Path) -> None:
    """A joint type that URDF does not define is named with the valid ones."""
    with pytest.raises(RobotModelError) as error:
        load_robot(chain_urdf(tmp_path, j1_type="revolut"), task_frame="tip")
    assert_one_line(
        error,
        "joint[j1].type: joint 'j1' has unknown type 'revolut'",
        "use revolute, continuous, prismatic or fixed",
    )


def test_floating_joint_is_refused(tmp_path: Path) -> None:
    """A floating joint (mobile base) is refused with the base-pose alternative."""
    with pytest.raises(RobotModelError) as error:
        load_robot(chain_urdf(tmp_path, j1_type="floating", j1_extra=""), task_frame="tip")
    assert_one_line(error, "joint 'j1' is floating", "place it in the cell with the base pose")


def test_mimic_joint_on_the_chain_is_refused(tmp_path: Path) -> None:
    """A mimic joint that moves the task frame is refused."""
    urdf = chain_urdf(tmp_path, j2_extra='<mimic joint="j1" multiplier="1" offset="0"/>')
    with pytest.raises(RobotModelError) as error:
        load_robot(urdf, task_frame="tip")
    assert_one_line(error, "mimic joint(s) j2 move the task frame", "remove the <mimic> tag")


def test_unknown_frame_lists_the_valid_frames() -> None:
    """A wrong task frame name lists the robot's links."""
    with pytest.raises(RobotModelError) as error:
        load_robot("panda", task_frame="panda_tcp")
    assert_one_line(
        error,
        "task frame 'panda_tcp' does not exist",
        "panda_link8, panda_hand, ",
        "panda_hand_tcp",
    )


def test_limit_override_for_unknown_joint_is_refused() -> None:
    """Overriding a joint that is not on the chain names the valid joints."""
    with pytest.raises(RobotModelError) as error:
        load_robot("panda", limits={"panda_joint8": JointLimit(upper=1.0)}, capsules=None)
    assert_one_line(
        error, "limit override for unknown joint 'panda_joint8'", "panda_joint1, panda_joint2"
    )


def test_inverted_limit_override_is_refused() -> None:
    """An override making lower >= upper is refused naming the joint."""
    with pytest.raises(RobotModelError) as error:
        load_robot("panda", limits={"panda_joint1": JointLimit(lower=3.0)}, capsules=None)
    assert_one_line(error, "joint 'panda_joint1' has lower limit 3.0 >= upper limit 2.8973")


def test_base_pose_that_is_not_a_rigid_transform_is_refused() -> None:
    """A scaled 'rotation' is refused."""
    T = np.diag([2.0, 1.0, 1.0, 1.0])
    with pytest.raises(RobotModelError) as error:
        load_robot("panda", base_pose=T, capsules=None)
    assert_one_line(error, "base pose rotation is not a proper rotation")


def test_missing_mesh_is_refused(tmp_path: Path) -> None:
    """A collision mesh that does not exist gives one line naming the mesh and the link
    (not assimp's source file, issue 11)."""
    path = tmp_path / "mesh.urdf"
    path.write_text(
        chain_urdf(tmp_path)
        .read_text()
        .replace(
            '<link name="l1"/>',
            '<link name="l1"><collision><geometry><mesh filename="nowhere/x.stl"/></geometry>'
            "</collision></link>",
        )
    )
    with pytest.raises(RobotModelError) as error:
        load_robot(path, task_frame="tip")
    assert_one_line(
        error, str(path), "link[l1].collision.mesh", "collision mesh 'nowhere/x.stl' not found"
    )


def test_loading_a_robot_does_not_import_casadi() -> None:
    """``ssmcheck.robot`` loads robots and capsules without CasADi (the verifier needs none)."""
    import subprocess
    import sys

    code = (
        "import sys; from ssmcheck.robot import load_robot; load_robot('ur5', capsules=None); "
        "assert 'casadi' not in sys.modules, 'casadi imported'; "
        "from ssmcheck.robot import CasadiKinematics; assert 'casadi' in sys.modules"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
