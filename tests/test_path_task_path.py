"""Tests of the arc-length task path ``x_des(s)`` (ssmcheck.path.task_path)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from ssmcheck.errors import TrajectoryError
from ssmcheck.path.task_path import TaskPath


def _random_waypoints(seed: int, count: int = 6) -> np.ndarray:
    rng = np.random.default_rng(seed)
    steps = rng.uniform(-0.1, 0.1, (count, 3)) + np.array([0.12, 0.0, 0.0])
    return np.cumsum(steps, axis=0)


def _away_from_knots(path: TaskPath, s: np.ndarray, margin: float) -> np.ndarray:
    gap = np.min(np.abs(s[:, None] - path.waypoint_s[None, :]), axis=1)
    return s[gap > margin]


@pytest.fixture(scope="module")
def spline_path() -> TaskPath:
    return TaskPath(kind="position", waypoints=_random_waypoints(1))


def test_tangent_has_unit_norm(spline_path):
    """|x'_des(s)| = 1 to rounding at 1000 random arc lengths (arc-length parametrisation)."""
    s = np.random.default_rng(2).uniform(0.0, spline_path.length, 1000)
    norms = np.linalg.norm(spline_path.tangent(s), axis=-1)
    assert_allclose(norms, 1.0, atol=1e-12)


def test_tangent_matches_finite_differences(spline_path):
    """x'_des(s) equals the central difference of x_des with h = 1e-6 m (error O(h^2) ~ 1e-10)."""
    h = 1e-6
    s = np.random.default_rng(3).uniform(h, spline_path.length - h, 500)
    fd = (spline_path.position(s + h) - spline_path.position(s - h)) / (2 * h)
    assert_allclose(spline_path.tangent(s), fd, atol=1e-8)


def test_curvature_matches_finite_differences(spline_path):
    """x''_des(s) equals the central difference of the tangent (away from the knots, where the
    spline's third derivative jumps); central-difference error O(h^2) relative to |x''|."""
    h = 1e-6
    s = np.random.default_rng(4).uniform(h, spline_path.length - h, 500)
    s = _away_from_knots(spline_path, s, 10 * h)
    fd = (spline_path.tangent(s + h) - spline_path.tangent(s - h)) / (2 * h)
    curvature = spline_path.curvature_vector(s)
    scale = np.max(np.linalg.norm(curvature, axis=-1))
    assert_allclose(curvature, fd, atol=1e-6 * scale)
    # An arc-length curve's second derivative is normal to its tangent.
    dots = np.sum(curvature * spline_path.tangent(s), axis=-1)
    assert np.max(np.abs(dots)) < 1e-9 * scale


def test_arc_length_matches_quadrature_of_independent_spline():
    """length = ∫|c'(u)| du of an independently built chord-length not-a-knot cubic spline,
    integrated by scipy.integrate.quad piece by piece; also for each waypoint's s."""
    points = _random_waypoints(5, count=8)
    path = TaskPath(kind="position", waypoints=points)
    knots = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    derivative = CubicSpline(knots, points, axis=0, bc_type="not-a-knot").derivative()
    pieces = [
        quad(lambda u: np.linalg.norm(derivative(u)), a, b, epsabs=1e-14, epsrel=1e-13)[0]
        for a, b in zip(knots[:-1], knots[1:], strict=True)
    ]
    assert path.length == pytest.approx(sum(pieces), abs=1e-11)
    assert_allclose(path.waypoint_s, np.concatenate([[0.0], np.cumsum(pieces)]), atol=1e-11)


def test_sampled_chords_sum_to_the_length(spline_path):
    """Sum of |x(s_k+1) - x(s_k)| over 200 001 samples equals length (chord sum -> arc length;
    the deficit is O(kappa^2 h^2 L) < 1e-9 m here) and each chord is at most its Δs."""
    s = np.linspace(0.0, spline_path.length, 200_001)
    chords = np.linalg.norm(np.diff(spline_path.position(s), axis=0), axis=1)
    assert chords.sum() == pytest.approx(spline_path.length, abs=1e-9)
    assert np.all(chords <= np.diff(s) + 1e-15)


def test_path_passes_through_waypoints(spline_path):
    """x_des(s_i) is waypoint i for every waypoint."""
    assert_allclose(spline_path.position(spline_path.waypoint_s), spline_path.waypoints, atol=1e-12)


