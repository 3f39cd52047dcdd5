"""Tests of ssmcheck.geometry.capsule_distance: hand-derived cases, coal, and properties."""

from __future__ import annotations

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from numpy.testing import assert_allclose, assert_array_equal
from scipy.spatial.transform import Rotation

from ssmcheck.errors import InputError
from ssmcheck.geometry import (
    NORMAL_EPS,
    CapsuleDistance,
    capsule_distance,
    closest_points_segments,
    pairwise_capsule_distance,
)


def _v(*xyz: float) -> np.ndarray:
    return np.array(xyz, dtype=float)


# --------------------------------------------------------------------------- hand-derived cases


def test_parallel_offset_segments() -> None:
    """Parallel segments 1 m apart with overlap [0.5, 1] in x: distance 1 - ra - rb, normal +y.

    a: (0,0,0)->(1,0,0); b: (0.5,1,0)->(1.5,1,0). Every point of a with x in [0.5, 1] is at
    distance 1 from the point of b straight above it (same x, y = 1), and no pair is closer
    since the y-offset alone is 1. So centre distance 1, distance 1 - 0.125 - 0.25 = 0.625,
    ca.x == cb.x in [0.5, 1], sb = sa - 0.5, normal (0, 1, 0).
    """
    r = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.125, _v(0.5, 1, 0), _v(1.5, 1, 0), 0.25)
    assert r.centre_distance == pytest.approx(1.0, abs=1e-15)
    assert r.distance == pytest.approx(0.625, abs=1e-15)
    assert 0.5 <= r.sa <= 1.0
    assert r.sb == pytest.approx(r.sa - 0.5, abs=1e-15)
    assert r.ca[0] == pytest.approx(r.cb[0], abs=1e-15)
    assert_allclose(r.normal, [0, 1, 0], atol=1e-15)


def test_crossing_perpendicular_segments() -> None:
    """a along x through the origin, b along y at z = 1: closest points at the middles.

    a: (-1,0,0)->(1,0,0), b: (0,-1,1)->(0,1,1). |a(s) - b(t)|^2 = (2s-1)^2 + (2t-1)^2 + 1 is
    minimal at s = t = 1/2, with ca = (0,0,0), cb = (0,0,1), centre distance 1, normal +z;
    radii 0.25 + 0.5 give distance 0.25.
    """
    r = capsule_distance(_v(-1, 0, 0), _v(1, 0, 0), 0.25, _v(0, -1, 1), _v(0, 1, 1), 0.5)
    assert r.sa == pytest.approx(0.5, abs=1e-15)
    assert r.sb == pytest.approx(0.5, abs=1e-15)
    assert_allclose(r.ca, [0, 0, 0], atol=1e-15)
    assert_allclose(r.cb, [0, 0, 1], atol=1e-15)
    assert_allclose(r.normal, [0, 0, 1], atol=1e-15)
    assert r.centre_distance == pytest.approx(1.0, abs=1e-15)
    assert r.distance == pytest.approx(0.25, abs=1e-15)


def test_touching_and_overlapping_capsules_have_zero_distance() -> None:
    """Radii summing exactly to the axis gap give 0 (binary fractions, exact); overlap clamps to 0.

    a: (0,0,0)->(1,0,0), b: (0,0.5,0)->(1,0.5,0): axis gap 0.5 = 0.25 + 0.25 exactly in binary,
    so 0.5 - 0.25 - 0.25 = 0 exactly. With radii 0.5 + 0.5 the capsules overlap by 0.5 and the
    distance is clamped to 0 while the centre distance stays 0.5.
    """
    touch = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.25, _v(0, 0.5, 0), _v(1, 0.5, 0), 0.25)
    assert touch.distance == 0.0
    assert touch.centre_distance == 0.5
    overlap = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.5, _v(0, 0.5, 0), _v(1, 0.5, 0), 0.5)
    assert overlap.distance == 0.0
    assert overlap.centre_distance == 0.5
    assert_allclose(overlap.normal, [0, 1, 0], atol=1e-15)


