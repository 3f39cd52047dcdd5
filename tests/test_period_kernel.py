"""The compiled period-bound margins equal PeriodBound's numpy margins (issue 10).

:meth:`PeriodBound.certified` and :meth:`PeriodBound.largest_scale` run on the numba kernel of
:mod:`ssmcheck.control.period_kernel`; the numpy :meth:`PeriodBound.margins` stays the
readable reference. Random bounds in all three human-speed models (v_h_max only, with
a_h_max, constant v_h), with credited and uncredited velocities, are compared.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ssmcheck.control import period_kernel
from ssmcheck.control.period_bound import HumanAssumptions, PeriodBound
from ssmcheck.iso15066.ssm import SsmParameters


def _bound(seed: int, kind: str) -> PeriodBound:
    rng = np.random.default_rng(seed)
    R, S, n = 10, 9, 7
    normal = rng.normal(size=(R, S, 3))
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    v_age = rng.uniform(0.01, 0.05, S)
    v_age[0] = np.inf  # a segment whose velocity may not be credited
    params = dataclasses.replace(
        SsmParameters(), v_h_mode="constant" if kind == "constant" else "measured"
    )
    return PeriodBound(
        D=rng.uniform(1.0, 2.0, (R, S)),
        normal=normal,
        sigma=rng.uniform(0.0, 1.0, (R, S)),
        radii=rng.uniform(0.05, 0.2, (R, S)),
        rho_h=0.01,
        J0=rng.normal(scale=0.5, size=(R, 3, n)),
        J1=rng.normal(scale=0.5, size=(R, 3, n)),
        moves=rng.uniform(size=(R, n)) < 0.7,
        arm=rng.uniform(0.1, 0.8, R),
        v_human=rng.normal(scale=0.5, size=(2, S, 3)),
        v_age=v_age,
        assumptions=HumanAssumptions(v_h_max=2.0, a_h_max=10.0 if kind == "a_h_max" else None),
        params=params,
        dt=0.01,
    )


@pytest.mark.parametrize("kind", ["v_h_max", "a_h_max", "constant"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kernel_equals_the_numpy_margins(seed, kind):
    """The kernel's margins equal PeriodBound.margins (numpy) to 1e-12 for commands of
    several sizes; certified() is "all numpy margins >= 0" and largest_scale() the bisection
    on the numpy margins, with both outcomes present."""
    bound = _bound(seed, kind)
    rng = np.random.default_rng(100 + seed)
    outcomes = set()
    for size in (1e-4, 0.3, 3.0):
        u = rng.normal(scale=size, size=bound.J0.shape[-1])
        want = bound.margins(u)
        got = np.empty_like(want)
        period_kernel.period_margins(u, *bound._kernel_args(), got)
        np.testing.assert_allclose(got, want, atol=1e-12, rtol=0)
        certified = bool(np.all(want >= 0.0))
        assert bound.certified(u) is certified
        outcomes.add(certified)
        lo, hi = 0.0, 1.0  # bisection on the numpy margins, as largest_scale documents
        if not certified:
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if np.all(bound.margins(mid * u) >= 0.0) else (lo, mid)
        assert bound.largest_scale(u) == (1.0 if certified else lo)
    assert outcomes == {True, False}
