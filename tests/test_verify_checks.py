"""Per-sample checks other than eq. (6), on small hand-made arrays."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ssmcheck.verify import checks as C


def test_rotation_angle_matches_scipy():
    """The angle of R_des^T R equals scipy's rotation-vector magnitude, also near 0 and pi."""
    rng = np.random.default_rng(2)
    angles = np.concatenate([[0.0, 1e-9, 1e-4, np.pi - 1e-6, np.pi], rng.uniform(0, np.pi, 50)])
    axes = rng.normal(size=(angles.size, 3))
    rel = Rotation.from_rotvec(axes / np.linalg.norm(axes, axis=1)[:, None] * angles[:, None])
    base = Rotation.random(angles.size, random_state=3)
    R_des = base.as_matrix()
    R = (base * rel).as_matrix()
    np.testing.assert_allclose(C.rotation_angle(R_des, R), angles, atol=1e-12)


def test_joint_limits_with_continuous_joint():
    """Infinite limits (continuous joint) never violate; a finite one does, by the excess."""
    q = np.array([[10.0, 1.0], [-10.0, 2.5]])
    f = C.joint_position_limits(
        q,
        np.array([-np.inf, -2.0]),
        np.array([np.inf, 2.0]),
        np.array([True, True]),
        ("wrist", "elbow"),
    )
    assert list(f.k) == [1] and f.link == ("elbow",)
    assert f.value[0] == pytest.approx(0.5) and f.worst_margin == pytest.approx(1e-9 - 0.5)


def test_unknown_human_needs_alpha_zero_too():
    """Where the human is unknown, u = 0 with alpha = 0.5 still violates; known samples
    never do."""
    u = np.zeros((3, 2))
    u[0] = 1.0  # known: fine
    f = C.human_unknown_stopped(
        u, np.array([1.0, 0.5, 0.0]), np.array([True, False, False]), np.ones(3, bool)
    )
    assert list(f.k) == [1] and "alpha = 0.5" in f.detail[0]
    assert f.samples_checked == 3


def test_s_range_and_backward_steps():
    """s below 0 or beyond s_max, and backward steps, each violate once at their sample."""
    s = np.array([0.0, 0.1, 0.05, 0.2, 0.3 + 1e-6])
    f = C.s_monotonic(s, 0.3, np.ones(5, bool))
    assert sorted(f.k) == [2, 4]
    assert f.value[list(f.k).index(2)] == pytest.approx(0.05)
    assert f.value[list(f.k).index(4)] == pytest.approx(1e-6)


def _log(s_next_candidates, q=None, t=None):
    t = np.arange(3) * 0.01 if t is None else t
    q = np.array([[0.0], [0.001], [0.002]]) if q is None else q
    u = np.array([[0.1], [0.1], [0.0]])
    s = np.array([0.0, 0.0005, 0.001])
    return C.log_consistency(
        t, s, np.array([1.0, 1.0, 0.0]), q, u, s_next_candidates, 0.01, [], ("j",)
    )


def test_log_accepts_either_integration_of_s():
    """s_{k+1} may match any one accepted candidate (exact advance or Euler)."""
    good = np.array([[0.0005, 0.7], [0.9, 0.001], [0.001, 0.001]])
    assert _log(good).k.size == 0
    bad = np.array([[0.0006, 0.0007], [0.9, 0.001], [0.001, 0.001]])
    f = _log(bad)
    assert list(f.k) == [1] and "sdot" in f.detail[0]


def test_log_flags_q_and_time_and_nonfinite():
    """A q update off by 1e-6 rad, an irregular time step and a non-finite cell are flagged,
    each at the sample where it shows."""
    ok = np.array([[0.0005], [0.001], [0.001]])
    f = _log(ok, q=np.array([[0.0], [0.001 + 1e-6], [0.002 + 1e-6]]))
    assert list(f.k) == [1] and f.link == ("j",)
    f = _log(ok, t=np.array([0.0, 0.01, 0.03]))
    assert list(f.k) == [2] and "time step" in f.detail[0]
    f = C.log_consistency(
        np.zeros(1), np.zeros(1), np.zeros(1), np.zeros((1, 1)), np.zeros((1, 1)),
        np.zeros((1, 1)), 0.01, [(0, "solve_time")], ("j",),
    )  # fmt: skip
    assert list(f.k) == [0] and "solve_time" in f.detail[0] and f.worst_margin == -np.inf
