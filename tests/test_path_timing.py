"""Tests of the nominal path-speed profiles (ssmcheck.path.timing)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ssmcheck.errors import TrajectoryError
from ssmcheck.path.task_path import TaskPath
from ssmcheck.path.timing import constant_timing, csv_timing, toppra_timing


def _straight(length: float = 0.3) -> TaskPath:
    return TaskPath(kind="position", waypoints=np.array([[0.4, 0.0, 0.4], [0.4 + length, 0, 0.4]]))


def _arc(radius: float, degrees: float, count: int = 13) -> TaskPath:
    angles = np.radians(np.linspace(0.0, degrees, count))
    points = np.column_stack([radius * np.cos(angles), radius * np.sin(angles), np.zeros(count)])
    return TaskPath(kind="position", waypoints=points)


def _profile_checks(path: TaskPath, timing, samples: int = 200_001):
    """Speed, path acceleration by finite differences of sdot^2, and Cartesian acceleration."""
    s = np.linspace(0.0, path.length, samples)
    sdot = timing.sdot_hat(s)
    x = sdot**2
    sddot = np.gradient(x, s) / 2.0  # d(sdot^2/2)/ds
    acceleration = path.tangent(s) * sddot[:, None] + path.curvature_vector(s) * x[:, None]
    return s, sdot, sddot, np.linalg.norm(acceleration, axis=1)


def test_constant_timing_duration_is_length_over_speed():
    """Constant sdot_hat: duration = 0.3 m / 0.05 m/s = 6 s; sdot_hat = 0.05 everywhere."""
    timing = constant_timing(0.3, 0.05)
    assert timing.nominal_duration == pytest.approx(6.0, abs=1e-12)
    assert_allclose(timing.sdot_hat(np.linspace(0, 0.3, 7)), 0.05)
    assert timing.time_at(0.15) == pytest.approx(3.0)
    assert timing.s_at(4.0) == pytest.approx(0.2)


def test_constant_timing_advance_is_euler_exact():
    """With constant speed, advance(s, alpha, dt) = s + alpha sdot_hat dt (clipped at s_max)."""
    timing = constant_timing(0.3, 0.05)
    assert_allclose(timing.advance([0.0, 0.1], [1.0, 0.5], 0.01), [5e-4, 0.1 + 2.5e-4])
    assert timing.advance(0.2999, 1.0, 1.0) == pytest.approx(0.3)
    assert timing.advance(0.1, 0.0, 1.0) == pytest.approx(0.1)


def test_toppra_straight_line_matches_trapezoid():
    """Rest-to-rest on a straight line of length L: the time-optimal profile is a trapezoid,
    T = L/v + v/a when L >= v^2/a, else a triangle T = 2 sqrt(L/a) (hand derivation). toppra on
    a <= 1 mm grid is within 0.1 % (grid granularity at the corners) and never faster."""
    path = _straight(0.3)
    for v, a in ((0.1, 0.5), (0.25, 0.5), (0.5, 0.2)):
        timing = toppra_timing(path, max_speed=v, max_acceleration=a)
        expected = 0.3 / v + v / a if 0.3 >= v * v / a else 2.0 * np.sqrt(0.3 / a)
        assert timing.nominal_duration >= expected * (1 - 1e-9)
        assert timing.nominal_duration == pytest.approx(expected, rel=1e-3), (v, a)
        assert timing.nominal_duration >= 0.3 / v


def test_toppra_profile_respects_the_cartesian_limits():
    """On a curved path, |xdot| = sdot <= v_max, and |xddot| = |x' sddot + x'' sdot^2| <= a_max
    with sddot from finite differences of sdot^2; duration >= L / v_max; rest to rest."""
    path = _arc(0.25, 120.0)
    v_max, a_max = 0.3, 0.5
    timing = toppra_timing(path, max_speed=v_max, max_acceleration=a_max)
    _, sdot, _, acceleration = _profile_checks(path, timing)
    assert timing.nominal_duration >= path.length / v_max
    assert np.max(sdot) <= v_max * (1 + 1e-9)
    assert np.max(acceleration) <= a_max * (1 + 1e-6)
    assert timing.sdot_hat(0.0) == 0.0 and timing.sdot_hat(path.length) == 0.0


def test_toppra_centripetal_limit_on_a_tight_arc():
    """On an arc of radius r, centripetal acceleration v^2 kappa <= a_max gives
    v <= sqrt(a_max / kappa(s)); mid-arc the time-optimal speed reaches it within 3 %."""
    path = _arc(0.1, 180.0)
    timing = toppra_timing(path, max_speed=10.0, max_acceleration=1.0)
    s = np.linspace(0.3 * path.length, 0.7 * path.length, 200)
    kappa = np.linalg.norm(path.curvature_vector(s), axis=1)
    ratio = timing.sdot_hat(s) / np.sqrt(1.0 / kappa)
    assert np.max(ratio) <= 1.0
    assert np.min(ratio) >= 0.97


def test_toppra_angular_limits_on_a_pose_path():
    """A straight 0.2 m line turning 90° about z: |omega| = |omega'| sdot with
    |omega'| = (pi/2)/0.2 rad/m; angular speed <= 0.5 rad/s and angular acceleration
    |omega'| |sddot| <= 1 rad/s^2 bind instead of the loose linear limits."""
    quaternions = Rotation.from_euler("z", [[0.0], [90.0]], degrees=True).as_quat()
    path = TaskPath(
        kind="pose", waypoints=np.array([[0.4, 0, 0.3], [0.6, 0, 0.3]]), orientations=quaternions
    )
    timing = toppra_timing(
        path,
        max_speed=1.0,
        max_acceleration=10.0,
        max_angular_speed=0.5,
        max_angular_acceleration=1.0,
    )
    rate = (np.pi / 2) / 0.2
    _, sdot, sddot, _ = _profile_checks(path, timing)
    assert np.max(sdot * rate) <= 0.5 * (1 + 1e-9)
    assert np.max(np.abs(sddot) * rate) <= 1.0 * (1 + 1e-6)
    # Angular trapezoid: T = theta/w + w/alpha = (pi/2)/0.5 + 0.5/1 (hand derivation).
    assert timing.nominal_duration == pytest.approx(np.pi + 0.5, rel=2e-3)