def test_degenerate_segment_is_a_sphere() -> None:
    """A zero-length segment a0 == a1 is a sphere; its distance to a segment is point-segment.

    Sphere at the origin, radius 0.5. Segment b (-1,2,0)->(1,2,0): foot of the perpendicular
    (0,2,0) is inside b (sb = 1/2), centre distance 2, distance 2 - 0.5 - 0.25 = 1.25.
    Segment b (3,4,0)->(6,8,0) points away from the origin, so the closest point is its start
    (sb = 0), centre distance sqrt(9 + 16) = 5, normal (0.6, 0.8, 0).
    """
    r = capsule_distance(_v(0, 0, 0), _v(0, 0, 0), 0.5, _v(-1, 2, 0), _v(1, 2, 0), 0.25)
    assert r.sb == pytest.approx(0.5, abs=1e-15)
    assert_allclose(r.cb, [0, 2, 0], atol=1e-15)
    assert_allclose(r.ca, [0, 0, 0], atol=0)
    assert r.distance == pytest.approx(1.25, abs=1e-15)
    r = capsule_distance(_v(0, 0, 0), _v(0, 0, 0), 0.5, _v(3, 4, 0), _v(6, 8, 0), 0.0)
    assert r.sb == 0.0
    assert r.centre_distance == pytest.approx(5.0, abs=1e-15)
    assert r.distance == pytest.approx(4.5, abs=1e-15)
    assert_allclose(r.normal, [0.6, 0.8, 0], atol=1e-15)
    # The same with the roles swapped: the segment is a, the point is b.
    r = capsule_distance(_v(3, 4, 0), _v(6, 8, 0), 0.0, _v(0, 0, 0), _v(0, 0, 0), 0.5)
    assert r.sa == 0.0
    assert r.distance == pytest.approx(4.5, abs=1e-15)
    assert_allclose(r.normal, [-0.6, -0.8, 0], atol=1e-15)


def test_point_point() -> None:
    """Two points (1,2,3) and (4,6,3): a 3-4-5 triangle, centre distance 5, normal (0.6,0.8,0)."""
    r = capsule_distance(_v(1, 2, 3), _v(1, 2, 3), 1.0, _v(4, 6, 3), _v(4, 6, 3), 1.5)
    assert r.centre_distance == pytest.approx(5.0, abs=1e-15)
    assert r.distance == pytest.approx(2.5, abs=1e-15)
    assert_allclose(r.normal, [0.6, 0.8, 0.0], atol=1e-15)
    assert r.sa == 0.0 and r.sb == 0.0


def test_overlapping_colinear_segments() -> None:
    """Colinear segments overlapping on [1, 2] of the x axis: centre distance 0, fallback normal.

    a: (0,0,0)->(2,0,0), b: (1,0,0)->(3,0,0). Any x in [1, 2] is common to both, so the
    segments intersect: centre distance 0, distance 0, ca == cb with x in [1, 2]. The
    directions are parallel (da x db = 0), so the normal is the documented (1, 0, 0).
    """
    r = capsule_distance(_v(0, 0, 0), _v(2, 0, 0), 0.1, _v(1, 0, 0), _v(3, 0, 0), 0.1)
    assert r.centre_distance == 0.0
    assert r.distance == 0.0
    assert_allclose(r.ca, r.cb, atol=0)
    assert 1.0 <= r.ca[0] <= 2.0
    assert_array_equal(r.normal, [1.0, 0.0, 0.0])


def test_colinear_disjoint_segments() -> None:
    """Colinear segments [0,1] and [2,3] on x: gap 1 between a's end (sa=1) and b's start (sb=0)."""
    r = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.0, _v(2, 0, 0), _v(3, 0, 0), 0.0)
    assert (r.sa, r.sb) == (1.0, 0.0)
    assert r.distance == 1.0
    assert_array_equal(r.normal, [1.0, 0.0, 0.0])


