"""Velocities of tracked points by local linear regression over a short time window.

The velocity at a frame is the slope of the least-squares line through the tracked samples
of the same point whose time stamps lie in a window around (or, causally, before) it:

    v = sum (t_i - t_m)(p_i - p_m) / sum (t_i - t_m)^2,   t_m, p_m the window means.

It is exact for motion at constant velocity whatever the sampling, and for uniform sampling
in a symmetric window it equals the Savitzky-Golay first derivative of order 1 or 2 (exact
also for constant acceleration). With 5 frames at 100 Hz the variance of the estimate under
white position noise is 5 times lower than with a central difference. Irregular time stamps
(frame jitter) and untracked frames inside the window are handled by using the actual times of
the tracked samples only.
"""

from __future__ import annotations

import numpy as np

from ssmcheck.human.gaps import TIME_EPS, last_tracked, next_tracked

VELOCITY_WINDOW = 0.05  # [s] total width of the regression window (5 frames at 100 Hz)


def local_slope(
    t: np.ndarray,
    values: np.ndarray,
    tracked: np.ndarray,
    center: np.ndarray,
    back: float,
    ahead: float,
) -> np.ndarray:
    """Least-squares slope over the tracked samples in ``[t_c - back, t_c + ahead]``.

    Args:
        t: (K,) strictly increasing frame times [s].
        values: (K, S, D) samples (NaN allowed where untracked).
        tracked: (K, S) True where a segment's sample is valid.
        center: (Q, S) frame index of the window centre, per query and segment.
        back: window extent before the centre [s], >= 0.
        ahead: window extent after the centre [s], >= 0.

    Returns:
        (Q, S, D) slopes [unit of values / s]; NaN where fewer than two samples are usable.
    """
    q, s = center.shape
    d = values.shape[2]
    if q == 0 or s == 0:
        return np.zeros((q, s, d))
    tc = t[center]
    lo = np.searchsorted(t, tc - back - TIME_EPS, side="left")
    hi = np.searchsorted(t, tc + ahead + TIME_EPS, side="right")  # exclusive
    seg = np.arange(s)[None, :]
    n = np.zeros((q, s))
    st = np.zeros((q, s))
    stt = np.zeros((q, s))
    sp = np.zeros((q, s, d))
    stp = np.zeros((q, s, d))
    for off in range(int((lo - center).min()), int((hi - center).max())):
        idx = center + off
        inside = (idx >= lo) & (idx < hi)
        idx_c = np.clip(idx, 0, len(t) - 1)
        ok = inside & tracked[idx_c, seg]
        dt = np.where(ok, t[idx_c] - tc, 0.0)
        p = np.where(ok[..., None], values[idx_c, seg], 0.0)
        n += ok
        st += dt
        stt += dt * dt
        sp += p
        stp += dt[..., None] * p
    den = n * stt - st * st
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = (n[..., None] * stp - st[..., None] * sp) / den[..., None]
    slope[(n < 2) | (den <= 0)] = np.nan
    return slope


def frame_velocities(
    t: np.ndarray, values: np.ndarray, tracked: np.ndarray, window: float = VELOCITY_WINDOW
) -> np.ndarray:
    """Velocity at every frame, from a centred window (offline use).

    Where the window holds no other tracked sample, the nearest tracked samples on either
    side are used (a central difference across the gap, or a one-sided difference at the
    ends); a point tracked in a single frame has no velocity (NaN).

    Args:
        t: (K,) frame times [s].
        values: (K, S, D) positions [m], NaN where untracked.
        tracked: (K, S) tracked mask.
        window: total width of the regression window [s].

    Returns:
        (K, S, D) velocities [m/s]; NaN where untracked or not estimable.
    """
    k, s = tracked.shape
    center = np.broadcast_to(np.arange(k)[:, None], (k, s))
    vel = local_slope(t, values, tracked, center, window / 2, window / 2)
    todo = tracked & np.isnan(vel).any(axis=2)
    if todo.any():
        prev = np.vstack([np.full((1, s), -1), last_tracked(tracked)[:-1]])
        nxt = np.vstack([next_tracked(tracked)[1:], np.full((1, s), k)])
        for f, g in zip(*np.nonzero(todo), strict=True):
            a = prev[f, g] if prev[f, g] >= 0 else f
            b = nxt[f, g] if nxt[f, g] < k else f
            if a != b:
                vel[f, g] = (values[b, g] - values[a, g]) / (t[b] - t[a])
    vel[~tracked] = np.nan
    return vel


def backward_velocities(
    t: np.ndarray, values: np.ndarray, tracked: np.ndarray, window: float = VELOCITY_WINDOW
) -> np.ndarray:
    """Causal velocity at every frame, from samples at or before it only (the controller).

    Uses the tracked samples in ``[t_f - window, t_f]``; if there is only the frame itself, the
    backward difference to the previous tracked sample (however old). The value at frame f
    depends on frames 0..f alone, so computing all frames at once looks into no future.

    Args:
        t: (K,) frame times [s].
        values: (K, S, D) positions [m], NaN where untracked.
        tracked: (K, S) tracked mask.
        window: width of the backward window [s].

    Returns:
        (K, S, D) velocities [m/s]; NaN where untracked or no earlier tracked sample exists.
    """
    k, s = tracked.shape
    center = np.broadcast_to(np.arange(k)[:, None], (k, s))
    vel = local_slope(t, values, tracked, center, window, 0.0)
    todo = tracked & np.isnan(vel).any(axis=2)
    if todo.any():
        prev = np.vstack([np.full((1, s), -1), last_tracked(tracked)[:-1]])
        for f, g in zip(*np.nonzero(todo), strict=True):
            if prev[f, g] >= 0:
                a = prev[f, g]
                vel[f, g] = (values[f, g] - values[a, g]) / (t[f] - t[a])
    vel[~tracked] = np.nan
    return vel
