"""The NMPC of Pupa & Secchi (eqs. 7, 11–14), solved by real-time iteration (SPEC §4).

Per stage ``k = 0..N-1``: state ``x_k = [q_k; s_k]``, input
``w_k = [u_k; alpha_k; xi_k; beta_k]`` with ``q_{k+1} = q_k + dt u_k`` and
``s_{k+1} = f(s_k, alpha_k)``, the exact solution of ``sdot = alpha sdot_hat(s)`` over ``dt``.

- Path preservation (7) at position level (SPEC §4 allows it; the velocity form drifts):
  ``x_des(s_{k+1}) - FK(q_{k+1}) = beta_k (x_des(s_k) - FK(q_k))`` (rotation vectors for the
  orientation rows of a pose task). ``beta_k in [0, 1]`` with cost ``W_beta beta^2`` prefers a
  deadbeat correction of the error, and keeps a full stop (``u = 0, alpha = 0, beta = 1``)
  feasible whatever the error.
- SSM (11)–(12): ``n_rh J_c(q_k) u_k <= v_max`` per robot capsule against the human predicted
  to ``t + k dt`` (constant velocity from the latest measurement). At stage 0 — the command
  that is executed — every robot capsule x human capsule pair is a hard row evaluated at the
  true state (the linearisation is exact there). Later stages keep the ``pairs_per_capsule``
  most constraining pairs per robot capsule, with ``n``, ``sigma`` and ``v_max`` from the guess
  (the paper's modified Jacobian ``J_r``), and share one slack ``xi_k >= 0`` (heavily
  penalised), so that a pessimistic prediction cannot make the executed step infeasible.
- Bounds (13) on ``q``, ``u``, ``s``, ``alpha``; cost (14) ``W_a (1-alpha)^2 + W_u |u|^2``.

One SQP step per control period (RTI, Gauss–Newton; the cost is already quadratic), warm
started by shifting, solved with HPIPM (robust mode) through ``casadi.conic`` with the OCP
structure given explicitly. The QP's status and the executed step (speeds, joint limits, true
path error from pinocchio, every SSM pair) are checked on every step; a failure retries once
from a cold guess, then returns the safe stop ``u = 0, alpha = 0`` with the reason.
``solver="ipopt"`` is the reference full solve: the same NLP solved to convergence by
Gauss–Newton SQP (re-linearising until the step is below ``sqp_step_tol``), each subproblem
solved by IPOPT.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Literal

import casadi as ca
import numpy as np

from ssmcheck.control.base import STATUS_HUMAN_UNKNOWN, STATUS_OK, Command, PairLog
from ssmcheck.control.linearisation import Lineariser
from ssmcheck.control.problem import ControlProblem
from ssmcheck.control.ssm_geometry import pair_geometry
from ssmcheck.human import HumanCapsules, predict
from ssmcheck.robot.capsules import capsule_labels

_INF = 1e8  # HPIPM's stand-in for infinity (casadi option "inf")


@dataclass(frozen=True)
class MpcSettings:
    """NMPC parameters (defaults follow the paper: N = 8, W_alpha >> W_u)."""

    horizon: int = 8  # N [-]
    W_alpha: float = 1e4  # [-] weight of (1 - alpha)^2
    W_u: float = 0.1  # [s^2/rad^2] weight of |u|^2
    W_beta: float = 1e3  # [-] weight of beta^2, beta = path-error contraction per period
    path_check_tol: float = 5e-4  # [m] largest path error a checked step may leave
    pairs_per_capsule: int = 2  # human capsules per robot capsule at stages k >= 1
    slack_weight: float = 1e5  # [s^2/m^2] quadratic weight of the SSM slack (stages >= 1)
    slack_linear: float = 1e3  # [s/m] linear weight of the SSM slack
    human_margin: float = 0.0  # [m] added to human radii by the controller (robustness)
    solver: Literal["rti", "ipopt"] = "rti"  # ipopt: full solve (SQP to convergence)
    max_sqp_iterations: int = 30  # [-] full solve only
    sqp_step_tol: float = 1e-8  # [rad/s] full solve: stop when the step is this small
    check_tol: float = 1e-6  # tolerance of the stage-0 constraint check [m/s]

    def __post_init__(self) -> None:
        from ssmcheck.errors import ProjectError

        if self.horizon < 1:
            raise ProjectError("horizon must be >= 1", field="mpc.horizon")
        for name in (
            "W_alpha",
            "W_u",
            "W_beta",
            "path_check_tol",
            "slack_weight",
            "slack_linear",
            "check_tol",
        ):
            if not getattr(self, name) > 0:
                raise ProjectError(f"{name} must be > 0", field=f"mpc.{name}")
        if self.human_margin < 0:
            raise ProjectError("human_margin must be >= 0", field="mpc.human_margin")
        if self.solver not in ("rti", "ipopt"):
            raise ProjectError("solver must be 'rti' or 'ipopt'", field="mpc.solver")

    def as_dict(self) -> dict:
        """Plain dict for the run metadata."""
        return asdict(self)


class NmpcController:
    """Closed-loop NMPC: one ``command`` call per control period."""

    name = "mpc"
    segment_names: tuple[str, ...] = ()  # human segment names, for the log only

    def __init__(self, problem: ControlProblem, settings: MpcSettings | None = None) -> None:
        self.problem = problem
        self.settings = settings or MpcSettings()
        robot = problem.robot
        self.n = robot.nq
        self.m = problem.task_dim
        self.N = self.settings.horizon
        self.R = len(robot.capsules)
        self.robot_radius = np.array([c.radius for c in robot.capsules], dtype=float)
        self.capsule_labels = capsule_labels([c.link for c in robot.capsules])
        self.lineariser = Lineariser(robot, self.m, self.N + 1)
        self.nx = self.n + 1
        self.nw = self.n + 3  # u, alpha, slack xi, error contraction beta
        self._qp_cache: dict[int, _QpLayout] = {}
        self._guess_U: np.ndarray | None = None  # (N, n)
        self._guess_alpha: np.ndarray | None = None  # (N,)
        self._guess_beta: np.ndarray | None = None  # (N,)
        self._had_warm_start = False

    # ----------------------------------------------------------------------------- public
    def command(self, t: float, q: np.ndarray, s: float, human: HumanCapsules) -> Command:
        """Command for ``[t, t + dt)``; ``human`` is the latest (delayed) measurement."""
        start = time.perf_counter()
        if not bool(np.all(human.known)):
            self._guess_U = None
            return Command.safe_stop(self.n, STATUS_HUMAN_UNKNOWN, time.perf_counter() - start)
        try:
            result = self._solve(t, np.asarray(q, float), float(s), human)
            if result[2] != STATUS_OK and self._had_warm_start:
                # A shifted guess can leave the RTI linearisation badly conditioned (HPIPM then
                # stops at its minimum step); one retry from the cold guess, same period.
                result = self._solve(t, np.asarray(q, float), float(s), human)
        except (RuntimeError, ValueError, np.linalg.LinAlgError) as error:
            self._guess_U = None
            reason = f"solver_error: {type(error).__name__}"
            return Command.safe_stop(self.n, reason, time.perf_counter() - start)
        u, alpha, status, pairs = result
        elapsed = time.perf_counter() - start
        if status != STATUS_OK:
            return Command.safe_stop(self.n, status, elapsed)
        return Command(u=u, alpha=alpha, status=STATUS_OK, solve_time=elapsed, pairs=pairs)

    # ---------------------------------------------------------------------------- helpers
    def _initial_guess(self, q: np.ndarray, s: float):
        """Shifted previous solution, or the cold guess ``u = 0, alpha = 1, beta = 0``."""
        N, n = self.N, self.n
        self._had_warm_start = self._guess_U is not None
        if self._guess_U is None:
            return np.zeros((N, n)), np.ones(N), np.zeros(N)

        def shift(x):
            return np.concatenate([x[1:], x[-1:]])

        return shift(self._guess_U), shift(self._guess_alpha), shift(self._guess_beta)

    def _rollout(self, q: np.ndarray, s: float, U: np.ndarray, A: np.ndarray):
        """Rollout of the guess with the model's exact dynamics: Q (N+1, n), S (N+1,)."""
        N = self.N
        Q = np.empty((N + 1, self.n))
        S = np.empty(N + 1)
        Q[0], S[0] = q, s
        for k in range(N):
            Q[k + 1] = Q[k] + self.problem.dt * U[k]
            S[k + 1] = self.problem.predict_s(S[k], A[k])
        return Q, S

    def _layout(self, S_h: int) -> _QpLayout:
        layout = self._qp_cache.get(S_h)
        if layout is None:
            M = min(self.settings.pairs_per_capsule, S_h)
            rows0 = self.R * S_h
            rows = [rows0] + [self.R * M] * (self.N - 1)
            layout = _QpLayout(self, rows, M)
            self._qp_cache[S_h] = layout
        return layout

    def _solve(self, t: float, q: np.ndarray, s: float, human: HumanCapsules):
        """RTI: one SQP step from the shifted guess. IPOPT reference: SQP to convergence."""
        n = self.n
        U, A, B = self._initial_guess(q, s)
        full = self.settings.solver == "ipopt"
        iterations = self.settings.max_sqp_iterations if full else 1
        for _ in range(iterations):
            W, status, lin, geometry = self._sqp_step(t, q, s, human, U, A, B)
            if status != STATUS_OK:
                self._guess_U = None
                return None, 0.0, status, ()
            U_new, A_new, B_new = W[:, :n], np.clip(W[:, n], 0, 1), np.clip(W[:, n + 2], 0, 1)
            step = max(np.max(np.abs(U_new - U)), np.max(np.abs(A_new - A)))
            U, A, B = U_new, A_new, B_new
            if step < self.settings.sqp_step_tol:
                break
        u0, alpha0 = U[0].copy(), float(A[0])
        status, pairs_log = self._check_stage0(q, s, u0, alpha0, lin, geometry, human)
        if status != STATUS_OK:
            self._guess_U = None
            return None, 0.0, status, ()
        self._guess_U, self._guess_alpha, self._guess_beta = U.copy(), A.copy(), B.copy()
        return u0, alpha0, STATUS_OK, pairs_log

    def _sqp_step(self, t, q, s, human, U, A, B):
        """Linearise at the guess, build the QP, solve it: ``(W, status, lin, geometry)``."""
        p, st = self.problem, self.settings
        N, n, m, dt = self.N, self.n, self.m, p.dt
        Q, S = self._rollout(q, s, U, A)
        lin = self.lineariser.evaluate(Q, np.vstack([U, U[-1:]]))
        S_h = len(human.radius[0]) if human.radius.ndim == 2 else 0
        layout = self._layout(S_h)

        # Predicted human at the N stage instants (constant velocity from the measurement).
        stage_times = t + dt * np.arange(N)
        geometry = None
        if S_h > 0 and self.R > 0:
            pred = predict(human, stage_times)
            geometry = pair_geometry(
                lin.capsule_p0[:N],
                lin.capsule_p1[:N],
                self.robot_radius,
                pred.p0,
                pred.p1,
                pred.radius,
                pred.v0,
                pred.v1,
                p.ssm,
                st.human_margin,
            )

        qp = layout.new_matrices()
        for k in range(N):
            # ---- dynamics gap k: A x_k + B w_k - x_{k+1} = rhs (s part linearised)
            ds_ds, ds_da = p.predict_s_jacobian(S[k], A[k])
            g0 = layout.gap_row(k)
            xk, wk, xk1 = layout.x_col(k), layout.w_col(k), layout.x_col(k + 1)
            qp.A[g0 : g0 + n, xk : xk + n] = np.eye(n)
            qp.A[g0 : g0 + n, wk : wk + n] = dt * np.eye(n)
            qp.A[g0 : g0 + n, xk1 : xk1 + n] = -np.eye(n)
            qp.A[g0 + n, xk + n] = ds_ds
            qp.A[g0 + n, wk + n] = ds_da
            qp.A[g0 + n, xk1 + n] = -1.0
            qp.lba[g0 + n] = qp.uba[g0 + n] = ds_ds * S[k] + ds_da * A[k] - S[k + 1]

            # ---- path preservation, position level: err(x_{k+1}) = beta_k err(x_k), with
            # err(q, s) = x_des(s) - FK(q), q_{k+1} = q_k + dt u_k, s_{k+1} = f(s_k, alpha_k).
            # beta in [0, 1] (cost W_beta beta^2: deadbeat preferred) contracts the error and
            # lets a full stop (u = 0, alpha = 0, beta = 1) stay feasible.
            r0 = layout.path_row(k)
            J_now, J_next = lin.J_task[k], lin.J_task[k + 1]
            err_now = p.task_error(lin.position[k], lin.rotation[k], S[k])
            err_next = p.task_error(lin.position[k + 1], lin.rotation[k + 1], S[k + 1])
            t_now, t_next = p.task_tangent(S[k]), p.task_tangent(S[k + 1])
            c_bar = err_next - B[k] * err_now
            dc_dq = -J_next + B[k] * J_now
            dc_ds = t_next * ds_ds - B[k] * t_now
            dc_du = -dt * J_next
            dc_da = t_next * ds_da
            dc_db = -err_now
            rhs = dc_dq @ Q[k] + dc_ds * S[k] + dc_du @ U[k] + dc_da * A[k] + dc_db * B[k]
            qp.A[r0 : r0 + m, xk : xk + n] = dc_dq
            qp.A[r0 : r0 + m, xk + n] = dc_ds
            qp.A[r0 : r0 + m, wk : wk + n] = dc_du
            qp.A[r0 : r0 + m, wk + n] = dc_da
            qp.A[r0 : r0 + m, wk + n + 2] = dc_db
            qp.lba[r0 : r0 + m] = qp.uba[r0 : r0 + m] = rhs - c_bar

            # ---- SSM rows (11): n^T J_c u (- xi) <= v_max
            if geometry is not None:
                rows = layout.ssm_rows[k]
                pairs = _select_pairs(geometry, k, layout.M if k > 0 else S_h)
                base = layout.ssm_row(k)
                for row, (i, j) in enumerate(pairs):
                    sig = geometry.sigma[k, i, j]
                    Jc = (1.0 - sig) * lin.J_p0[k, i] + sig * lin.J_p1[k, i]
                    qp.A[base + row, wk : wk + n] = geometry.normal[k, i, j] @ Jc
                    if k > 0:
                        qp.A[base + row, wk + n + 1] = -1.0
                    qp.uba[base + row] = geometry.v_max[k, i, j]
                assert len(pairs) == rows

        qp.set_bounds(q, s)
        solution, status = layout.solve(qp, np.concatenate([Q[:N], U], axis=1), A, Q, S)
        if status != STATUS_OK:
            return None, status, lin, geometry
        return solution["w"], STATUS_OK, lin, geometry

    def _check_stage0(self, q, s, u0, alpha0, lin, geometry, human):
        """Never trust a QP step blindly: re-check the executed command's constraints."""
        p, st = self.problem, self.settings
        tol = st.check_tol
        limit = p.robot.qdot_max
        if not np.all(np.isfinite(u0)) or not np.isfinite(alpha0):
            return "qp_nan", ()
        if np.any(np.abs(u0) > limit + 1e-9):
            return "qp_velocity_bound", ()
        q1 = q + p.dt * u0
        if np.any(q1 < p.robot.q_min - 1e-9) or np.any(q1 > p.robot.q_max + 1e-9):
            return "qp_position_bound", ()
        pose = p.robot.task_pose(q1)  # pinocchio: the executed step's true path error
        error = p.task_error(pose.translation, pose.rotation, p.next_s(s, alpha0))
        if np.linalg.norm(error[:3]) > st.path_check_tol:
            return "qp_path_error", ()
        if geometry is None:
            return STATUS_OK, tuple(PairLog("", np.inf, 0.0, np.inf, 0.0) for _ in range(self.R))
        Jc = (1.0 - geometry.sigma[0, :, :, None, None]) * lin.J_p0[0][:, None] + geometry.sigma[
            0, :, :, None, None
        ] * lin.J_p1[0][:, None]
        v_rh = np.einsum("rsa,rsan,n->rs", geometry.normal[0], Jc, u0)
        margin = geometry.v_max[0] - v_rh
        if np.min(margin) < -tol:
            return "qp_ssm_violated", ()
        names = human_segment_names(human, self.segment_names)
        worst = np.argmin(margin, axis=1)
        logs = tuple(
            PairLog(
                names[j],
                float(geometry.d[0, i, j]),
                float(geometry.v_h[0, i, j]),
                float(geometry.v_max[0, i, j]),
                float(v_rh[i, j]),
            )
            for i, j in enumerate(worst)
        )
        return STATUS_OK, logs


