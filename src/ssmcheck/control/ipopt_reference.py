"""The NMPC's optimal control problem solved by IPOPT, once per period: the speed reference.

What a user of CasADi would write for the same controller: the OCP of :mod:`.nmpc` as one
nonlinear program (``casadi.nlpsol`` with IPOPT, default tolerances, exact Hessian), built once
and solved once per control period from the previous solution shifted by one stage. Nonlinear
in the joint positions of every stage: the forward kinematics of the path equalities and the
capsule Jacobians of the SSM rows. Fixed per period, as in the RTI step and the paper (its
``J_r``): the SSM pairs chosen, their normals, closest-point parameters ``sigma`` and bounds
``v_max`` (from the predicted human and the rolled-out guess), and the path coordinate's
dynamics linearised at the guess (exact for constant timing). Same bounds, cost, slack and
stage-0 checks as the RTI controller. Position tasks (m = 3) only.
"""

from __future__ import annotations

import inspect
import time

import casadi as ca
import numpy as np

from ssmcheck.control.base import STATUS_OK
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import HumanCapsules
from ssmcheck.robot.casadi_kinematics import CasadiKinematics

_PATH_SAMPLES = 2001  # x_des(s) as a linear interpolant on this many samples (exact for lines)


class IpoptReference(NmpcController):
    """Closed-loop NMPC whose every period is one warm-started IPOPT solve of the OCP."""

    def __init__(self, problem: ControlProblem, settings: MpcSettings | None = None) -> None:
        super().__init__(problem, settings)
        if self.m != 3:
            raise ValueError("the IPOPT reference supports position tasks (m = 3) only")
        self._kin = CasadiKinematics(problem.robot)
        self._nlps: dict[int, _Nlp] = {}
        self._guess_z: np.ndarray | None = None
        self.last_solve_seconds = 0.0  # wall time of the last IPOPT call [s]

    def _solve(self, t: float, q: np.ndarray, s: float, human: HumanCapsules):
        """One IPOPT solve of the OCP from the shifted previous solution."""
        N, n = self.N, self.n
        U, A, B = self._initial_guess(q, s)
        Q, S = self._rollout(q, s, U, A)
        lin = self.lineariser.evaluate(Q)
        S_h = len(human.radius[0]) if human.radius.ndim == 2 else 0
        layout = self._layout(S_h)
        nlp = self._nlps.get(S_h)
        if nlp is None:
            nlp = self._nlps[S_h] = _Nlp(self, layout, S_h)
        ssm = self._rows(t, human, lin, Q, U[0])
        p = self.problem
        ds = np.array([p.predict_s_jacobian(S[k], A[k]) for k in range(N)]).reshape(N, 2)
        s_rhs = ds[:, 0] * S[:N] + ds[:, 1] * A - S[1:]
        qp = layout.new_qp(q, s)
        params, v_max = nlp.parameters(ds, s_rhs, ssm)
        z0 = self._warm_start(layout, Q, S, U, A, B)
        start = time.perf_counter()
        lbg, ubg = nlp.bounds(s_rhs, v_max)
        result = nlp.solver(x0=z0, p=params, lbx=qp.lbx, ubx=qp.ubx, lbg=lbg, ubg=ubg)
        self.last_solve_seconds = time.perf_counter() - start
        stats = nlp.solver.stats()
        if not stats.get("success", False):
            self._guess_U = self._guess_z = None
            return None, 0.0, f"ipopt_failed: {stats.get('return_status', 'unknown')}", ()
        z = np.asarray(result["x"]).ravel()
        W = z[layout._w_cols[:, None] + np.arange(self.nw)]
        U, A, B = W[:, :n], np.clip(W[:, n], 0, 1), np.clip(W[:, n + 2], 0, 1)
        u0, alpha0 = U[0].copy(), float(A[0])
        checked = self._check_stage0(q, s, u0, alpha0, ssm, human)
        status, pairs_log = checked[:2]
        if len(checked) == 4:  # the controller also returns the certified part it executes
            u0, alpha0 = checked[2], float(checked[3])
        if status != STATUS_OK:
            self._guess_U = self._guess_z = None
            return None, 0.0, status, ()
        self._guess_U, self._guess_alpha, self._guess_beta = U.copy(), A.copy(), B.copy()
        self._guess_z = z
        return u0, alpha0, STATUS_OK, pairs_log

    def _rows(self, t, human, lin, Q, u_guess):
        """The RTI controller's SSM rows for this step (stage 0 linearised around ``u_guess``
        where the controller's rows take one)."""
        if len(inspect.signature(self._ssm_rows).parameters) == 3:
            return self._ssm_rows(t, human, lin)
        return self._ssm_rows(t, human, lin, Q, u_guess)

    def _warm_start(self, layout, Q, S, U, A, B) -> np.ndarray:
        """The previous solution shifted by one stage (or the rollout of the cold guess)."""
        nx, nw, n = self.nx, self.nw, self.n
        stride = nx + nw
        if self._had_warm_start and self._guess_z is not None:
            z = self._guess_z
            return np.concatenate([z[stride:], z[-(nw + nx) :]])
        z0 = np.zeros(layout.nz)
        x_cols = np.arange(self.N + 1) * stride
        z0[x_cols[:, None] + np.arange(n)] = Q
        z0[x_cols + n] = S
        w_cols = x_cols[:-1] + nx
        z0[w_cols[:, None] + np.arange(n)] = U
        z0[w_cols + n] = A
        z0[w_cols + n + 2] = B
        return z0


