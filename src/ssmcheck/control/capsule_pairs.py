"""All robot capsule x human capsule distances for the controllers, without the overhead.

Same algorithm, same floating-point operations in the same order as
:func:`ssmcheck.geometry.capsule_distance.pairwise_capsule_distance` (five feasible
candidates of the segment-segment problem, ties keep the earlier candidate, the documented
normal fallback below ``NORMAL_EPS``, NaN for non-finite input), so the results agree bit for
bit (tested). What is left out is what a controller calling it thousands of times does not
need: input validation (the controller builds its arrays itself), read-only copies, and the
candidate-by-candidate ``np.where`` chain, replaced by one evaluation of the five candidates
stacked on a leading axis and a first-minimum ``argmin``.
"""

from __future__ import annotations

import numpy as np

from ssmcheck.geometry.capsule_distance import NORMAL_EPS


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Dot product over the FIRST axis (coordinates first), in the geometry module's order."""
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product over the first axis."""
    return np.stack(
        (
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        )
    )


def _max_scaled(v: np.ndarray) -> np.ndarray:
    """``v / max|v_i|`` over the FIRST axis (zero vectors unchanged)."""
    scale = np.max(np.abs(v), axis=0, keepdims=True)
    return v / np.where(scale > 0.0, scale, 1.0)


def _ratio01(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``clip(num / den, 0, 1)`` where ``den > 0``, else 0."""
    positive = den > 0.0
    q = np.where(positive, num / np.where(positive, den, 1.0), 0.0)
    return np.minimum(np.maximum(q, 0.0), 1.0)


def pairwise_distances(
    robot_p0: np.ndarray,
    robot_p1: np.ndarray,
    robot_r: np.ndarray,
    human_p0: np.ndarray,
    human_p1: np.ndarray,
    human_r: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distances of robot capsules ``(..., R, 3)`` to human capsules ``(..., S, 3)``.

    Args:
        robot_p0, robot_p1: robot axis endpoints [m], float arrays ``(..., R, 3)``.
        robot_r: robot radii [m], ``(R,)`` or ``(..., R)``.
        human_p0, human_p1: human axis endpoints [m], float arrays ``(..., S, 3)``.
        human_r: human radii [m], ``(S,)`` or ``(..., S)``.

    Returns:
        ``(distance, normal, sa, sb)`` of shapes ``(..., R, S)``, ``(..., R, S, 3)``,
        ``(..., R, S)``, ``(..., R, S)``: surface separation [m], unit normal robot -> human,
        closest-point parameters on the robot and the human segment — the ``distance``,
        ``normal``, ``sa`` and ``sb`` of ``pairwise_capsule_distance``.
    """
    # Coordinates first, (3, ..., R, S): every coordinate is a contiguous block. The
    # arithmetic is elementwise, so the layout does not change a single result.
    a0 = np.moveaxis(robot_p0, -1, 0)[..., :, None]
    a1 = np.moveaxis(robot_p1, -1, 0)[..., :, None]
    b0 = np.moveaxis(human_p0, -1, 0)[..., None, :]
    b1 = np.moveaxis(human_p1, -1, 0)[..., None, :]
    shape = np.broadcast_shapes(a0.shape, a1.shape, b0.shape, b1.shape)[1:]
    da = a1 - a0  # (3, ..., R, 1) [m]
    db = b1 - b0  # (3, ..., 1, S) [m]
    aa = _dot(da, da)
    bb = _dot(db, db)
    n = _cross(da, db)  # (3, ..., R, S)
    s_int = _ratio01(_dot(_cross(b0 - a0, db), n), _dot(n, n))
    t_int = _ratio01(_dot((a0 + s_int * da) - b0, db), bb)
    zeros = np.zeros(shape)
    ones = np.ones(shape)
    s_all = np.stack(
        np.broadcast_arrays(
            s_int,
            zeros,
            ones,
            _ratio01(_dot(b0 - a0, da), aa),
            _ratio01(_dot(b1 - a0, da), aa),
        )
    )  # (5, ..., R, S): the candidates of the geometry module, in its order
    t_all = np.stack(
        np.broadcast_arrays(
            t_int,
            _ratio01(_dot(a0 - b0, db), bb),
            _ratio01(_dot(a1 - b0, db), bb),
            zeros,
            ones,
        )
    )
    a0c, dac, b0c, dbc = (x[:, None] for x in (a0, da, b0, db))  # (3, 1, ..., R|1, S|1)
    diff = (b0c + t_all * dbc) - (a0c + s_all * dac)  # (3, 5, ..., R, S)
    best = np.argmin(_dot(diff, diff), axis=0)[None]  # first minimum: ties keep the earlier
    sa = np.take_along_axis(s_all, best, axis=0)[0]
    sb = np.take_along_axis(t_all, best, axis=0)[0]
    finite = np.isfinite(a0) & np.isfinite(a1) & np.isfinite(b0) & np.isfinite(b1)
    finite = finite[0] & finite[1] & finite[2]
    if not np.all(finite):
        sa = np.where(finite, sa, np.nan)
        sb = np.where(finite, sb, np.nan)
    gap = (b0 + sb * db) - (a0 + sa * da)  # cb - ca
    centre = np.sqrt(_dot(gap, gap))  # [m]
    distance = np.maximum(centre - robot_r[..., :, None] - human_r[..., None, :], 0.0)
    separated = centre >= NORMAL_EPS
    if np.all(separated):
        normal = gap / centre
    else:
        # As the geometry module: each direction max-scaled before the cross product.
        common = _cross(_max_scaled(da), _max_scaled(db))
        common_len = np.sqrt(_dot(common, common))
        fallback = np.where(
            common_len > 0.0,
            common / np.where(common_len > 0.0, common_len, 1.0),
            np.array([1.0, 0.0, 0.0]).reshape((3,) + (1,) * len(shape)),
        )
        normal = np.where(separated, gap / np.where(separated, centre, 1.0), fallback)
        normal = np.where(np.isnan(centre), np.nan, normal)
    normal = np.ascontiguousarray(np.moveaxis(normal, 0, -1))  # the C kernel's layout
    return (
        np.broadcast_to(distance, shape),
        np.broadcast_to(normal, (*shape, 3)),
        np.broadcast_to(sa, shape),
        np.broadcast_to(sb, shape),
    )
