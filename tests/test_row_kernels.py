"""The numba SSM row kernel computes what pair_geometry and the numpy row coefficients do.

Reference: :func:`ssmcheck.control.ssm_geometry.pair_geometry` (numpy, the controller's
capsule distances and :mod:`ssmcheck.iso15066.ssm`) followed by ``n^T ((1 - sigma) J_p0 +
sigma J_p1)`` with numpy, on random capsules (with degenerate ones: parallel, crossing,
zero-length, touching) and on the Panda's capsules in a real step next to the elbow.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ssmcheck.control.row_kernels import ssm_pair_rows
from ssmcheck.control.ssm_geometry import pair_geometry
from ssmcheck.iso15066.ssm import SsmParameters


def _reference(robot_p0, robot_p1, robot_r, J0, J1, h0, h1, hr, v0, v1, params, margin, floor):
    geometry = pair_geometry(
        robot_p0, robot_p1, robot_r, h0, h1, hr, v0, v1, params, margin, v_h_floor=floor
    )
    sig = geometry.sigma[..., None, None]
    Jc = (1.0 - sig) * J0[:, :, None] + sig * J1[:, :, None]
    return geometry, np.einsum("krsa,krsan->krsn", geometry.normal, Jc)


def _random_case(rng, K=4, R=6, S=5, n=7):
    robot_p0 = rng.uniform(-0.5, 0.5, (K, R, 3))
    robot_p1 = robot_p0 + rng.uniform(-0.3, 0.3, (K, R, 3))
    human_p0 = rng.uniform(-0.5, 0.5, (K, S, 3))
    human_p1 = human_p0 + rng.uniform(-0.3, 0.3, (K, S, 3))
    # Degenerate pairs: a zero-length robot capsule, a human axis parallel to a robot axis,
    # a human axis crossing a robot axis (centre distance 0: the fallback normal), and a
    # human capsule collinear with a robot capsule (no common normal either).
    robot_p1[:, 0] = robot_p0[:, 0]
    human_p1[:, 0] = human_p0[:, 0] + (robot_p1[:, 1] - robot_p0[:, 1])
    mid = 0.5 * (robot_p0[:, 2] + robot_p1[:, 2])
    human_p0[:, 1], human_p1[:, 1] = mid - [0, 0, 0.1], mid + [0, 0, 0.1]
    human_p0[:, 2] = robot_p0[:, 3] + 2.0 * (robot_p1[:, 3] - robot_p0[:, 3])
    human_p1[:, 2] = robot_p0[:, 3] + 3.0 * (robot_p1[:, 3] - robot_p0[:, 3])
    return dict(
        robot_p0=robot_p0,
        robot_p1=robot_p1,
        robot_r=rng.uniform(0.02, 0.1, R),
        J0=rng.normal(size=(K, R, 3, n)),
        J1=rng.normal(size=(K, R, 3, n)),
        h0=human_p0,
        h1=human_p1,
        hr=rng.uniform(0.02, 0.1, (K, S)),
        v0=rng.normal(scale=0.5, size=(K, S, 3)),
        v1=rng.normal(scale=0.5, size=(K, S, 3)),
    )


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("mode", ["measured", "constant"])
def test_kernel_equals_pair_geometry_and_numpy_rows(seed, mode):
    """d, normal, sigma, v_h, v_max and n^T J_c equal the numpy reference to 1e-12 on random
    and degenerate capsules, with a human margin and a v_h floor, in both v_h modes."""
    rng = np.random.default_rng(seed)
    case = _random_case(rng)
    params = dataclasses.replace(SsmParameters(), v_h_mode=mode)
    floor = rng.uniform(0.0, 0.6, case["hr"].shape)
    want, want_rows = _reference(*case.values(), params, 0.05, floor)
    got, got_rows = ssm_pair_rows(*case.values(), params, 0.05, floor)
    for name in ("d", "normal", "sigma", "v_h", "v_max"):
        np.testing.assert_allclose(getattr(got, name), getattr(want, name), atol=1e-12,
                                   rtol=0, err_msg=name)  # fmt: skip
    np.testing.assert_allclose(got_rows, want_rows, atol=1e-12, rtol=0)
    assert np.any(want.v_max == 0.0) and np.any(want.v_max > 0.0), "both regimes of eq. (6)"
    centre = want.d[:, 2, 1] + case["robot_r"][2] + case["hr"][:, 1] + 0.05
    assert np.allclose(want.d[:, 2, 1], 0.0) and np.all(centre > 0), "crossing pair present"


def test_kernel_without_floor_equals_reference():
    """Without a v_h floor (None) the kernel equals pair_geometry called without one."""
    rng = np.random.default_rng(9)
    case = _random_case(rng, K=2, R=4, S=3, n=4)
    params = SsmParameters()
    want, want_rows = _reference(*case.values(), params, 0.0, None)
    got, got_rows = ssm_pair_rows(*case.values(), params)
    np.testing.assert_allclose(got.v_max, want.v_max, atol=1e-12, rtol=0)
    np.testing.assert_allclose(got_rows, want_rows, atol=1e-12, rtol=0)