class _Nlp:
    """The symbolic OCP for one number of human capsules, and its IPOPT solver."""

    def __init__(self, ctrl: IpoptReference, layout, S_h: int) -> None:
        N, n, nx, nw, R = ctrl.N, ctrl.n, ctrl.nx, ctrl.nw, ctrl.R
        p = ctrl.problem
        self.N, self.R, self.S_h, self.M = N, R, S_h, layout.M
        stride = nx + nw
        z = ca.SX.sym("z", layout.nz)
        x = [z[k * stride : k * stride + nx] for k in range(N + 1)]
        w = [z[k * stride + nx : (k + 1) * stride] for k in range(N)]
        # Path x_des(s), continued along the end tangent past s_max (prediction only).
        s_top = p.s_max + (N + 2) * p.dt * float(
            np.max(p.timing.sdot_hat(np.linspace(0.0, p.s_max, 200)))
        )
        grid = np.linspace(0.0, s_top, _PATH_SAMPLES)
        inside = np.minimum(grid, p.s_max)
        points = p.path.position(inside) + np.outer(grid - inside, p.path.tangent(p.s_max))
        x_des = [ca.interpolant(f"x_des_{i}", "linear", [grid], points[:, i]) for i in range(3)]
        robot = p.robot
        q_sym = ca.SX.sym("q", n)
        _, position = ctrl._kin.task_pose(q_sym)
        jac0, jac1 = [], []
        for capsule in robot.capsules:
            for local, out in ((capsule.p0, jac0), (capsule.p1, jac1)):
                point = ctrl._kin.point_position(
                    q_sym, capsule.joint_id, ca.DM(np.asarray(local, float))
                )
                out.append(ca.jacobian(point, q_sym))
        kin = ca.Function(
            "stage_kinematics", [q_sym], [position, *jac0, *jac1], {"cse": True}
        )  # FK(q) and the endpoint Jacobians of every robot capsule
        # Parameters: s dynamics (N, 2); stage-0 SSM rows as numbers (q_0 is fixed: its rows
        # are linear in u_0), (R S_h, n); later stages per row (sigma, n_x, n_y, n_z).
        self.rows_per_stage = [R * S_h] + [R * self.M] * (N - 1) if S_h else [0] * N
        n_later = sum(self.rows_per_stage[1:])
        rows0 = self.rows_per_stage[0]
        par = ca.SX.sym("p", 2 * N + rows0 * n + 4 * n_later)
        g_dyn, g_path, g_ssm = [], [], []
        err = []
        stage = [kin(x[k][:n]) for k in range(N + 1)]
        for k in range(N + 1):
            s_k = x[k][n]
            des = ca.vertcat(*[f(s_k) for f in x_des])
            err.append(des - stage[k][0])
        offset = 2 * N
        if rows0:
            G0 = ca.reshape(par[offset : offset + rows0 * n], n, rows0).T  # row-major rows
            g_ssm.append(ca.mtimes(G0, w[0][:n]))
            offset += rows0 * n
        for k in range(N):
            u, alpha, xi, beta = w[k][:n], w[k][n], w[k][n + 1], w[k][n + 2]
            g_dyn.append(x[k][:n] + p.dt * u - x[k + 1][:n])
            g_dyn.append(par[k] * x[k][n] + par[N + k] * alpha - x[k + 1][n])
            g_path.append(err[k + 1] - beta * err[k])
            per_capsule = self.rows_per_stage[k] // R if R and k > 0 else 0
            for i in range(R):
                J0, J1 = stage[k][1 + i], stage[k][1 + R + i]
                for _ in range(per_capsule):
                    sigma = par[offset]
                    normal = par[offset + 1 : offset + 4]
                    offset += 4
                    J_c = (1 - sigma) * J0 + sigma * J1
                    g_ssm.append(ca.dot(normal, ca.mtimes(J_c, u)) - xi)
        g = ca.vertcat(*g_dyn, *g_path, *g_ssm)
        self._n_dyn, self._n_path = N * nx, N * 3
        objective = 0.5 * ca.dot(ca.DM(layout.h) * z, z) + ca.dot(ca.DM(layout.g), z)
        self.solver = ca.nlpsol(
            "ssmcheck_ipopt_reference",
            "ipopt",
            {"x": z, "p": par, "f": objective, "g": g},
            {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes"},
        )

    def parameters(self, ds: np.ndarray, s_rhs: np.ndarray, ssm) -> tuple[np.ndarray, np.ndarray]:
        """Parameter vector and the SSM rows' bounds ``v_max`` [m/s], rows as in the RTI QP."""
        N, M = self.N, self.M
        if ssm is None:
            return np.concatenate([ds[:, 0], ds[:, 1]]), np.zeros(0)
        geometry, order = ssm.geometry, ssm.order
        limits = getattr(ssm, "limits", geometry.v_max)  # the rows' right-hand sides [m/s]
        first = np.take_along_axis(ssm.coefficients[0], order[0][..., None], axis=1)
        chunks = [first.ravel()]  # (R, S_h, n) rows of stage 0, as the RTI QP orders them
        bounds = [np.take_along_axis(limits[0], order[0], axis=1).ravel()]
        for k in range(1, N):
            chosen = order[k][:, :M]  # (R, M)
            sigma = np.take_along_axis(geometry.sigma[k], chosen, axis=1)
            normal = np.take_along_axis(geometry.normal[k], chosen[..., None], axis=1)
            chunks.append(np.concatenate([sigma[..., None], normal], axis=-1).ravel())
            bounds.append(np.take_along_axis(limits[k], chosen, axis=1).ravel())
        return np.concatenate([ds[:, 0], ds[:, 1], *chunks]), np.concatenate(bounds)

    def bounds(self, s_rhs: np.ndarray, v_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row bounds: dynamics and path equalities; SSM rows ``<= v_max`` [m/s]."""
        rhs = np.zeros((self.N, self._n_dyn // self.N))
        rhs[:, -1] = s_rhs
        equal = np.concatenate([rhs.ravel(), np.zeros(self._n_path)])
        return (
            np.concatenate([equal, np.full(len(v_max), -np.inf)]),
            np.concatenate([equal, v_max]),
        )
