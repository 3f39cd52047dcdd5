"""The verifier's pinocchio kinematics: capsule end points, point velocities, EE pose."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose
from verify_fixtures import panda

from ssmcheck.robot.capsules import capsule_endpoints_world
from ssmcheck.verify.kinematics import capsule_segments, point_velocity, run_kinematics


def _setup(K: int = 20, seed: int = 3):
    robot = panda()
    rng = np.random.default_rng(seed)
    q = rng.uniform(robot.q_min, robot.q_max, (K, robot.nq))
    u = rng.uniform(-1.0, 1.0, (K, robot.nq))
    joint_ids = tuple(sorted({c.joint_id for c in robot.capsules}))
    index = np.array([joint_ids.index(c.joint_id) for c in robot.capsules])
    p0 = np.array([c.p0 for c in robot.capsules])
    p1 = np.array([c.p1 for c in robot.capsules])
    kin = run_kinematics(robot.model, robot.task_frame_id, q, u, joint_ids)
    return robot, q, u, kin, index, p0, p1, joint_ids


def test_capsule_segments_match_the_robot_module():
    """Capsule end points in the cell frame equal those of robot.capsules'
    capsule_endpoints_world at 20 random configurations (1e-12 m)."""
    robot, q, _, kin, index, p0, p1, _ = _setup()
    P0, P1 = capsule_segments(kin, index, p0, p1)
    R0, R1 = capsule_endpoints_world(robot, q)
    assert_allclose(P0, R0, atol=1e-12)
    assert_allclose(P1, R1, atol=1e-12)


def test_point_velocity_matches_finite_differences():
    """The velocity of a point fixed to a link under u equals the central finite difference
    (h = 1e-6 s) of its position along q + h u, for points on every capsule (1e-7 m/s)."""
    robot, q, u, kin, index, p0, p1, joint_ids = _setup()
    rng = np.random.default_rng(5)
    lam = rng.uniform(0, 1, (q.shape[0], len(index), 1))
    P0, P1 = capsule_segments(kin, index, p0, p1)
    points = P0 + lam * (P1 - P0)
    v = point_velocity(kin, index, points)
    h = 1e-6
    plus = run_kinematics(robot.model, robot.task_frame_id, q + h * u, u, joint_ids)
    minus = run_kinematics(robot.model, robot.task_frame_id, q - h * u, u, joint_ids)
    # the same material point: joint-frame coordinates of `points` carried by each placement
    local = np.einsum("krji,krj->kri", kin.rotation[:, index], points - kin.origin[:, index])

    def world(k):
        return k.origin[:, index] + np.einsum("krij,krj->kri", k.rotation[:, index], local)

    assert_allclose(v, (world(plus) - world(minus)) / (2 * h), atol=1e-7)


def test_point_velocity_broadcasts_over_human_axis():
    """Points of shape (K, R, S, 3) (one per human capsule) get the velocity of their robot
    capsule's link, equal to the (K, R, 3) evaluation of each slice."""
    _, _, _, kin, index, p0, p1, _ = _setup(K=4)
    rng = np.random.default_rng(9)
    points = rng.normal(size=(4, len(index), 3, 3))
    v = point_velocity(kin, index, points)
    for j in range(3):
        assert_allclose(v[:, :, j], point_velocity(kin, index, points[:, :, j]), atol=1e-15)


def test_ee_pose_and_nan_rows():
    """The EE pose equals RobotModel.task_pose; a row with a NaN command yields NaN values
    (never a silently finite pose)."""
    robot, q, u, _, _, _, _, joint_ids = _setup(K=5)
    u[2, 3] = np.nan
    kin = run_kinematics(robot.model, robot.task_frame_id, q, u, joint_ids)
    for k in (0, 1, 3, 4):
        pose = robot.task_pose(q[k])
        assert_allclose(kin.ee_position[k], pose.translation, atol=1e-14)
        assert_allclose(kin.ee_rotation[k], pose.rotation, atol=1e-14)
    assert np.isnan(kin.ee_position[2]).all() and np.isnan(kin.linear[2]).all()