def test_time_and_arc_length_are_inverse():
    """s_at(time_at(s)) = s and time_at(0) = 0, time_at(L) = nominal duration."""
    path = _arc(0.25, 90.0)
    timing = toppra_timing(path, max_speed=0.2, max_acceleration=0.4)
    s = np.linspace(0.0, path.length, 1001)
    assert_allclose(timing.s_at(timing.time_at(s)), s, atol=1e-12)
    assert timing.time_at(0.0) == 0.0
    assert timing.time_at(path.length) == pytest.approx(timing.nominal_duration)


def test_advance_starts_from_rest_and_reproduces_the_duration():
    """Rest-to-rest: sdot_hat(0) = 0 yet advance() leaves s = 0 (first step s = a dt^2 / 2 on a
    straight line, within toppra's 1e-4 shrink of each forward step), and stepping with
    alpha = 1 reaches s_max after the nominal duration."""
    path = _straight(0.3)
    timing = toppra_timing(path, max_speed=0.1, max_acceleration=0.5)
    dt = 0.01
    assert timing.advance(0.0, 1.0, dt) == pytest.approx(0.5 * 0.5 * dt**2, rel=1e-4)
    s, steps = 0.0, 0
    while s < path.length and steps < 10_000:
        s = float(timing.advance(s, 1.0, dt))
        steps += 1
    assert steps == int(np.ceil(timing.nominal_duration / dt - 1e-9))


def test_csv_timing_hits_every_sample_time():
    """Mean speed between samples: time_at(s_i) = t_i - t_0, duration = t_last - t_0 and the
    speed on piece i is Δs_i / Δt_i."""
    s = np.array([0.0, 0.01, 0.05, 0.12, 0.2])
    t = np.array([1.0, 1.2, 1.5, 2.0, 2.2])
    timing = csv_timing(s, t)
    assert_allclose(timing.time_at(s), t - 1.0, atol=1e-15)
    assert timing.nominal_duration == pytest.approx(1.2)
    assert_allclose(timing.sdot_hat([0.005, 0.1, 0.19]), [0.05, 0.14, 0.4])


@pytest.mark.parametrize(
    ("kwargs", "message", "field"),
    [
        ({"max_speed": -1.0, "max_acceleration": 1.0}, "must be positive", "timing.max_speed"),
        (
            {"max_speed": 0.1, "max_acceleration": 1.0, "start_speed": 0.2},
            "start_speed must be in",
            "timing.start_speed",
        ),
        (
            {"max_speed": 0.1, "max_acceleration": 1.0, "max_angular_speed": 0.0},
            "must be positive",
            "timing.max_angular_speed",
        ),
    ],
)
def test_toppra_refuses_bad_limits(kwargs, message, field):
    """Non-positive limits and a start speed above max_speed raise TrajectoryError."""
    with pytest.raises(TrajectoryError) as raised:
        toppra_timing(_straight(), **kwargs)
    assert message in str(raised.value)
    assert raised.value.field == field


def test_constant_timing_refuses_nonpositive_speed():
    """sdot_hat = 0 is refused (the task would never finish)."""
    with pytest.raises(TrajectoryError, match="positive speed"):
        constant_timing(0.3, 0.0)
