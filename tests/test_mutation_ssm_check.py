"""The rules of the SSM check (eq. (6) per capsule pair), stated so that a wrong check fails.

Issue 17: each test states one rule of :mod:`ssmcheck.verify.ssm_check` on hand-made
kinematics (one joint at the origin, a given twist) and checks it against a hand derivation
or a per-sample oracle written here. Hand numbers use the default cell: a = 3 m/s^2,
T_r = 0.15 s, C + Z_d + Z_r = 0.12 m, tol_v = 1e-3 m/s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ssmcheck.iso15066.ssm import SsmParameters
from ssmcheck.verify import ssm_check
from ssmcheck.verify.kinematics import RunKinematics
from ssmcheck.verify.ssm_check import RobotCapsules, evaluate_ssm

PARAMS = SsmParameters()


def v_max_by_hand(d: float, v_h: float) -> float:
    """Eq. (6), textbook form with the clamp: sqrt(v_h^2 + (aT)^2 - 2aK) - aT - v_h."""
    a, T = PARAMS.a_max, PARAMS.T_r
    K = PARAMS.static_margin - d
    radicand = v_h**2 + (a * T) ** 2 - 2 * a * K
    return max(0.0, math.sqrt(radicand) - a * T - v_h) if radicand >= 0 else 0.0


def kinematics(linear, angular) -> RunKinematics:
    """K samples of one joint at the origin, identity orientation, twist (linear, angular)."""
    linear = np.asarray(linear, dtype=float).reshape(-1, 1, 3)
    angular = np.asarray(angular, dtype=float).reshape(-1, 1, 3)
    K = linear.shape[0]
    return RunKinematics(
        joint_ids=(1,),
        origin=np.zeros((K, 1, 3)),
        rotation=np.broadcast_to(np.eye(3), (K, 1, 3, 3)).copy(),
        linear=linear,
        angular=angular,
        ee_position=np.zeros((K, 3)),
        ee_rotation=np.broadcast_to(np.eye(3), (K, 3, 3)).copy(),
    )


ARM = RobotCapsules(  # along x from 0 to 1 m, radius 0.1 m
    labels=("arm",),
    joint_index=np.array([0]),
    p0=np.array([[0.0, 0.0, 0.0]]),
    p1=np.array([[1.0, 0.0, 0.0]]),
    radius=np.array([0.1]),
)


def vertical_humans(K, xy, v0=None, v1=None, radius=0.1):
    """Vertical human capsules through the points ``xy`` (S, 2), z from -1 to 1, K samples."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    S = xy.shape[0]
    p0 = np.zeros((K, S, 3))
    p0[..., :2] = xy
    p1 = p0.copy()
    p0[..., 2], p1[..., 2] = -1.0, 1.0
    v0 = np.zeros((K, S, 3)) if v0 is None else np.broadcast_to(v0, (K, S, 3)).astype(float)
    v1 = v0.copy() if v1 is None else np.broadcast_to(v1, (K, S, 3)).astype(float)
    return p0, p1, np.full((K, S), radius), v0, v1


def run(kin, humans, checked=None, params=PARAMS, robot=ARM):
    K = kin.origin.shape[0]
    checked = np.ones(K, bool) if checked is None else checked
    return evaluate_ssm(kin, robot, *humans, checked, params)


# --------------------------------------------------------------------------- chunking


