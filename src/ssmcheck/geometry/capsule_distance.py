"""Closest points of segments and distances between capsules, vectorised with numpy.

A capsule is a segment ``p0 -> p1`` [m] swept by a sphere of radius ``r`` [m]. The distance of
two capsules is ``max(0, |c_b - c_a| - r_a - r_b)`` where ``c_a``, ``c_b`` are the closest points
of the two segments (docs/design.md#models). Every function broadcasts over leading axes, so
one call handles many capsule pairs at many samples.

Algorithm. The squared distance ``f(s, t) = |a0 + s da - b0 - t db|^2`` is a convex quadratic on
the square ``[0, 1]^2``; its minimum is either the unconstrained minimum (inside the square) or
lies on one of the four edges. We evaluate five feasible candidates and keep the nearest:

* interior: ``s`` from the cross-product form of the line-line solution,
  ``s = ((b0 - a0) x db) . n / |n|^2`` with ``n = da x db``, clamped, then ``t`` as the clamped
  projection of ``c_a`` on segment b. This is the clamped algorithm of Ericson (Real-Time
  Collision Detection §5.1.9) with two changes for robustness: the cross-product form is
  better conditioned than ``a e - b^2`` for nearly parallel segments, and recomputing ``t``
  from ``s`` leaves only the error along the (flat) valley of ``f``, so the distance keeps
  close to full precision even for nearly parallel crossing segments;
* edges ``s = 0``, ``s = 1``, ``t = 0``, ``t = 1``: exact point-to-segment projections. They
  cover parallel, colinear and degenerate (point) segments without any tolerance.

Ties keep the earlier candidate in the order above, so results are deterministic. Non-finite
input coordinates give NaN outputs (never a silently finite distance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ssmcheck.errors import InputError

__all__ = [
    "NORMAL_EPS",
    "CapsuleDistance",
    "capsule_distance",
    "closest_points_segments",
    "pairwise_capsule_distance",
]

NORMAL_EPS = 1e-12
"""Below this centre distance [m] the normal is the documented fallback, not ``(cb-ca)/|cb-ca|``."""


@dataclass(frozen=True)
class CapsuleDistance:
    """Distance between capsule a and capsule b; all arrays are read-only.

    Attributes:
        distance: Surface separation ``max(0, centre_distance - ra - rb)`` [m], shape (...).
        centre_distance: ``|cb - ca|``, distance of the two segments [m], shape (...).
        ca: Closest point on segment a [m], shape (..., 3).
        cb: Closest point on segment b [m], shape (..., 3).
        normal: Unit vector from capsule a to capsule b, shape (..., 3). It is
            ``(cb - ca) / |cb - ca|`` when ``centre_distance >= NORMAL_EPS``. Otherwise (the
            segments touch or intersect) it is the unit common normal ``da x db / |da x db|``
            of the two segment directions when that is defined (|da x db| > 0: the limit of
            ``(cb - ca)/|cb - ca|`` as crossing segments are pulled apart; it flips sign when a
            and b are swapped), and ``(1, 0, 0)`` for parallel or degenerate segments. In that
            case ``distance`` is 0 whenever ``ra + rb > 0``, so eq. (6) allows no approach.
        sa: Parameter of ``ca`` on segment a, in [0, 1] [-], shape (...).
        sb: Parameter of ``cb`` on segment b, in [0, 1] [-], shape (...).
    """

    distance: np.ndarray
    centre_distance: np.ndarray
    ca: np.ndarray
    cb: np.ndarray
    normal: np.ndarray
    sa: np.ndarray
    sb: np.ndarray


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Dot product over the last axis, in a fixed summation order (bitwise reproducible)."""
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product over the last axis."""
    return np.stack(
        (
            u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1],
            u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2],
            u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0],
        ),
        axis=-1,
    )


def _max_scaled(v: np.ndarray) -> np.ndarray:
    """``v / max|v_i|`` over the last axis (zero vectors unchanged): no underflow."""
    scale = np.max(np.abs(v), axis=-1, keepdims=True)
    return v / np.where(scale > 0.0, scale, 1.0)


def _ratio01(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``clip(num / den, 0, 1)`` where ``den > 0``, else 0 (degenerate segment or parallel)."""
    positive = den > 0.0
    q = np.where(positive, num / np.where(positive, den, 1.0), 0.0)
    return np.clip(q, 0.0, 1.0)


