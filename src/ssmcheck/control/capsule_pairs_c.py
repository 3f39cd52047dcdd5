"""The controller's capsule distances as a small C kernel (opt-in, ``MpcSettings.compiled``).

:func:`ssmcheck.control.capsule_pairs.pairwise_distances` spends its time in numpy's per-call
overhead (some eighty small array operations for a few hundred pairs). This module is the
same computation, operation for operation, in C: every product, sum, division, square root,
comparison and tie rule in the order of the numpy code, compiled by gcc at ``-O1`` with
``-ffp-contract=off`` (no fused multiply-add, no fast-math), so its results equal the numpy
version's, and hence the geometry module's, bit for bit (tested). The library is built once
and cached like the compiled linearisation (:mod:`ssmcheck.control.codegen`); without gcc,
:func:`compiled_pairwise_distances` warns and returns None and the caller keeps numpy.

Only the controller's layout is handled: robot capsules ``(N, R, 3)``, radii ``(R,)``, human
capsules ``(N, S, 3)``, radii ``(N, S)`` (or ``(S,)``); anything else goes to numpy.
"""

from __future__ import annotations

import ctypes
import subprocess
import warnings

import numpy as np

from ssmcheck.control import codegen
from ssmcheck.control.capsule_pairs import pairwise_distances
from ssmcheck.geometry.capsule_distance import NORMAL_EPS

_NAME = "ssmcheck_capsule_pairs"

_SOURCE = r"""
#include <math.h>

/* np.where(den > 0, num / den, 0) then np.maximum(., 0) and np.minimum(., 1). */
static double ratio01(double num, double den) {
    double q = den > 0.0 ? num / den : 0.0;
    q = (q >= 0.0 || q != q) ? q : 0.0;
    q = (q <= 1.0 || q != q) ? q : 1.0;
    return q;
}

static double dot3(const double *u, const double *v) {
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

static void cross3(const double *u, const double *v, double *out) {
    out[0] = u[1] * v[2] - u[2] * v[1];
    out[1] = u[2] * v[0] - u[0] * v[2];
    out[2] = u[0] * v[1] - u[1] * v[0];
}

void ssmcheck_capsule_pairs(
    long N, long R, long S,
    const double *rp0, const double *rp1, const double *rr,
    const double *hp0, const double *hp1, const double *hr, double normal_eps,
    double *distance, double *normal, double *sa_out, double *sb_out)
{
    for (long k = 0; k < N; ++k) {
        for (long i = 0; i < R; ++i) {
            const double *a0 = rp0 + 3 * (k * R + i), *a1 = rp1 + 3 * (k * R + i);
            double da[3] = {a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]};
            double aa = dot3(da, da);
            int a_finite = isfinite(a0[0]) && isfinite(a0[1]) && isfinite(a0[2])
                && isfinite(a1[0]) && isfinite(a1[1]) && isfinite(a1[2]);
            for (long j = 0; j < S; ++j) {
                const double *b0 = hp0 + 3 * (k * S + j), *b1 = hp1 + 3 * (k * S + j);
                double db[3] = {b1[0] - b0[0], b1[1] - b0[1], b1[2] - b0[2]};
                double bb = dot3(db, db);
                double n[3], w[3], cw[3], tmp[3];
                cross3(da, db, n);
                for (int c = 0; c < 3; ++c) w[c] = b0[c] - a0[c];
                cross3(w, db, cw);
                double s_c[5], t_c[5];
                s_c[0] = ratio01(dot3(cw, n), dot3(n, n));
                for (int c = 0; c < 3; ++c) tmp[c] = (a0[c] + s_c[0] * da[c]) - b0[c];
                t_c[0] = ratio01(dot3(tmp, db), bb);
                s_c[1] = 0.0;
                for (int c = 0; c < 3; ++c) tmp[c] = a0[c] - b0[c];
                t_c[1] = ratio01(dot3(tmp, db), bb);
                s_c[2] = 1.0;
                for (int c = 0; c < 3; ++c) tmp[c] = a1[c] - b0[c];
                t_c[2] = ratio01(dot3(tmp, db), bb);
                s_c[3] = ratio01(dot3(w, da), aa);
                t_c[3] = 0.0;
                for (int c = 0; c < 3; ++c) tmp[c] = b1[c] - a0[c];
                s_c[4] = ratio01(dot3(tmp, da), aa);
                t_c[4] = 1.0;
                int best = 0;  /* first minimum: ties keep the earlier candidate */
                double best_f = 0.0;
                for (int m = 0; m < 5; ++m) {
                    for (int c = 0; c < 3; ++c)
                        tmp[c] = (b0[c] + t_c[m] * db[c]) - (a0[c] + s_c[m] * da[c]);
                    double f = dot3(tmp, tmp);
                    if (m == 0 || f < best_f) {
                        best = m;
                        best_f = f;
                    }
                }
                double sa = s_c[best], sb = t_c[best];
                int finite = a_finite && isfinite(b0[0]) && isfinite(b0[1]) && isfinite(b0[2])
                    && isfinite(b1[0]) && isfinite(b1[1]) && isfinite(b1[2]);
                if (!finite) { sa = NAN; sb = NAN; }
                double gap[3];
                for (int c = 0; c < 3; ++c) gap[c] = (b0[c] + sb * db[c]) - (a0[c] + sa * da[c]);
                double centre = sqrt(dot3(gap, gap));
                long p = (k * R + i) * S + j;
                double d = centre - rr[i] - hr[k * S + j];
                distance[p] = (d >= 0.0 || d != d) ? d : 0.0;
                sa_out[p] = sa;
                sb_out[p] = sb;
                double *out = normal + 3 * p;
                if (centre >= normal_eps) {
                    for (int c = 0; c < 3; ++c) out[c] = gap[c] / centre;
                } else if (centre != centre) {
                    for (int c = 0; c < 3; ++c) out[c] = NAN;
                } else {
                    double sa3[3], sb3[3], m[3];
                    double ma = fmax(fabs(da[0]), fmax(fabs(da[1]), fabs(da[2])));
                    double mb = fmax(fabs(db[0]), fmax(fabs(db[1]), fabs(db[2])));
                    for (int c = 0; c < 3; ++c) {
                        sa3[c] = da[c] / (ma > 0.0 ? ma : 1.0);
                        sb3[c] = db[c] / (mb > 0.0 ? mb : 1.0);
                    }
                    cross3(sa3, sb3, m);
                    double len = sqrt(dot3(m, m));
                    if (len > 0.0) {
                        for (int c = 0; c < 3; ++c) out[c] = m[c] / len;
                    } else {
                        out[0] = 1.0; out[1] = 0.0; out[2] = 0.0;
                    }
                }
            }
        }
    }
}
"""