@pytest.mark.parametrize("chunk", [1, 2, 3, 7, 512])
def test_every_sample_is_checked_exactly_once_whatever_the_chunk_size(monkeypatch, chunk):
    """Every checked sample gets its own row of results and each violation is listed once,
    in time order, for any block size of the vectorised evaluation (also 1 and sizes that do
    not divide the sample count); unchecked samples are skipped."""
    K = 20
    speeds = np.linspace(0.2, 3.0, K)  # [m/s] towards the person: from compliant to violating
    kin = kinematics([(0.0, v, 0.0) for v in speeds], np.zeros((K, 3)))
    checked = np.ones(K, bool)
    checked[[4, 11]] = False
    monkeypatch.setattr(ssm_check, "CHUNK", chunk)
    ev = run(kin, vertical_humans(K, [(0.5, 1.0)]), checked)
    vm = v_max_by_hand(0.8, 0.0)
    expected = [k for k in range(K) if checked[k] and speeds[k] > vm + PARAMS.tol_v]
    assert ev.violations[:, 0].tolist() == expected
    assert np.isnan(ev.distance[~checked]).all() and (ev.worst_human[~checked] == -1).all()
    np.testing.assert_allclose(ev.distance[checked, 0], 0.8, atol=1e-15)
    np.testing.assert_allclose(ev.v_rh[checked, 0], speeds[checked], atol=1e-15)
    np.testing.assert_allclose(ev.margin[checked, 0], vm + 1e-3 - speeds[checked], atol=1e-12)


def test_more_samples_than_one_block():
    """With the real block size, a run longer than two blocks has one result per sample:
    the violation at the very last sample and those at both block edges are found."""
    K = 2 * ssm_check.CHUNK + 3
    speeds = np.zeros(K)
    edges = [0, ssm_check.CHUNK - 1, ssm_check.CHUNK, 2 * ssm_check.CHUNK, K - 1]
    speeds[edges] = 2.0  # [m/s] > v_max(0.8 m) = 1.33 m/s
    kin = kinematics([(0.0, v, 0.0) for v in speeds], np.zeros((K, 3)))
    ev = run(kin, vertical_humans(K, [(0.5, 1.0)]))
    assert ev.violations[:, 0].tolist() == edges
    assert np.isfinite(ev.margin).all()


# ------------------------------------------------------------------- which point, which speed


@pytest.mark.parametrize("x", [0.9, 0.2])
def test_approach_speed_is_that_of_the_closest_point_not_the_centre(x):
    """Arm along x rotating about z at 2 rad/s, person at (x, 1): the closest point of the
    arm is (x, 0, 0), moving at omega x c = (0, 2x, 0), so v_rh = 2x m/s (not 1.0 m/s of
    the capsule centre, not 2.0 m/s of its tip)."""
    ev = run(kinematics([(0, 0, 0)], [(0, 0, 2.0)]), vertical_humans(1, [(x, 1.0)]))
    assert ev.v_rh[0, 0] == pytest.approx(2.0 * x, abs=1e-14)
    assert ev.v_max[0, 0] == pytest.approx(v_max_by_hand(0.8, 0.0), rel=1e-12)


def test_human_speed_is_that_of_the_closest_point_of_its_segment():
    """A human segment along y from (0.5, 1) to (0.5, 3) whose end points move towards the
    arm at 1.2 and 0.4 m/s: the closest point is its first end point, so v_h = 1.2 m/s and
    v_max = eq. (6)(d = 0.8, v_h = 1.2); mirrored (closest point the second end point),
    v_h is again 1.2 m/s (from v1)."""
    p0 = np.array([[[0.5, 1.0, 0.0]]])
    p1 = np.array([[[0.5, 3.0, 0.0]]])
    v0, v1 = np.array([[[0.0, -1.2, 0.0]]]), np.array([[[0.0, -0.4, 0.0]]])
    kin = kinematics([(0, 0, 0)], [(0, 0, 0)])
    ev = run(kin, (p0, p1, np.array([[0.1]]), v0, v1))
    assert ev.v_max[0, 0] == pytest.approx(v_max_by_hand(0.8, 1.2), rel=1e-12)
    ev = run(kin, (p1, p0, np.array([[0.1]]), v1, v0))
    assert ev.v_max[0, 0] == pytest.approx(v_max_by_hand(0.8, 1.2), rel=1e-12)