def test_two_waypoints_give_the_exact_straight_line():
    """Two waypoints: x(s) = p0 + s (p1 - p0)/|p1 - p0|, length |p1 - p0| = 0.5 (3-4-5 triangle
    scaled by 0.1), zero curvature."""
    p0, p1 = np.array([0.1, 0.2, 0.3]), np.array([0.4, 0.6, 0.3])
    path = TaskPath(kind="position", waypoints=np.array([p0, p1]))
    assert path.length == 0.5
    s = np.linspace(0.0, 0.5, 11)
    expected = p0 + s[:, None] * np.array([0.6, 0.8, 0.0])
    assert_allclose(path.position(s), expected, atol=1e-15)
    assert_allclose(path.tangent(s), np.tile([0.6, 0.8, 0.0], (11, 1)), atol=1e-15)
    assert_allclose(path.curvature_vector(s), 0.0)


def test_collinear_waypoints_stay_on_their_line():
    """Uneven collinear waypoints: the spline stays on the line, length = end-to-end distance."""
    direction = np.array([1.0, 2.0, 2.0]) / 3.0
    points = np.outer([0.0, 0.05, 0.2, 0.21, 0.6], direction)
    path = TaskPath(kind="position", waypoints=points)
    assert path.length == pytest.approx(0.6, abs=1e-12)
    s = np.linspace(0.0, path.length, 101)
    assert_allclose(path.position(s), np.outer(s, direction), atol=1e-12)


def test_circular_waypoints_approximate_the_arc_length():
    """Nine waypoints on a 90° arc of radius 0.2 m: the spline's length is within 1e-5 of
    r·π/2 = 0.314159 m (a spline only approximates a circle)."""
    angles = np.linspace(0.0, np.pi / 2, 9)
    points = np.column_stack([0.2 * np.cos(angles), 0.2 * np.sin(angles), np.zeros(9)])
    path = TaskPath(kind="position", waypoints=points)
    assert path.length == pytest.approx(0.2 * np.pi / 2, rel=1e-5)
    mid = np.linalg.norm(path.curvature_vector(path.length / 2))
    assert mid == pytest.approx(1 / 0.2, rel=1e-2)


def test_evaluation_is_vectorised_and_clipped(spline_path):
    """Array shapes (2, 5) give (2, 5, 3) and (2, 5, 3, 3); s outside [0, L] is clipped."""
    s = np.linspace(-0.1, spline_path.length + 0.1, 10).reshape(2, 5)
    assert spline_path.position(s).shape == (2, 5, 3)
    assert spline_path.orientation(s).shape == (2, 5, 3, 3)
    assert spline_path.angular_tangent(s).shape == (2, 5, 3)
    assert spline_path.position(0.3).shape == (3,)
    assert_allclose(spline_path.position(-1.0), spline_path.waypoints[0], atol=1e-15)
    assert_allclose(spline_path.position(1e3), spline_path.waypoints[-1], atol=1e-12)


def _pose_path() -> tuple[TaskPath, Rotation]:
    rotations = Rotation.from_euler(
        "xyz", [[180, 0, 0], [170, 10, 20], [160, -5, 60]], degrees=True
    )
    points = np.array([[0.4, -0.1, 0.3], [0.5, 0.0, 0.35], [0.45, 0.15, 0.3]])
    return TaskPath(kind="pose", waypoints=points, orientations=rotations.as_quat()), rotations


def test_slerp_midpoint_matches_scipy_rotation():
    """Halfway (in s) between waypoints i and i+1 the orientation is R_i Exp(½ Log(R_i⁻¹ R_i+1)),
    computed with scipy Rotation; at the waypoints it is R_i."""
    path, rotations = _pose_path()
    for i in range(2):
        mid = 0.5 * (path.waypoint_s[i] + path.waypoint_s[i + 1])
        half = Rotation.from_rotvec(0.5 * (rotations[i].inv() * rotations[i + 1]).as_rotvec())
        assert_allclose(path.orientation(mid), (rotations[i] * half).as_matrix(), atol=1e-12)
    assert_allclose(path.orientation(path.waypoint_s), rotations.as_matrix(), atol=1e-12)


def test_angular_tangent_matches_finite_differences():
    """omega'(s) equals vee(log(R(s+h) R(s-h)^T)) / 2h (cell-frame angular rate per metre)."""
    path, _ = _pose_path()
    h = 1e-6
    s = _away_from_knots(path, np.linspace(h, path.length - h, 200), 10 * h)
    R_plus, R_minus = path.orientation(s + h), path.orientation(s - h)
    fd = Rotation.from_matrix(R_plus @ np.swapaxes(R_minus, -1, -2)).as_rotvec() / (2 * h)
    assert_allclose(path.angular_tangent(s), fd, atol=1e-7)


