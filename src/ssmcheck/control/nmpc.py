"""The NMPC of Pupa & Secchi (eqs. 7, 11–14), solved by real-time iteration (docs/design.md#nmpc).

Per stage ``k = 0..N-1``: state ``x_k = [q_k; s_k]``, input
``w_k = [u_k; alpha_k; xi_k; beta_k]`` with ``q_{k+1} = q_k + dt u_k`` and
``s_{k+1} = f(s_k, alpha_k)``, the exact solution of ``sdot = alpha sdot_hat(s)`` over ``dt``.

- Path preservation (7) at position level (docs/design.md#nmpc allows it; the velocity form drifts):
  ``x_des(s_{k+1}) - FK(q_{k+1}) = beta_k (x_des(s_k) - FK(q_k))`` (rotation vectors for the
  orientation rows of a pose task). ``beta_k in [0, 1]`` with cost ``W_beta beta^2`` prefers a
  deadbeat correction of the error, and keeps a full stop (``u = 0, alpha = 0, beta = 1``)
  feasible whatever the error.
- SSM (11)–(12). Stage 0 — the command that is executed — has one hard row per robot
  capsule x human capsule pair: the period bound of :mod:`.period_bound` (eq. (6) over the
  whole held period for every human motion within the cell's assumptions,
  ``docs/robust-planner.md``), linearised around the guess. Later stages keep the
  ``pairs_per_capsule`` most constraining pairs per robot capsule against the human predicted
  to ``t + k dt`` (constant velocity, grown as at stage 0), with ``n``, ``sigma`` and ``v_max``
  from the guess (the paper's modified Jacobian ``J_r``), and share one slack ``xi_k >= 0``
  (heavily penalised), so that a pessimistic prediction cannot make the executed step
  infeasible.
- Bounds (13) on ``q``, ``u``, ``s``, ``alpha``; cost (14) ``W_a (1-alpha)^2 + W_u |u|^2``.

One SQP step per control period (RTI, Gauss–Newton; the cost is already quadratic), warm
started by shifting. The QP is solved by one of two back ends (``qp_solver``): by default
condensed (states eliminated) and solved by a DAQP model kept warm between steps
(:mod:`.qp_condensed`); or HPIPM (robust mode, started from the shifted primal guess)
through ``casadi.conic`` with the OCP structure given explicitly. The QP's status and the
step (speeds, joint limits, true path error from pinocchio) are checked on every step; a step
the period bound does not certify is re-linearised (twice at most), then only its certified
part ``lambda (u, alpha)`` is executed. A failure retries once from a cold guess, then
executes the baseline's certified command (status ``fallback (<reason>)``); when the
baseline's certified step from the same state has a larger ``alpha``, it is executed instead
(status ``baseline_step``). ``solver="ipopt"`` is the reference full solve: the same NLP
solved to convergence by Gauss–Newton SQP (re-linearising until the step is below
``sqp_step_tol``), each subproblem solved by IPOPT.

How a step is computed (the control period is a few milliseconds): all stages are linearised
by one CasADi call (:mod:`.linearisation`, compiled C by default); the path coordinate is
rolled out on Python floats (:class:`.scalar_timing.ScalarTiming`); the pair geometry of all
stages comes from one vectorised call (or a C kernel with ``compiled=True``); the QP is
written straight into the nonzero vector of ``A`` through index arrays built once per layout
(:class:`_QpLayout`); the variables fixed by their bounds (``x_0``, ``xi_0``) are eliminated
before HPIPM; and numpy arrays reach CasADi through function buffers, not DM conversions.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any, Literal

import casadi as ca
import numpy as np
import pinocchio as pin

from ssmcheck.control.base import STATUS_HUMAN_UNKNOWN, STATUS_OK, Command, PairLog
from ssmcheck.control.capsule_pairs import pairwise_distances
from ssmcheck.control.capsule_pairs_c import compiled_pairwise_distances
from ssmcheck.control.linearisation import Linearisation, Lineariser
from ssmcheck.control.period_bound import ChainGeometry, PeriodBound
from ssmcheck.control.problem import ControlProblem
from ssmcheck.control.qp_condensed import CondensedDaqp, OcpStructure, condensed_solver
from ssmcheck.control.row_kernels import ssm_pair_rows
from ssmcheck.control.ssm_geometry import PairGeometry
from ssmcheck.human import HumanCapsules, predict
from ssmcheck.robot.capsules import capsule_labels

STATUS_FALLBACK = "fallback"  # the QP failed; the certified baseline command was executed
STATUS_BASELINE = "baseline_step"  # the baseline's certified step progressed more
_ROW_FLOOR = 1e-3  # [m/s] smallest right-hand side of a stage-0 row (see _ssm_rows)
_CERTIFY_RETRIES = 2  # [-] re-linearisations of the stage-0 rows around an uncertified step
_INF = 1e8  # HPIPM's stand-in for infinity (casadi option "inf")
_HPIPM_OPTIONS: dict[str, Any] = {
    "mode": "robust",
    "iter_max": 200,
    "res_g_max": 1e-6,
    "res_b_max": 1e-8,
    "res_d_max": 1e-8,
    "res_m_max": 1e-8,
    "warm_start": 1,  # start from the primal guess (the shifted solution): fewer iterations
}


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
    compiled: bool = True  # linearisation and capsule distances as gcc-compiled C (cached)
    # QP back end of the RTI step: the condensed QP by DAQP, warm (:mod:`.qp_condensed`), or
    # the multistage QP by HPIPM through casadi.conic.
    qp_solver: Literal["daqp", "hpipm"] = "daqp"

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
        ):
            if not getattr(self, name) > 0:
                raise ProjectError(f"{name} must be > 0", field=f"mpc.{name}")
        if self.human_margin < 0:
            raise ProjectError("human_margin must be >= 0", field="mpc.human_margin")
        if self.solver not in ("rti", "ipopt"):
            raise ProjectError("solver must be 'rti' or 'ipopt'", field="mpc.solver")
        if self.qp_solver not in ("daqp", "hpipm"):
            raise ProjectError("qp_solver must be 'daqp' or 'hpipm'", field="mpc.qp_solver")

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
        self.lineariser = Lineariser(robot, self.m, self.N + 1, compiled=self.settings.compiled)
        self._pin_data = robot.model.createData()
        self.chain = ChainGeometry(robot)
        self._distances = pairwise_distances
        if self.settings.compiled:
            self._distances = compiled_pairwise_distances() or pairwise_distances
        self.nx = self.n + 1
        self.nw = self.n + 3  # u, alpha, slack xi, error contraction beta
        self._qp_cache: dict[int, _QpLayout] = {}
        self._guess_U: np.ndarray | None = None  # (N, n)
        self._guess_alpha: np.ndarray | None = None  # (N,)
        self._guess_beta: np.ndarray | None = None  # (N,)
        self._had_warm_start = False
        from ssmcheck.control.scaling import ScalingController  # (scaling imports this module)

        self._fallback = ScalingController(problem)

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
        if status != STATUS_OK:
            return self._fallback_command(t, q, s, human, status, start)
        if alpha < 1.0 and human.segment_count:
            # The certified part of the NMPC's step can progress less than the baseline's
            # certified step from the same state (the step's null-space motion is scaled
            # too): then execute the baseline's (docs/robust-planner.md).
            self._fallback.segment_names = self.segment_names
            other = self._fallback.command(t, np.asarray(q, float), float(s), human)
            if other.status == STATUS_OK and other.alpha > alpha:
                elapsed = time.perf_counter() - start
                return Command(other.u, other.alpha, STATUS_BASELINE, elapsed, other.pairs)
        elapsed = time.perf_counter() - start
        return Command(u=u, alpha=alpha, status=STATUS_OK, solve_time=elapsed, pairs=pairs)

    def _fallback_command(self, t, q, s, human, reason: str, start: float) -> Command:
        """When the QP step fails: the baseline's command (minimum-norm path following,
        scaled until the period bound certifies it), status ``fallback (<reason>)``."""
        self._fallback.segment_names = self.segment_names
        command = self._fallback.command(t, np.asarray(q, float), float(s), human)
        elapsed = time.perf_counter() - start
        if command.status != STATUS_OK:
            return Command.safe_stop(self.n, reason, elapsed)
        return Command(
            command.u, command.alpha, f"{STATUS_FALLBACK} ({reason})", elapsed, command.pairs
        )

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
        steps = np.empty((N + 1, self.n))
        steps[0] = q
        steps[1:] = self.problem.dt * U
        Q = np.cumsum(steps, axis=0)  # sequential sums: q_{k+1} = q_k + dt u_k
        S = [float(s)]
        predict_s = self.problem.predict_s
        for k in range(N):
            S.append(predict_s(S[k], A[k]))
        return Q, np.array(S)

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
            W, status, ssm = self._sqp_step(t, q, s, human, U, A, B)
            for _ in range(_CERTIFY_RETRIES):
                # Stage-0 rows approximate the period bound around the guess; when the step
                # is not certified whole, linearise them around the step (same QP otherwise).
                if status != STATUS_OK or ssm is None:
                    break
                step0 = W[0, :n]
                if not np.all(np.isfinite(step0)) or ssm.bound.certified(step0):
                    break
                W, status, ssm = self._sqp_step(t, q, s, human, U, A, B, step0)
            if status != STATUS_OK:
                self._guess_U = None
                return None, 0.0, status, ()
            U_new, A_new, B_new = W[:, :n], np.clip(W[:, n], 0, 1), np.clip(W[:, n + 2], 0, 1)
            step = max(np.max(np.abs(U_new - U)), np.max(np.abs(A_new - A)))
            U, A, B = U_new, A_new, B_new
            if step < self.settings.sqp_step_tol:
                break
        u0, alpha0 = U[0].copy(), float(A[0])
        status, pairs_log, u0, alpha0 = self._check_stage0(q, s, u0, alpha0, ssm, human)
        if status != STATUS_OK:
            self._guess_U = None
            return None, 0.0, status, ()
        self._guess_U, self._guess_alpha, self._guess_beta = U.copy(), A.copy(), B.copy()
        return u0, alpha0, STATUS_OK, pairs_log

    def _ssm_rows(
        self, t: float, human: HumanCapsules, lin: Linearisation, Q: np.ndarray, u0: np.ndarray
    ) -> _SsmRows | None:
        """SSM rows: stage 0 from the period bound (:mod:`.period_bound`, valid over the whole
        held period), later stages against the constant-velocity prediction grown as stage 0."""
        S_h = len(human.radius[0]) if human.radius.ndim == 2 else 0
        if S_h == 0 or self.R == 0:
            return None
        N, p = self.N, self.problem
        bound = PeriodBound.build(
            t,
            p.dt,
            lin.capsule_p0[0],
            lin.capsule_p1[0],
            self.robot_radius,
            lin.J_p0[0],
            lin.J_p1[0],
            self.chain,
            Q[0],
            human,
            p.human,
            p.ssm,
            self.settings.human_margin,
        )
        # Predicted human at the N stage instants (constant velocity from the measurement),
        # grown as at stage 0; approach speed at least what stage 0 assumes without a cone.
        pred = predict(human, t + p.dt * np.arange(N))
        # Pair geometry and the row coefficients n^T J_c, J_c = (1 - sigma) J_p0 + sigma J_p1
        # (N, R, S, n), in one compiled pass (:mod:`.row_kernels`, = pair_geometry + numpy).
        geometry, coefficients = ssm_pair_rows(
            lin.capsule_p0[:N],
            lin.capsule_p1[:N],
            self.robot_radius,
            lin.J_p0[:N],
            lin.J_p1[:N],
            pred.p0,
            pred.p1,
            pred.radius,
            pred.v0,
            pred.v1,
            p.ssm,
            self.settings.human_margin + bound.rho_h,
            v_h_floor=np.maximum(pred.growth, bound.v_h_floor()[None, :]),
        )
        limits = np.array(geometry.v_max)
        G, h = bound.rows(u0)
        coefficients[0] = G
        # The linearised path rows leave the stop feasible only to second order, so the rows
        # get a small floor (a relaxation of the QP, not of the guarantee: the certificate
        # decides what is executed).
        limits[0] = np.maximum(h, _ROW_FLOOR)
        # Rows per robot capsule, most constraining human capsule first.
        order = np.argsort(limits + 1e-9 * geometry.d, axis=-1)
        return _SsmRows(geometry, coefficients, order, limits, bound)

    def _sqp_step(self, t, q, s, human, U, A, B, u_rows=None):
        """Linearise at the guess, build the QP, solve it: ``(W, status, ssm)``."""
        p = self.problem
        N, dt = self.N, p.dt
        Q, S = self._rollout(q, s, U, A)
        lin = self.lineariser.evaluate(Q)
        S_h = len(human.radius[0]) if human.radius.ndim == 2 else 0
        layout = self._layout(S_h)
        ssm = self._ssm_rows(t, human, lin, Q, U[0] if u_rows is None else u_rows)

        # ---- dynamics gap k: A x_k + B w_k - x_{k+1} = rhs (s part linearised)
        ds = np.array([p.predict_s_jacobian(S[k], A[k]) for k in range(N)]).reshape(N, 2)
        ds_ds, ds_da = ds[:, 0], ds[:, 1]
        gap_rhs = ds_ds * S[:N] + ds_da * A - S[1:]

        # ---- path preservation, position level: err(x_{k+1}) = beta_k err(x_k), with
        # err(q, s) = x_des(s) - FK(q), q_{k+1} = q_k + dt u_k, s_{k+1} = f(s_k, alpha_k).
        # beta in [0, 1] (cost W_beta beta^2: deadbeat preferred) contracts the error and
        # lets a full stop (u = 0, alpha = 0, beta = 1) stay feasible. All stages at once.
        err = p.task_errors(lin.position, lin.rotation, S)  # (N+1, m)
        tangent = p.task_tangents(S)  # (N+1, m)
        J = lin.J_task  # (N+1, m, n)
        Bc = B[:, None]
        c_bar = err[1:] - Bc * err[:-1]
        dc_dq = -J[1:] + B[:, None, None] * J[:-1]
        dc_ds = tangent[1:] * ds_ds[:, None] - Bc * tangent[:-1]
        dc_du = -dt * J[1:]
        dc_da = tangent[1:] * ds_da[:, None]
        dc_db = -err[:-1]
        rhs = (
            np.einsum("kij,kj->ki", dc_dq, Q[:N])
            + dc_ds * S[:N, None]
            + np.einsum("kij,kj->ki", dc_du, U)
            + dc_da * A[:, None]
            + dc_db * Bc
        )
        qp = layout.new_qp(q, s)
        layout.fill_dynamics(qp, ds_ds, ds_da, gap_rhs)
        layout.fill_path(qp, dc_dq, dc_ds, dc_du, dc_da, dc_db, rhs - c_bar)
        # ---- SSM rows (11): n^T J_c u (- xi) <= v_max
        if ssm is not None:
            layout.fill_ssm(qp, ssm)

        W, status = layout.solve(qp, U, A, Q, S)
        if status != STATUS_OK:
            return None, status, ssm
        return W, STATUS_OK, ssm

    def _check_stage0(self, q, s, u0, alpha0, ssm, human):
        """Never trust a QP step blindly: check it, keep its certified part (period bound),
        check that too. ``(status, pair logs, u, alpha)`` of what is executed."""
        limit = self.problem.robot.qdot_max
        if not np.all(np.isfinite(u0)) or not np.isfinite(alpha0):
            return "qp_nan", (), u0, alpha0
        if np.any(np.abs(u0) > limit + 1e-9):
            return "qp_velocity_bound", (), u0, alpha0
        status = self._check_step(q, s, u0, alpha0)
        scale = ssm.bound.largest_scale(u0) if ssm is not None and status == STATUS_OK else 1.0
        if scale < 1.0:  # execute the certified part of the step (docs/robust-planner.md)
            u0, alpha0 = scale * u0, scale * alpha0
            status = self._check_step(q, s, u0, alpha0)
        if status != STATUS_OK:
            return status, (), u0, alpha0
        if ssm is None:
            logs = tuple(PairLog("", np.inf, 0.0, np.inf, 0.0) for _ in range(self.R))
            return STATUS_OK, logs, u0, alpha0
        names = human_segment_names(human, self.segment_names)
        return STATUS_OK, ssm.bound.pair_logs(u0, names), u0, alpha0

    def _check_step(self, q, s, u0, alpha0) -> str:
        """Joint position limits and the true path error (pinocchio) after the step."""
        p = self.problem
        q1 = q + p.dt * u0
        if np.any(q1 < p.robot.q_min - 1e-9) or np.any(q1 > p.robot.q_max + 1e-9):
            return "qp_position_bound"
        pin.framesForwardKinematics(p.robot.model, self._pin_data, q1)
        pose = self._pin_data.oMf[p.robot.task_frame_id]
        error = p.task_error(pose.translation, pose.rotation, p.next_s_fast(s, alpha0))
        if np.linalg.norm(error[:3]) > self.settings.path_check_tol:
            return "qp_path_error"
        return STATUS_OK


def human_segment_names(human: HumanCapsules, names: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Segment names for a measurement: ``names`` when they match, else ``segment<j>``."""
    count = human.radius.shape[-1] if human.radius.ndim else 0
    if len(names) == count:
        return tuple(names)
    return tuple(f"segment{j}" for j in range(count))


