"""Nominal path speed ``sdot_hat(s)`` along a task path (docs/design.md#models, eqs. 4-5).

Three profiles, one value type :class:`Timing`:

- ``constant``: ``sdot_hat`` [m/s] everywhere (the paper's choice); duration ``length / sdot_hat``.
- ``toppra``: time-optimal profile under Cartesian limits, computed by toppra (reachability
  analysis, seidel solver) on a grid of at most 1 mm spacing (at least 200 intervals) that
  contains every waypoint. Limits: path speed ``|xdot| = sdot <= max_speed`` (exact, because
  ``|x'(s)| = 1``); linear acceleration ``|xddot| <= max_acceleration`` where, since
  ``x' ⟂ x''`` for an arc-length path, ``|xddot|^2 = sddot^2 + kappa^2 sdot^4``; toppra needs
  linear constraints, so this disc in ``(sddot, kappa sdot^2)`` is replaced by the inscribed
  regular 64-gon with vertices on both axes: purely tangential or purely normal acceleration
  reaches ``max_acceleration`` exactly, mixed ones are conservative by at most
  ``1 - cos(pi/64)`` = 0.12 %. Optionally, for pose
  tasks, angular speed ``|omega'(s)| sdot`` and angular acceleration ``|omega'(s)| |sddot|``
  (within each slerp piece; at a waypoint the larger of the two pieces' rates is used). Between
  grid points ``sdot^2`` is linear in ``s`` (constant ``sddot``), as toppra assumes.
- ``csv``: the times of a timed CSV. The path goes through the samples; on the piece between
  samples ``i`` and ``i+1`` the nominal speed is the piece's mean speed
  ``(s_{i+1} - s_i) / (t_{i+1} - t_i)``, so the nominal time reaches every sample exactly at its
  recorded time and the nominal duration is ``t_last - t_first``. The speed is piecewise constant
  (it steps at the samples).

A rest-to-rest toppra profile has ``sdot_hat(0) = 0``: integrating ``sdot = alpha sdot_hat(s)``
with explicit Euler from ``s = 0`` would never start. :meth:`Timing.advance` integrates it
exactly (through the nominal time ``T(s)``: ``dT/dt = alpha``) and is what a controller should
use to step ``s``.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import TYPE_CHECKING, Literal

import numpy as np
import numpy.typing as npt

from ssmcheck.errors import TrajectoryError

if TYPE_CHECKING:
    from ssmcheck.path.task_path import TaskPath

POLYGON_SIDES = 64  # inner polygon of the acceleration disc used with toppra
GRID_SPACING = 1e-3  # [m] largest toppra grid step
MIN_GRID_INTERVALS = 200
MAX_GRID_INTERVALS = 20_000


@dataclass(frozen=True, eq=False)
class Timing:
    """Nominal path-speed profile ``sdot_hat(s)`` on ``s`` in ``[0, length]``.

    Attributes:
        kind: ``"constant"``, ``"toppra"`` or ``"csv"``.
        length: path length ``s_max`` [m].
        knots_s: ``(n,)`` profile knots [m], ``0 ... length``.
        knots_t: ``(n,)`` nominal time at each knot [s], ``0 ... nominal_duration``.
        speeds: ramp profiles (constant, toppra): ``(n,)`` path speed at the knots [m/s],
            ``sdot^2`` linear in ``s`` between knots; step profile (csv): ``(n-1,)`` constant
            path speed on each piece [m/s].
        parameters: the limits or speed the profile was built from (SI units), for reports.
    """

    kind: Literal["constant", "toppra", "csv"]
    length: float
    knots_s: np.ndarray
    knots_t: np.ndarray
    speeds: np.ndarray
    parameters: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("knots_s", "knots_t", "speeds"):
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def _step(self) -> bool:
        return self.kind == "csv"

    @property
    def nominal_duration(self) -> float:
        """Nominal execution time of the whole path at ``alpha = 1`` [s]."""
        return float(self.knots_t[-1])

    @property
    def max_sdot_hat(self) -> float:
        """Largest nominal path speed [m/s]."""
        return float(np.max(self.speeds))

    def _piece(self, s: np.ndarray) -> np.ndarray:
        last = len(self.knots_s) - 2
        return np.clip(np.searchsorted(self.knots_s, s, side="right") - 1, 0, last)

    def sdot_hat(self, s: npt.ArrayLike) -> np.ndarray:
        """Nominal path speed [m/s] at arc length ``s`` [m] (clipped to ``[0, length]``)."""
        arc = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        i = self._piece(arc)
        if self._step:
            return self.speeds[i]
        x_lo, x_hi = self.speeds[i] ** 2, self.speeds[i + 1] ** 2
        ds = self.knots_s[i + 1] - self.knots_s[i]
        x = x_lo + (x_hi - x_lo) * (arc - self.knots_s[i]) / ds
        return np.sqrt(np.maximum(x, 0.0))

    def time_at(self, s: npt.ArrayLike) -> np.ndarray:
        """Nominal time ``T(s)`` [s] to reach arc length ``s`` [m] from ``s = 0``."""
        arc = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        i = self._piece(arc)
        offset = arc - self.knots_s[i]
        if self._step:
            return self.knots_t[i] + offset / self.speeds[i]
        # Constant sddot on the piece: elapsed time = distance / mean of the end speeds.
        mean_speed = 0.5 * (self.speeds[i] + self.sdot_hat(arc))
        with np.errstate(divide="ignore", invalid="ignore"):
            elapsed = np.where(offset > 0.0, offset / mean_speed, 0.0)
        return self.knots_t[i] + elapsed

    def s_at(self, t: npt.ArrayLike) -> np.ndarray:
        """Arc length [m] reached at nominal time ``t`` [s] (inverse of :meth:`time_at`)."""
        time = np.clip(np.asarray(t, dtype=float), 0.0, self.nominal_duration)
        last = len(self.knots_t) - 2
        i = np.clip(np.searchsorted(self.knots_t, time, side="right") - 1, 0, last)
        tau = time - self.knots_t[i]
        if self._step:
            s = self.knots_s[i] + self.speeds[i] * tau
        else:
            ds = self.knots_s[i + 1] - self.knots_s[i]
            sddot = (self.speeds[i + 1] ** 2 - self.speeds[i] ** 2) / (2.0 * ds)
            s = self.knots_s[i] + self.speeds[i] * tau + 0.5 * sddot * tau**2
        return np.clip(s, self.knots_s[i], self.knots_s[i + 1])

    def advance(self, s: npt.ArrayLike, alpha: npt.ArrayLike, dt: float) -> np.ndarray:
        """Exact solution of ``sdot = alpha sdot_hat(s)`` after ``dt`` [s] with constant ``alpha``.

        Args:
            s: current arc length [m].
            alpha: scaling factor in ``[0, 1]`` held over ``dt``.
            dt: step [s].

        Returns:
            The arc length after the step [m], never below ``s`` and never past ``length``.
        """
        arc = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        target = self.time_at(arc) + np.asarray(alpha, dtype=float) * dt
        return np.maximum(self.s_at(target), arc)


def constant_timing(length: float, sdot_hat: float) -> Timing:
    """Constant nominal path speed ``sdot_hat`` [m/s] along a path of ``length`` [m]."""
    if not (np.isfinite(sdot_hat) and sdot_hat > 0.0):
        raise TrajectoryError(
            f"sdot_hat must be a positive speed, got {sdot_hat}", field="timing.sdot_hat"
        )
    return Timing(
        kind="constant",
        length=length,
        knots_s=np.array([0.0, length]),
        knots_t=np.array([0.0, length / sdot_hat]),
        speeds=np.array([sdot_hat, sdot_hat]),
        parameters={"sdot_hat": sdot_hat},
    )


def csv_timing(sample_s: npt.ArrayLike, sample_t: npt.ArrayLike) -> Timing:
    """Nominal timing from timed samples: arc length ``sample_s`` [m] at times ``sample_t`` [s].

    The speed on each piece is its mean speed, so ``time_at(sample_s[i]) = sample_t[i] -
    sample_t[0]`` exactly.
    """
    s = np.asarray(sample_s, dtype=float)
    t = np.asarray(sample_t, dtype=float)
    t = t - t[0]
    if len(s) != len(t) or len(s) < 2:
        raise TrajectoryError("need the same number (>= 2) of samples and times", field="t")
    dt = np.diff(t)
    if np.any(~(dt > 0.0)):
        i = int(np.flatnonzero(~(dt > 0.0))[0])
        raise TrajectoryError(f"times are not increasing at sample {i + 1}", field="t")
    return Timing(
        kind="csv",
        length=float(s[-1]),
        knots_s=s,
        knots_t=t,
        speeds=np.diff(s) / dt,
        parameters={},
    )


def toppra_timing(
    path: TaskPath,
    *,
    max_speed: float,
    max_acceleration: float,
    max_angular_speed: float | None = None,
    max_angular_acceleration: float | None = None,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
) -> Timing:
    """Time-optimal nominal profile under Cartesian limits (toppra).

    Args:
        path: the task path.
        max_speed: bound on the task-frame speed ``|xdot|`` [m/s].
        max_acceleration: bound on the task-frame acceleration ``|xddot|`` [m/s^2].
        max_angular_speed: bound on ``|omega|`` [rad/s] (pose paths), or None.
        max_angular_acceleration: bound on ``|omega_dot|`` within slerp pieces [rad/s^2], or None.
        start_speed: path speed at ``s = 0`` [m/s] (0: start at rest).
        end_speed: path speed at ``s = length`` [m/s] (0: stop at the end).

    Raises:
        TrajectoryError: a limit is not positive, or toppra finds no feasible profile.
    """
    import toppra

    adapters = _toppra_classes()
    limits = {
        "max_speed": max_speed,
        "max_acceleration": max_acceleration,
        "max_angular_speed": max_angular_speed,
        "max_angular_acceleration": max_angular_acceleration,
    }
    for name, value in limits.items():
        if value is not None and not (np.isfinite(value) and value > 0.0):
            raise TrajectoryError(f"{name} must be positive, got {value}", field=f"timing.{name}")
    for name, value in (("start_speed", start_speed), ("end_speed", end_speed)):
        if not (np.isfinite(value) and 0.0 <= value <= max_speed):
            raise TrajectoryError(
                f"{name} must be in [0, max_speed = {max_speed}] m/s, got {value}",
                field=f"timing.{name}",
            )

    intervals = int(
        np.clip(np.ceil(path.length / GRID_SPACING), MIN_GRID_INTERVALS, MAX_GRID_INTERVALS)
    )
    grid = np.union1d(np.linspace(0.0, path.length, intervals + 1), path.waypoint_s)
    grid = grid[np.concatenate([[True], np.diff(grid) > 1e-9 * path.length])]
    grid[-1] = path.length

    geometric_path = adapters.ToppraPath(path)
    x_upper = np.full(len(grid), max_speed**2)
    constraints: list = []
    omega_rate = _angular_rate_on_grid(path, grid)
    if max_angular_speed is not None:
        with np.errstate(divide="ignore"):
            x_upper = np.minimum(x_upper, (max_angular_speed / omega_rate) ** 2)
    constraints.append(adapters.SpeedBound(x_upper))
    constraints.append(adapters.AccelerationDisc(path, max_acceleration))
    if max_angular_acceleration is not None:
        constraints.append(adapters.AngularAccelerationBound(omega_rate, max_angular_acceleration))
    algorithm = toppra.algorithm.TOPPRA(
        constraints, geometric_path, gridpoints=grid, solver_wrapper="seidel"
    )
    _, sd, _ = algorithm.compute_parameterization(start_speed, end_speed)
    if sd is None or not np.all(np.isfinite(sd)):
        raise TrajectoryError(
            f"toppra found no feasible profile ({algorithm.problem_data.return_code.value})",
            field="timing",
            fix="check the limits against start_speed/end_speed, or raise the limits",
        )
    sd = np.minimum(np.asarray(sd, dtype=float), np.sqrt(x_upper))
    mean = 0.5 * (sd[:-1] + sd[1:])
    if np.any(mean <= 0.0):
        raise TrajectoryError(
            "toppra's profile stops inside the path", field="timing", fix="raise the limits"
        )
    times = np.concatenate([[0.0], np.cumsum(np.diff(grid) / mean)])
    parameters = {k: float(v) for k, v in limits.items() if v is not None}
    parameters |= {"start_speed": float(start_speed), "end_speed": float(end_speed)}
    return Timing(
        kind="toppra",
        length=path.length,
        knots_s=grid,
        knots_t=times,
        speeds=sd,
        parameters=parameters,
    )


def _angular_rate_on_grid(path: TaskPath, grid: np.ndarray) -> np.ndarray:
    """``|omega'(s)|`` [rad/m] on the grid; at a waypoint the larger of its two pieces'."""
    right = np.linalg.norm(path.angular_tangent(grid), axis=-1)
    left_s = np.clip(grid - 1e-9 * path.length, 0.0, None)
    left = np.linalg.norm(path.angular_tangent(left_s), axis=-1)
    return np.maximum(left, right)


@functools.cache
def _toppra_classes() -> SimpleNamespace:
    """toppra adapters, built on first use (importing toppra takes ~0.7 s)."""
    from toppra.constraint import DiscretizationType, LinearConstraint
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate
    from toppra.interpolator import AbstractGeometricPath

    class ToppraPath(AbstractGeometricPath):
        """A :class:`TaskPath` position curve seen by toppra (dof 3, parameter = arc length)."""

        def __init__(self, path: TaskPath) -> None:
            self._path = path

        def __call__(self, path_positions, order: int = 0) -> np.ndarray:
            evaluate = (self._path.position, self._path.tangent, self._path.curvature_vector)
            return evaluate[order](path_positions)

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self) -> np.ndarray:
            return np.array([0.0, self._path.length])

    class SpeedBound(LinearConstraint):
        """``0 <= sdot^2 <= x_upper(s_i)`` on the grid."""

        def __init__(self, x_upper: np.ndarray) -> None:
            super().__init__()
            self._x_upper = x_upper

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            xbound = np.column_stack([np.zeros(len(gridpoints)), self._x_upper])
            return None, None, None, None, None, None, xbound

    class AccelerationDisc(LinearConstraint):
        """``sddot^2 + (kappa sdot^2)^2 <= a_max^2`` by the inscribed regular polygon."""

        def __init__(self, path: TaskPath, max_acceleration: float) -> None:
            super().__init__()
            self._path = path
            self._a_max = max_acceleration
            self.identical = True
            self.set_discretization_type(DiscretizationType.Interpolation)

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            kappa = np.linalg.norm(self._path.curvature_vector(gridpoints), axis=-1)
            n = len(gridpoints)
            a = np.column_stack([np.ones(n), np.zeros(n)])
            b = np.column_stack([np.zeros(n), kappa])
            c = np.zeros((n, 2))
            # Facet normals between the vertices, so pure tangential and pure normal
            # acceleration (polygon vertices) reach a_max exactly.
            angles = 2.0 * np.pi * (np.arange(POLYGON_SIDES) + 0.5) / POLYGON_SIDES
            F = np.column_stack([np.cos(angles), np.sin(angles)])
            g = np.full(POLYGON_SIDES, self._a_max * np.cos(np.pi / POLYGON_SIDES))
            return canlinear_colloc_to_interpolate(
                a, b, c, F, g, None, None, gridpoints, identical=True
            )

    class AngularAccelerationBound(LinearConstraint):
        """``|omega'(s_i)| |sddot| <= max_angular_acceleration`` on the grid."""

        def __init__(self, omega_rate: np.ndarray, limit: float) -> None:
            super().__init__()
            self._omega_rate = omega_rate
            self._limit = limit

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            with np.errstate(divide="ignore"):
                u_max = np.where(self._omega_rate > 0.0, self._limit / self._omega_rate, 1e12)
            ubound = np.column_stack([-u_max, u_max])
            return None, None, None, None, None, ubound, None

    return SimpleNamespace(
        ToppraPath=ToppraPath,
        SpeedBound=SpeedBound,
        AccelerationDisc=AccelerationDisc,
        AngularAccelerationBound=AngularAccelerationBound,
    )
