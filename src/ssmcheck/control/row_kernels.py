"""The NMPC's SSM pair rows in one numba pass (compiled once, cached on disk).

:func:`ssm_pair_rows` computes, for every stage, robot capsule and human capsule, what
:func:`ssmcheck.control.ssm_geometry.pair_geometry` and the controller's row coefficients
``n^T J_c`` compute with numpy: the capsule distance by the same five-candidate algorithm as
:mod:`ssmcheck.control.capsule_pairs` (ties keep the earlier candidate, the documented normal
fallback below ``NORMAL_EPS``), the human approach speed at the closest point, eq. (6) as in
:func:`ssmcheck.iso15066.ssm.max_approach_speed`, and ``n^T ((1 - sigma) J_p0 + sigma J_p1)``.
Hand-written because the numpy version is ~15 array passes over a few hundred pairs, each
dominated by call overhead; equal to it to rounding (tested to 1e-12).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ssmcheck.control.ssm_geometry import PairGeometry
from ssmcheck.geometry.capsule_distance import NORMAL_EPS
from ssmcheck.iso15066.ssm import SsmParameters


def ssm_pair_rows(
    robot_p0: np.ndarray,
    robot_p1: np.ndarray,
    robot_radius: np.ndarray,
    J_p0: np.ndarray,
    J_p1: np.ndarray,
    human_p0: np.ndarray,
    human_p1: np.ndarray,
    human_radius: np.ndarray,
    human_v0: np.ndarray,
    human_v1: np.ndarray,
    params: SsmParameters,
    human_margin: float = 0.0,
    v_h_floor: np.ndarray | None = None,
) -> tuple[PairGeometry, np.ndarray]:
    """Pair geometry ``(K, R, S)`` and row coefficients ``n^T J_c`` ``(K, R, S, n)`` [m/rad].

    Args:
        robot_p0, robot_p1: robot capsule axes ``(K, R, 3)`` [m]; robot_radius ``(R,)`` [m].
        J_p0, J_p1: linear Jacobians of the axis endpoints ``(K, R, 3, n)`` [m/rad].
        human_p0, human_p1: human capsule axes ``(K, S, 3)`` [m]; human_radius ``(K, S)``.
        human_v0, human_v1: endpoint velocities ``(K, S, 3)`` [m/s].
        params: the cell's SSM parameters.
        human_margin: added to every human radius [m].
        v_h_floor: ``(K, S)`` lower bound on the human approach speed [m/s], or None.
    """
    K, R = robot_p0.shape[:2]
    S = human_p0.shape[1]
    n = J_p0.shape[-1]
    floor = np.zeros((K, S)) if v_h_floor is None else np.asarray(v_h_floor, float)
    floor = np.broadcast_to(floor, (K, S)).astype(float)
    d = np.empty((K, R, S))
    normal = np.empty((K, R, S, 3))
    sigma = np.empty((K, R, S))
    v_h = np.empty((K, R, S))
    v_max = np.empty((K, R, S))
    coefficients = np.empty((K, R, S, n))
    radius = np.broadcast_to(np.asarray(human_radius, float), (K, S)) + human_margin
    _rows(
        np.ascontiguousarray(robot_p0, float),
        np.ascontiguousarray(robot_p1, float),
        np.ascontiguousarray(robot_radius, float),
        np.ascontiguousarray(J_p0, float),
        np.ascontiguousarray(J_p1, float),
        np.ascontiguousarray(human_p0, float),
        np.ascontiguousarray(human_p1, float),
        np.ascontiguousarray(radius, float),
        np.ascontiguousarray(human_v0, float),
        np.ascontiguousarray(human_v1, float),
        np.ascontiguousarray(floor),
        params.v_h_mode == "constant",
        float(params.v_h_constant),
        float(params.a_max),
        float(params.T_r),
        float(params.static_margin),
        d,
        normal,
        sigma,
        v_h,
        v_max,
        coefficients,
    )
    return PairGeometry(d=d, normal=normal, sigma=sigma, v_h=v_h, v_max=v_max), coefficients


@numba.njit(cache=True, inline="always")
def _ratio01(num, den):
    """``clip(num / den, 0, 1)`` where ``den > 0``, else 0 (as capsule_pairs)."""
    if den > 0.0:
        q = num / den
        return min(max(q, 0.0), 1.0)
    return 0.0


@numba.njit(cache=True)
def _rows(
    rp0,
    rp1,
    rr,
    J0,
    J1,
    hp0,
    hp1,
    hr,
    hv0,
    hv1,
    floor,
    constant_v_h,
    v_h_constant,
    a_max,
    T_r,
    static_margin,
    d,
    normal,
    sigma,
    v_h,
    v_max,
    coefficients,
):  # pragma: no cover - compiled; tested against pair_geometry and numpy coefficients
    """Fill the output arrays (see :func:`ssm_pair_rows`)."""  # fmt: skip
    K, R, _ = rp0.shape
    S = hp0.shape[1]
    n = J0.shape[3]
    sqrt_2a = math.sqrt(2.0 * a_max)
    cand_s = np.empty(5)
    cand_t = np.empty(5)
    for k in range(K):
        for i in range(R):
            a0x, a0y, a0z = rp0[k, i, 0], rp0[k, i, 1], rp0[k, i, 2]
            dax, day, daz = rp1[k, i, 0] - a0x, rp1[k, i, 1] - a0y, rp1[k, i, 2] - a0z
            aa = dax * dax + day * day + daz * daz
            for j in range(S):
                b0x, b0y, b0z = hp0[k, j, 0], hp0[k, j, 1], hp0[k, j, 2]
                b1x, b1y, b1z = hp1[k, j, 0], hp1[k, j, 1], hp1[k, j, 2]
                dbx, dby, dbz = b1x - b0x, b1y - b0y, b1z - b0z
                bb = dbx * dbx + dby * dby + dbz * dbz
                nx = day * dbz - daz * dby
                ny = daz * dbx - dax * dbz
                nz = dax * dby - day * dbx
                wx, wy, wz = b0x - a0x, b0y - a0y, b0z - a0z  # b0 - a0
                cx = wy * dbz - wz * dby
                cy = wz * dbx - wx * dbz
                cz = wx * dby - wy * dbx
                nn = nx * nx + ny * ny + nz * nz
                s_int = _ratio01(cx * nx + cy * ny + cz * nz, nn)
                px = (a0x + s_int * dax) - b0x
                py = (a0y + s_int * day) - b0y
                pz = (a0z + s_int * daz) - b0z
                t_int = _ratio01(px * dbx + py * dby + pz * dbz, bb)
                cand_s[0], cand_t[0] = s_int, t_int
                cand_s[1] = 0.0
                cand_t[1] = _ratio01((a0x - b0x) * dbx + (a0y - b0y) * dby + (a0z - b0z) * dbz, bb)
                cand_s[2] = 1.0
                a1x, a1y, a1z = rp1[k, i, 0], rp1[k, i, 1], rp1[k, i, 2]
                cand_t[2] = _ratio01((a1x - b0x) * dbx + (a1y - b0y) * dby + (a1z - b0z) * dbz, bb)
                cand_s[3] = _ratio01(wx * dax + wy * day + wz * daz, aa)
                cand_t[3] = 0.0
                cand_s[4] = _ratio01((b1x - a0x) * dax + (b1y - a0y) * day + (b1z - a0z) * daz, aa)
                cand_t[4] = 1.0
                best, best_value = 0, np.inf
                for c in range(5):
                    ex = (b0x + cand_t[c] * dbx) - (a0x + cand_s[c] * dax)
                    ey = (b0y + cand_t[c] * dby) - (a0y + cand_s[c] * day)
                    ez = (b0z + cand_t[c] * dbz) - (a0z + cand_s[c] * daz)
                    value = ex * ex + ey * ey + ez * ez
                    if value < best_value:  # strict: ties keep the earlier candidate
                        best, best_value = c, value
                sa, sb = cand_s[best], cand_t[best]
                gx = (b0x + sb * dbx) - (a0x + sa * dax)
                gy = (b0y + sb * dby) - (a0y + sa * day)
                gz = (b0z + sb * dbz) - (a0z + sa * daz)
                centre = math.sqrt(gx * gx + gy * gy + gz * gz)
                dist = max(centre - rr[i] - hr[k, j], 0.0)
                if centre >= NORMAL_EPS:
                    ux, uy, uz = gx / centre, gy / centre, gz / centre
                else:
                    # As the geometry module: directions max-scaled before the cross.
                    ma = max(abs(dax), max(abs(day), abs(daz)))
                    mb = max(abs(dbx), max(abs(dby), abs(dbz)))
                    ma = ma if ma > 0.0 else 1.0
                    mb = mb if mb > 0.0 else 1.0
                    sx, sy, sz = dax / ma, day / ma, daz / ma
                    tx, ty, tz = dbx / mb, dby / mb, dbz / mb
                    mx = sy * tz - sz * ty
                    my = sz * tx - sx * tz
                    mz = sx * ty - sy * tx
                    length = math.sqrt(mx * mx + my * my + mz * mz)
                    if length > 0.0:
                        ux, uy, uz = mx / length, my / length, mz / length
                    else:
                        ux, uy, uz = 1.0, 0.0, 0.0
                # Human point velocity at the closest point; approach speed -n . v, >= floor.
                if constant_v_h:
                    vh = v_h_constant
                else:
                    vx = (1.0 - sb) * hv0[k, j, 0] + sb * hv1[k, j, 0]
                    vy = (1.0 - sb) * hv0[k, j, 1] + sb * hv1[k, j, 1]
                    vz = (1.0 - sb) * hv0[k, j, 2] + sb * hv1[k, j, 2]
                    vh = max(-(ux * vx + uy * vy + uz * vz), 0.0)
                vh = max(vh, floor[k, j])
                # Eq. (6) in max_approach_speed's cancellation-free form.
                b = a_max * T_r + vh
                m = (dist - static_margin) - vh * T_r
                limit = 0.0
                if m > 0.0:
                    s = sqrt_2a * math.sqrt(m)
                    den = math.hypot(b, s) + b
                    limit = s * (s / den) if den > 0.0 else 0.0
                d[k, i, j] = dist
                normal[k, i, j, 0], normal[k, i, j, 1], normal[k, i, j, 2] = ux, uy, uz
                sigma[k, i, j] = sa
                v_h[k, i, j] = vh
                v_max[k, i, j] = limit
                for col in range(n):
                    jx = (1.0 - sa) * J0[k, i, 0, col] + sa * J1[k, i, 0, col]
                    jy = (1.0 - sa) * J0[k, i, 1, col] + sa * J1[k, i, 1, col]
                    jz = (1.0 - sa) * J0[k, i, 2, col] + sa * J1[k, i, 2, col]
                    coefficients[k, i, j, col] = ux * jx + uy * jy + uz * jz