@dataclass(frozen=True)
class _SsmRows:
    """Pair geometry of one step and what the SSM rows are made of."""

    geometry: PairGeometry  # (N, R, S) pairs against the predicted human
    coefficients: np.ndarray  # (N, R, S, n) n^T J_c of every pair [m/rad]
    order: np.ndarray  # (N, R, S) human capsules of each robot capsule, most constraining first
    limits: np.ndarray  # (N, R, S) right-hand sides of the rows [m/s]
    bound: PeriodBound  # stage 0: the certificate of the executed period


@dataclass
class _Qp:
    """The numeric data of one QP: nonzeros of A (CSC order of the layout) and bounds."""

    a: np.ndarray  # (nnz,)
    lba: np.ndarray  # (nrows,)
    uba: np.ndarray  # (nrows,)
    lbx: np.ndarray  # (nz,)
    ubx: np.ndarray  # (nz,)


class _QpLayout:
    """Index bookkeeping and the HPIPM solver for one number of human capsules.

    Everything that does not change between steps is built here once: the sparsity of ``A``
    (dense blocks on the OCP structure), the constant entries of ``A`` (the ``q`` dynamics
    and the slack columns), the bounds, the cost, and index arrays that say where each
    changing block of ``A`` sits in its nonzero vector, so that a step writes its values with
    a few vectorised assignments.
    """

    def __init__(self, ctrl: NmpcController, ssm_rows: list[int], M: int) -> None:
        self.ctrl = ctrl
        self.M = M
        self.ssm_rows = ssm_rows
        N, nx, nw, m, n = ctrl.N, ctrl.nx, ctrl.nw, ctrl.m, ctrl.n
        p, st = ctrl.problem, ctrl.settings
        self.nz = N * (nx + nw) + nx
        ng = [m + r for r in ssm_rows] + [0]
        self.row_offsets = np.concatenate([[0], np.cumsum([nx + ng[k] for k in range(N)])])
        self.nrows = int(self.row_offsets[-1])
        k = np.arange(N)
        g0 = self.row_offsets[:N]  # first gap row of stage k
        xk = k * (nx + nw)  # first column of x_k
        wk = xk + nx  # first column of w_k
        xk1 = xk + nx + nw  # first column of x_{k+1}
        r0 = g0 + nx  # first path row
        # Sparsity: dense blocks on the OCP structure.
        pattern = np.zeros((self.nrows, self.nz), dtype=bool)
        for i in range(N):
            pattern[g0[i] : g0[i] + nx, xk[i] : xk[i] + nx + nw] = True
            pattern[g0[i] : g0[i] + nx, xk1[i] : xk1[i] + nx] = np.eye(nx, dtype=bool)
            pattern[r0[i] : r0[i] + ng[i], xk[i] : xk[i] + nx + nw] = True
        cols, rows = np.nonzero(pattern.T)  # column-major (CSC) order
        self.A_sparsity = ca.Sparsity.triplet(self.nrows, self.nz, rows.tolist(), cols.tolist())
        # CSC order from casadi itself, to fill nonzeros consistently.
        sp_rows = np.array(self.A_sparsity.row())
        colind = np.array(self.A_sparsity.colind())
        sp_cols = np.repeat(np.arange(self.nz), np.diff(colind))
        position = np.full((self.nrows, self.nz), -1, dtype=np.intp)
        position[sp_rows, sp_cols] = np.arange(len(sp_rows))
        self.nnz = len(sp_rows)

        # Constant entries of A.
        a = np.zeros(self.nnz)
        jn = np.arange(n)
        gap_q = (g0[:, None] + jn)[:, :, None]  # (N, n, 1) rows of the q gap
        a[position[gap_q, (xk[:, None] + jn)[:, None, :]]] = np.eye(n)
        a[position[gap_q, (wk[:, None] + jn)[:, None, :]]] = p.dt * np.eye(n)
        a[position[gap_q, (xk1[:, None] + jn)[:, None, :]]] = -np.eye(n)
        a[position[g0 + n, xk1 + n]] = -1.0
        self.ssm_base = r0 + m  # first SSM row of stage k
        self.ssm_row_index = [self.ssm_base[i] + np.arange(ssm_rows[i]) for i in range(N)]
        for i in range(1, N):  # shared slack xi_k of the predicted stages
            a[position[self.ssm_row_index[i], wk[i] + n + 1]] = -1.0
        self._a_template = a
        # Where the changing blocks go.
        self._i_ds_ds = position[g0 + n, xk + n]
        self._i_ds_da = position[g0 + n, wk + n]
        self._gap_s_rows = g0 + n
        path_rows = r0[:, None] + np.arange(m)  # (N, m)
        self._path_rows = path_rows
        self._i_dq = position[path_rows[:, :, None], (xk[:, None] + jn)[:, None, :]]
        self._i_ds = position[path_rows, (xk + n)[:, None]]
        self._i_du = position[path_rows[:, :, None], (wk[:, None] + jn)[:, None, :]]
        self._i_da = position[path_rows, (wk + n)[:, None]]
        self._i_db = position[path_rows, (wk + n + 2)[:, None]]
        self._i_ssm = [
            position[self.ssm_row_index[i][:, None], (wk[i] + jn)[None, :]] for i in range(N)
        ]
        if N > 1 and M > 0:
            self._i_ssm_later = np.stack(self._i_ssm[1:])  # (N-1, R M, n)
            self._ssm_rows_later = np.stack(self.ssm_row_index[1:])  # (N-1, R M)
        assert np.all(position[pattern] >= 0)

        # Bounds (13) that do not change: everything but the current state x_0.
        robot = p.robot
        q_lo = np.where(np.isfinite(robot.q_min), robot.q_min, -_INF)
        q_hi = np.where(np.isfinite(robot.q_max), robot.q_max, _INF)
        s_beyond = p.s_max + (N + 1) * p.dt * float(
            np.max(p.timing.sdot_hat(np.linspace(0.0, p.s_max, 200)))
        )
        lbx, ubx = np.zeros(self.nz), np.zeros(self.nz)
        for i in range(1, N + 1):
            x = i * (nx + nw)
            lbx[x : x + n], ubx[x : x + n] = q_lo, q_hi
            # The executed step must not overshoot the path end (k = 1); later predicted
            # stages may run past it, along the end tangent, so that the cost (14) does not
            # make the robot slow down geometrically on the last N steps.
            lbx[x + n], ubx[x + n] = 0.0, (p.s_max if i == 1 else s_beyond)
        for i in range(N):
            w = wk[i]
            lbx[w : w + n], ubx[w : w + n] = -robot.qdot_max, robot.qdot_max
            lbx[w + n], ubx[w + n] = 0.0, 1.0
            lbx[w + n + 1], ubx[w + n + 1] = 0.0, (0.0 if i == 0 else _INF)
            lbx[w + n + 2], ubx[w + n + 2] = 0.0, 1.0
        self._lbx, self._ubx = lbx, ubx
        self._lba = np.zeros(self.nrows)
        for i in range(N):
            self._lba[self.ssm_row_index[i]] = -_INF
        # Columns of the primal guess.
        self._x_cols = np.arange(N + 1) * (nx + nw)
        self._w_cols = wk

        # Cost (14): diagonal Hessian and gradient, constant.
        h = np.zeros(self.nz)
        g = np.zeros(self.nz)
        for i in range(N):
            w = wk[i]
            h[w : w + n] = 2.0 * st.W_u
            h[w + n] = 2.0 * st.W_alpha
            g[w + n] = -2.0 * st.W_alpha
            h[w + n + 1] = 2.0 * st.slack_weight
            g[w + n + 1] = st.slack_linear
            h[w + n + 2] = 2.0 * st.W_beta
        h[h == 0.0] = 1e-9  # states: tiny regularisation keeps the Riccati recursion definite
        self.h, self.g = h, g
        self.H = ca.DM(ca.Sparsity.diag(self.nz), h)
        # HPIPM gets the QP without the variables that are fixed by their bounds (x_0 = the
        # current state, and the stage-0 slack xi_0 = 0): their columns times their values
        # move to the row bounds. The same QP, smaller: no zero-width boxes for the IPM.
        fixed = np.concatenate([np.arange(nx), [wk[0] + n + 1]])
        keep = np.ones(self.nz, dtype=bool)
        keep[fixed] = False
        kept_nz = keep[sp_cols]
        self._fixed_cols, self._keep_cols = fixed, np.flatnonzero(keep)
        self._kept_nz = np.flatnonzero(kept_nz)
        self._fixed_nz = np.flatnonzero(~kept_nz)
        self._fixed_nz_rows, self._fixed_nz_cols = sp_rows[~kept_nz], sp_cols[~kept_nz]
        new_col = np.cumsum(keep) - 1
        reduced = ca.Sparsity.triplet(
            self.nrows,
            int(keep.sum()),
            sp_rows[kept_nz].tolist(),
            new_col[sp_cols[kept_nz]].tolist(),
        )
        assert np.array_equal(np.array(reduced.row()), sp_rows[kept_nz])  # same CSC order
        self.solver = ca.conic(
            "nmpc_qp",
            "hpipm",
            {"h": ca.Sparsity.diag(int(keep.sum())), "a": reduced},
            {
                "N": N,
                "nx": [0] + [nx] * N,
                "nu": [nw - 1] + [nw] * (N - 1) + [0],
                "ng": ng,
                "inf": _INF,
                "error_on_fail": False,
                "print_problem": False,
                "hpipm": _HPIPM_OPTIONS,
            },
        )
        self._call = _BufferedCall(self.solver)
        self._call.inputs["h"][:] = h[keep]
        self._call.inputs["g"][:] = g[keep]
        self.ipopt: ca.Function | None = None
        self.ng = ng
        self.condensed: CondensedDaqp | None = None

    def new_qp(self, q: np.ndarray, s: float) -> _Qp:
        """Constant parts of a QP, with the current state ``x_0 = (q, s)`` fixed."""
        n = self.ctrl.n
        qp = _Qp(
            self._a_template.copy(),
            self._lba.copy(),
            np.zeros(self.nrows),
            self._lbx.copy(),
            self._ubx.copy(),
        )
        qp.lbx[:n] = qp.ubx[:n] = q
        qp.lbx[n] = qp.ubx[n] = s
        return qp

    def fill_dynamics(self, qp: _Qp, ds_ds, ds_da, rhs) -> None:
        """Linearised path-coordinate dynamics of every stage."""
        qp.a[self._i_ds_ds] = ds_ds
        qp.a[self._i_ds_da] = ds_da
        qp.lba[self._gap_s_rows] = qp.uba[self._gap_s_rows] = rhs

    def fill_path(self, qp: _Qp, dc_dq, dc_ds, dc_du, dc_da, dc_db, bound) -> None:
        """Path-preservation equalities (N, m) of every stage."""
        qp.a[self._i_dq] = dc_dq
        qp.a[self._i_ds] = dc_ds
        qp.a[self._i_du] = dc_du
        qp.a[self._i_da] = dc_da
        qp.a[self._i_db] = dc_db
        qp.lba[self._path_rows] = qp.uba[self._path_rows] = bound

    def fill_ssm(self, qp: _Qp, ssm: _SsmRows) -> None:
        """SSM rows: stage 0 all pairs (hard), later stages the ``M`` most constraining."""
        n, R = self.ctrl.n, self.ctrl.R
        coefficients, v_max, order = ssm.coefficients, ssm.limits, ssm.order
        S_h = order.shape[-1]
        first = np.take_along_axis(coefficients[0], order[0][..., None], axis=1)
        qp.a[self._i_ssm[0]] = first.reshape(R * S_h, n)
        qp.uba[self.ssm_row_index[0]] = np.take_along_axis(v_max[0], order[0], axis=1).ravel()
        if self.ctrl.N > 1 and self.M > 0:
            chosen = order[1:, :, : self.M]
            later = np.take_along_axis(coefficients[1:], chosen[..., None], axis=2)
            qp.a[self._i_ssm_later] = later.reshape(self.ctrl.N - 1, R * self.M, n)
            qp.uba[self._ssm_rows_later] = np.take_along_axis(v_max[1:], chosen, axis=2).reshape(
                self.ctrl.N - 1, R * self.M
            )

    def solve(self, qp: _Qp, U: np.ndarray, A_guess, Q, S):
        """Solve; ``(W (N, nw), status)`` with ``W`` None on failure."""
        ctrl = self.ctrl
        n = ctrl.n
        if ctrl.settings.solver != "ipopt" and ctrl.settings.qp_solver == "daqp":
            return self._solve_condensed(qp)  # warm from its working set: no primal guess
        z0 = np.zeros(self.nz)
        z0[self._x_cols[:, None] + np.arange(n)] = Q
        z0[self._x_cols + n] = S
        z0[self._w_cols[:, None] + np.arange(n)] = U
        z0[self._w_cols + n] = A_guess
        if ctrl.settings.solver == "ipopt":
            return self._solve_ipopt(qp, z0)
        call = self._call
        z_fixed = np.zeros(self.nz)
        z_fixed[self._fixed_cols] = qp.lbx[self._fixed_cols]
        shift = np.bincount(
            self._fixed_nz_rows,
            weights=qp.a[self._fixed_nz] * z_fixed[self._fixed_nz_cols],
            minlength=self.nrows,
        )
        keep = self._keep_cols
        for name, value in (
            ("a", qp.a[self._kept_nz]),
            ("lba", qp.lba - shift),
            ("uba", qp.uba - shift),
            ("lbx", qp.lbx[keep]),
            ("ubx", qp.ubx[keep]),
            ("x0", z0[keep]),
        ):
            call.inputs[name][:] = value
        call()
        stats = call.stats()
        if not stats.get("success", False):
            return None, f"qp_failed: {stats.get('return_status', 'unknown')}"
        z = z_fixed
        z[keep] = call.outputs["x"]
        return self._unpack(z), STATUS_OK

    def _solve_condensed(self, qp: _Qp):
        """The same QP condensed and solved by DAQP (:mod:`.qp_condensed`), warm started."""
        if self.condensed is None:
            c = self.ctrl
            structure = OcpStructure(c.N, c.nx, c.nw, tuple(self.ng[: c.N]))
            self.condensed = condensed_solver(structure, self.A_sparsity, self.h, self.g, _INF)
        result = self.condensed.solve(qp.a, qp.lba, qp.uba, qp.lbx, qp.ubx)
        return result.W, result.status

    def _unpack(self, z: np.ndarray) -> np.ndarray:
        nw = self.ctrl.nw
        return z[self._w_cols[:, None] + np.arange(nw)]

    def _solve_ipopt(self, qp: _Qp, z0: np.ndarray):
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
                    # Honour bounds exactly (default relaxes them by 1e-8 relative): a step on
                    # a joint limit must pass the stage-0 check like HPIPM's does.
                    "ipopt.bound_relax_factor": 0.0,
                    "ipopt.sb": "yes",
                    "error_on_fail": False,
                },
            )
        result = self.ipopt(
            x0=z0,
            p=ca.DM(self.A_sparsity, qp.a),
            lbg=qp.lba,
            ubg=qp.uba,
            lbx=qp.lbx,
            ubx=qp.ubx,
        )
        stats = self.ipopt.stats()
        if not stats.get("success", False):
            return None, f"ipopt_failed: {stats.get('return_status', 'unknown')}"
        return self._unpack(np.asarray(result["x"]).ravel()), STATUS_OK


