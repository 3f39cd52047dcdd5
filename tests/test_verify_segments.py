"""The verifier's own segment closest-point routine, against hand cases and coal."""

from __future__ import annotations

import coal
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import minimize

from ssmcheck.verify.segments import segment_closest_points


def _coal_capsule(p0: np.ndarray, p1: np.ndarray, radius: float):
    """A coal capsule (axis along local z, ``Capsule(radius, length)``) placed on p0 -> p1."""
    length = float(np.linalg.norm(p1 - p0))
    z = (p1 - p0) / length if length > 0 else np.array([0.0, 0.0, 1.0])
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(z, helper)
    x /= np.linalg.norm(x)
    rotation = np.column_stack([x, np.cross(z, x), z])
    return coal.Capsule(radius, length), coal.Transform3s(rotation, 0.5 * (p0 + p1))


def _coal_distance(a0, a1, ra, b0, b1, rb) -> float:
    ga, ta = _coal_capsule(a0, a1, ra)
    gb, tb = _coal_capsule(b0, b1, rb)
    return coal.distance(ga, ta, gb, tb, coal.DistanceRequest(), coal.DistanceResult())


def test_hand_cases():
    """Crossing, parallel-overlapping, colinear-disjoint, point-segment and point-point cases
    give the distances worked out by hand."""
    cases = [
        # a0, a1, b0, b1, distance (hand), s, t
        ((0, 0, 0), (1, 0, 0), (0.5, -1, 1), (0.5, 1, 1), 1.0, 0.5, 0.5),  # skew cross at z = 1
        ((0, 0, 0), (2, 0, 0), (3, 0, 0), (4, 0, 0), 1.0, 1.0, 0.0),  # colinear, gap 1
        ((0, 0, 0), (0, 0, 0), (1, -1, 0), (1, 1, 0), 1.0, 0.0, 0.5),  # point to segment
        ((1, 2, 3), (1, 2, 3), (1, 2, 5), (1, 2, 5), 2.0, 0.0, 0.0),  # point to point
        ((0, 0, 0), (3, 4, 0), (3, 4, 0), (6, 0, 0), 0.0, 1.0, 0.0),  # touching at an end
    ]
    for a0, a1, b0, b1, d, s, t in cases:
        c = segment_closest_points(a0, a1, b0, b1)
        assert_allclose(c.distance, d, atol=1e-15, err_msg=f"{a0, a1, b0, b1}")
        assert_allclose([c.s, c.t], [s, t], atol=1e-15)
    # parallel with overlap: distance is the offset, any overlapping pair is a minimiser
    c = segment_closest_points((0, 0, 0), (2, 0, 0), (1, 0.5, 0), (3, 0.5, 0))
    assert_allclose(c.distance, 0.5, atol=1e-15)
    assert 1.0 <= float(c.ca[0]) <= 2.0
    assert_allclose(np.linalg.norm(c.cb - c.ca), 0.5, atol=1e-15)


def test_agrees_with_coal_on_random_capsules():
    """On 3000 random capsule pairs (a third nearly parallel, 200 point-like), the separation
    max(0, |cb - ca| - ra - rb) equals coal's capsule distance: to 1e-9 m in general; for
    nearly parallel pairs coal itself is only good to ~1e-7 m (it overestimates: a bounded
    scipy minimisation of one such pair agrees with this routine, not with coal), so there
    the routine must be within 1e-6 m of coal and never above it."""
    rng = np.random.default_rng(15066)
    n = 3000
    third = n // 3
    a0 = rng.uniform(-1, 1, (n, 3))
    a1 = a0 + rng.normal(size=(n, 3)) * rng.uniform(0, 0.6, (n, 1))
    b0 = rng.uniform(-1, 1, (n, 3))
    b1 = b0 + rng.normal(size=(n, 3)) * 0.4
    b1[:third] = (
        b0[:third]
        + (a1[:third] - a0[:third]) * rng.uniform(-1.5, 1.5, (third, 1))
        + rng.normal(size=(third, 3)) * 1e-7
    )
    a1[third : third + 200] = a0[third : third + 200]  # spheres
    ra = rng.uniform(0.0, 0.2, n)
    rb = rng.uniform(0.0, 0.2, n)
    mine = np.maximum(0.0, segment_closest_points(a0, a1, b0, b1).distance - ra - rb)
    reference = np.array(
        [_coal_distance(a0[i], a1[i], ra[i], b0[i], b1[i], rb[i]) for i in range(n)]
    )
    reference = np.maximum(reference, 0.0)  # coal reports penetration as a negative distance
    assert_allclose(mine[third:], reference[third:], atol=1e-9, rtol=0)
    assert_allclose(mine[:third], reference[:third], atol=1e-6, rtol=0)
    assert np.all(mine[:third] <= reference[:third] + 1e-12)
    assert np.count_nonzero(reference == 0) > 10, "the sample must include touching pairs"

    i = int(np.argmax(reference[:third] - mine[:third]))  # the worst disagreement

    def gap(x: np.ndarray) -> float:
        return float(
            np.linalg.norm(a0[i] + x[0] * (a1[i] - a0[i]) - b0[i] - x[1] * (b1[i] - b0[i]))
        )

    grid = [
        (gap(np.array([u, v])), u, v)
        for u in np.linspace(0, 1, 101)
        for v in np.linspace(0, 1, 101)
    ]
    _, u0, v0 = min(grid)
    best = minimize(
        gap,
        [u0, v0],
        bounds=[(0, 1), (0, 1)],
        method="L-BFGS-B",
        options={"ftol": 1e-16, "gtol": 1e-14},
    )
    assert_allclose(mine[i] + ra[i] + rb[i], best.fun, atol=1e-10)