def test_endpoint_to_endpoint_skew() -> None:
    """a (0,0,0)->(1,0,0) and b (2,0,1)->(2,0,3): closest pair a1=(1,0,0), b0=(2,0,1).

    For any point (x,0,0) of a and (2,0,z) of b, |.|^2 = (2-x)^2 + z^2 >= 1 + 1 with equality
    only at x = 1, z = 1: sa = 1, sb = 0, centre distance sqrt(2), normal (1,0,1)/sqrt(2).
    """
    r = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.0, _v(2, 0, 1), _v(2, 0, 3), 0.0)
    assert (r.sa, r.sb) == (1.0, 0.0)
    assert r.centre_distance == pytest.approx(np.sqrt(2.0), abs=1e-15)
    assert_allclose(r.normal, np.array([1, 0, 1]) / np.sqrt(2.0), atol=1e-15)


def test_intersecting_crossing_segments_normal_is_common_normal() -> None:
    """Crossing segments x-axis and y-axis meet at the origin: normal is da x db / |da x db| = +z.

    Swapping a and b gives db x da = -z, so the fallback stays antisymmetric.
    """
    ab = capsule_distance(_v(-1, 0, 0), _v(1, 0, 0), 0.1, _v(0, -1, 0), _v(0, 1, 0), 0.1)
    ba = capsule_distance(_v(0, -1, 0), _v(0, 1, 0), 0.1, _v(-1, 0, 0), _v(1, 0, 0), 0.1)
    assert ab.centre_distance == 0.0 and ab.distance == 0.0
    assert_array_equal(ab.normal, [0.0, 0.0, 1.0])
    assert_array_equal(ba.normal, [0.0, 0.0, -1.0])


@pytest.mark.parametrize("delta", [1e-4, 1e-7, 1e-8, 1e-10, 0.0])
@pytest.mark.parametrize("h", [0.0, 1e-9, 1e-3])
def test_nearly_parallel_crossing_is_accurate(delta: float, h: float) -> None:
    """Nearly parallel segments crossing at height h: distance h to ~1e-15, in a rotated frame.

    a: (0,0,0)->(1,0,0); b: (0,-delta,h)->(1,delta,h). b lies in the plane z = h and crosses
    y = 0 at x = 1/2, so the distance is at least h (z separation) and equals h there. (For
    delta = 0 the segments are parallel and the distance is h along the whole overlap.) A
    rotation and translation keep it h. The textbook clamped algorithm errs by up to ~1e-8 m
    here (ill-conditioned a*e - b^2); this guards the better-conditioned form.
    """
    rng = np.random.default_rng(7)
    for _ in range(10):
        rot = Rotation.random(random_state=rng).as_matrix()
        off = rng.uniform(-1.0, 1.0, 3)
        a0, a1, b0, b1 = (
            rot @ p + off for p in (_v(0, 0, 0), _v(1, 0, 0), _v(0, -delta, h), _v(1, delta, h))
        )
        r = capsule_distance(a0, a1, 0.0, b0, b1, 0.0)
        assert abs(r.centre_distance - h) < 2e-15, (delta, h, r.centre_distance)


# --------------------------------------------------------------------------------- against coal


def _coal_capsule(p0: np.ndarray, p1: np.ndarray, radius: float):
    """coal capsule along the segment p0 -> p1.

    coal.Capsule(radius, lz) lies along the local z axis, centred at the origin; in coal 3.0.3
    the second argument is the FULL length (Capsule(r, 0.5).halfLength == 0.25).
    """
    axis = p1 - p0
    length = float(np.linalg.norm(axis))
    if length > 0.0:
        rot, _ = Rotation.align_vectors(axis[None, :], np.array([[0.0, 0.0, 1.0]]))
        rot_m = rot.as_matrix()
    else:
        rot_m = np.eye(3)
    return coal.Capsule(radius, length), coal.Transform3s(rot_m, 0.5 * (p0 + p1))


def test_coal_capsule_length_convention() -> None:
    """Pins the coal convention used below: the second constructor argument is the full length."""
    assert coal.Capsule(0.1, 0.5).halfLength == pytest.approx(0.25)


