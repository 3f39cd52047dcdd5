"""Closest points of two segments, the verifier's own routine (independent of ``geometry``).

The squared distance of ``a(s) = a0 + s da`` and ``b(t) = b0 + t db`` is the convex quadratic
``f(s, t) = |r + s da - t db|^2`` (``r = a0 - b0``) on the square ``[0, 1]^2``. Its minimum
is the stationary point of ``f`` when that lies inside the square, and otherwise on the
boundary, where each of the four edges is a one-dimensional convex problem solved exactly by a
clamped projection. So we form five candidate parameter pairs:

* the stationary point, from the 2x2 normal equations by Cramer's rule
  ``[A -B; -B C] (s, t) = (-D, E)``, kept only when the system is well conditioned
  (``AC - B^2 > 1e-12 AC``) and the solution lies in the square (never clamped);
* the four edges ``s = 0``, ``s = 1``, ``t = 0``, ``t = 1`` with the other parameter
  projected and clamped (degenerate, point-like segments take parameter 0),

evaluate ``|a(s) - b(t)|`` at each from the points themselves (not from the quadratic form,
which cancels) and keep the smallest. Every candidate is a feasible pair, so the result is
never below the true distance, and the boundary candidates are exact, which covers parallel,
colinear and point segments without special cases. Everything broadcasts over leading axes.

A compiled kernel (numba, the same candidates in the same order, one pass without
temporaries) computes the result; the numpy form is its reference
(``tests/test_verify_segments.py``: distances equal to 1e-12 m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["SegmentClosest", "segment_closest_points"]

_CONDITION = 1e-12  # relative bound on AC - B^2 below which the stationary point is skipped


@dataclass(frozen=True)
class SegmentClosest:
    """Closest points of segment a and segment b (broadcast shape ``(...)``).

    Attributes:
        s: parameter of the closest point on a, in [0, 1] [-].
        t: parameter of the closest point on b, in [0, 1] [-].
        ca: closest point on a [m], shape (..., 3).
        cb: closest point on b [m], shape (..., 3).
        distance: ``|cb - ca|`` [m].
    """

    s: np.ndarray
    t: np.ndarray
    ca: np.ndarray
    cb: np.ndarray
    distance: np.ndarray


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", x, y)


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``clip(num / den, 0, 1)``, 0 where ``den == 0`` (a point-like segment)."""
    safe = np.where(den > 0.0, den, 1.0)
    return np.where(den > 0.0, np.clip(num / safe, 0.0, 1.0), 0.0)


# Pairs from which the compiled kernel is used. 0: always, so that a result never depends on
# how many pairs were evaluated together (the two forms may differ in the last bit).
NUMBA_MIN = 0
_KERNEL = None


def _kernel():
    """The compiled per-pair kernel (numba, cached on disk), built on first use."""
    global _KERNEL
    if _KERNEL is None:
        import numba

        @numba.njit(cache=True, nogil=True)
        def closest(a0, a1, b0, b1, out_s, out_t, out_d):  # pragma: no cover - compiled
            inf = np.inf
            for i in range(a0.shape[0]):
                ok = True
                for j in range(3):
                    if not (
                        np.isfinite(a0[i, j])
                        and np.isfinite(a1[i, j])
                        and np.isfinite(b0[i, j])
                        and np.isfinite(b1[i, j])
                    ):
                        ok = False
                if not ok:
                    out_s[i] = np.nan
                    out_t[i] = np.nan
                    out_d[i] = np.nan
                    continue
                da0, da1, da2 = a1[i, 0] - a0[i, 0], a1[i, 1] - a0[i, 1], a1[i, 2] - a0[i, 2]
                db0, db1, db2 = b1[i, 0] - b0[i, 0], b1[i, 1] - b0[i, 1], b1[i, 2] - b0[i, 2]
                r0, r1, r2 = a0[i, 0] - b0[i, 0], a0[i, 1] - b0[i, 1], a0[i, 2] - b0[i, 2]
                A = da0 * da0 + da1 * da1 + da2 * da2
                B = da0 * db0 + da1 * db1 + da2 * db2
                C = db0 * db0 + db1 * db1 + db2 * db2
                D = da0 * r0 + da1 * r1 + da2 * r2
                E = db0 * r0 + db1 * r1 + db2 * r2
                det = A * C - B * B
                best_s, best_t, best_d = 0.0, 0.0, inf
                if det > _CONDITION * A * C:
                    s_in = (B * E - C * D) / det
                    t_in = (A * E - B * D) / det
                    if 0.0 <= s_in <= 1.0 and 0.0 <= t_in <= 1.0:
                        x0 = r0 + s_in * da0 - t_in * db0
                        x1 = r1 + s_in * da1 - t_in * db1
                        x2 = r2 + s_in * da2 - t_in * db2
                        best_s, best_t = s_in, t_in
                        best_d = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
                for c in range(4):
                    if c == 0:
                        sc, tc = 0.0, (min(max(E / C, 0.0), 1.0) if C > 0.0 else 0.0)
                    elif c == 1:
                        sc, tc = 1.0, (min(max((E + B) / C, 0.0), 1.0) if C > 0.0 else 0.0)
                    elif c == 2:
                        sc, tc = (min(max(-D / A, 0.0), 1.0) if A > 0.0 else 0.0), 0.0
                    else:
                        sc, tc = (min(max((B - D) / A, 0.0), 1.0) if A > 0.0 else 0.0), 1.0
                    x0 = r0 + sc * da0 - tc * db0
                    x1 = r1 + sc * da1 - tc * db1
                    x2 = r2 + sc * da2 - tc * db2
                    dc = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
                    if dc < best_d:
                        best_s, best_t, best_d = sc, tc, dc
                out_s[i] = best_s
                out_t[i] = best_t
                out_d[i] = best_d

        _KERNEL = closest
    return _KERNEL


