"""The NMPC's multistage QP with the states eliminated (condensing), solved by DAQP.

The full QP has variables ``z = [x_0, w_0, x_1, w_1, ..., w_{N-1}, x_N]`` and, per stage
``k``, first ``nx`` dynamics rows ``P_k x_k + Q_k w_k - x_{k+1} = b_k`` and then ``ng_k``
constraint rows on ``(x_k, w_k)`` only (the OCP structure HPIPM is given too). With ``x_0``
fixed by its bounds, the dynamics give every state as an affine function of the stacked inputs
``v = [w_0; ...; w_{N-1}]``: ``x_k = c_k + G_k v`` (``G_0 = 0``, ``G_{k+1} = P_k G_k + Q_k
E_k``, ``c_{k+1} = P_k c_k - b_k``). Substituted into the constraint rows and the state bounds,
the QP has only the inputs left (79 variables instead of 143 for the Panda at N = 8), dense but
small. The solver is generic over the constraint rows: whatever rows the controller assembles
for a stage are condensed the same way.

The condensed QP is solved by DAQP (a dual active-set solver, ``daqp`` on PyPI), kept as a
persistent :class:`daqp.Model`: its workspace is set up once per QP size and every later step
only updates the constraint matrix and bounds, so that DAQP starts from the previous step's
working set (a median of one iteration on the elbow case, see NOTES-solvers). The cost must be
on the inputs only (a diagonal Hessian, constant): the states' tiny regularisation that HPIPM's
Riccati recursion needs (``<= 1e-8``) is dropped, any larger state cost is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np

_STATE_REGULARISATION = 1e-8  # largest state Hessian entry treated as regularisation [-]
_EQUALITY, _INEQUALITY = 5, 0  # DAQP constraint senses
# DAQP accepts an inactive constraint violated by up to primal_tol (default 1e-6): the
# controller's stage-0 check rejects a joint speed 1e-9 beyond its limit, so ask for 1e-9.
PRIMAL_TOL = 1e-9  # [units of each row]


@dataclass(frozen=True)
class OcpStructure:
    """Order of the variables and rows of a multistage QP (see the module docstring)."""

    N: int  # number of stages [-]
    nx: int  # states per stage [-]
    nw: int  # inputs per stage [-]
    ng: tuple[int, ...]  # constraint rows of stages 0..N-1 [-]

    @property
    def nz(self) -> int:
        """Number of variables of the full QP."""
        return self.N * (self.nx + self.nw) + self.nx

    @property
    def nrows(self) -> int:
        """Number of rows of the full QP."""
        return self.N * self.nx + sum(self.ng)


@dataclass(frozen=True)
class QpSolution:
    """Outcome of one solve: inputs ``W`` (N, nw) or None, and the solver's report."""

    W: np.ndarray | None
    status: str  # "ok" or "qp_failed: daqp exitflag <flag>"
    iterations: int  # DAQP iterations [-]