def test_agrees_with_coal_on_random_pairs() -> None:
    """Distance and witness points agree with coal on 2500 random capsule pairs to 1e-12 m.

    coal's capsule-capsule distance is analytic (segment closest points), not GJK, so it is
    accurate to rounding; measured agreement is ~3e-14 m, and 1e-12 leaves margin for
    platform differences without hiding an algorithmic error. coal reports witness points on
    the capsule surfaces, i.e. ca + ra n and cb - rb n when separated. Overlapping pairs
    (coal returns a negative penetration depth) must give distance 0 here.
    """
    rng = np.random.default_rng(20240601)
    n = 2500
    pts = rng.uniform(-1.0, 1.0, (n, 4, 3))
    ra = rng.uniform(0.0, 0.3, n)
    rb = rng.uniform(0.0, 0.3, n)
    # Include exact degenerate segments (spheres) on both sides.
    pts[:50, 1] = pts[:50, 0]
    pts[50:100, 3] = pts[50:100, 2]
    ours = capsule_distance(pts[:, 0], pts[:, 1], ra, pts[:, 2], pts[:, 3], rb)
    overlaps = 0
    for i in range(n):
        g1, t1 = _coal_capsule(pts[i, 0], pts[i, 1], ra[i])
        g2, t2 = _coal_capsule(pts[i, 2], pts[i, 3], rb[i])
        res = coal.DistanceResult()
        d_coal = coal.distance(g1, t1, g2, t2, coal.DistanceRequest(), res)
        if d_coal <= 0.0:
            overlaps += 1
            assert ours.distance[i] == 0.0, f"pair {i}"
            continue
        assert abs(ours.distance[i] - d_coal) < 1e-12, f"pair {i}"
        p1 = ours.ca[i] + ra[i] * ours.normal[i]
        p2 = ours.cb[i] - rb[i] * ours.normal[i]
        assert_allclose(p1, res.getNearestPoint1(), atol=1e-12, err_msg=f"pair {i}")
        assert_allclose(p2, res.getNearestPoint2(), atol=1e-12, err_msg=f"pair {i}")
    assert 0 < overlaps < n  # both branches were exercised


# --------------------------------------------------------------------------------- properties

_coord = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
_segments = arrays(np.float64, (4, 3), elements=_coord)
_radius = st.floats(0.0, 0.5, allow_nan=False)
_quat = arrays(np.float64, (4,), elements=st.floats(-1.0, 1.0)).filter(
    lambda q: np.linalg.norm(q) > 0.1
)
_PROPS = settings(max_examples=200, deadline=None)


def _brute_force_sq(p: np.ndarray) -> float:
    """Squared segment distance from a dense grid plus exact endpoint projections (upper bound)."""
    s = np.linspace(0.0, 1.0, 201)
    ca = p[0] + s[:, None] * (p[1] - p[0])
    cb = p[2] + s[:, None] * (p[3] - p[2])
    return float(np.min(np.sum((ca[:, None, :] - cb[None, :, :]) ** 2, axis=-1)))


@_PROPS
@given(_segments, _radius, _radius)
def test_symmetric_and_non_negative(p: np.ndarray, ra: float, rb: float) -> None:
    """Swapping a and b leaves the distances unchanged and swaps sa/sb; distance is >= 0."""
    ab = capsule_distance(p[0], p[1], ra, p[2], p[3], rb)
    ba = capsule_distance(p[2], p[3], rb, p[0], p[1], ra)
    assert ab.distance >= 0.0
    assert ab.centre_distance >= 0.0
    assert abs(ab.distance - ba.distance) <= 1e-12
    assert abs(ab.centre_distance - ba.centre_distance) <= 1e-12
    assert 0.0 <= ab.sa <= 1.0 and 0.0 <= ab.sb <= 1.0