def human_segment_names(human: HumanCapsules, names: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Segment names for a measurement: ``names`` when they match, else ``segment<j>``."""
    count = human.radius.shape[-1] if human.radius.ndim else 0
    if len(names) == count:
        return tuple(names)
    return tuple(f"segment{j}" for j in range(count))


def _select_pairs(geometry, k: int, per_capsule: int) -> list[tuple[int, int]]:
    """The ``per_capsule`` most constraining human capsules of every robot capsule at stage k."""
    v_max = geometry.v_max[k]
    d = geometry.d[k]
    order = np.lexsort((d, v_max), axis=-1) if False else np.argsort(v_max + 1e-9 * d, axis=1)
    return [(i, int(j)) for i in range(v_max.shape[0]) for j in order[i, :per_capsule]]


@dataclass
class _QpMatrices:
    A: np.ndarray
    lba: np.ndarray
    uba: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    layout: _QpLayout

    def set_bounds(self, q: np.ndarray, s: float) -> None:
        self.layout.fill_bounds(self, q, s)


class _QpLayout:
    """Index bookkeeping and the HPIPM solver for one number of human capsules."""

    def __init__(self, ctrl: NmpcController, ssm_rows: list[int], M: int) -> None:
        self.ctrl = ctrl
        self.M = M
        self.ssm_rows = ssm_rows
        N, nx, nw, m = ctrl.N, ctrl.nx, ctrl.nw, ctrl.m
        self.nz = N * (nx + nw) + nx
        ng = [m + r for r in ssm_rows] + [0]
        self.row_offsets = []
        offset = 0
        for k in range(N):
            self.row_offsets.append(offset)
            offset += nx + ng[k]
        self.nrows = offset
        # Sparsity: dense blocks on the OCP structure.
        pattern = np.zeros((self.nrows, self.nz), dtype=bool)
        for k in range(N):
            g0, xk, xk1 = self.gap_row(k), self.x_col(k), self.x_col(k + 1)
            pattern[g0 : g0 + nx, xk : xk + nx + nw] = True
            pattern[g0 : g0 + nx, xk1 : xk1 + nx] = np.eye(nx, dtype=bool)
            r0 = self.path_row(k)
            pattern[r0 : r0 + ng[k], xk : xk + nx + nw] = True
        rows, cols = np.nonzero(pattern.T)  # column-major (CSC) order
        self._cols, self._rows = rows, cols
        self.A_sparsity = ca.Sparsity.triplet(self.nrows, self.nz, cols.tolist(), rows.tolist())
        # CSC order from casadi itself, to fill nonzeros consistently.
        sp_rows = np.array(self.A_sparsity.row())
        colind = np.array(self.A_sparsity.colind())
        sp_cols = np.repeat(np.arange(self.nz), np.diff(colind))
        self._fill_rows, self._fill_cols = sp_rows, sp_cols
        # Cost (14): diagonal Hessian and gradient, constant.
        st = ctrl.settings
        h = np.zeros(self.nz)
        g = np.zeros(self.nz)
        n = ctrl.n
        for k in range(N):
            w = self.w_col(k)
            h[w : w + n] = 2.0 * st.W_u
            h[w + n] = 2.0 * st.W_alpha
            g[w + n] = -2.0 * st.W_alpha
            h[w + n + 1] = 2.0 * st.slack_weight
            g[w + n + 1] = st.slack_linear
            h[w + n + 2] = 2.0 * st.W_beta
        h[h == 0.0] = 1e-9  # states: tiny regularisation keeps the Riccati recursion definite
        self.H = ca.DM(ca.Sparsity.diag(self.nz), h)
        self.g = g
        self.solver = ca.conic(
            "nmpc_qp",
            "hpipm",
            {"h": self.H.sparsity(), "a": self.A_sparsity},
            {
                "N": N,
                "nx": [nx] * (N + 1),
                "nu": [nw] * N + [0],
                "ng": ng,
                "inf": _INF,
                "error_on_fail": False,
                "print_problem": False,
                "hpipm": {
                    "mode": "robust",
                    "iter_max": 200,
                    "res_g_max": 1e-6,
                    "res_b_max": 1e-8,
                    "res_d_max": 1e-8,
                    "res_m_max": 1e-8,
                },
            },
        )
        self.ipopt = None
        p = ctrl.problem
        self.s_beyond = p.s_max + (N + 1) * p.dt * float(
            np.max(p.timing.sdot_hat(np.linspace(0.0, p.s_max, 200)))
        )

    # indices
    def x_col(self, k: int) -> int:
        return k * (self.ctrl.nx + self.ctrl.nw)

    def w_col(self, k: int) -> int:
        return k * (self.ctrl.nx + self.ctrl.nw) + self.ctrl.nx

    def gap_row(self, k: int) -> int:
        return self.row_offsets[k]

    def path_row(self, k: int) -> int:
        return self.row_offsets[k] + self.ctrl.nx

    def ssm_row(self, k: int) -> int:
        return self.path_row(k) + self.ctrl.m

    def new_matrices(self) -> _QpMatrices:
        A = np.zeros((self.nrows, self.nz))
        lba = np.zeros(self.nrows)
        uba = np.zeros(self.nrows)
        for k in range(self.ctrl.N):
            r = self.ssm_row(k)
            lba[r : r + self.ssm_rows[k]] = -_INF
        return _QpMatrices(A, lba, uba, np.zeros(self.nz), np.zeros(self.nz), self)

    def fill_bounds(self, qp: _QpMatrices, q: np.ndarray, s: float) -> None:
        ctrl = self.ctrl
        robot, n = ctrl.problem.robot, ctrl.n
        q_lo = np.where(np.isfinite(robot.q_min), robot.q_min, -_INF)
        q_hi = np.where(np.isfinite(robot.q_max), robot.q_max, _INF)
        for k in range(ctrl.N + 1):
            x = self.x_col(k)
            if k == 0:
                qp.lbx[x : x + n] = qp.ubx[x : x + n] = q
                qp.lbx[x + n] = qp.ubx[x + n] = s
            else:
                qp.lbx[x : x + n], qp.ubx[x : x + n] = q_lo, q_hi
                # The executed step must not overshoot the path end (k = 1); later predicted
                # stages may run past it, along the end tangent, so that the cost (14) does not
                # make the robot slow down geometrically on the last N steps.
                s_hi = ctrl.problem.s_max if k == 1 else self.s_beyond
                qp.lbx[x + n], qp.ubx[x + n] = 0.0, s_hi
            if k < ctrl.N:
                w = self.w_col(k)
                qp.lbx[w : w + n], qp.ubx[w : w + n] = -robot.qdot_max, robot.qdot_max
                qp.lbx[w + n], qp.ubx[w + n] = 0.0, 1.0
                qp.lbx[w + n + 1] = 0.0
                qp.ubx[w + n + 1] = 0.0 if k == 0 else _INF
                qp.lbx[w + n + 2], qp.ubx[w + n + 2] = 0.0, 1.0

    def solve(self, qp: _QpMatrices, QU: np.ndarray, A_guess, Q, S):
        ctrl = self.ctrl
        N, n = ctrl.N, ctrl.n
        z0 = np.zeros(self.nz)
        for k in range(N + 1):
            x = self.x_col(k)
            z0[x : x + n], z0[x + n] = Q[k], S[k]
            if k < N:
                w = self.w_col(k)
                z0[w : w + n], z0[w + n] = QU[k, n:], A_guess[k]
        if ctrl.settings.solver == "ipopt":
            return self._solve_ipopt(qp, z0)
        values = qp.A[self._fill_rows, self._fill_cols]
        result = self.solver(
            h=self.H,
            g=self.g,
            a=ca.DM(self.A_sparsity, values),
            lba=qp.lba,
            uba=qp.uba,
            lbx=qp.lbx,
            ubx=qp.ubx,
            x0=z0,
        )
        stats = self.solver.stats()
        if not stats.get("success", False):
            return None, f"qp_failed: {stats.get('return_status', 'unknown')}"
        return self._unpack(np.asarray(result["x"]).ravel()), STATUS_OK

    def _unpack(self, z: np.ndarray) -> dict:
        ctrl = self.ctrl
        W = np.stack([z[self.w_col(k) : self.w_col(k) + ctrl.nw] for k in range(ctrl.N)])
        return {"w": W}

    def _solve_ipopt(self, qp: _QpMatrices, z0: np.ndarray):
        """The SQP subproblem solved by IPOPT (interior point, tol 1e-10): reference solver."""
        if self.ipopt is None:
            z = ca.MX.sym("z", self.nz)
            a = ca.MX.sym("a", self.A_sparsity)
            nlp = {
                "x": z,
                "p": a,
                "f": 0.5 * ca.dot(ca.diag(self.H) * z, z) + ca.dot(ca.DM(self.g), z),
                "g": ca.mtimes(a, z),
            }
            self.ipopt = ca.nlpsol(
                "nmpc_ipopt",
                "ipopt",
                nlp,
                {
                    "ipopt.print_level": 0,
                    "print_time": False,
                    "ipopt.tol": 1e-10,
                    "ipopt.sb": "yes",
                    "error_on_fail": False,
                },
            )
        values = qp.A[self._fill_rows, self._fill_cols]
        result = self.ipopt(
            x0=z0,
            p=ca.DM(self.A_sparsity, values),
            lbg=qp.lba,
            ubg=qp.uba,
            lbx=qp.lbx,
            ubx=qp.ubx,
        )
        stats = self.ipopt.stats()
        if not stats.get("success", False):
            return None, f"ipopt_failed: {stats.get('return_status', 'unknown')}"
        return self._unpack(np.asarray(result["x"]).ravel()), STATUS_OK