def _compiled(a0, a1, b0, b1) -> SegmentClosest:
    """:func:`segment_closest_points` by the compiled kernel (same candidates, same order)."""
    shape = a0.shape[:-1]
    flat = [np.ascontiguousarray(x.reshape(-1, 3)) for x in (a0, a1, b0, b1)]
    n = flat[0].shape[0]
    s, t, d = np.empty(n), np.empty(n), np.empty(n)
    _kernel()(*flat, s, t, d)
    s, t, d = s.reshape(shape), t.reshape(shape), d.reshape(shape)
    return SegmentClosest(
        s=s, t=t, ca=a0 + s[..., None] * (a1 - a0), cb=b0 + t[..., None] * (b1 - b0), distance=d
    )


def segment_closest_points(
    a0: npt.ArrayLike, a1: npt.ArrayLike, b0: npt.ArrayLike, b1: npt.ArrayLike
) -> SegmentClosest:
    """Closest points of segments ``a0 -> a1`` and ``b0 -> b1`` [m], broadcast over ``(...)``.

    Args:
        a0, a1: end points of segment a [m], shape (..., 3).
        b0, b1: end points of segment b [m], shape (..., 3).

    Returns:
        The parameters, points and distance of the closest pair. Non-finite input gives NaN.
    """
    a0, a1, b0, b1 = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a0, a1, b0, b1)))
    if a0.size // 3 >= NUMBA_MIN:
        return _compiled(a0, a1, b0, b1)
    return _numpy(a0, a1, b0, b1)


def _numpy(a0, a1, b0, b1) -> SegmentClosest:
    """The vectorised numpy form (the reference the compiled kernel is tested against)."""
    da = a1 - a0
    db = b1 - b0
    r = a0 - b0
    A = _dot(da, da)
    B = _dot(da, db)
    C = _dot(db, db)
    D = _dot(da, r)
    E = _dot(db, r)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        det = A * C - B * B
        well_posed = det > _CONDITION * A * C
        safe_det = np.where(well_posed, det, 1.0)
        s_in = (B * E - C * D) / safe_det
        t_in = (A * E - B * D) / safe_det
        inside = well_posed & (s_in >= 0.0) & (s_in <= 1.0) & (t_in >= 0.0) & (t_in <= 1.0)
        zero = np.zeros_like(A)
        one = np.ones_like(A)
        s_cand = np.stack(
            [np.where(inside, s_in, 0.0), zero, one, _ratio(-D, A), _ratio(B - D, A)], axis=-1
        )
        t_cand = np.stack(
            [np.where(inside, t_in, 0.0), _ratio(E, C), _ratio(E + B, C), zero, one], axis=-1
        )
        diff = (
            r[..., None, :]
            + s_cand[..., None] * da[..., None, :]
            - t_cand[..., None] * db[..., None, :]
        )
        dist = np.sqrt(_dot(diff, diff))
        dist[..., 0] = np.where(inside, dist[..., 0], np.inf)
        # argmin over candidates; NaN distances (non-finite input) propagate below
        best = np.argmin(np.where(np.isnan(dist), np.inf, dist), axis=-1)[..., None]
        s = np.take_along_axis(s_cand, best, axis=-1)[..., 0]
        t = np.take_along_axis(t_cand, best, axis=-1)[..., 0]
        distance = np.take_along_axis(dist, best, axis=-1)[..., 0]
    bad = ~np.all(np.isfinite(np.concatenate([a0, a1, b0, b1], axis=-1)), axis=-1)
    s = np.where(bad, np.nan, s)
    t = np.where(bad, np.nan, t)
    distance = np.where(bad, np.nan, distance)
    ca = a0 + s[..., None] * da
    cb = b0 + t[..., None] * db
    return SegmentClosest(s=s, t=t, ca=ca, cb=cb, distance=distance)