@_PROPS
@given(_segments)
def test_minimum_is_not_beaten_by_grid(p: np.ndarray) -> None:
    """The returned centre distance is <= any sampled pair's distance (it is the minimum).

    Also the returned points lie on the segments at sa, sb and realise the reported distance.
    """
    r = capsule_distance(p[0], p[1], 0.0, p[2], p[3], 0.0)
    assert r.centre_distance**2 <= _brute_force_sq(p) + 1e-12
    assert_allclose(r.ca, p[0] + r.sa * (p[1] - p[0]), atol=1e-12)
    assert_allclose(r.cb, p[2] + r.sb * (p[3] - p[2]), atol=1e-12)
    assert abs(np.linalg.norm(r.cb - r.ca) - r.centre_distance) <= 1e-12


@_PROPS
@given(_segments, _radius, _radius, arrays(np.float64, (3,), elements=_coord))
def test_translation_invariance(p: np.ndarray, ra: float, rb: float, shift: np.ndarray) -> None:
    """Translating both capsules by the same vector changes no distance (to rounding)."""
    r0 = capsule_distance(p[0], p[1], ra, p[2], p[3], rb)
    r1 = capsule_distance(p[0] + shift, p[1] + shift, ra, p[2] + shift, p[3] + shift, rb)
    assert abs(r0.distance - r1.distance) <= 1e-12
    assert abs(r0.centre_distance - r1.centre_distance) <= 1e-12


@_PROPS
@given(_segments, _radius, _radius, _quat)
def test_rotation_invariance(p: np.ndarray, ra: float, rb: float, q: np.ndarray) -> None:
    """Rotating both capsules changes no distance; the normal rotates with them when defined."""
    rot = Rotation.from_quat(q / np.linalg.norm(q)).as_matrix()
    pr = p @ rot.T
    r0 = capsule_distance(p[0], p[1], ra, p[2], p[3], rb)
    r1 = capsule_distance(pr[0], pr[1], ra, pr[2], pr[3], rb)
    assert abs(r0.distance - r1.distance) <= 1e-12
    assert abs(r0.centre_distance - r1.centre_distance) <= 1e-12
    if r0.centre_distance > 1e-4:
        # n = (cb - ca)/|cb - ca| rotates; the closest pair may be non-unique (parallel), but
        # every closest pair of parallel segments has the same connecting vector. Rounding of
        # n is ~ eps * |coordinates| / centre_distance <= ~1e-11 above this threshold.
        assert_allclose(r1.normal, rot @ r0.normal, atol=1e-9)


@_PROPS
@given(_segments, _radius, _radius)
def test_normal_is_unit_and_points_from_a_to_b(p: np.ndarray, ra: float, rb: float) -> None:
    """|normal| = 1 always; it points from a to b where the separation can tell a direction.

    Where ``centre_distance >= NORMAL_EPS`` (1e-12 m, about 1000x the rounding of the closest
    points, ~eps * |coordinates| ~ 1e-15 m here) the normal is ``(cb - ca) / |cb - ca|``, so
    ``normal . (cb - ca) = |cb - ca|`` to rounding. Below it, ``cb - ca`` is within a few
    hundred ulps of rounding noise and carries no direction: the documented fallback (unit
    ``da x db``, or +x for parallel segments) is returned instead, and all that can be said is
    ``|normal . (cb - ca)| <= |cb - ca|`` (Cauchy-Schwarz). Asserting the direction there
    (the former form of this test) fails for points 0.9e-12 m apart on the -x side of each
    other (issue 17), see :func:`test_normal_below_resolution_is_the_fallback`.
    """
    r = capsule_distance(p[0], p[1], ra, p[2], p[3], rb)
    assert abs(np.linalg.norm(r.normal) - 1.0) <= 1e-12
    diff = r.cb - r.ca
    if r.centre_distance >= NORMAL_EPS:
        assert abs(np.dot(r.normal, diff) - r.centre_distance) <= 1e-12
    else:
        assert abs(np.dot(r.normal, diff)) <= r.centre_distance + 1e-15
        da, db = p[1] - p[0], p[3] - p[2]
        # Directions scaled to max-norm 1 before crossing, so that the reference itself does
        # not underflow for segments ~1e-80 m long (np.linalg.norm squares its input).
        da = da / max(np.max(np.abs(da)), 1e-300)
        db = db / max(np.max(np.abs(db)), 1e-300)
        common = np.cross(da, db)
        if np.linalg.norm(common) > 0.0:
            assert_allclose(r.normal, common / np.linalg.norm(common), atol=1e-12)
        else:
            assert_array_equal(r.normal, [1.0, 0.0, 0.0])