def _points(name: str, value: npt.ArrayLike) -> np.ndarray:
    """Convert a point array to float and check that its last axis has length 3."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 3:
        raise InputError(
            f"expected points of shape (..., 3), got shape {arr.shape}",
            field=name,
            fix="pass 3-D coordinates in the last axis",
        )
    return arr


def _radii(name: str, value: npt.ArrayLike) -> np.ndarray:
    """Convert radii to float and reject negative values."""
    arr = np.asarray(value, dtype=float)
    if np.any(arr < 0.0):
        raise InputError(
            f"capsule radius must be >= 0 [m], got min {np.nanmin(arr)!r}",
            field=name,
            fix="use a non-negative radius",
        )
    return arr


def _readonly(arr: np.ndarray) -> np.ndarray:
    """Return a read-only, contiguous copy of ``arr`` (materialises broadcast views)."""
    out = np.array(arr, dtype=float)
    out.setflags(write=False)
    return out


def closest_points_segments(
    a0: npt.ArrayLike, a1: npt.ArrayLike, b0: npt.ArrayLike, b1: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Closest points of segment ``a0 -> a1`` and segment ``b0 -> b1``.

    Args:
        a0: Start of segment a [m], shape (..., 3).
        a1: End of segment a [m], shape (..., 3); ``a1 == a0`` is a point.
        b0: Start of segment b [m], shape (..., 3).
        b1: End of segment b [m], shape (..., 3); ``b1 == b0`` is a point.

    Returns:
        ``(sa, sb, ca, cb)``: parameters in [0, 1] [-] of shape (...) and closest points
        ``ca = a0 + sa (a1 - a0)``, ``cb = b0 + sb (b1 - b0)`` [m] of shape (..., 3), for the
        broadcast shape of the inputs. When the closest pair is not unique (parallel
        overlapping segments) one of them is returned, deterministically.

    Raises:
        InputError: An input does not have 3 coordinates in its last axis.
    """
    a0, a1, b0, b1 = np.broadcast_arrays(
        _points("a0", a0), _points("a1", a1), _points("b0", b0), _points("b1", b1)
    )
    da = a1 - a0  # [m]
    db = b1 - b0  # [m]
    aa = _dot(da, da)  # [m^2]
    bb = _dot(db, db)  # [m^2]

    def project_on_a(p: np.ndarray) -> np.ndarray:
        return _ratio01(_dot(p - a0, da), aa)

    def project_on_b(p: np.ndarray) -> np.ndarray:
        return _ratio01(_dot(p - b0, db), bb)

    # Interior candidate: s of the line-line solution (cross-product form), t re-projected.
    n = _cross(da, db)
    s_int = _ratio01(_dot(_cross(b0 - a0, db), n), _dot(n, n))
    t_int = project_on_b(a0 + s_int[..., None] * da)

    zeros = np.zeros(aa.shape)
    ones = np.ones(aa.shape)
    candidates = (
        (s_int, t_int),
        (zeros, project_on_b(a0)),
        (ones, project_on_b(a1)),
        (project_on_a(b0), zeros),
        (project_on_a(b1), ones),
    )

    def squared_gap(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        diff = (b0 + t[..., None] * db) - (a0 + s[..., None] * da)
        return _dot(diff, diff)  # [m^2]

    best_s, best_t = candidates[0]
    best_f = squared_gap(best_s, best_t)
    for s, t in candidates[1:]:
        f = squared_gap(s, t)
        better = f < best_f  # strict: ties keep the earlier candidate
        best_s = np.where(better, s, best_s)
        best_t = np.where(better, t, best_t)
        best_f = np.where(better, f, best_f)

    finite = np.all(np.isfinite(a0) & np.isfinite(a1) & np.isfinite(b0) & np.isfinite(b1), axis=-1)
    sa = np.where(finite, best_s, np.nan)
    sb = np.where(finite, best_t, np.nan)
    ca = a0 + sa[..., None] * da
    cb = b0 + sb[..., None] * db
    return sa, sb, ca, cb


def capsule_distance(
    a0: npt.ArrayLike,
    a1: npt.ArrayLike,
    ra: npt.ArrayLike,
    b0: npt.ArrayLike,
    b1: npt.ArrayLike,
    rb: npt.ArrayLike,
) -> CapsuleDistance:
    """Distance between capsule a (``a0 -> a1``, radius ``ra``) and capsule b.

    Args:
        a0: Start of the axis of capsule a [m], shape (..., 3).
        a1: End of the axis of capsule a [m], shape (..., 3).
        ra: Radius of capsule a [m], shape broadcastable to (...).
        b0: Start of the axis of capsule b [m], shape (..., 3).
        b1: End of the axis of capsule b [m], shape (..., 3).
        rb: Radius of capsule b [m], shape broadcastable to (...).

    Returns:
        The :class:`CapsuleDistance` of the broadcast shape (...).

    Raises:
        InputError: Points without 3 coordinates in the last axis, or a negative radius.
    """
    ra = _radii("ra", ra)
    rb = _radii("rb", rb)
    sa, sb, ca, cb = closest_points_segments(a0, a1, b0, b1)
    diff = cb - ca
    centre = np.sqrt(_dot(diff, diff))  # [m]
    distance = np.maximum(centre - ra - rb, 0.0)  # [m]; NaN propagates

    a0b, a1b, b0b, b1b = np.broadcast_arrays(
        np.asarray(a0, float), np.asarray(a1, float), np.asarray(b0, float), np.asarray(b1, float)
    )
    # Each direction scaled to max-norm 1 first: for segments shorter than ~1e-77 m the raw
    # |da x db|^2 is subnormal and its square root loses the unit length (issue 17).
    common = _cross(_max_scaled(a1b - a0b), _max_scaled(b1b - b0b))
    common_len = np.sqrt(_dot(common, common))
    fallback = np.where(
        (common_len > 0.0)[..., None],
        common / np.where(common_len > 0.0, common_len, 1.0)[..., None],
        np.array([1.0, 0.0, 0.0]),
    )
    separated = centre >= NORMAL_EPS
    normal = np.where(
        separated[..., None],
        diff / np.where(separated, centre, 1.0)[..., None],
        fallback,
    )
    normal = np.where(np.isnan(centre)[..., None], np.nan, normal)

    shape = distance.shape
    return CapsuleDistance(
        distance=_readonly(distance),
        centre_distance=_readonly(np.broadcast_to(centre, shape)),
        ca=_readonly(np.broadcast_to(ca, (*shape, 3))),
        cb=_readonly(np.broadcast_to(cb, (*shape, 3))),
        normal=_readonly(np.broadcast_to(normal, (*shape, 3))),
        sa=_readonly(np.broadcast_to(sa, shape)),
        sb=_readonly(np.broadcast_to(sb, shape)),
    )


def pairwise_capsule_distance(
    robot_p0: npt.ArrayLike,
    robot_p1: npt.ArrayLike,
    robot_r: npt.ArrayLike,
    human_p0: npt.ArrayLike,
    human_p1: npt.ArrayLike,
    human_r: npt.ArrayLike,
) -> CapsuleDistance:
    """All-pairs distances: robot capsule i against human capsule j, for many samples at once.

    Capsule a of the result is the robot capsule, b the human one, so ``normal`` is the unit
    vector robot -> human (``n_rh`` of docs/design.md#models) and ``ca``/``cb`` are ``c_r``/``c_h``.

    Args:
        robot_p0: Axis starts of the R robot capsules [m], shape (..., R, 3).
        robot_p1: Axis ends of the robot capsules [m], shape (..., R, 3).
        robot_r: Robot capsule radii [m], shape (R,) or (..., R).
        human_p0: Axis starts of the H human capsules [m], shape (..., H, 3).
        human_p1: Axis ends of the human capsules [m], shape (..., H, 3).
        human_r: Human capsule radii [m], shape (H,) or (..., H).

    Returns:
        The :class:`CapsuleDistance` of shape (..., R, H); the leading axes of the robot and
        the human inputs are broadcast against each other.

    Raises:
        InputError: Points not of shape (..., N, 3), or a negative radius.
    """
    rp0, rp1 = _points("robot_p0", robot_p0), _points("robot_p1", robot_p1)
    hp0, hp1 = _points("human_p0", human_p0), _points("human_p1", human_p1)
    for name, arr in (("robot_p0", rp0), ("robot_p1", rp1), ("human_p0", hp0), ("human_p1", hp1)):
        if arr.ndim < 2:
            raise InputError(
                f"expected capsule points of shape (..., N, 3), got shape {arr.shape}",
                field=name,
                fix="stack the capsules of one body along the second-to-last axis",
            )
    rr = np.asarray(robot_r, dtype=float)
    hr = np.asarray(human_r, dtype=float)
    if rr.ndim == 0 or hr.ndim == 0:
        raise InputError(
            "expected one radius per capsule, shape (N,) or (..., N), got a scalar",
            field="robot_r" if rr.ndim == 0 else "human_r",
            fix="pass an array of radii",
        )
    return capsule_distance(
        rp0[..., :, None, :],
        rp1[..., :, None, :],
        rr[..., :, None],
        hp0[..., None, :, :],
        hp1[..., None, :, :],
        hr[..., None, :],
    )
