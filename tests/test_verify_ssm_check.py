"""The SSM check on hand-made kinematics: eq. (6) evaluated per pair, by hand formula."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ssmcheck.iso15066.ssm import SsmParameters
from ssmcheck.verify.kinematics import RunKinematics
from ssmcheck.verify.ssm_check import RobotCapsules, evaluate_ssm

PARAMS = SsmParameters()  # a = 3 m/s^2, T_r = 0.15 s, C + Z_d + Z_r = 0.12 m, tol_v = 1e-3


def v_max_by_hand(d: float, v_h: float) -> float:
    """Eq. (6) in its textbook form with the clamp (docs/design.md#ssm)."""
    a, T = PARAMS.a_max, PARAMS.T_r
    K = PARAMS.C + PARAMS.Z_d + PARAMS.Z_r - d
    radicand = v_h**2 + (a * T) ** 2 - 2 * a * K
    return max(0.0, math.sqrt(radicand) - a * T - v_h) if radicand >= 0 else 0.0


def one_link(linear=(0.0, 0.0, 0.0), angular=(0.0, 0.0, 0.0)) -> RunKinematics:
    """One sample, one joint at the origin with identity orientation and the given twist."""
    return RunKinematics(
        joint_ids=(1,),
        origin=np.zeros((1, 1, 3)),
        rotation=np.eye(3)[None, None],
        linear=np.array(linear, dtype=float)[None, None],
        angular=np.array(angular, dtype=float)[None, None],
        ee_position=np.zeros((1, 3)),
        ee_rotation=np.eye(3)[None],
    )


ARM = RobotCapsules(
    labels=("arm",),
    joint_index=np.array([0]),
    p0=np.array([[0.0, 0.0, 0.0]]),
    p1=np.array([[1.0, 0.0, 0.0]]),
    radius=np.array([0.1]),
)


def human(x: float, y: float, velocity=(0.0, 0.0, 0.0), radius: float = 0.1):
    """One vertical human capsule through (x, y) from z = -1 to z = 1."""
    p0 = np.array([[[x, y, -1.0]]])
    p1 = np.array([[[x, y, 1.0]]])
    v = np.array(velocity, dtype=float)[None, None]
    return p0, p1, np.array([[radius]]), v, v.copy()


def evaluate(kin, h):
    return evaluate_ssm(kin, ARM, *h, np.array([True]), PARAMS)


@pytest.mark.parametrize(
    ("robot_speed", "human_speed", "violated"),
    [(0.5, 0.0, False), (2.0, 0.0, True), (0.5, 1.0, False), (1.2, 1.0, True)],
)
def test_bound_by_hand(robot_speed, human_speed, violated):
    """Robot arm translating towards a person 1 m away (d = 0.8 m), the person walking
    towards it: v_max and the verdict follow the textbook form of eq. (6)."""
    ev = evaluate(one_link(linear=(0, robot_speed, 0)), human(0.5, 1.0, (0, -human_speed, 0)))
    assert ev.distance[0, 0] == pytest.approx(0.8, abs=1e-15)
    assert ev.v_rh[0, 0] == pytest.approx(robot_speed, abs=1e-15)
    expected = v_max_by_hand(0.8, human_speed)
    assert ev.v_max[0, 0] == pytest.approx(expected, rel=1e-12)
    assert ev.margin[0, 0] == pytest.approx(expected + 1e-3 - robot_speed, rel=1e-9)
    assert (len(ev.violations) == 1) is violated


def test_rotation_gives_the_point_velocity():
    """Rotating about z at 0.8 rad/s, the arm's closest point (0.5, 0, 0) approaches the person
    at (0.5, 1) with v_rh = 0.5 x 0.8 = 0.4 m/s."""
    ev = evaluate(one_link(angular=(0, 0, 0.8)), human(0.5, 1.0))
    assert ev.v_rh[0, 0] == pytest.approx(0.4, abs=1e-15)


def test_receding_robot_is_always_compliant():
    """Moving away (v_rh < 0) is compliant even in contact distance (v_max = 0)."""
    ev = evaluate(one_link(linear=(0, -0.5, 0)), human(0.5, 0.25))
    assert ev.v_max[0, 0] == 0.0 and ev.violations.size == 0


def test_touching_capsules_take_the_worst_direction():
    """Segments that intersect (no normal): any robot motion is a violation, v_rh = |v|."""
    ev = evaluate(one_link(linear=(0.0, 0.0, 0.3)), human(0.5, 0.0))
    assert ev.distance[0, 0] == 0.0
    assert ev.v_rh[0, 0] == pytest.approx(0.3, abs=1e-15)
    assert len(ev.violations) == 1
    still = evaluate(one_link(), human(0.5, 0.0))
    assert still.violations.size == 0  # stopping is always compliant


def test_unchecked_samples_are_nan():
    """A sample that is not checked (human unknown) has NaN curves and no violation."""
    ev = evaluate_ssm(one_link(linear=(0, 5, 0)), ARM, *human(0.5, 0.3), np.array([False]), PARAMS)
    assert np.isnan(ev.distance).all() and ev.violations.size == 0 and ev.closest_sample == -1