@pytest.mark.parametrize("scale", [1e-78, 1e-80, 1e-100, 1e-150])
def test_fallback_normal_is_unit_for_tiny_segments(scale: float) -> None:
    """Touching segments ~1e-80 m long still get a unit fallback normal along da x db.

    Hand derivation: da = (4.6, 0, 0.3) s, db = (1, 1.3, 0.2) s meet at the origin, so the
    fallback is da x db / |da x db| = (-0.39, -0.62, 5.98) / 6.0247 whatever s is. The raw
    cross product of the unscaled directions squares to a subnormal below s ~ 1e-77 and its
    normalisation drifted to |n| = 1 - 1.7e-6 at s = 1e-80 before the fix.
    """
    r = capsule_distance(
        np.zeros(3),
        np.array([4.6, 0.0, 0.3]) * scale,
        0.0,
        np.zeros(3),
        np.array([1.0, 1.3, 0.2]) * scale,
        0.0,
    )
    expected = np.array([-0.39, -0.62, 5.98]) / np.sqrt(0.39**2 + 0.62**2 + 5.98**2)
    assert abs(np.linalg.norm(r.normal) - 1.0) <= 1e-12
    assert_allclose(r.normal, expected, atol=1e-12)


def test_normal_below_resolution_is_the_fallback() -> None:
    """Two points 0.9e-12 m apart (b on the -x side of a): the +x fallback, not cb - ca.

    The case Hypothesis found (issue 17): centre distance 0.9e-12 m < NORMAL_EPS, both segments
    points, so ``da x db = 0`` and the fallback is +x, which points from b to a; the normal is
    still a unit vector and ``|normal . (cb - ca)| = 0.9e-12 <= centre_distance``.
    """
    b = _v(-0.9e-12, 0, 0)
    r = capsule_distance(_v(0, 0, 0), _v(0, 0, 0), 0.1, b, b, 0.1)
    assert r.centre_distance == pytest.approx(0.9e-12, rel=1e-12)
    assert_array_equal(r.normal, [1.0, 0.0, 0.0])
    assert abs(np.dot(r.normal, r.cb - r.ca)) <= r.centre_distance


# ---------------------------------------------------------------------- vectorised vs per pair


def test_pairwise_equals_per_pair_loop() -> None:
    """pairwise_capsule_distance over (S, R, H) equals capsule_distance called pair by pair.

    Includes a degenerate robot capsule (sphere) and per-sample radii on the human side.
    """
    rng = np.random.default_rng(3)
    s_, r_, h_ = 6, 4, 5
    rp0 = rng.uniform(-1, 1, (s_, r_, 3))
    rp1 = rng.uniform(-1, 1, (s_, r_, 3))
    rp1[:, 0] = rp0[:, 0]
    hp0 = rng.uniform(-1, 1, (s_, h_, 3))
    hp1 = rng.uniform(-1, 1, (s_, h_, 3))
    rr = rng.uniform(0, 0.2, r_)
    hr = rng.uniform(0, 0.2, (s_, h_))
    res = pairwise_capsule_distance(rp0, rp1, rr, hp0, hp1, hr)
    assert res.distance.shape == (s_, r_, h_)
    assert res.ca.shape == (s_, r_, h_, 3)
    for k in range(s_):
        for i in range(r_):
            for j in range(h_):
                one = capsule_distance(rp0[k, i], rp1[k, i], rr[i], hp0[k, j], hp1[k, j], hr[k, j])
                for name in ("distance", "centre_distance", "sa", "sb", "ca", "cb", "normal"):
                    assert_allclose(
                        getattr(res, name)[k, i, j],
                        getattr(one, name),
                        rtol=0,
                        atol=1e-15,
                        err_msg=f"{name} sample {k} robot {i} human {j}",
                    )