class CondensedDaqp:
    """Condense-and-solve for one QP size: the DAQP model persists between solves.

    Args:
        structure: stages and sizes of the full QP.
        rows: row index of every nonzero of ``A`` (any fixed order).
        cols: column index of every nonzero of ``A``.
        h: diagonal of the Hessian of the full QP (nz,).
        g: gradient of the full QP (nz,).
        inf: bound magnitude that stands for infinity in the full QP.
    """

    def __init__(
        self,
        structure: OcpStructure,
        rows: np.ndarray,
        cols: np.ndarray,
        h: np.ndarray,
        g: np.ndarray,
        inf: float,
    ) -> None:
        self.structure = st = structure
        N, nx, nw = st.N, st.nx, st.nw
        if len(st.ng) != N:
            raise ValueError(f"ng must have N = {N} entries, got {len(st.ng)}")
        self.inf = inf
        stride = nx + nw
        self._x_cols = np.arange(N + 1) * stride
        w_cols = (self._x_cols[:N, None] + nx + np.arange(nw)).ravel()
        x_cols = (self._x_cols[:, None] + np.arange(nx)).ravel()
        if np.max(np.abs(h[x_cols])) > _STATE_REGULARISATION or np.any(g[x_cols] != 0.0):
            raise ValueError("the condensed QP needs a cost on the inputs only")
        self._w_cols = w_cols
        self.h_w, self.g_w = h[w_cols].copy(), g[w_cols].copy()
        # Where each nonzero of A sits: dense index maps into [a, 0] (index nnz = a zero).
        nnz = len(rows)
        position = np.full((st.nrows, st.nz), nnz, dtype=np.intp)
        position[rows, cols] = np.arange(nnz)
        used = np.zeros((st.nrows, st.nz), dtype=bool)
        gap0 = np.concatenate([[0], np.cumsum([nx + ng for ng in st.ng])])[:N]
        stage_cols = self._x_cols[:N, None] + np.arange(stride)  # (N, nx+nw)
        gap_rows = gap0[:, None] + np.arange(nx)  # (N, nx)
        self._i_dyn = position[gap_rows[:, :, None], stage_cols[:, None, :]]  # (N, nx, nx+nw)
        next_cols = self._x_cols[1:, None] + np.arange(nx)
        self._i_next = position[gap_rows[:, :, None], next_cols[:, None, :]]  # (N, nx, nx)
        self._gap_rows = gap_rows
        con_rows = [gap0[k] + nx + np.arange(st.ng[k]) for k in range(N)]
        self._con_rows = con_rows
        self._i_con = [position[r[:, None], stage_cols[k][None, :]] for k, r in enumerate(con_rows)]
        for k in range(N):
            used[gap_rows[k][:, None], stage_cols[k][None, :]] = True
            used[gap_rows[k][:, None], next_cols[k][None, :]] = True
            used[con_rows[k][:, None], stage_cols[k][None, :]] = True
        if np.any(~used[rows, cols]):
            raise ValueError("A has nonzeros outside the OCP structure")
        self._model: daqp.Model | None = None
        self._layout_key: tuple | None = None
        self._G = np.zeros((N + 1, nx, N * nw))  # state sensitivities dx_k/dv
        self._c = np.zeros((N + 1, nx))  # state offsets

    def solve(
        self,
        a: np.ndarray,
        lba: np.ndarray,
        uba: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
    ) -> QpSolution:
        """Solve the full QP given by the nonzeros ``a`` and its bounds (``x_0`` fixed)."""
        st = self.structure
        N, nx, nw = st.N, st.nx, st.nw
        a_ext = np.append(a, 0.0)
        if not np.all(a_ext[self._i_next] == -np.eye(nx)):
            raise ValueError("the dynamics rows must be P x_k + Q w_k - x_{k+1} = b")
        x0 = lbx[:nx]
        if not np.array_equal(x0, ubx[:nx]):
            raise ValueError("the initial state x_0 must be fixed by its bounds")
        dyn = a_ext[self._i_dyn]  # (N, nx, nx + nw)
        P, Q = dyn[:, :, :nx], dyn[:, :, nx:]
        b = lba[self._gap_rows]  # (N, nx)
        G, c = self._G, self._c
        c[0] = x0
        for k in range(N):
            G[k + 1] = P[k] @ G[k]
            G[k + 1, :, k * nw : (k + 1) * nw] += Q[k]
            c[k + 1] = P[k] @ c[k] - b[k]
        # Constraint rows of every stage, then the state bounds of stages 1..N.
        blocks, lower, upper = [], [], []
        for k in range(N):
            con = a_ext[self._i_con[k]]  # (ng_k, nx + nw)
            C, D = con[:, :nx], con[:, nx:]
            block = C @ G[k]
            block[:, k * nw : (k + 1) * nw] += D
            offset = C @ c[k]
            blocks.append(block)
            lower.append(self._shift(lba[self._con_rows[k]], offset, -1))
            upper.append(self._shift(uba[self._con_rows[k]], offset, +1))
        x_lo = lbx[self._x_cols[1:, None] + np.arange(nx)]
        x_hi = ubx[self._x_cols[1:, None] + np.arange(nx)]
        bounded = (x_lo > -self.inf) | (x_hi < self.inf)  # (N, nx)
        blocks.append(G[1:][bounded])
        lower.append(self._shift(x_lo[bounded], c[1:][bounded], -1))
        upper.append(self._shift(x_hi[bounded], c[1:][bounded], +1))
        A_all = np.concatenate(blocks)
        lo_all, hi_all = np.concatenate(lower), np.concatenate(upper)
        # Inputs fixed by their bounds leave the problem; their columns move to the bounds.
        w_lo, w_hi = lbx[self._w_cols], ubx[self._w_cols]
        fixed = w_lo == w_hi
        free = ~fixed
        if np.any(fixed):
            moved = A_all[:, fixed] @ w_lo[fixed]
            lo_all, hi_all = lo_all - moved, hi_all - moved
        A_free = np.ascontiguousarray(A_all[:, free])
        blower = np.concatenate([self._inf_map(w_lo[free], -1), lo_all])
        bupper = np.concatenate([self._inf_map(w_hi[free], +1), hi_all])
        sense = np.where(blower == bupper, _EQUALITY, _INEQUALITY).astype(np.int32)
        key = (bounded.tobytes(), fixed.tobytes(), sense.tobytes())
        if self._model is None or key != self._layout_key:
            self._model = daqp.Model()
            self._model.settings = {"primal_tol": PRIMAL_TOL}
            self._model.setup(
                np.diag(self.h_w[free]),
                self.g_w[free],
                A_free,
                bupper,
                blower,
                sense,
            )
            self._layout_key = key
        else:
            self._model.update(A=A_free, bupper=bupper, blower=blower)
        y, _, exitflag, info = self._model.solve()
        iterations = int(info.get("iterations", 0))
        if exitflag != 1:
            # A failed solve leaves no working set worth starting from.
            self._model = None
            return QpSolution(None, f"qp_failed: daqp exitflag {exitflag}", iterations)
        v = np.where(fixed, w_lo, 0.0)
        v[free] = y
        return QpSolution(v.reshape(N, nw), "ok", iterations)

    def _shift(self, bound: np.ndarray, offset: np.ndarray, side: int) -> np.ndarray:
        """``bound - offset``, infinite bounds (beyond ``inf``) mapped to ``side * inf``."""
        infinite = bound <= -self.inf if side < 0 else bound >= self.inf
        return np.where(infinite, side * np.inf, bound - offset)

    def _inf_map(self, bound: np.ndarray, side: int) -> np.ndarray:
        return self._shift(bound, np.zeros_like(bound), side)


def condensed_solver(
    structure: OcpStructure, sparsity, h: np.ndarray, g: np.ndarray, inf: float
) -> CondensedDaqp:
    """A :class:`CondensedDaqp` for a QP whose ``A`` has the CasADi ``sparsity`` (CSC)."""
    rows = np.asarray(sparsity.row(), dtype=np.intp)
    cols = np.repeat(np.arange(sparsity.size2()), np.diff(np.asarray(sparsity.colind())))
    return CondensedDaqp(structure, rows, cols, np.asarray(h, float), np.asarray(g, float), inf)
