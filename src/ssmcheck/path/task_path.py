"""Task path ``x_des(s)``: position by arc length, orientation by slerp along ``s``.

The model is in docs/design.md#models.

The position curve through the waypoints is a cubic spline (scipy, not-a-knot end conditions)
in the chord-length parameter ``u``, reparametrised numerically by its arc length ``s``:
``u(s)`` comes from a table of the arc length (8-point Gauss-Legendre on 32 sub-intervals of
every spline piece) refined by Newton's method, so ``|x'_des(s)| = 1`` to rounding and
``s`` is the arc length to ~1e-12 m. Two waypoints give the exact straight segment. The
spline is C2 and passes through every waypoint; collinear waypoints stay on their line.

Orientation is piecewise slerp between the waypoint orientations, at the arc length of each
waypoint; without orientations it is the identity (a position task ignores it). The angular
rate per unit path speed is then constant on each piece and jumps at interior waypoints.

Every evaluation is vectorised over ``s`` (scalar or array of any shape) and clips ``s`` to
``[0, length]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, Slerp

from ssmcheck.errors import TrajectoryError

MIN_SEGMENT_LENGTH = 1e-9  # [m] consecutive waypoints closer than this count as identical
QUATERNION_NORM_TOLERANCE = 1e-6  # [-] allowed | |q| - 1 | before a quaternion is refused
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)
_SUBDIVISIONS = 32  # arc-length table intervals per spline piece
_CUSP_RATIO = 1e-3  # [-] min |dc/du| (chord-length speed, ~1) before the spline counts as a cusp
_SAMPLE_SPACING = 1e-3  # [m] dense sampling of the curve for distance queries


class _Line:
    """Straight segment from ``start`` to ``end``, parametrised by arc length."""

    def __init__(self, start: np.ndarray, end: np.ndarray) -> None:
        self.start = start
        self.length = float(np.linalg.norm(end - start))
        self.direction = (end - start) / self.length
        self.pieces = 1

    def point(self, s: np.ndarray) -> np.ndarray:
        return self.start + s[..., None] * self.direction

    def tangent(self, s: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.direction, (*s.shape, 3)).copy()

    def curvature(self, s: np.ndarray) -> np.ndarray:
        return np.zeros((*s.shape, 3))

    def knot_s(self) -> np.ndarray:
        return np.array([0.0, self.length])


class _Spline:
    """Cubic spline in chord length ``u``, evaluated at arc length ``s`` through ``u(s)``."""

    def __init__(self, points: np.ndarray) -> None:
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        knots_u = np.concatenate([[0.0], np.cumsum(chords)])
        self._c = CubicSpline(knots_u, points, axis=0, bc_type="not-a-knot")
        self._dc = self._c.derivative(1)
        self._ddc = self._c.derivative(2)
        self.pieces = len(points) - 1
        fractions = np.linspace(0.0, 1.0, _SUBDIVISIONS + 1)[:-1]
        table_u = (knots_u[:-1, None] + np.outer(chords, fractions)).ravel()
        self._table_u = np.append(table_u, knots_u[-1])
        self._check_no_cusp(knots_u)
        lower, upper = self._table_u[:-1], self._table_u[1:]
        speeds = self._speed_at_gauss_nodes(lower, upper)
        pieces = 0.5 * (upper - lower) * (speeds @ _GAUSS_W)
        self._table_s = np.concatenate([[0.0], np.cumsum(pieces)])
        self.length = float(self._table_s[-1])
        self._knot_s = self._table_s[::_SUBDIVISIONS].copy()

    def _check_no_cusp(self, knots_u: np.ndarray) -> None:
        """Refuse a spline whose speed ``|dc/du|`` nearly vanishes (exact minimum per piece)."""
        coefficients = self._dc.c  # (3, pieces, 3): quadratic in the local parameter
        for piece in range(coefficients.shape[1]):
            squared = np.polynomial.Polynomial([0.0])
            for axis in range(3):
                squared = squared + np.polynomial.Polynomial(coefficients[::-1, piece, axis]) ** 2
            width = knots_u[piece + 1] - knots_u[piece]
            roots = squared.deriv().roots()
            inside = (np.abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < width)
            candidates = np.concatenate([[0.0, width], roots.real[inside]])
            slowest = float(np.sqrt(max(np.min(squared(candidates)), 0.0)))
            if slowest < _CUSP_RATIO:
                raise TrajectoryError(
                    f"the spline through the waypoints nearly stops (cusp) between waypoints "
                    f"{piece} and {piece + 1} (|dx/du| = {slowest:.2g})",
                    field="path.waypoints",
                    fix="remove back-and-forth waypoints or space them more evenly",
                )

    def _speed_at_gauss_nodes(self, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        nodes = lower[..., None] + 0.5 * (upper - lower)[..., None] * (_GAUSS_X + 1.0)
        return np.linalg.norm(self._dc(nodes), axis=-1)

    def u_of_s(self, s: np.ndarray) -> np.ndarray:
        """Chord parameter ``u`` [m] at arc length ``s`` [m] (table + Newton)."""
        last = len(self._table_s) - 2
        j = np.clip(np.searchsorted(self._table_s, s, side="right") - 1, 0, last)
        u_lo, u_hi = self._table_u[j], self._table_u[j + 1]
        s_lo, s_hi = self._table_s[j], self._table_s[j + 1]
        u = u_lo + (u_hi - u_lo) * (s - s_lo) / (s_hi - s_lo)
        for _ in range(8):
            arc = s_lo + 0.5 * (u - u_lo) * (self._speed_at_gauss_nodes(u_lo, u) @ _GAUSS_W)
            step = (arc - s) / np.linalg.norm(self._dc(u), axis=-1)
            u = np.clip(u - step, u_lo, u_hi)
            if np.all(np.abs(step) < 1e-15 * max(self.length, 1.0)):
                break
        return u

    def point(self, s: np.ndarray) -> np.ndarray:
        return self._c(self.u_of_s(s))

    def tangent(self, s: np.ndarray) -> np.ndarray:
        d1 = self._dc(self.u_of_s(s))
        return d1 / np.linalg.norm(d1, axis=-1, keepdims=True)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        u = self.u_of_s(s)
        d1, d2 = self._dc(u), self._ddc(u)
        speed = np.linalg.norm(d1, axis=-1, keepdims=True)
        t = d1 / speed
        normal_part = d2 - np.sum(d2 * t, axis=-1, keepdims=True) * t
        return normal_part / speed**2

    def knot_s(self) -> np.ndarray:
        return self._knot_s


def _as_array(s: npt.ArrayLike, length: float) -> np.ndarray:
    return np.clip(np.asarray(s, dtype=float), 0.0, length)


def check_quaternions(quaternions: np.ndarray, field_name: str = "orientation") -> np.ndarray:
    """Validate scalar-last quaternions ``(k, 4)`` and return them normalised exactly.

    Raises:
        TrajectoryError: a quaternion is not finite or its norm differs from 1 by more than
            ``QUATERNION_NORM_TOLERANCE`` (1e-6).
    """
    quaternions = np.asarray(quaternions, dtype=float)
    if quaternions.ndim != 2 or quaternions.shape[1] != 4:
        raise TrajectoryError(
            f"orientations must have shape (k, 4), got {quaternions.shape}", field=field_name
        )
    norms = np.linalg.norm(quaternions, axis=1)
    bad = np.flatnonzero(~np.isfinite(norms) | (np.abs(norms - 1.0) > QUATERNION_NORM_TOLERANCE))
    if bad.size:
        i = int(bad[0])
        raise TrajectoryError(
            f"quaternion {quaternions[i].tolist()} has norm {norms[i]:.9g}, not 1 "
            f"(tolerance {QUATERNION_NORM_TOLERANCE:g})",
            field=f"{field_name}[{i}]",
            fix="give unit quaternions in the order qx qy qz qw",
        )
    return quaternions / norms[:, None]


@dataclass(frozen=True, eq=False)
class TaskPath:
    """Desired task-frame path ``x_des(s)``, ``s`` in ``[0, length]`` the arc length [m].

    Attributes:
        kind: ``"position"`` (m = 3) or ``"pose"`` (m = 6).
        waypoints: ``(k, 3)`` waypoint positions in the cell frame [m].
        orientations: ``(k, 4)`` unit quaternions ``qx qy qz qw`` (scalar last) of the
            waypoints, or ``None`` (orientation constant, the identity).
        length: arc length ``s_max`` of the position path [m].
        waypoint_s: ``(k,)`` arc length at each waypoint [m].
    """

    kind: Literal["position", "pose"]
    waypoints: np.ndarray
    orientations: np.ndarray | None = None
    length: float = field(init=False)
    waypoint_s: np.ndarray = field(init=False)
    _curve: _Line | _Spline = field(init=False, repr=False)
    _slerp: Slerp | None = field(init=False, repr=False)
    _omega: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in ("position", "pose"):
            raise TrajectoryError(f"unknown task kind {self.kind!r}", field="kind")
        points = np.array(self.waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
            raise TrajectoryError(
                f"need at least 2 waypoints of shape (3,), got an array of shape {points.shape}",
                field="path.waypoints",
                fix="give two or more waypoints [x, y, z] in metres",
            )
        if not np.all(np.isfinite(points)):
            row = int(np.flatnonzero(~np.all(np.isfinite(points), axis=1))[0])
            raise TrajectoryError(
                f"waypoint position {points[row].tolist()} is not finite",
                field=f"path.waypoints[{row}].position",
            )
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        if float(np.sum(chords)) < MIN_SEGMENT_LENGTH:
            raise TrajectoryError(
                "the path has zero length (all waypoints coincide)",
                field="path.waypoints",
                fix="give waypoints that move the task frame; pure reorientation is not a path",
            )
        short = np.flatnonzero(chords < MIN_SEGMENT_LENGTH)
        if short.size:
            i = int(short[0])
            raise TrajectoryError(
                f"waypoints {i} and {i + 1} coincide (zero-length segment, "
                f"< {MIN_SEGMENT_LENGTH:g} m)",
                field=f"path.waypoints[{i + 1}]",
                fix="remove the duplicate waypoint",
            )
        curve: _Line | _Spline = (
            _Line(points[0], points[1]) if len(points) == 2 else _Spline(points)
        )
        points.setflags(write=False)
        object.__setattr__(self, "waypoints", points)
        object.__setattr__(self, "_curve", curve)
        object.__setattr__(self, "length", curve.length)
        knot_s = curve.knot_s().copy()
        knot_s.setflags(write=False)
        object.__setattr__(self, "waypoint_s", knot_s)

        if self.orientations is None:
            if self.kind == "pose":
                raise TrajectoryError(
                    "a pose task needs an orientation on every waypoint",
                    field="path.waypoints",
                    fix="add orientation: [qx, qy, qz, qw] to each waypoint, or use kind: position",
                )
            object.__setattr__(self, "_slerp", None)
            object.__setattr__(self, "_omega", np.zeros((1, 3)))
            return
        quaternions = check_quaternions(self.orientations, "path.waypoints.orientation")
        if len(quaternions) != len(points):
            raise TrajectoryError(
                f"{len(quaternions)} orientations for {len(points)} waypoints",
                field="path.waypoints",
                fix="give an orientation on every waypoint or on none",
            )
        quaternions.setflags(write=False)
        object.__setattr__(self, "orientations", quaternions)
        rotations = Rotation.from_quat(quaternions)
        object.__setattr__(self, "_slerp", Slerp(knot_s, rotations))
        # R(s) = R_i Exp(tau phi_i): world angular rate R_i phi_i / ds_i, constant per piece.
        relative = (rotations[:-1].inv() * rotations[1:]).as_rotvec()
        omega = rotations[:-1].apply(relative) / np.diff(knot_s)[:, None]
        object.__setattr__(self, "_omega", omega)

    @property
    def m(self) -> int:
        """Task dimension: 3 for a position task, 6 for a pose task."""
        return 3 if self.kind == "position" else 6

    @property
    def has_orientation(self) -> bool:
        """Whether the waypoints carry orientations."""
        return self.orientations is not None

    def position(self, s: npt.ArrayLike) -> np.ndarray:
        """Desired position ``x_des(s)`` ``(..., 3)`` [m] in the cell frame."""
        return self._curve.point(_as_array(s, self.length))

    def tangent(self, s: npt.ArrayLike) -> np.ndarray:
        """Unit tangent ``dx_des/ds`` ``(..., 3)`` [-]."""
        return self._curve.tangent(_as_array(s, self.length))

    def curvature_vector(self, s: npt.ArrayLike) -> np.ndarray:
        """Curvature vector ``d2x_des/ds2`` ``(..., 3)`` [1/m], normal to the tangent."""
        return self._curve.curvature(_as_array(s, self.length))

    def orientation(self, s: npt.ArrayLike) -> np.ndarray:
        """Desired orientation ``(..., 3, 3)`` (rotation matrices, cell frame) by slerp."""
        s = _as_array(s, self.length)
        if self._slerp is None:
            return np.broadcast_to(np.eye(3), (*s.shape, 3, 3)).copy()
        return self._slerp(s.ravel()).as_matrix().reshape(*s.shape, 3, 3)

    def angular_tangent(self, s: npt.ArrayLike) -> np.ndarray:
        """Angular velocity per unit path speed ``(..., 3)`` [rad/m], cell frame.

        Constant on each piece between waypoints; at an interior waypoint the piece that
        starts there applies.
        """
        s = _as_array(s, self.length)
        piece = np.clip(np.searchsorted(self.waypoint_s, s, side="right") - 1, 0, None)
        piece = np.minimum(piece, len(self._omega) - 1)
        return self._omega[piece]

    def distance_to_curve(self, points: npt.ArrayLike) -> np.ndarray:
        """Geometric distance ``(...,)`` [m] of ``points`` ``(..., 3)`` to the position curve.

        Independent of any ``s``: the curve is sampled densely (every <= 1 mm, >= 8 samples per
        spline piece), every sampled local minimum within one spacing of the best sample is
        refined by safeguarded Newton on ``(x(s) - p) . x'(s) = 0``; accuracy < 1e-9 m.
        """
        pts = np.asarray(points, dtype=float)
        if pts.shape[-1] != 3:
            raise ValueError(f"points must have shape (..., 3), got {pts.shape}")
        flat = pts.reshape(-1, 3)
        count = int(max(64, np.ceil(self.length / _SAMPLE_SPACING), 8 * self._curve.pieces))
        samples_s = np.linspace(0.0, self.length, count + 1)
        samples = self.position(samples_s)
        spacing = self.length / count
        result = np.empty(len(flat))
        chunk = max(1, 2_000_000 // len(samples_s))
        for start in range(0, len(flat), chunk):
            block = flat[start : start + chunk]
            result[start : start + chunk] = self._distance_block(block, samples_s, samples, spacing)
        return result.reshape(pts.shape[:-1])

    def _distance_block(
        self, block: np.ndarray, samples_s: np.ndarray, samples: np.ndarray, spacing: float
    ) -> np.ndarray:
        sampled = np.linalg.norm(block[:, None, :] - samples[None, :, :], axis=-1)
        best = sampled.min(axis=1)
        padded = np.pad(sampled, ((0, 0), (1, 1)), constant_values=np.inf)
        local_min = (sampled <= padded[:, :-2]) & (sampled <= padded[:, 2:])
        candidate = local_min & (sampled <= best[:, None] + spacing)
        rows, cols = np.nonzero(candidate)
        last = len(samples_s) - 1
        lo = samples_s[np.maximum(cols - 1, 0)]
        hi = samples_s[np.minimum(cols + 1, last)]
        s_star = self._refine(block[rows], lo, hi)
        refined = np.linalg.norm(self.position(s_star) - block[rows], axis=-1)
        np.minimum.at(best, rows, refined)
        return best

    def _refine(self, p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Minimiser of ``|x(s) - p|`` on ``[lo, hi]`` by Newton safeguarded with bisection."""

        def slope(s: np.ndarray) -> np.ndarray:
            return np.sum((self.position(s) - p) * self.tangent(s), axis=-1)

        f_lo, f_hi = slope(lo), slope(hi)
        # Minimum at an end of the bracket when the slope does not change sign across it.
        s = np.where(f_lo >= 0.0, lo, np.where(f_hi <= 0.0, hi, 0.5 * (lo + hi)))
        active = (f_lo < 0.0) & (f_hi > 0.0)
        lo, hi = lo.copy(), hi.copy()
        for _ in range(60):
            if not np.any(active):
                break
            x = self.position(s)
            t = self.tangent(s)
            offset = x - p
            f = np.sum(offset * t, axis=-1)
            df = 1.0 + np.sum(offset * self.curvature_vector(s), axis=-1)
            lo = np.where(active & (f < 0.0), s, lo)
            hi = np.where(active & (f > 0.0), s, hi)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = s - f / df
            inside = (df > 0.0) & (newton > lo) & (newton < hi)
            s_new = np.where(inside, newton, 0.5 * (lo + hi))
            s_new = np.where(active, s_new, s)
            done = np.abs(s_new - s) < 1e-13 * max(self.length, 1.0)
            s = s_new
            active &= ~done
        return s