def test_orientation_is_identity_without_orientations(spline_path):
    """A position path without orientations has R(s) = I and omega'(s) = 0."""
    assert_allclose(spline_path.orientation([0.0, 0.1]), np.tile(np.eye(3), (2, 1, 1)))
    assert_allclose(spline_path.angular_tangent([0.0, 0.1]), 0.0)


def test_distance_to_straight_segment_matches_closed_form():
    """Distance to a 2-waypoint path equals the point-segment distance by projection clamping."""
    p0, p1 = np.array([0.0, 0.0, 0.0]), np.array([0.3, 0.1, -0.2])
    path = TaskPath(kind="position", waypoints=np.array([p0, p1]))
    points = np.random.default_rng(6).uniform(-0.3, 0.6, (400, 3))
    d = p1 - p0
    t = np.clip((points - p0) @ d / (d @ d), 0.0, 1.0)
    expected = np.linalg.norm(points - (p0 + t[:, None] * d), axis=1)
    assert_allclose(path.distance_to_curve(points), expected, atol=1e-12)


def test_distance_to_curve_of_normal_offsets(spline_path):
    """A point offset by δ along a unit normal at s is δ from the curve when δ is small compared
    with the radius of curvature (δ = 1 mm and 1 cm); points on the curve are at distance 0."""
    s = np.linspace(0.01, spline_path.length - 0.01, 300)
    tangent = spline_path.tangent(s)
    normal = np.cross(tangent, [0.3, -0.2, 1.0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    radius = 1.0 / np.max(np.linalg.norm(spline_path.curvature_vector(s), axis=1))
    for delta in (1e-3, min(1e-2, 0.2 * radius)):
        points = spline_path.position(s) + delta * normal
        assert_allclose(spline_path.distance_to_curve(points), delta, atol=1e-9)
    on_curve = spline_path.position(np.random.default_rng(7).uniform(0, spline_path.length, 50))
    assert np.max(spline_path.distance_to_curve(on_curve)) < 1e-9
    assert spline_path.distance_to_curve(on_curve.reshape(5, 10, 3)).shape == (5, 10)


def test_distance_to_curve_beyond_the_end_is_to_the_end_point(spline_path):
    """A point 5 cm beyond the end along the end tangent is 5 cm from the curve (its end)."""
    end = spline_path.waypoints[-1] + 0.05 * spline_path.tangent(spline_path.length)
    assert spline_path.distance_to_curve(end) == pytest.approx(0.05, abs=1e-9)


@pytest.mark.parametrize(
    ("waypoints", "orientations", "kind", "message", "field"),
    [
        ([[0.1, 0.2, 0.3], [0.1, 0.2, 0.3]], None, "position", "zero length", "path.waypoints"),
        (
            [[0, 0, 0], [0.1, 0, 0], [0.1, 0, 0], [0.2, 0, 0]],
            None,
            "position",
            "coincide",
            "path.waypoints[2]",
        ),
        ([[0.1, 0.2, 0.3]], None, "position", "at least 2 waypoints", "path.waypoints"),
        ([[0, 0, 0], [0.1, 0, 0]], None, "pose", "needs an orientation", "path.waypoints"),
        (
            [[0, 0, 0], [0.1, 0, 0]],
            [[0, 0, 0, 1], [0, 0, 0.1, 1]],
            "pose",
            "tolerance 1e-06",
            "path.waypoints.orientation[1]",
        ),
        ([[0, 0, 0], [0.1, 0, 0], [0.0, 1e-6, 0]], None, "position", "cusp", "path.waypoints"),
    ],
)
def test_invalid_paths_are_refused(waypoints, orientations, kind, message, field):
    """Zero-length, duplicated, single, orientation-less pose, unnormalised quaternion and
    back-and-forth (cusp) waypoints each raise TrajectoryError naming the field."""
    with pytest.raises(TrajectoryError) as raised:
        TaskPath(
            kind=kind,
            waypoints=np.array(waypoints, dtype=float),
            orientations=None if orientations is None else np.array(orientations, dtype=float),
        )
    assert message in str(raised.value)
    assert raised.value.field == field
