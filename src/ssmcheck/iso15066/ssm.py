"""ISO/TS 15066 speed and separation monitoring: bound (6) of Pupa & Secchi and its forward form.

The protective separation distance for a robot approaching at ``v_rh`` [m/s] and a human
approaching at ``v_h`` [m/s] (docs/design.md#ssm) is::

    d = v_h (T_r + v_rh / a) + v_rh T_r + v_rh^2 / (2 a) + C + Z_d + Z_r

and eq. (6) is its positive root in ``v_rh``::

    v_max = sqrt(v_h^2 + (a T_r)^2 - 2 a K) - a T_r - v_h,    K = C + Z_d + Z_r - d

clamped to 0 where the radicand or the result is negative, i.e. where
``d <= C + Z_d + Z_r + v_h T_r``.

Numerics. With ``m = d - (C + Z_d + Z_r) - v_h T_r`` [m] and ``b = a T_r + v_h`` [m/s], the
radicand is ``b^2 + 2 a m``, so (6) equals ``2 a m / (sqrt(b^2 + 2 a m) + b)``. We evaluate
that form as ``s * (s / (hypot(b, s) + b))`` with ``s = sqrt(2 a) sqrt(m)``: it has no
cancellation (the textbook form loses about half the digits when ``2 a m << b^2``, e.g. small
``a_max`` or a fast human), no overflow for any finite ``d``, the clamp is the exact sign test
``m > 0``, and ``d = inf`` (no human) gives ``v_max = inf``. NaN inputs give NaN, which
:func:`is_compliant` reports as non-compliant.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Literal, get_args

import numpy as np
import numpy.typing as npt

from ssmcheck.errors import InputError

__all__ = [
    "HumanSpeedMode",
    "SsmParameters",
    "human_approach_speed",
    "is_compliant",
    "max_approach_speed",
    "required_separation",
    "robot_approach_speed",
]

HumanSpeedMode = Literal["measured", "constant"]
_MODES: tuple[str, ...] = get_args(HumanSpeedMode)


@dataclass(frozen=True)
class SsmParameters:
    """Cell parameters of the speed-and-separation bound (6).

    Attributes:
        a_max: Maximum robot deceleration [m/s^2], > 0.
        T_r: Robot reaction time [s], >= 0 (sensor latency plus one control period).
        C: Intrusion distance [m], >= 0.
        Z_d: Position uncertainty of the human [m], >= 0.
        Z_r: Position uncertainty of the robot [m], >= 0.
        v_h_mode: ``"measured"``: human speed towards the robot from the trace, never credited
            when receding; ``"constant"``: always ``v_h_constant``.
        v_h_constant: Human approach speed used in ``"constant"`` mode [m/s], > 0
            (ISO 13855: 1.6 m/s).
        tol_v: Tolerance of the inclusive comparison ``v_rh <= v_max + tol_v`` [m/s], >= 0.
    """

    a_max: float = 3.0  # [m/s^2]
    T_r: float = 0.15  # [s]
    C: float = 0.05  # [m]
    Z_d: float = 0.05  # [m]
    Z_r: float = 0.02  # [m]
    v_h_mode: HumanSpeedMode = "measured"
    v_h_constant: float = 1.6  # [m/s]
    tol_v: float = 1e-3  # [m/s]

    def __post_init__(self) -> None:
        """Normalise numbers to float and validate every field (InputError names the field)."""
        strictly_positive = {"a_max", "v_h_constant"}
        for f in fields(self):
            if f.name == "v_h_mode":
                continue
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise InputError(
                    f"must be a number, got {value!r}",
                    field=f.name,
                    fix=f"give a finite real number (default {f.default})",
                )
            number = float(value)
            if not math.isfinite(number):
                raise InputError(
                    f"must be finite, got {number!r}",
                    field=f.name,
                    fix=f"give a finite real number (default {f.default})",
                )
            if f.name in strictly_positive and number <= 0.0:
                raise InputError(
                    f"must be > 0, got {number!r}",
                    field=f.name,
                    fix=f"give a positive value (default {f.default})",
                )
            if number < 0.0:
                raise InputError(
                    f"must be >= 0, got {number!r}",
                    field=f.name,
                    fix=f"give a non-negative value (default {f.default})",
                )
            object.__setattr__(self, f.name, number)
        if self.v_h_mode not in _MODES:
            raise InputError(
                f"unknown human speed mode {self.v_h_mode!r}",
                field="v_h_mode",
                fix=f"use one of {', '.join(repr(m) for m in _MODES)}",
            )

    @property
    def static_margin(self) -> float:
        """``C + Z_d + Z_r`` [m]: the separation needed even when nothing moves."""
        return self.C + self.Z_d + self.Z_r


def _scalar_or_array(x: np.ndarray) -> np.ndarray:
    """Return numpy scalars for 0-d results (ufunc convention), arrays otherwise."""
    return x[()] if x.ndim == 0 else x


def max_approach_speed(d: npt.ArrayLike, v_h: npt.ArrayLike, params: SsmParameters) -> np.ndarray:
    """Maximum robot speed towards the human allowed by eq. (6) [m/s].

    Args:
        d: Current separation of the robot and the human capsule [m], broadcastable.
        v_h: Speed of the human towards the robot [m/s], broadcastable. Negative values
            (human receding) are treated as 0: a receding human is never credited, which can
            only lower ``v_max``.
        params: Cell parameters.

    Returns:
        ``v_max >= 0`` [m/s] of the broadcast shape (a numpy scalar for scalar inputs); 0
        where ``d <= C + Z_d + Z_r + v_h T_r``, ``inf`` where ``d = inf``, NaN where an input
        is NaN.
    """
    sep = np.asarray(d, dtype=float)  # [m]
    vh = np.maximum(np.asarray(v_h, dtype=float), 0.0)  # [m/s]; NaN propagates
    a = params.a_max
    m = (sep - params.static_margin) - vh * params.T_r  # [m], margin beyond the v = 0 threshold
    b = a * params.T_r + vh  # [m/s]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        s = math.sqrt(2.0 * a) * np.sqrt(np.where(m > 0.0, m, 0.0))  # [m/s]
        den = np.hypot(b, s) + b
        v = s * np.where(den > 0.0, s / np.where(den > 0.0, den, 1.0), 0.0)
        v = np.where(np.isinf(s), np.inf, v)  # d = inf: no human, no limit
    v = np.where(m > 0.0, v, 0.0)
    v = np.where(np.isnan(m), np.nan, v)
    return _scalar_or_array(v)


def required_separation(
    v_rh: npt.ArrayLike, v_h: npt.ArrayLike, params: SsmParameters
) -> np.ndarray:
    """Protective separation distance for the given speeds: the forward form of eq. (6) [m].

    ``d = v_h (T_r + v_rh/a) + v_rh T_r + v_rh^2/(2a) + C + Z_d + Z_r``. It is the inverse of
    :func:`max_approach_speed` on ``v_rh > 0``: a robot at ``v_rh > 0`` is compliant iff
    ``d >= required_separation(v_rh, v_h)``.

    Args:
        v_rh: Robot speed towards the human [m/s], broadcastable. Negative values (robot
            receding) are evaluated as 0, giving ``C + Z_d + Z_r + v_h T_r``, the separation
            below which (6) forbids any approach. A robot with ``v_rh <= 0`` is compliant at
            every separation, so a forward cross-check reads
            ``v_rh <= 0 or d >= required_separation(v_rh, v_h)``.
        v_h: Speed of the human towards the robot [m/s], broadcastable; negative values are
            treated as 0 (as in :func:`max_approach_speed`).
        params: Cell parameters.

    Returns:
        The separation [m] of the broadcast shape (a numpy scalar for scalar inputs).
    """
    v = np.maximum(np.asarray(v_rh, dtype=float), 0.0)  # [m/s]
    vh = np.maximum(np.asarray(v_h, dtype=float), 0.0)  # [m/s]
    a, t_r = params.a_max, params.T_r
    d = vh * (t_r + v / a) + v * t_r + v * v / (2.0 * a) + params.static_margin
    return _scalar_or_array(np.asarray(d))


def _vectors(name: str, value: npt.ArrayLike) -> np.ndarray:
    """Convert to float and check for 3 components in the last axis."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise InputError(
            f"expected vectors of shape (..., 3), got shape {arr.shape}",
            field=name,
            fix="pass 3-D vectors in the last axis",
        )
    return arr