def test_closest_points_lie_on_segments_and_realise_the_distance():
    """The returned points are a0 + s da, b0 + t db with s, t in [0, 1], their distance is
    the one returned, and no point pair on a fine grid of both segments is closer."""
    rng = np.random.default_rng(7)
    a0, a1, b0, b1 = (rng.normal(size=(200, 3)) for _ in range(4))
    c = segment_closest_points(a0, a1, b0, b1)
    assert np.all((c.s >= 0) & (c.s <= 1) & (c.t >= 0) & (c.t <= 1))
    assert_allclose(c.ca, a0 + c.s[:, None] * (a1 - a0), atol=1e-15)
    assert_allclose(np.linalg.norm(c.cb - c.ca, axis=1), c.distance, atol=1e-14)
    grid = np.linspace(0, 1, 101)
    pa = a0[:, None] + grid[None, :, None] * (a1 - a0)[:, None]
    pb = b0[:, None] + grid[None, :, None] * (b1 - b0)[:, None]
    brute = np.linalg.norm(pa[:, :, None] - pb[:, None, :], axis=-1).min(axis=(1, 2))
    assert np.all(c.distance <= brute + 1e-12)


@pytest.mark.parametrize("shape", [(4, 1, 3), (2, 3, 5, 3)])
def test_broadcasts_and_propagates_nan(shape):
    """Leading axes broadcast; a NaN coordinate gives NaN, never a finite distance."""
    rng = np.random.default_rng(1)
    a0 = rng.normal(size=shape)
    a0.flat[0] = np.nan
    c = segment_closest_points(a0, a0 + 1.0, rng.normal(size=shape[-2:]), np.zeros(3))
    assert c.distance.shape == np.broadcast_shapes(shape, shape[-2:])[:-1]
    assert np.isnan(c.distance.flat[0])
    assert np.isfinite(c.distance.flat[1:]).all()


def test_compiled_kernel_agrees_with_the_numpy_form():
    """The compiled kernel (used for every evaluation) against the numpy form on 20,000
    random pairs with point-like, parallel and non-finite cases mixed in: the same distance
    to 1e-12 m, and where the parameters differ (ties of parallel segments) both pairs of
    points are at that distance; NaN input gives NaN."""
    from ssmcheck.verify import segments as S

    rng = np.random.default_rng(7)
    n = 20_000
    a0, a1, b0, b1 = (rng.normal(size=(n, 3)) for _ in range(4))
    b1[:500] = b0[:500]  # human point
    a1[500:1000] = a0[500:1000]  # robot point
    b1[1000:1500] = b0[1000:1500] + 0.7 * (a1[1000:1500] - a0[1000:1500])  # parallel
    a0[7, 1] = np.nan
    ref, fast = S._numpy(a0, a1, b0, b1), S._compiled(a0, a1, b0, b1)
    ok = np.isfinite(ref.distance)
    assert np.isnan(fast.distance[7]) and np.count_nonzero(~ok) == 1
    np.testing.assert_allclose(fast.distance[ok], ref.distance[ok], rtol=0, atol=1e-12)
    gap = np.linalg.norm(fast.cb - fast.ca, axis=-1)
    np.testing.assert_allclose(gap[ok], ref.distance[ok], rtol=0, atol=1e-12)
    assert S.segment_closest_points(a0, a1, b0, b1).distance.shape == (n,)