def test_human_speed_interpolates_between_the_end_point_velocities():
    """Human segment from (0.5, 1, -1) to (0.5, 1, 3): the closest point to the arm (z = 0)
    is at parameter 1/4, so its velocity is 3/4 v0 + 1/4 v1 = (0, -1, 0) m/s for
    v0 = (0, -0.6, 0), v1 = (0, -2.2, 0): v_h = 1 m/s."""
    p0 = np.array([[[0.5, 1.0, -1.0]]])
    p1 = np.array([[[0.5, 1.0, 3.0]]])
    v0, v1 = np.array([[[0.0, -0.6, 0.0]]]), np.array([[[0.0, -2.2, 0.0]]])
    ev = run(kinematics([(0, 0, 0)], [(0, 0, 0)]), (p0, p1, np.array([[0.1]]), v0, v1))
    assert ev.v_max[0, 0] == pytest.approx(v_max_by_hand(0.8, 1.0), rel=1e-12)


def test_tangential_motion_does_not_approach():
    """Arm translating along its own axis (x) at 5 m/s past a person at (0.5, 0.5): the
    approach speed is n . v = 0, no violation; the separation 0.5 - 0.2 = 0.3 m."""
    ev = run(kinematics([(5.0, 0, 0)], [(0, 0, 0)]), vertical_humans(1, [(0.5, 0.5)]))
    assert ev.v_rh[0, 0] == pytest.approx(0.0, abs=1e-15)
    assert ev.distance[0, 0] == pytest.approx(0.3, abs=1e-15)
    assert ev.violations.size == 0


def test_separation_subtracts_both_radii_and_is_never_negative():
    """d = |c_h - c_r| - r_robot - r_human: 1 - 0.1 - 0.25 = 0.65 m; capsules that overlap
    (centre distance 0.3 m < 0.35 m) have d = 0, not -0.05."""
    kin = kinematics([(0, 0, 0)], [(0, 0, 0)])
    ev = run(kin, vertical_humans(1, [(0.5, 1.0)], radius=0.25))
    assert ev.distance[0, 0] == pytest.approx(0.65, abs=1e-15)
    ev = run(kin, vertical_humans(1, [(0.5, 0.3)], radius=0.25))
    assert ev.distance[0, 0] == 0.0


def test_touching_segments_report_the_worst_direction_speeds():
    """Where the segments touch, the reported speeds are the worst-direction ones:
    v_rh = |v(c_r)| = 0.5 m/s and v_h = |c_h'| = 1.3 m/s (whatever their directions)."""
    kin = kinematics([(0.3, 0.0, 0.4)], [(0, 0, 0)])
    ev = run(kin, vertical_humans(1, [(0.5, 0.0)], v0=(0.5, 1.2, 0.0)))
    assert ev.violations.tolist() == [[0, 0, 0]]
    v_rh, v_max, d, v_h = ev.violation_values[0]
    assert v_rh == pytest.approx(0.5, rel=1e-12) and v_h == pytest.approx(1.3, rel=1e-12)
    assert d == 0.0 and v_max == 0.0


# ------------------------------------------------------------------- reductions over pairs


def test_worst_pair_and_nearest_human_per_robot_capsule():
    """Two people: A at (0.5, 1) standing, B at (0.5, -1.5) running at the arm at 2 m/s, the
    arm moving towards B at 1 m/s. A is nearer (d 0.8 m vs 1.3 m), but B's pair has the
    worse margin: distance is A's, margin, v_max, v_rh and worst_human are B's; only B's pair
    is violated (v_max(1.3, 2.0) = sqrt(2.45^2 + 6 * 0.88) - 2.45 = 0.909 m/s < 1 m/s)."""
    kin = kinematics([(0, -1.0, 0)], [(0, 0, 0)])
    v0 = np.array([[[0.0, 0.0, 0.0], [0.0, 2.0, 0.0]]])
    ev = run(kin, vertical_humans(1, [(0.5, 1.0), (0.5, -1.5)], v0=v0))
    assert ev.distance[0, 0] == pytest.approx(0.8, abs=1e-15)
    vm_b = v_max_by_hand(1.3, 2.0)
    assert ev.worst_human[0, 0] == 1
    assert ev.v_max[0, 0] == pytest.approx(vm_b, rel=1e-12)
    assert vm_b == pytest.approx(0.909, abs=5e-4)
    assert ev.v_rh[0, 0] == pytest.approx(1.0, abs=1e-15)
    assert ev.margin[0, 0] == pytest.approx(vm_b + 1e-3 - 1.0, rel=1e-9)
    assert ev.violations.tolist() == [[0, 0, 1]]
    np.testing.assert_allclose(ev.violation_values[0], [1.0, vm_b, 1.3, 2.0], rtol=1e-12)
    assert ev.forms_disagree == 0


