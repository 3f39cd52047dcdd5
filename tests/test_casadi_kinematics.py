"""Tests of ssmcheck.robot.casadi_kinematics against pinocchio and finite differences."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from ssmcheck.errors import RobotModelError
from ssmcheck.robot.casadi_kinematics import CasadiKinematics
from ssmcheck.robot.model import load_robot

TOL = 1e-9
SAMPLES = 120


def random_configurations(robot, count: int, seed: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Uniform samples within the joint limits; continuous joints in [-2 pi, 2 pi]."""
    lower = np.where(np.isfinite(robot.q_min), robot.q_min, -2 * np.pi)
    upper = np.where(np.isfinite(robot.q_max), robot.q_max, 2 * np.pi)
    return np.random.default_rng(seed).uniform(lower, upper, size=(count, robot.nq))


def pinocchio_point_jacobian(model, data, joint_id: int, point_world: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Linear Jacobian of a point on joint_id's link: the joint Jacobian (LOCAL_WORLD_ALIGNED)
    shifted from the joint origin to the point, v_p = v_o + w x (p - o)."""
    J = pin.getJointJacobian(model, data, joint_id, pin.LOCAL_WORLD_ALIGNED)
    offset = point_world - data.oMi[joint_id].translation
    return J[:3] - pin.skew(offset) @ J[3:]


def compare_with_pinocchio(robot, seed: int = 0) -> None:  # type: ignore[no-untyped-def]
    """Task pose, task Jacobian and point Jacobians (one random point per joint) vs pinocchio."""
    kin = CasadiKinematics(robot)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(seed + 100)
    locals_ = rng.uniform(-0.2, 0.2, size=(model.njoints, 3))
    q = ca.SX.sym("q", robot.nq)
    R, p = kin.task_pose(q)
    outputs = [R, p, kin.task_jacobian(q)]
    for j in range(1, model.njoints):
        outputs.append(kin.point_position(q, j, locals_[j]))
        outputs.append(kin.point_jacobian(q, j, locals_[j]))
    evaluate = ca.Function("all", [q], outputs)
    for k, qk in enumerate(random_configurations(robot, SAMPLES, seed)):
        values = [v.full() for v in evaluate(qk)]
        pin.computeJointJacobians(model, data, qk)
        pin.updateFramePlacements(model, data)
        M = data.oMf[robot.task_frame_id]
        J_task = pin.getFrameJacobian(model, data, robot.task_frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(values[0], M.rotation, atol=TOL, rtol=0, err_msg=f"R, q #{k}")
        np.testing.assert_allclose(
            values[1].ravel(), M.translation, atol=TOL, rtol=0, err_msg=f"p, q #{k}"
        )
        np.testing.assert_allclose(values[2], J_task, atol=TOL, rtol=0, err_msg=f"J, q #{k}")
        for j in range(1, model.njoints):
            point = data.oMi[j].act(locals_[j])
            position, jacobian = values[2 * j + 1], values[2 * j + 2]
            np.testing.assert_allclose(position.ravel(), point, atol=TOL, rtol=0)
            np.testing.assert_allclose(
                jacobian,
                pinocchio_point_jacobian(model, data, j, point),
                atol=TOL,
                rtol=0,
                err_msg=f"point Jacobian joint {j}, q #{k}",
            )


@pytest.mark.parametrize("name", ["panda", "ur10", "kinova"])
def test_pose_and_jacobians_match_pinocchio(name: str) -> None:
    """On 120 random configurations within limits: task pose, task Jacobian (6xn, linear on top,
    LOCAL_WORLD_ALIGNED) and point Jacobians on every link agree with pinocchio to 1e-9."""
    compare_with_pinocchio(load_robot(name, capsules=None))


def test_base_pose_is_included() -> None:
    """With a base pose, the CasADi results still match pinocchio (cell frame)."""
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(0.3, 0.2, -1.1)
    T[:3, 3] = [0.5, 1.0, 0.2]
    compare_with_pinocchio(load_robot("panda", base_pose=T, capsules=None), seed=5)


def test_prismatic_and_unaligned_axes_match_pinocchio(tmp_path: Path) -> None:
    """Unaligned revolute, aligned and unaligned prismatic joints agree with pinocchio."""
    urdf = tmp_path / "mixed.urdf"
    urdf.write_text(
        """<robot name="mixed">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0.1 0 0.2" rpy="0.1 0.2 0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.3 0" rpy="0 0.5 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <joint name="j3" type="prismatic"><parent link="b"/><child link="c"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" velocity="1" effort="1"/></joint>
  <joint name="j4" type="revolute"><parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.1" rpy="-0.4 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>"""
    )
    robot = load_robot(urdf, task_frame="d", capsules=None)
    kinds = [robot.model.joints[j].shortname() for j in range(1, 5)]
    assert kinds == [
        "JointModelRevoluteUnaligned",
        "JointModelPZ",
        "JointModelPrismaticUnaligned",
        "JointModelRY",
    ]
    compare_with_pinocchio(robot, seed=2)


def test_point_jacobian_matches_finite_differences() -> None:
    """Central differences of point_position (step 1e-6) equal point_jacobian to 1e-8."""
    robot = load_robot("panda", capsules=None)
    kin = CasadiKinematics(robot)
    q = ca.SX.sym("q", robot.nq)
    local = np.array([0.05, -0.02, 0.1])
    position = ca.Function("p", [q], [kin.point_position(q, 6, local)])
    jacobian = ca.Function("J", [q], [kin.point_jacobian(q, 6, local)])
    q0 = np.array([0.2, 0.4, -0.3, -1.5, 0.6, 1.2, 0.1])
    h = 1e-6
    numeric = np.column_stack(
        [
            (position(q0 + h * e).full() - position(q0 - h * e).full()).ravel() / (2 * h)
            for e in np.eye(robot.nq)
        ]
    )
    np.testing.assert_allclose(jacobian(q0).full(), numeric, atol=1e-8, rtol=0)
    assert np.all(numeric[:, 6:] == 0)  # joint 7 does not move a point on link 6


def test_symbolic_point_and_mx_inputs_give_the_same_numbers() -> None:
    """MX q and a symbolic local point produce the same values as SX with numbers."""
    robot = load_robot("ur10", capsules=None)
    kin = CasadiKinematics(robot)
    qs, qm = ca.SX.sym("q", 6), ca.MX.sym("q", 6)
    point = ca.MX.sym("p", 3)
    sx = ca.Function("sx", [qs], [kin.point_jacobian(qs, 4, [0.01, 0.02, 0.03])])
    mx = ca.Function("mx", [qm, point], [kin.point_jacobian(qm, 4, point)])
    q0 = np.array([0.3, -1.0, 1.2, -0.5, 0.8, 0.1])
    np.testing.assert_allclose(mx(q0, [0.01, 0.02, 0.03]).full(), sx(q0).full(), atol=1e-14, rtol=0)
    R, p = kin.joint_pose(q0, 0)
    np.testing.assert_array_equal(ca.DM(R).full(), np.eye(3))
    zero = kin.point_jacobian(q0, 0, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(ca.DM(zero).full(), np.zeros((3, 6)))


def test_ready_made_functions_match_pinocchio(tmp_path: Path) -> None:
    """fk_task and capsule_points agree with pinocchio placements on 100 configurations."""
    robot = load_robot("panda", capsule_cache=tmp_path)
    kin = CasadiKinematics(robot)
    model, data = robot.model, robot.model.createData()
    assert kin.capsule_points.size_out(0) == (3, len(robot.capsules))
    for q in random_configurations(robot, 100, 9):
        R, p = kin.fk_task(q)
        P0, P1 = (m.full() for m in kin.capsule_points(q))
        pin.framesForwardKinematics(model, data, q)
        M = data.oMf[robot.task_frame_id]
        np.testing.assert_allclose(R.full(), M.rotation, atol=TOL, rtol=0)
        np.testing.assert_allclose(p.full().ravel(), M.translation, atol=TOL, rtol=0)
        np.testing.assert_allclose(
            kin.jac_task(q).full(),
            pin.computeFrameJacobian(model, data, q, robot.task_frame_id, pin.LOCAL_WORLD_ALIGNED),
            atol=TOL,
            rtol=0,
        )
        for c, capsule in enumerate(robot.capsules):
            oMi = data.oMi[capsule.joint_id]
            np.testing.assert_allclose(P0[:, c], oMi.act(capsule.p0), atol=TOL, rtol=0)
            np.testing.assert_allclose(P1[:, c], oMi.act(capsule.p1), atol=TOL, rtol=0)


def test_unsupported_joint_type_is_refused() -> None:
    """A pinocchio model with a spherical joint raises RobotModelError naming joint and type."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    frame = model.addFrame(pin.Frame("tip", joint, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    fake = SimpleNamespace(model=model, task_frame_id=frame, capsules=())
    with pytest.raises(
        RobotModelError, match="joint 'ball' has pinocchio type JointModelSpherical"
    ):
        CasadiKinematics(fake)  # type: ignore[arg-type]


def test_wrong_q_shape_is_refused() -> None:
    """A q of the wrong length is a ValueError naming the expected shape."""
    kin = CasadiKinematics(load_robot("panda", capsules=None))
    with pytest.raises(ValueError, match="q must be a 7x1 vector"):
        kin.task_pose(ca.SX.sym("q", 6))