class _BufferedCall:
    """A CasADi function evaluated on numpy arrays (``Function.buffer``): no DM per call.

    Converting numpy arrays to DM costs ~50 ns per value (a quarter of a millisecond for the
    nonzeros of ``A``); a buffer reads and writes the arrays in place. ``inputs[name]`` and
    ``outputs[name]`` hold the nonzeros of each argument (sparse ones in their CSC order).
    The buffer is made anew for every call: a conic's buffer evaluates correctly only once.
    """

    def __init__(self, function: ca.Function) -> None:
        self.function = function
        # At least one element each: an empty array has no buffer to bind.
        self.inputs = {
            function.name_in(i): np.zeros(max(function.nnz_in(i), 1))
            for i in range(function.n_in())
        }
        self.outputs = {
            function.name_out(i): np.zeros(max(function.nnz_out(i), 1))
            for i in range(function.n_out())
        }
        self._stats: dict = {}

    def __call__(self) -> None:
        buffer, trigger = self.function.buffer()
        for i, array in enumerate(self.inputs.values()):
            buffer.set_arg(i, memoryview(array))  # type: ignore[call-arg, arg-type]
        for i, array in enumerate(self.outputs.values()):
            array.fill(0.0)  # a regular call starts from zeros too
            buffer.set_res(i, memoryview(array))  # type: ignore[call-arg, arg-type]
        trigger()
        self._stats = buffer.stats()

    def stats(self) -> dict:
        """Statistics of the last call."""
        return self._stats
