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

from ssmcheck.control.condense_kernel import condense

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
        self._con_index = np.concatenate(self._i_con) if N else np.zeros((0, stride), np.intp)
        self._con_row_ids = np.concatenate(con_rows).astype(np.intp)
        self._con_stage = np.repeat(np.arange(N), st.ng).astype(np.intp)
        self._minus_eye = np.broadcast_to(-np.eye(nx), (N, nx, nx)).copy()
        self._model: daqp.Model | None = None
        self._equal = np.zeros(0, dtype=bool)  # equality rows of the model's setup
        self._a_ext = np.zeros(len(rows) + 1)  # the nonzeros of A, then one zero
        self._state_cols = self._x_cols[1:, None] + np.arange(nx)
        self._buffers: _Buffers | None = None
        self._bounded = self._fixed = np.zeros(0, dtype=bool)
        self._G = np.zeros((N + 1, nx, N * nw))  # workspace: state sensitivities dx_k/dv
        self._c = np.zeros((N + 1, nx))  # workspace: state offsets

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
        a_ext = self._a_ext
        a_ext[:-1] = a
        if not np.array_equal(a_ext[self._i_next], self._minus_eye):
            raise ValueError("the dynamics rows must be P x_k + Q w_k - x_{k+1} = b")
        if not np.array_equal(lbx[:nx], ubx[:nx]):
            raise ValueError("the initial state x_0 must be fixed by its bounds")
        state_cols = self._state_cols
        bounded = (lbx[state_cols] > -self.inf) | (ubx[state_cols] < self.inf)  # (N, nx)
        fixed = lbx[self._w_cols] == ubx[self._w_cols]
        if self._buffers is None or not (
            np.array_equal(bounded, self._bounded) and np.array_equal(fixed, self._fixed)
        ):
            self._allocate(bounded, fixed)
        b = self._buffers
        condense(
            a_ext, lba, uba, lbx, ubx, self._i_dyn, self._gap_rows, self._con_index,
            self._con_row_ids, self._con_stage, b.state_stage, b.state_component,
            self._x_cols, self._w_cols, b.position, self.inf, self._G, self._c,
            b.A, b.lower, b.upper,
        )  # fmt: skip
        equal = b.lower == b.upper
        if self._model is None or not np.array_equal(equal, self._equal):
            sense = np.where(equal, _EQUALITY, _INEQUALITY).astype(np.intc)
            self._model = daqp.Model()
            self._model.settings = {"primal_tol": PRIMAL_TOL}
            self._model.setup(np.diag(self.h_w[b.free]), self.g_w[b.free], b.A, b.upper,
                              b.lower, sense)  # fmt: skip
            self._equal = equal
        else:
            self._model.update(A=b.A, bupper=b.upper, blower=b.lower)
        y, _, exitflag, info = self._model.solve()
        iterations = int(info.get("iterations", 0))
        if exitflag != 1:
            # A failed solve leaves no working set worth starting from.
            self._model = None
            return QpSolution(None, f"qp_failed: daqp exitflag {exitflag}", iterations)
        v = np.where(fixed, lbx[self._w_cols], 0.0)
        v[b.free] = y
        return QpSolution(v.reshape(N, nw), "ok", iterations)

    def _allocate(self, bounded: np.ndarray, fixed: np.ndarray) -> None:
        """Index lists and output arrays for one pattern of bounded states and fixed inputs."""
        stage, component = np.nonzero(bounded)
        free = np.flatnonzero(~fixed)
        position = np.full(len(fixed), -1, dtype=np.intp)
        position[free] = np.arange(len(free))
        rows = len(self._con_row_ids) + len(stage)
        self._buffers = _Buffers(
            state_stage=(stage + 1).astype(np.intp),
            state_component=component.astype(np.intp),
            free=free.astype(np.intp),
            position=position,
            A=np.zeros((rows, len(free))),
            lower=np.zeros(len(free) + rows),
            upper=np.zeros(len(free) + rows),
        )
        self._bounded, self._fixed = bounded, fixed
        self._model = None


@dataclass(frozen=True)
class _Buffers:
    """Index lists and outputs of the condensing for one bound pattern."""

    state_stage: np.ndarray  # (b,) stage 1..N of each bounded state component
    state_component: np.ndarray  # (b,) its index in x_k
    free: np.ndarray  # (nv,) inputs (of the stacked v) not fixed by their bounds
    position: np.ndarray  # (N nw,) column of each input in A, -1 when fixed
    A: np.ndarray  # (rows, nv) condensed constraint matrix
    lower: np.ndarray  # (nv + rows,) input bounds, then row bounds
    upper: np.ndarray  # (nv + rows,)


def condensed_solver(
    structure: OcpStructure, sparsity, h: np.ndarray, g: np.ndarray, inf: float
) -> CondensedDaqp:
    """A :class:`CondensedDaqp` for a QP whose ``A`` has the CasADi ``sparsity`` (CSC)."""
    rows = np.asarray(sparsity.row(), dtype=np.intp)
    cols = np.repeat(np.arange(sparsity.size2()), np.diff(np.asarray(sparsity.colind())))
    return CondensedDaqp(structure, rows, cols, np.asarray(h, float), np.asarray(g, float), inf)