def test_pairwise_broadcasts_static_robot_against_moving_human() -> None:
    """A robot without a sample axis (R, 3) broadcasts against a human of shape (S, H, 3)."""
    rng = np.random.default_rng(4)
    rp0, rp1 = rng.uniform(-1, 1, (2, 3, 3))
    hp0, hp1 = rng.uniform(-1, 1, (2, 7, 2, 3))
    res = pairwise_capsule_distance(rp0, rp1, [0.1, 0.1, 0.1], hp0, hp1, [0.05, 0.05])
    assert res.distance.shape == (7, 3, 2)
    one = capsule_distance(rp0[2], rp1[2], 0.1, hp0[5, 1], hp1[5, 1], 0.05)
    assert abs(res.distance[5, 2, 1] - one.distance) <= 1e-15


def test_closest_points_segments_vectorised_shapes() -> None:
    """closest_points_segments broadcasts (N,1,3) against (M,3) to (N,M) and (N,M,3)."""
    rng = np.random.default_rng(5)
    a0, a1 = rng.uniform(-1, 1, (2, 4, 1, 3))
    b0, b1 = rng.uniform(-1, 1, (2, 6, 3))
    sa, sb, ca, cb = closest_points_segments(a0, a1, b0, b1)
    assert sa.shape == sb.shape == (4, 6)
    assert ca.shape == cb.shape == (4, 6, 3)
    s1, t1, c1, d1 = closest_points_segments(a0[2, 0], a1[2, 0], b0[3], b1[3])
    assert_allclose([sa[2, 3], sb[2, 3]], [s1, t1], atol=1e-15)
    assert_allclose(ca[2, 3], c1, atol=1e-15)
    assert_allclose(cb[2, 3], d1, atol=1e-15)


# ------------------------------------------------------------------------- errors and safety


def test_result_is_read_only() -> None:
    """The arrays of a CapsuleDistance cannot be modified in place."""
    r = capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.1, _v(0, 1, 0), _v(1, 1, 0), 0.1)
    assert isinstance(r, CapsuleDistance)
    with pytest.raises(ValueError, match="read-only"):
        r.distance[...] = 5.0


def test_non_finite_input_gives_nan_not_a_distance() -> None:
    """A NaN coordinate (e.g. an occluded marker) yields NaN outputs, never a finite distance."""
    r = capsule_distance(
        np.array([[0.0, 0, 0], [0, 0, 0]]),
        np.array([[1.0, 0, 0], [1, 0, 0]]),
        0.1,
        np.array([[0.0, np.nan, 0], [0, 1, 0]]),
        np.array([[1.0, 1, 0], [1, 1, 0]]),
        0.1,
    )
    assert np.isnan(r.distance[0]) and np.isnan(r.normal[0]).all() and np.isnan(r.sa[0])
    assert r.distance[1] == pytest.approx(0.8, abs=1e-15)


def test_bad_shapes_and_radii_raise_input_error_naming_the_field() -> None:
    """Wrong point shapes and negative radii raise InputError whose message names the field."""
    with pytest.raises(InputError, match=r"b1: expected points of shape \(\.\.\., 3\)"):
        capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.1, _v(0, 1, 0), np.zeros(2), 0.1)
    with pytest.raises(InputError, match=r"rb: capsule radius must be >= 0"):
        capsule_distance(_v(0, 0, 0), _v(1, 0, 0), 0.1, _v(0, 1, 0), _v(1, 1, 0), -0.1)
    with pytest.raises(InputError, match=r"human_p0: expected capsule points of shape"):
        pairwise_capsule_distance(
            np.zeros((2, 3)), np.ones((2, 3)), [0.1, 0.1], _v(0, 0, 0), _v(1, 1, 1), [0.1]
        )