def _project(normal: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """``normal . velocity`` over the last axis, broadcast."""
    n, v = np.broadcast_arrays(normal, velocity)
    return n[..., 0] * v[..., 0] + n[..., 1] * v[..., 1] + n[..., 2] * v[..., 2]


def human_approach_speed(
    normal_rh: npt.ArrayLike, human_point_velocity: npt.ArrayLike, params: SsmParameters
) -> np.ndarray:
    """Speed of the human's closest point towards the robot, ``v_h = -n_rh . c_h'`` [m/s].

    Args:
        normal_rh: Unit vector robot -> human [-], shape (..., 3).
        human_point_velocity: Velocity of the human's closest point [m/s], shape (..., 3).
        params: Cell parameters; ``v_h_mode`` selects the model.

    Returns:
        ``v_h`` of the broadcast shape (...): ``max(0, -n_rh . c_h')`` in ``"measured"`` mode
        (NaN velocities stay NaN: unknown, hence non-compliant), ``v_h_constant`` everywhere
        in ``"constant"`` mode.

    Raises:
        InputError: An input does not have 3 components in its last axis.
    """
    n = _vectors("normal_rh", normal_rh)
    v = _vectors("human_point_velocity", human_point_velocity)
    if params.v_h_mode == "constant":
        shape = np.broadcast_shapes(n.shape, v.shape)[:-1]
        return _scalar_or_array(np.full(shape, params.v_h_constant))
    return _scalar_or_array(np.maximum(-_project(n, v), 0.0))


def robot_approach_speed(
    normal_rh: npt.ArrayLike, robot_point_velocity: npt.ArrayLike
) -> np.ndarray:
    """Speed of the robot's closest point towards the human, ``v_rh = n_rh . v`` [m/s].

    Args:
        normal_rh: Unit vector robot -> human [-], shape (..., 3).
        robot_point_velocity: Velocity of the robot's closest point, as a point fixed to its
            link [m/s], shape (..., 3).

    Returns:
        ``v_rh`` of the broadcast shape (...); positive = approaching.

    Raises:
        InputError: An input does not have 3 components in its last axis.
    """
    n = _vectors("normal_rh", normal_rh)
    v = _vectors("robot_point_velocity", robot_point_velocity)
    return _scalar_or_array(_project(n, v))


def is_compliant(v_rh: npt.ArrayLike, v_max: npt.ArrayLike, params: SsmParameters) -> np.ndarray:
    """Inclusive SSM check ``v_rh <= v_max + tol_v``.

    Args:
        v_rh: Robot speed towards the human [m/s], broadcastable.
        v_max: Bound of eq. (6) [m/s], broadcastable.
        params: Cell parameters (``tol_v``).

    Returns:
        Boolean array of the broadcast shape (numpy bool for scalar inputs); NaN in either
        input gives ``False``.
    """
    speed = np.asarray(v_rh, dtype=float)
    bound = np.asarray(v_max, dtype=float)
    return _scalar_or_array(np.asarray(speed <= bound + params.tol_v))