def test_closest_sample_is_that_of_the_smallest_separation():
    """The person walks from 2 m to 0.6 m and back: closest_sample is the sample of the
    smallest separation over all pairs (index 3), and robot_segments hold the arm."""
    ys = np.array([2.0, 1.5, 1.0, 0.6, 1.2])
    K = ys.size
    p0, p1, r, v0, v1 = vertical_humans(K, [(0.5, 0.0)])
    p0[:, 0, 1] = p1[:, 0, 1] = ys
    ev = run(kinematics(np.zeros((K, 3)), np.zeros((K, 3))), (p0, p1, r, v0, v1))
    np.testing.assert_allclose(ev.distance[:, 0], ys - 0.2, atol=1e-15)
    assert ev.closest_sample == 3
    np.testing.assert_allclose(ev.robot_segments[2, 0], [[0, 0, 0], [1, 0, 0]])
    checked = np.array([True, False, True, True, False])  # unchecked samples are skipped
    ev = run(kinematics(np.zeros((K, 3)), np.zeros((K, 3))), (p0, p1, r, v0, v1), checked)
    assert ev.closest_sample == 3


def test_no_human_capsule_means_nothing_to_check():
    """With no human capsule there is no pair: no violation, NaN curves, closest -1."""
    p = np.zeros((2, 0, 3))
    ev = run(kinematics(np.ones((2, 3)), np.zeros((2, 3))), (p, p, np.zeros((2, 0)), p, p))
    assert ev.violations.shape == (0, 3) and ev.violation_values.shape == (0, 4)
    assert np.isnan(ev.distance).all() and ev.closest_sample == -1


def test_forms_agree_and_violations_follow_eq6_sample_by_sample():
    """On 40 random poses and speeds the forward form agrees with eq. (6) (no disagreement
    counted) and the violations are exactly the pairs with v_rh > v_max(d, v_h) + tol_v,
    v_max from the textbook form."""
    rng = np.random.default_rng(17)
    K = 40
    lin = rng.uniform(-1.5, 1.5, (K, 3))
    hv = rng.uniform(-1.5, 1.5, (K, 1, 3))
    xy = rng.uniform([-0.5, 0.4], [1.5, 1.8], (K, 2))
    p0, p1, r, v0, v1 = vertical_humans(K, [(0.0, 0.0)], v0=hv)
    p0[:, 0, :2] = p1[:, 0, :2] = xy
    ev = run(kinematics(lin, np.zeros((K, 3))), (p0, p1, r, v0, v1))
    expected = []
    for k in range(K):
        x = min(max(xy[k, 0], 0.0), 1.0)
        diff = np.array([xy[k, 0] - x, xy[k, 1], 0.0])
        n = diff / np.linalg.norm(diff)
        d = max(0.0, np.linalg.norm(diff) - 0.2)
        v_h = max(0.0, -n @ hv[k, 0])
        if n @ lin[k] > v_max_by_hand(d, v_h) + PARAMS.tol_v:
            expected.append(k)
    assert ev.forms_disagree == 0
    assert ev.violations[:, 0].tolist() == expected
    assert 0 < len(expected) < K


