"""The condensing of :mod:`.qp_condensed` as one numba kernel (compiled once, cached on disk).

Written by hand rather than with numpy because the work is many small blocks (a few rows of
a few stages each): as numpy calls, Python's per-call overhead dominates (~0.3 ms per step at
N = 8); one compiled pass over the blocks writes the condensed matrix and bounds straight into
the arrays handed to DAQP. ``cache=True`` keeps the machine code in numba's on-disk cache
(``__pycache__`` next to this file, or ``NUMBA_CACHE_DIR``), so that only the first process
ever compiles it.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def condense(
    a_ext,
    lba,
    uba,
    lbx,
    ubx,
    i_dyn,
    gap_rows,
    con_index,
    con_rows,
    con_stage,
    state_stage,
    state_component,
    x_cols,
    w_cols,
    position,
    inf,
    G,
    c,
    A_out,
    lower,
    upper,
):  # pragma: no cover - compiled; tested through CondensedDaqp against KKT, IPOPT and HPIPM
    """Condense the full QP into ``A_out`` (rows, nv) and ``lower``/``upper`` (nv + rows).

    Args:
        a_ext: nonzeros of A followed by one zero (index nnz stands for a structural zero).
        lba, uba: row bounds of the full QP; lbx, ubx: its variable bounds.
        i_dyn: (N, nx, nx + nw) index of each dynamics block ``[P_k Q_k]`` entry in ``a_ext``.
        gap_rows: (N, nx) rows of the dynamics.
        con_index: (rows, nx + nw) index of each constraint row's ``[C D]`` entries.
        con_rows, con_stage: full-QP row and stage of each constraint row.
        state_stage, state_component: bounded state components (stage 1..N, index).
        x_cols: (N + 1,) first column of each state; w_cols: (N nw,) input columns.
        position: (N nw,) column of each stacked input in ``A_out``, -1 when fixed by its
            bounds (its value then moves to the row bounds).
        inf: bound magnitude that stands for infinity.
        G, c: workspaces (N + 1, nx, N nw), (N + 1, nx).
        A_out, lower, upper: outputs; ``lower[:nv]``/``upper[:nv]`` are the input bounds.
            Entries of ``A_out`` right of a row's stage are never written (zero from the
            allocation: a stage-k row does not depend on later inputs).
    """
    N, nx, _ = i_dyn.shape
    nw = w_cols.shape[0] // N
    nv = A_out.shape[1]
    n_con = con_rows.shape[0]
    # States: x_k = c_k + G_k v (G_k zero right of the inputs of stages < k).
    for i in range(nx):
        c[0, i] = lbx[x_cols[0] + i]
    coefficient = np.empty(nx)
    for k in range(N):
        width = k * nw
        for i in range(nx):
            acc_c = -lba[gap_rows[k, i]]
            for e in range(nx):
                coefficient[e] = a_ext[i_dyn[k, i, e]]
                acc_c += coefficient[e] * c[k, e]
            c[k + 1, i] = acc_c
            for j in range(width):
                G[k + 1, i, j] = 0.0
            for e in range(nx):
                p = coefficient[e]
                if p != 0.0:
                    for j in range(width):
                        G[k + 1, i, j] += p * G[k, e, j]
            for j in range(nw):
                G[k + 1, i, width + j] = a_ext[i_dyn[k, i, nx + j]]
    # Input bounds.
    for j in range(N * nw):
        col = position[j]
        if col >= 0:
            lower[col] = -np.inf if lbx[w_cols[j]] <= -inf else lbx[w_cols[j]]
            upper[col] = np.inf if ubx[w_cols[j]] >= inf else ubx[w_cols[j]]
    # Constraint rows: C x_k + D w_k = (C G_k + D E_k) v + C c_k.
    for r in range(n_con):
        k = con_stage[r]
        width = k * nw
        moved = 0.0  # C c_k plus the fixed inputs' part
        for j in range(width + nw):
            if position[j] >= 0:
                A_out[r, position[j]] = 0.0
        for e in range(nx):
            p = a_ext[con_index[r, e]]
            if p != 0.0:
                moved += p * c[k, e]
                for j in range(width):
                    value = p * G[k, e, j]
                    if position[j] >= 0:
                        A_out[r, position[j]] += value
                    else:
                        moved += value * lbx[w_cols[j]]
        for j in range(nw):
            value = a_ext[con_index[r, nx + j]]
            col = position[width + j]
            if col >= 0:
                A_out[r, col] += value
            else:
                moved += value * lbx[w_cols[width + j]]
        lo, hi = lba[con_rows[r]], uba[con_rows[r]]
        lower[nv + r] = -np.inf if lo <= -inf else lo - moved
        upper[nv + r] = np.inf if hi >= inf else hi - moved
    # State bounds of stages 1..N: G_k[i] v in [lbx - c_k[i], ubx - c_k[i]].
    for b in range(state_stage.shape[0]):
        k, i = state_stage[b], state_component[b]
        r = n_con + b
        moved = c[k, i]
        for j in range(k * nw):
            if position[j] >= 0:
                A_out[r, position[j]] = G[k, i, j]
            else:
                moved += G[k, i, j] * lbx[w_cols[j]]
        col = x_cols[k] + i
        lower[nv + r] = -np.inf if lbx[col] <= -inf else lbx[col] - moved
        upper[nv + r] = np.inf if ubx[col] >= inf else ubx[col] - moved
