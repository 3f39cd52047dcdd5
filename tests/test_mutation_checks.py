"""The rules of the per-sample checks, stated so that a wrong check fails (issue 17).

Each test states one rule of docs/design.md#verification for :mod:`ssmcheck.verify.checks`
and checks it on hand-made or random arrays against an oracle written here sample by sample
(plain loops and the rule's own words, never the vectorised code under test). docs/mutation.md
lists the mutants of the module and which of these tests kills each.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ssmcheck.verify import checks as C

TOL = 1e-9  # [rad], [rad/s], [m], [s]: every tolerance of the module (its docstring)
_PROPS = settings(max_examples=60, deadline=None)
_factor = st.floats(-2.0, 2.0, allow_nan=False)
_mask = st.lists(st.booleans(), min_size=1, max_size=6)


# ------------------------------------------------------------------------ joint velocity limits


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_overspeed_in_either_direction_is_a_violation(sign):
    """``u = -1.05 qdot_max`` violates as ``+1.05 qdot_max`` does, by 0.05 qdot_max; +-limit
    itself passes. Value = |u| [rad/s], bound = qdot_max + 1e-9."""
    limit = np.array([2.0, 1.5])
    u = np.array([[sign * 1.05 * 2.0, 0.0], [sign * 2.0, sign * 1.5], [0.0, sign * 1.05 * 1.5]])
    f = C.joint_velocity_limits(u, limit, np.ones(3, bool), ("a", "b"))
    assert list(f.k) == [0, 2] and f.link == ("a", "b")
    np.testing.assert_allclose(f.value, [2.1, 1.575], rtol=1e-15)
    np.testing.assert_allclose(f.bound, [2.0 + TOL, 1.5 + TOL], rtol=1e-15)
    assert f.worst_margin == pytest.approx(TOL - 0.1, abs=1e-12)
    assert f.samples_checked == 3


def test_velocity_just_inside_the_tolerance_passes():
    """``|u| = qdot_max + 0.5e-9`` passes, ``qdot_max + 2e-9`` violates (tolerance 1e-9)."""
    u = np.array([[-(1.0 + 0.5e-9)], [-(1.0 + 2e-9)]])
    f = C.joint_velocity_limits(u, np.array([1.0]), np.ones(2, bool), ("j",))
    assert list(f.k) == [1]


@_PROPS
@given(
    arrays(np.float64, (5, 3), elements=_factor),
    st.lists(st.booleans(), min_size=5, max_size=5),
)
def test_velocity_limits_match_the_rule_sample_by_sample(factors, examined):
    """Exactly the examined (k, j) with ``|u_kj| > qdot_max_j + 1e-9`` are violations, in
    (k, j) order; samples_checked counts the examined rows; the worst margin is the smallest
    ``qdot_max_j + 1e-9 - |u_kj|`` over them (NaN when none is examined)."""
    limit = np.array([1.0, 2.0, 0.5])
    u = factors * limit
    rows = np.array(examined)
    f = C.joint_velocity_limits(u, limit, rows, ("j0", "j1", "j2"))
    expected = [
        (k, j) for k in range(5) for j in range(3) if rows[k] and abs(u[k, j]) > limit[j] + TOL
    ]
    assert list(zip(f.k.tolist(), [int(x[1]) for x in f.link], strict=True)) == expected
    assert f.samples_checked == sum(examined)
    margins = [limit[j] + TOL - abs(u[k, j]) for k in range(5) for j in range(3) if rows[k]]
    if margins:
        assert f.worst_margin == pytest.approx(min(margins), abs=1e-12)
    else:
        assert np.isnan(f.worst_margin)


# ------------------------------------------------------------------------ joint position limits


def test_lower_joint_limit_is_checked():
    """``q`` 0.1 rad below ``q_min`` violates with value 0.1 (the distance past the limit), as
    0.1 rad above ``q_max`` does; the limits themselves pass."""
    q = np.array([[-1.1, 0.0], [-1.0, 2.0], [0.0, 2.1]])
    f = C.joint_position_limits(
        q, np.array([-1.0, -3.0]), np.array([1.0, 2.0]), np.ones(3, bool), ("a", "b")
    )
    assert list(f.k) == [0, 2] and f.link == ("a", "b")
    np.testing.assert_allclose(f.value, [0.1, 0.1], atol=1e-15)
    np.testing.assert_allclose(f.bound, [TOL, TOL])
    assert f.worst_margin == pytest.approx(TOL - 0.1, abs=1e-15)


@_PROPS
@given(arrays(np.float64, (6, 2), elements=st.floats(-3.0, 3.0)), _mask)
def test_position_limits_match_the_rule_sample_by_sample(q, examined):
    """Exactly the examined (k, j) outside ``[q_min - 1e-9, q_max + 1e-9]`` violate, value =
    distance past the nearer limit; the worst margin is ``1e-9 - max(q_min - q, q - q_max)``
    minimised over the examined rows."""
    rows = np.resize(np.array(examined), 6)
    q_min, q_max = np.array([-1.0, -2.5]), np.array([1.5, 0.5])
    f = C.joint_position_limits(q, q_min, q_max, rows, ("a", "b"))
    excess = {
        (k, j): max(q_min[j] - q[k, j], q[k, j] - q_max[j])
        for k in range(6)
        for j in range(2)
        if rows[k]
    }
    bad = [kj for kj, e in excess.items() if e > TOL]
    assert [(int(k), "ab".index(n)) for k, n in zip(f.k, f.link, strict=True)] == bad
    np.testing.assert_allclose(f.value, [excess[kj] for kj in bad], atol=1e-15)
    assert f.samples_checked == int(rows.sum())
    if excess:
        assert f.worst_margin == pytest.approx(TOL - max(excess.values()), abs=1e-15)


def test_continuous_joint_margin_is_that_of_the_limited_joints():
    """A continuous joint (limits +-inf) never violates and does not set the worst margin."""
    q = np.array([[100.0, 0.5]])
    f = C.joint_position_limits(
        q, np.array([-np.inf, -1.0]), np.array([np.inf, 1.0]), np.ones(1, bool), ("c", "l")
    )
    assert f.k.size == 0
    assert f.worst_margin == pytest.approx(TOL - (0.5 - 1.0), abs=1e-15)


# --------------------------------------------------------------------- human unknown => stopped


@pytest.mark.parametrize("u_value", [1e-3, -1e-3, 2e-9, -2e-9])
def test_unknown_human_with_any_joint_moving_violates(u_value):
    """Human unknown and one joint of three at |u| > 1e-9 rad/s (either sign), alpha = 0: a
    violation with value max |u|; the same with |u| = 0.5e-9 passes (STOP_TOL 1e-9)."""
    u = np.zeros((2, 3))
    u[0, 2] = u_value
    u[1, 1] = 0.5e-9
    f = C.human_unknown_stopped(u, np.zeros(2), np.zeros(2, bool), np.ones(2, bool))
    assert list(f.k) == [0]
    assert f.value[0] == pytest.approx(abs(u_value), rel=1e-12)
    assert f.worst_margin == pytest.approx(TOL - abs(u_value), abs=1e-18)


def test_unknown_human_stopped_looks_at_u_and_at_alpha():
    """Unknown human: u = 0 with alpha = 0.5 violates, u != 0 with alpha = 0 violates, u = 0
    with alpha = 0 passes; a known human never violates; rows that are not finite are not
    examined (log_consistency fails them), and samples_checked counts the finite rows."""
    u = np.array([[0.0], [0.2], [0.0], [0.3], [0.4]])
    alpha = np.array([0.5, 0.0, 0.0, 1.0, 0.0])
    known = np.array([False, False, False, True, False])
    finite = np.array([True, True, True, True, False])
    f = C.human_unknown_stopped(u, alpha, known, finite)
    assert list(f.k) == [0, 1]
    assert f.samples_checked == 4
    np.testing.assert_allclose(f.bound, [C.STOP_TOL] * 2)
    assert f.worst_margin == pytest.approx(TOL - 0.2)


def test_known_human_everywhere_has_no_margin():
    """With the human known at every sample nothing is examined for stopping: NaN margin."""
    f = C.human_unknown_stopped(np.ones((3, 2)), np.ones(3), np.ones(3, bool), np.ones(3, bool))
    assert f.k.size == 0 and np.isnan(f.worst_margin) and f.samples_checked == 3


# ------------------------------------------------------------------------------- s monotonic


def test_backward_step_beyond_tolerance_violates_at_its_sample():
    """``s`` stepping back by 2e-9 m violates at the later sample (value 2e-9); by 0.5e-9 it
    passes; the worst margin is ``S_TOL - 2e-9``."""
    s = np.array([0.1, 0.1 - 0.5e-9, 0.2, 0.2 - 2e-9, 0.3])
    f = C.s_monotonic(s, 1.0, np.ones(5, bool))
    assert list(f.k) == [3]
    assert f.value[0] == pytest.approx(2e-9, rel=1e-6)
    assert f.worst_margin == pytest.approx(TOL - 2e-9, rel=1e-6)
    assert "stepped back" in f.detail[0]


def test_s_below_zero_violates():
    """``s = -1e-6`` m (below the start of the path) violates with value 1e-6; 0 passes."""
    f = C.s_monotonic(np.array([-1e-6, 0.0, 0.1]), 0.2, np.ones(3, bool))
    assert list(f.k) == [0] and f.value[0] == pytest.approx(1e-6)
    assert "outside" in f.detail[0]


def test_s_beyond_s_max_by_less_than_tolerance_passes():
    """``s = s_max + 0.5e-9`` passes, ``s_max + 2e-9`` violates."""
    s = np.array([0.0, 0.3 + 0.5e-9, 0.3 + 0.5e-9, 0.3 + 2e-9])
    f = C.s_monotonic(s, 0.3, np.ones(4, bool))
    assert list(f.k) == [3]


def test_non_finite_rows_break_the_backward_pair():
    """A step back across a non-finite row is not judged (either neighbour unknown), nor the
    row itself; a step back between two finite rows is; samples_checked counts finite rows."""
    s = np.array([0.5, 0.9, 0.4, 0.2])  # s is finite in row 1 (another column is not)
    finite = np.array([True, False, True, True])
    f = C.s_monotonic(s, 1.0, finite)
    assert list(f.k) == [3]
    assert f.value[0] == pytest.approx(0.2)
    assert f.samples_checked == 3


def test_violations_of_s_are_in_time_order():
    """Backward steps and out-of-range samples are listed together in sample order (a sample
    both below 0 and a step back counts twice, the step first)."""
    s = np.array([0.0, 0.5, 0.4, 1.5, -0.1])
    f = C.s_monotonic(s, 1.0, np.ones(5, bool))
    assert list(f.k) == [2, 3, 4, 4]
    np.testing.assert_allclose(f.value, [0.1, 0.5, 1.6, 0.1], rtol=1e-12)


# ---------------------------------------------------------------------------- upper bound check


def test_upper_bound_examines_only_the_given_samples_and_nan_violates():
    """Violations of ``value <= bound`` at the examined samples only; NaN violates and makes
    the worst margin -inf; a value equal to the bound passes."""
    value = np.array([0.1, 0.3, np.nan, 0.2, 0.5])
    examined = np.array([True, True, True, True, False])
    f = C.upper_bound_check("path_position", "m", value, 0.2, examined, "{value:.3g}")
    assert list(f.k) == [1, 2]
    assert f.samples_checked == 4
    assert f.worst_margin == -np.inf
    assert f.detail[0] == "0.3"
    g = C.upper_bound_check("path_position", "m", value[:2], 0.2, np.ones(2, bool), "")
    assert g.worst_margin == pytest.approx(-0.1)


# ---------------------------------------------------------------------------- log consistency


def _log_case(k=4, n=2, dt=0.01, seed=0):
    """A consistent log: t_k = k dt, q_{k+1} = q_k + dt u_k, s_{k+1} = candidates[k, 0]."""
    rng = np.random.default_rng(seed)
    t = np.arange(k) * dt
    u = rng.uniform(-1, 1, (k, n))
    q = np.vstack([np.zeros(n), np.cumsum(dt * u[:-1], axis=0)])
    s = np.linspace(0.0, 0.003, k)
    cand = np.column_stack([np.append(s[1:], s[-1]), np.full(k, 9.0)])
    return t, s, np.full(k, 0.5), q, u, cand, dt


def _log(t, s, alpha, q, u, cand, dt, nonfinite=()):
    return C.log_consistency(t, s, alpha, q, u, cand, dt, list(nonfinite), ("j0", "j1"))


@pytest.mark.parametrize("which", ["t", "s", "q"])
def test_worst_log_margin_is_that_of_the_largest_residual(which):
    """A residual of 0.6e-9 (within tolerance) in the time step, in s or in q sets the worst
    margin to 1e-9 - 0.6e-9 = 0.4e-9, whichever of the three it is in."""
    t, s, alpha, q, u, cand, dt = _log_case()
    t, q, cand = t.copy(), q.copy(), cand.copy()
    if which == "t":
        t[2:] += 0.6e-9
    elif which == "s":
        cand[1, 0] += 0.6e-9
    else:
        q[2:, 0] += 0.6e-9
    f = _log(t, s, alpha, q, u, cand, dt)
    assert f.k.size == 0
    assert f.worst_margin == pytest.approx(0.4e-9, abs=2e-17)


def test_consistent_log_has_no_violation_and_positive_margin():
    """A log that is its own Euler integration passes every rule with margin ~1e-9."""
    f = _log(*_log_case())
    assert f.k.size == 0 and f.samples_checked == 4
    assert 0.0 < f.worst_margin <= TOL


@pytest.mark.parametrize("delta", [2e-9, -2e-9])
def test_q_update_off_either_way_is_flagged_at_the_next_sample(delta):
    """``q_{k+1}`` off its Euler update by +-2e-9 rad on one joint: one violation at k + 1,
    value 2e-9, that joint named; +-0.5e-9 passes."""
    t, s, alpha, q, u, cand, dt = _log_case()
    q = q.copy()
    q[2:, 1] += delta  # the step 1 -> 2 is off, the later ones are not
    q[3:, 0] += 0.5e-9 * np.sign(delta)
    f = _log(t, s, alpha, q, u, cand, dt)
    assert list(f.k) == [2] and f.link == ("j1",)
    assert f.value[0] == pytest.approx(2e-9, rel=1e-3)
    assert f.worst_margin == pytest.approx(TOL - 2e-9, rel=1e-3)


@pytest.mark.parametrize("delta", [2e-9, -2e-9])
def test_time_step_off_either_way_is_flagged(delta):
    """``t_{k+1} - t_k = dt +- 2e-9`` s is flagged at k + 1; the next step (back to the grid)
    too, since it is off by the opposite amount."""
    t, s, alpha, q, u, cand, dt = _log_case()
    t = t.copy()
    t[1] += delta
    f = _log(t, s, alpha, q, u, cand, dt)
    assert list(f.k) == [1, 2]
    assert "time step" in f.detail[0]


@pytest.mark.parametrize("delta", [2e-9, -2e-9])
def test_s_must_match_a_candidate_either_way(delta):
    """``s_{k+1}`` 2e-9 m above or below its nearest accepted candidate is flagged at k + 1."""
    t, s, alpha, q, u, cand, dt = _log_case()
    cand = cand.copy()
    cand[2, 0] += delta
    f = _log(t, s, alpha, q, u, cand, dt)
    assert list(f.k) == [3] and "sdot" in f.detail[0]
    assert f.value[0] == pytest.approx(2e-9, rel=1e-3)


@pytest.mark.parametrize(("value", "bad"), [(-2e-9, True), (1 + 2e-9, True), (0.0, False),
                                            (1.0, False), (-0.5e-9, False)])  # fmt: skip
def test_alpha_outside_unit_interval_is_flagged(value, bad):
    """``alpha`` below 0 or above 1 by more than 1e-9 is a violation at its own sample."""
    t, s, alpha, q, u, cand, dt = _log_case()
    alpha = alpha.copy()
    alpha[3] = value
    f = _log(t, s, alpha, q, u, cand, dt)
    assert list(f.k) == ([3] if bad else [])
    if bad:
        assert "alpha" in f.detail[0] and f.value[0] == pytest.approx(2e-9, rel=1e-3)


def test_log_violations_are_in_sample_order_with_their_details():
    """Several rules broken at once: listed by sample, the non-finite cell first at its row."""
    t, s, alpha, q, u, cand, dt = _log_case(k=5)
    alpha = alpha.copy()
    alpha[1] = 1.5
    q = q.copy()
    q[4, 0] += 1e-6
    f = _log(t, s, alpha, q, u, cand, dt, nonfinite=[(3, "solve_time")])
    assert list(f.k) == [1, 3, 4]
    assert "alpha" in f.detail[0] and "solve_time" in f.detail[1] and f.link[2] == "j0"
    np.testing.assert_allclose(f.bound, [TOL, 0.0, TOL])
    assert f.worst_margin == -np.inf


def test_single_sample_log_checks_only_alpha():
    """With one sample there is no step to check; alpha is still checked."""
    f = C.log_consistency(
        np.zeros(1), np.zeros(1), np.array([2.0]), np.zeros((1, 2)), np.zeros((1, 2)),
        np.zeros((1, 1)), 0.01, [], ("j0", "j1"),
    )  # fmt: skip
    assert list(f.k) == [0] and f.worst_margin == pytest.approx(TOL - 1.0)


def test_human_becoming_unknown_inside_a_period_needs_the_held_command_to_stop():
    """Known at sample 1 but unknown from t = 0.013 s (onset inside period 1): the command
    held from sample 1 must be a stop, so u = 0.2 there violates (and the detail says from
    when); a stopped command with alpha = 0 passes; without onset only unknown samples count."""
    u = np.array([[0.0], [0.2], [0.0], [0.0]])
    alpha = np.array([1.0, 0.0, 0.0, 0.0])
    known = np.array([True, True, False, True])
    onset = np.array([np.nan, 0.013, np.nan, np.nan])
    f = C.human_unknown_stopped(u, alpha, known, np.ones(4, bool), onset)
    assert list(f.k) == [1] and "0.013" in f.detail[0]
    assert f.worst_margin == pytest.approx(TOL - 0.2)
    u[1] = 0.0
    assert C.human_unknown_stopped(u, alpha, known, np.ones(4, bool), onset).k.size == 0
    alpha[1] = 0.3
    assert list(C.human_unknown_stopped(u, alpha, known, np.ones(4, bool), onset).k) == [1]
    assert C.human_unknown_stopped(u, alpha, known, np.ones(4, bool)).k.size == 0


def test_every_tolerance_is_inclusive():
    """A value exactly at its tolerance passes, in every check (``value <= bound``): joint
    speed ``|u| = qdot_max + 1e-9``, joint position 1e-9 past either limit, a step back of s of
    exactly 1e-9 m and ``s = -1e-9`` m, ``max |u| = STOP_TOL`` with the human unknown, log
    residuals of exactly 1e-9 in t, q and s, and ``alpha = -1e-9``. (Values chosen so the
    residuals are exactly the tolerance in floating point.)"""
    one = np.ones(1, bool)
    qmax = np.array([1.0])
    assert C.joint_velocity_limits(np.array([[-(1.0 + TOL)]]), qmax, one, ("j",)).k.size == 0
    q, zero = np.array([[TOL]]), np.zeros(1)
    assert C.joint_position_limits(q, -qmax, zero, one, ("j",)).k.size == 0
    assert C.joint_position_limits(-q, zero, qmax, one, ("j",)).k.size == 0
    assert C.s_monotonic(np.array([TOL, 0.0]), 1.0, np.ones(2, bool)).k.size == 0
    assert C.s_monotonic(np.array([-TOL]), 1.0, one).k.size == 0
    u = np.array([[-C.STOP_TOL]])
    assert C.human_unknown_stopped(u, np.zeros(1), ~one, one).k.size == 0
    f = C.log_consistency(
        np.array([0.0, 2e-9]), np.array([0.0, TOL]), np.array([1.0, -TOL]),
        np.array([[0.0], [TOL]]), np.zeros((2, 1)), np.zeros((2, 1)), 1e-9, [], ("j",),
    )  # fmt: skip
    assert f.k.size == 0 and f.worst_margin == 0.0


def test_a_two_sample_log_is_checked():
    """The steps are checked from two samples on: a q step off by 1e-6 rad in a two-sample
    log is a violation at sample 1."""
    f = C.log_consistency(
        np.array([0.0, 0.01]), np.zeros(2), np.ones(2), np.array([[0.0], [1e-6]]),
        np.zeros((2, 1)), np.zeros((2, 1)), 0.01, [], ("j",),
    )  # fmt: skip
    assert list(f.k) == [1] and f.link == ("j",)


def test_rotation_angle_broadcasts_over_leading_axes():
    """``rotation_angle`` takes (..., 3, 3): on a (2, 5) batch it equals scipy's rotation
    angle of ``R_des^T R`` element by element, and a single pair gives a scalar."""
    from scipy.spatial.transform import Rotation

    a = Rotation.random(10, random_state=4)
    b = Rotation.random(10, random_state=5)
    expected = (a.inv() * b).magnitude().reshape(2, 5)
    got = C.rotation_angle(a.as_matrix().reshape(2, 5, 3, 3), b.as_matrix().reshape(2, 5, 3, 3))
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert np.ndim(C.rotation_angle(a.as_matrix()[0], b.as_matrix()[0])) == 0


def test_a_finding_without_violations_lists_none():
    """A Finding given only its name, unit, count and margin has no violation: empty k (int),
    value and bound, and no labels."""
    f = C.Finding(name="ssm", unit="m/s", samples_checked=3, worst_margin=0.1)
    assert f.k.shape == f.value.shape == f.bound.shape == (0,)
    assert f.k.dtype.kind == "i"
    assert f.link == f.human == f.detail == ()


def test_stop_check_of_a_robot_without_joints_looks_at_alpha():
    """A robot with no joint commands (u of shape (K, 0)) is stopped in u; with the human
    unknown only alpha != 0 violates, with value 0."""
    f = C.human_unknown_stopped(
        np.zeros((3, 0)), np.array([0.0, 0.5, 0.0]), np.zeros(3, bool), np.ones(3, bool)
    )
    assert list(f.k) == [1] and f.value.tolist() == [0.0]
