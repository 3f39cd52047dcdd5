"""The period bound's margins and certified scale (:mod:`.period_bound`) in numba.

Same formulas as :meth:`PeriodBound.margins` and :meth:`PeriodBound.largest_scale` (symbols of
``docs/robust-planner.md``), evaluated pair by pair in compiled code: the bisection of
``largest_scale`` evaluates the margins 30 times per step, ~0.3 ms each as numpy array passes
over a few hundred pairs; compiled, the whole bisection costs microseconds. Cached on disk
(``cache=True``). Equal to the numpy version to rounding (tested).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, inline="always")
def _cone_max(vx, vy, vz, ax, ay, az, cos_t, sin_t):
    """``max n . v`` over unit ``n`` within angle ``theta`` of the unit ``axis``."""
    along = vx * ax + vy * ay + vz * az
    norm = math.sqrt(vx * vx + vy * vy + vz * vz)
    across = math.sqrt(max(norm * norm - along * along, 0.0))
    if along >= cos_t * norm:
        return norm
    return cos_t * along + sin_t * across


@numba.njit(cache=True, inline="always")
def _v_max(d, v_h, a_max, T_r, static_margin):
    """Eq. (6) as :func:`ssmcheck.iso15066.ssm.max_approach_speed` computes it [m/s]."""
    vh = max(v_h, 0.0)
    m = (d - static_margin) - vh * T_r
    if not m > 0.0:
        return np.nan if math.isnan(m) else 0.0
    b = a_max * T_r + vh
    s = math.sqrt(2.0 * a_max) * math.sqrt(m)
    if math.isinf(s):
        return np.inf
    den = math.hypot(b, s) + b
    return s * (s / den) if den > 0.0 else 0.0


@numba.njit(cache=True)
def period_margins(
    u,
    J0,
    J1,
    moves,
    arm,
    dt,
    rho_h,
    D,
    radii,
    normal,
    v_human,
    v_age,
    v_h_kind,
    v_h_constant,
    v_h_max,
    a_h_max,
    a_max,
    T_r,
    static_margin,
    out,
):  # pragma: no cover - compiled; tested against PeriodBound.margins
    """Write the (R, S) margins ``v_max bound - v_rh bound`` [m/s] of command ``u`` to ``out``.

    ``v_h_kind``: 0 ``v_h_max`` (no ``a_h_max``), 1 with ``a_h_max``, 2 constant ``v_h``.
    """
    _margins(u, J0, J1, moves, arm, dt, rho_h, D, radii, normal, v_human, v_age, v_h_kind,
             v_h_constant, v_h_max, a_h_max, a_max, T_r, static_margin, out, False)  # fmt: skip


@numba.njit(cache=True)
def _margins(
    u,
    J0,
    J1,
    moves,
    arm,
    dt,
    rho_h,
    D,
    radii,
    normal,
    v_human,
    v_age,
    v_h_kind,
    v_h_constant,
    v_h_max,
    a_h_max,
    a_max,
    T_r,
    static_margin,
    out,
    stop,
):  # pragma: no cover - compiled
    """Margins into ``out``; with ``stop``, False at the first negative margin."""
    R, S = D.shape
    n = u.shape[0]
    for i in range(R):
        v0x = v0y = v0z = v1x = v1y = v1z = U = 0.0
        for col in range(n):
            uc = u[col]
            if moves[i, col]:
                U += abs(uc)
            v0x += J0[i, 0, col] * uc
            v0y += J0[i, 1, col] * uc
            v0z += J0[i, 2, col] * uc
            v1x += J1[i, 0, col] * uc
            v1y += J1[i, 1, col] * uc
            v1z += J1[i, 2, col] * uc
        A = 2.0 * U * U * arm[i] * math.exp(U * dt)
        w = max(
            math.sqrt(v0x * v0x + v0y * v0y + v0z * v0z),
            math.sqrt(v1x * v1x + v1y * v1y + v1z * v1z),
        )
        delta = dt * w + 0.5 * A * dt * dt
        eps = rho_h + delta
        for j in range(S):
            Dij = D[i, j]
            c = 1.0 - eps / max(Dij, 1e-300) if Dij > eps else -1.0
            s = math.sqrt(max(1.0 - c * c, 0.0))
            d_lo = max(Dij - radii[i, j] - eps, 0.0)
            nx, ny, nz = normal[i, j, 0], normal[i, j, 1], normal[i, j, 2]
            if v_h_kind == 2:
                v_h = v_h_constant if math.isfinite(v_age[j]) else max(v_h_constant, v_h_max)
            elif v_h_kind == 0:
                v_h = v_h_max
            else:
                towards = max(
                    _cone_max(-v_human[0, j, 0], -v_human[0, j, 1], -v_human[0, j, 2],
                              nx, ny, nz, c, s),
                    _cone_max(-v_human[1, j, 0], -v_human[1, j, 1], -v_human[1, j, 2],
                              nx, ny, nz, c, s),
                )  # fmt: skip
                grown = max(towards, 0.0) + a_h_max * v_age[j]
                v_h = min(grown, v_h_max) if math.isfinite(grown) else v_h_max
            limit = _v_max(d_lo, v_h, a_max, T_r, static_margin)
            approach = max(
                _cone_max(v0x, v0y, v0z, nx, ny, nz, c, s),
                _cone_max(v1x, v1y, v1z, nx, ny, nz, c, s),
            )
            margin = limit - (approach + A * dt)
            out[i, j] = margin
            if stop and not margin >= 0.0:
                return False
    return True


@numba.njit(cache=True)
def largest_scale(
    u,
    J0,
    J1,
    moves,
    arm,
    dt,
    rho_h,
    D,
    radii,
    normal,
    v_human,
    v_age,
    v_h_kind,
    v_h_constant,
    v_h_max,
    a_h_max,
    a_max,
    T_r,
    static_margin,
    bisections,
):  # pragma: no cover - compiled; tested against PeriodBound.largest_scale
    """Largest ``lambda`` in [0, 1] (``bisections`` halvings), ``lambda u`` certified."""
    out = np.empty(D.shape)
    if D.size == 0 or _margins(u, J0, J1, moves, arm, dt, rho_h, D, radii, normal, v_human,
                               v_age, v_h_kind, v_h_constant, v_h_max, a_h_max, a_max, T_r,
                               static_margin, out, True):  # fmt: skip
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        if _margins(mid * u, J0, J1, moves, arm, dt, rho_h, D, radii, normal, v_human, v_age,
                    v_h_kind, v_h_constant, v_h_max, a_h_max, a_max, T_r, static_margin, out,
                    True):  # fmt: skip
            lo = mid
        else:
            hi = mid
    return lo


@numba.njit(cache=True)
def certified(
    u,
    J0,
    J1,
    moves,
    arm,
    dt,
    rho_h,
    D,
    radii,
    normal,
    v_human,
    v_age,
    v_h_kind,
    v_h_constant,
    v_h_max,
    a_h_max,
    a_max,
    T_r,
    static_margin,
):  # pragma: no cover - compiled; tested against PeriodBound.certified
    """True when every margin of ``u`` is >= 0 (stops at the first that is not)."""
    out = np.empty(D.shape)
    return _margins(u, J0, J1, moves, arm, dt, rho_h, D, radii, normal, v_human, v_age,
                    v_h_kind, v_h_constant, v_h_max, a_h_max, a_max, T_r, static_margin, out,
                    True)  # fmt: skip
