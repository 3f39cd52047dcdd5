"""Tests of the start-configuration IK (ssmcheck.path.ik) on the Panda."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

from ssmcheck.errors import TrajectoryError
from ssmcheck.path.ik import pose_error, solve_ik
from ssmcheck.robot.model import load_robot

SEED = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda", capsules=None)


def _fk(robot, q):
    """Task-frame pose by pinocchio directly (independent of the IK's own FK calls)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return data.oMf[robot.task_frame_id]


def _random_configurations(robot, count, seed):
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
    # Stay 10 % inside the ranges so the targets are not at the workspace boundary.
    return lo + (hi - lo) * (0.1 + 0.8 * rng.random((count, robot.nq)))


def test_pose_round_trip(panda):
    """FK(q_true) as target, IK from SEED: FK(q_ik) equals the target to 1e-9 m / 1e-9 rad and
    q_ik is within the joint limits (8 random configurations)."""
    for q_true in _random_configurations(panda, 8, seed=0):
        target = _fk(panda, q_true)
        result = solve_ik(panda, target.translation, target.rotation, seed=SEED)
        reached = _fk(panda, result.q)
        assert np.linalg.norm(reached.translation - target.translation) < 1e-9
        assert np.linalg.norm(pin.log3(target.rotation.T @ reached.rotation)) < 1e-9
        assert np.all(result.q >= panda.q_min) and np.all(result.q <= panda.q_max)


def test_position_round_trip(panda):
    """Position-only target: FK(q_ik) position equals FK(q_true) position to 1e-9 m."""
    for q_true in _random_configurations(panda, 8, seed=1):
        target = _fk(panda, q_true).translation
        result = solve_ik(panda, target, seed=SEED)
        assert np.linalg.norm(_fk(panda, result.q).translation - target) < 1e-9
        assert result.orientation_error == 0.0
        assert np.all(result.q >= panda.q_min) and np.all(result.q <= panda.q_max)


def test_pose_error_measures_distance_and_angle(panda):
    """pose_error of a target 3 mm and 0.02 rad (about x) away from FK(SEED) is (3e-3, 0.02)."""
    pose = _fk(panda, SEED)
    rotation = pose.rotation @ pin.exp3(np.array([0.02, 0.0, 0.0]))
    position = pose.translation + np.array([0.0, 0.003, 0.0])
    e_p, e_o = pose_error(panda, SEED, position, rotation)
    assert e_p == pytest.approx(3e-3, abs=1e-12)
    assert e_o == pytest.approx(0.02, abs=1e-12)


def test_unreachable_target_is_refused(panda):
    """A point 2 m from the base raises TrajectoryError naming the file, the field q0 and the
    best residual. The shoulder is at z = 0.333 m, 2.001 m from the target; the sum of every
    Panda link offset after it (0.316 + 2 x 0.0825 + 0.384 + 0.088 + 0.107 + 0.1034 m) is
    1.16 m, so the residual is at least 0.84 m."""
    with pytest.raises(TrajectoryError) as raised:
        solve_ik(panda, [2.0, 0.0, 0.4], seed=SEED, source="cell/task.yaml")
    message = str(raised.value)
    assert message.startswith("cell/task.yaml: q0: IK cannot reach the first position")
    residual = float(re.search(r"best of 30 attempts: position error ([0-9.]+) m", message)[1])
    assert 0.84 <= residual <= 2.0


def test_seed_of_wrong_length_is_refused(panda):
    """An IK seed with 6 values for the 7-joint Panda is refused, naming ik_seed."""
    with pytest.raises(TrajectoryError) as raised:
        solve_ik(panda, [0.4, 0.0, 0.4], seed=np.zeros(6), source="t.yaml")
    assert str(raised.value).startswith("t.yaml: ik_seed: IK seed has 6 values")