def test_unknown_human_speed_at_a_checked_sample_is_a_violation():
    """A NaN human velocity at a sample given as checked makes v_h and v_max NaN: the pair
    counts as violated (eq. (6) cannot be shown to hold), whatever the forward form says."""
    kin = kinematics([(0, 0.1, 0)], [(0, 0, 0)])
    ev = run(kin, vertical_humans(1, [(0.5, 1.0)], v0=(np.nan, 0.0, 0.0)))
    assert ev.violations.tolist() == [[0, 0, 0]]
    assert np.isnan(ev.violation_values[0, 1]) and np.isnan(ev.violation_values[0, 3])
    # next to a person who is known and far, the NaN pair is still the worst one reported
    v0 = np.array([[[0.0, 0.0, 0.0], [np.nan, 0.0, 0.0]]])
    ev = run(kin, vertical_humans(1, [(0.5, 3.0), (0.5, 1.0)], v0=v0))
    assert ev.worst_human[0, 0] == 1 and np.isnan(ev.margin[0, 0])
    assert ev.violations.tolist() == [[0, 0, 1]]


def test_segments_exactly_touch_eps_apart_still_have_a_normal():
    """Centre distance exactly TOUCH_EPS = 1e-12 m is not touching (touching is ``<``): the
    normal is defined and an arm sliding along its own axis at 1 m/s has v_rh = 0."""
    y = ssm_check.TOUCH_EPS
    p0, p1, r, v0, v1 = vertical_humans(1, [(0.5, y)], radius=0.0)
    robot = RobotCapsules(ARM.labels, ARM.joint_index, ARM.p0, ARM.p1, np.array([0.0]))
    ev = run(kinematics([(1.0, 0, 0)], [(0, 0, 0)]), (p0, p1, r, v0, v1), robot=robot)
    assert ev.v_rh[0, 0] == 0.0


def test_approach_at_exactly_the_tolerance_is_compliant():
    """Inside the v = 0 threshold (d = 0.05 m < C + Z_d + Z_r = 0.12 m, so v_max = 0) a robot
    approaching at exactly tol_v = 1e-3 m/s is compliant (the bound ``v_rh <= v_max + tol_v``
    is inclusive, in both forms); at 2e-3 m/s it is a violation."""
    humans = vertical_humans(2, [(0.5, 0.25)])
    ev = run(kinematics([(0, 1e-3, 0), (0, 2e-3, 0)], np.zeros((2, 3))), humans)
    assert ev.distance[:, 0] == pytest.approx([0.05, 0.05], abs=1e-15)
    assert ev.margin[0, 0] == 0.0
    assert ev.violations[:, 0].tolist() == [1]
    assert ev.forms_disagree == 0


def test_rounding_at_the_bound_is_not_reported_as_a_disagreement():
    """300 approaches within 1e-15 m/s of v_max + tol_v at separations from 0.15 to 1.3 m: the
    inverse and forward forms of eq. (6) may round to opposite sides there, which is within
    FORMS_AGREE (1e-9 m/s) and never counted as a numerical defect; the pair is violated when
    either form says so."""
    from ssmcheck.iso15066.ssm import max_approach_speed

    rng = np.random.default_rng(3)
    K = 300
    y = rng.uniform(0.35, 1.5, K)
    d = (y - 0.1) - 0.1  # as the check computes it
    v = max_approach_speed(d, 0.0, PARAMS) + PARAMS.tol_v + rng.uniform(-1e-15, 1e-15, K)
    p0, p1, r, v0, v1 = vertical_humans(K, [(0.5, 0.0)])
    p0[:, 0, 1] = p1[:, 0, 1] = y
    ev = run(kinematics(np.column_stack([np.zeros(K), v, np.zeros(K)]), np.zeros((K, 3))),
             (p0, p1, r, v0, v1))  # fmt: skip
    assert np.abs(ev.margin[:, 0]).max() < 1e-12
    assert ev.forms_disagree == 0
    # a pair is violated when either form says so (the check's rule), forms by ssm.py
    from ssmcheck.iso15066.ssm import required_separation

    margin = max_approach_speed(d, 0.0, PARAMS) + PARAMS.tol_v - v
    excess = v - PARAMS.tol_v
    either = (margin < 0) | ((excess > 0) & (required_separation(excess, 0.0, PARAMS) > d))
    assert ev.violations[:, 0].tolist() == np.flatnonzero(either).tolist()
    assert ((margin < 0) != either).any()  # the forward form adds some here