class CompiledPairs:
    """:func:`pairwise_distances` evaluated by the C kernel (same results, bit for bit)."""

    def __init__(self, library: ctypes.CDLL) -> None:
        self._kernel = library.ssmcheck_capsule_pairs
        self._kernel.restype = None
        self._kernel.argtypes = [ctypes.c_long] * 3 + [ctypes.c_void_p] * 6 + [ctypes.c_double]
        self._kernel.argtypes += [ctypes.c_void_p] * 4

    def __call__(
        self,
        robot_p0: np.ndarray,
        robot_p1: np.ndarray,
        robot_r: np.ndarray,
        human_p0: np.ndarray,
        human_p1: np.ndarray,
        human_r: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Same arguments and results as :func:`pairwise_distances`."""
        if robot_p0.ndim != 3 or human_p0.ndim != 3 or robot_r.ndim != 1:
            return pairwise_distances(robot_p0, robot_p1, robot_r, human_p0, human_p1, human_r)
        N, R, _ = robot_p0.shape
        S = human_p0.shape[1]
        if human_p0.shape[0] != N or robot_p1.shape != robot_p0.shape:
            return pairwise_distances(robot_p0, robot_p1, robot_r, human_p0, human_p1, human_r)
        arrays = [
            np.ascontiguousarray(x, dtype=float)
            for x in (robot_p0, robot_p1, robot_r, human_p0, human_p1)
        ]
        arrays.append(np.ascontiguousarray(np.broadcast_to(human_r, (N, S)), dtype=float))
        distance = np.empty((N, R, S))
        normal = np.empty((N, R, S, 3))
        sa = np.empty((N, R, S))
        sb = np.empty((N, R, S))
        self._kernel(
            N,
            R,
            S,
            *(a.ctypes.data for a in arrays),
            NORMAL_EPS,
            distance.ctypes.data,
            normal.ctypes.data,
            sa.ctypes.data,
            sb.ctypes.data,
        )
        return distance, normal, sa, sb


def compiled_pairwise_distances() -> CompiledPairs | None:
    """The compiled kernel (built once, then loaded from the cache), or None after a warning."""
    try:
        path = codegen.shared_library(_NAME, _SOURCE)
        return CompiledPairs(ctypes.CDLL(str(path)))
    except (OSError, RuntimeError, subprocess.SubprocessError) as error:
        warnings.warn(
            f"compiling the capsule-distance kernel with {codegen.COMPILER} failed ({error}); "
            "using numpy instead",
            RuntimeWarning,
            stacklevel=2,
        )
        return None
