"""The condensed QP solved by DAQP is the controller's QP, solved as well as HPIPM (issue 10).

Condensing eliminates the states through the dynamics rows; it must not change the QP. Checked
against independent solutions: the KKT system of the full (uncondensed) QP solved by numpy on
random equality-constrained OCPs, IPOPT on random OCPs with active inequalities, and HPIPM on
QPs recorded from a closed loop of the NMPC next to the elbow (the same QPs solved by both back
ends, DAQP warm started in the recorded order as in the controller).
"""

from __future__ import annotations

import copy
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import ssmcheck.control.nmpc as nmpc
from ssmcheck.cell import CellSettings
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.control.qp_condensed import CondensedDaqp, OcpStructure, QpSolution
from ssmcheck.control.scaling import ScalingController
from ssmcheck.human import load_human_trace
from ssmcheck.path import load_trajectory
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.closed_loop import run_closed_loop

ROOT = Path(__file__).resolve().parents[1]
INF = 1e8


# ----------------------------------------------------------------- random multistage QPs
def _random_ocp(rng, structure: OcpStructure, inequalities: bool):
    """A random full QP with the OCP structure, feasible by construction (the bounds are set
    around a random point z*): dense A, bounds, diagonal cost on the inputs."""
    N, nx, nw = structure.N, structure.nx, structure.nw
    nz, nrows = structure.nz, structure.nrows
    A = np.zeros((nrows, nz))
    z_star = np.zeros(nz)
    z_star[:nx] = rng.standard_normal(nx)
    row, rows = 0, []
    for k in range(N):
        xk = k * (nx + nw)
        P = np.eye(nx) + 0.1 * rng.standard_normal((nx, nx))
        Q = rng.standard_normal((nx, nw))
        A[row : row + nx, xk : xk + nx] = P
        A[row : row + nx, xk + nx : xk + nx + nw] = Q
        A[row : row + nx, xk + nx + nw : xk + 2 * nx + nw] = -np.eye(nx)
        z_star[xk + nx : xk + nx + nw] = rng.uniform(-0.5, 0.5, nw)
        b = rng.standard_normal(nx)
        z_star[xk + nx + nw : xk + 2 * nx + nw] = (
            P @ z_star[xk : xk + nx] + Q @ z_star[xk + nx : xk + nx + nw] - b
        )
        row += nx
        ng = structure.ng[k]
        A[row : row + ng, xk : xk + nx + nw] = rng.standard_normal((ng, nx + nw))
        rows.append((row, ng))
        row += ng
    value = A @ z_star
    lba, uba = value.copy(), value.copy()  # dynamics and equality rows hold at z*
    if inequalities:  # per stage: first row an equality, the others one-sided
        for first, ng in rows:
            lba[first + 1 : first + ng] = -INF
            uba[first + 1 : first + ng] += rng.uniform(0.0, 0.3, ng - 1)
    lbx, ubx = np.full(nz, -INF), np.full(nz, INF)
    lbx[:nx] = ubx[:nx] = z_star[:nx]
    h, g = np.zeros(nz), np.zeros(nz)
    for k in range(N):
        w = k * (nx + nw) + nx
        h[w : w + nw] = rng.uniform(0.5, 2.0, nw)
        g[w : w + nw] = 3.0 * rng.standard_normal(nw)
        if inequalities:
            lbx[w : w + nw], ubx[w : w + nw] = -1.0, 1.0
    return A, lba, uba, lbx, ubx, h, g


def _solver(structure, A, h, g):
    rows, cols = np.nonzero(A)
    return CondensedDaqp(structure, rows, cols, h, g, INF), A[rows, cols]


def _inputs(structure, z):
    N, nx, nw = structure.N, structure.nx, structure.nw
    return np.stack([z[k * (nx + nw) + nx : (k + 1) * (nx + nw)] for k in range(N)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_condensed_equals_the_kkt_solution_of_the_full_qp(seed):
    """Equality-constrained OCP (dynamics, stage equalities, x_0 fixed): the condensed DAQP
    solution equals the solution of the full QP's KKT system (numpy, all 143-style variables
    kept) to 1e-9."""
    rng = np.random.default_rng(seed)
    structure = OcpStructure(N=5, nx=3, nw=4, ng=(2, 1, 2, 1, 2))
    A, lba, uba, lbx, ubx, h, g = _random_ocp(rng, structure, inequalities=False)
    nz, nx = structure.nz, structure.nx
    # KKT of min 1/2 z'Hz + g'z s.t. A z = b, z[:nx] = x0 (states: no cost, kept as variables).
    E = np.vstack([A, np.eye(nz)[:nx]])
    e = np.concatenate([lba, lbx[:nx]])
    H = np.diag(h)
    K = np.block([[H, E.T], [E, np.zeros((len(e), len(e)))]])
    z = np.linalg.solve(K, np.concatenate([-g, e]))[:nz]
    solver, a = _solver(structure, A, h, g)
    result = solver.solve(a, lba, uba, lbx, ubx)
    assert result.status == "ok"
    np.testing.assert_allclose(result.W, _inputs(structure, z), atol=1e-9)


def _ipopt_full(A, lba, uba, lbx, ubx, h, g):
    z = ca.SX.sym("z", len(h))
    solver = ca.nlpsol(
        "full_qp",
        "ipopt",
        {"x": z, "f": 0.5 * ca.dot(ca.DM(h) * z, z) + ca.dot(ca.DM(g), z), "g": ca.DM(A) @ z},
        {
            "ipopt.print_level": 0,
            "print_time": False,
            "ipopt.tol": 1e-12,
            "ipopt.bound_relax_factor": 0.0,
            "ipopt.sb": "yes",
        },
    )
    result = solver(lbx=lbx, ubx=ubx, lbg=lba, ubg=uba, x0=np.zeros(len(h)))
    assert solver.stats()["success"]
    return np.asarray(result["x"]).ravel()


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_condensed_equals_ipopt_with_active_inequalities(seed):
    """With one-sided rows and input bounds (several active at the optimum), the condensed
    DAQP solution equals IPOPT's (tol 1e-12, bounds exact) on the full QP to 1e-6."""
    rng = np.random.default_rng(seed)
    structure = OcpStructure(N=4, nx=2, nw=3, ng=(4, 3, 3, 3))
    A, lba, uba, lbx, ubx, h, g = _random_ocp(rng, structure, inequalities=True)
    solver, a = _solver(structure, A, h, g)
    result = solver.solve(a, lba, uba, lbx, ubx)
    assert result.status == "ok"
    z = _ipopt_full(A, lba, uba, lbx, ubx, h, g)
    W = _inputs(structure, z)
    assert np.sum(np.isclose(np.abs(W), 1.0, atol=1e-6)) > 0, "no input bound active"
    np.testing.assert_allclose(result.W, W, atol=1e-6)


def test_infeasible_qp_reports_daqp_failure():
    """Two contradictory stage rows (c'w <= -1 and c'w >= 1): status names DAQP's exit flag,
    no inputs returned."""
    rng = np.random.default_rng(7)
    structure = OcpStructure(N=2, nx=2, nw=2, ng=(2, 0))
    A, lba, uba, lbx, ubx, h, g = _random_ocp(rng, structure, inequalities=False)
    A[3] = A[2]  # stage-0 rows 2 and 3 (after the 2 dynamics rows) now coincide
    lba[2], uba[2] = -INF, -1.0
    lba[3], uba[3] = 1.0, INF
    solver, a = _solver(structure, A, h, g)
    result = solver.solve(a, lba, uba, lbx, ubx)
    assert result.W is None
    assert result.status.startswith("qp_failed: daqp exitflag -")


def test_structure_violations_are_refused():
    """A nonzero coupling stage 0 to stage 1's inputs, or a cost on a state, is refused (the
    elimination would silently drop it)."""
    rng = np.random.default_rng(8)
    structure = OcpStructure(N=3, nx=2, nw=2, ng=(1, 1, 1))
    A, _, _, _, _, h, g = _random_ocp(rng, structure, inequalities=False)
    coupled = A.copy()
    coupled[2, 4 + 2] = 1.0  # stage-0 constraint row touching w_1
    with pytest.raises(ValueError, match="outside the OCP structure"):
        _solver(structure, coupled, h, g)
    h_state = h.copy()
    h_state[4] = 1.0  # x_1
    with pytest.raises(ValueError, match="inputs only"):
        _solver(structure, A, h_state, g)


# ------------------------------------------------------------- recorded closed-loop QPs
@pytest.fixture(scope="module")
def recorded():
    """QPs of 2.4 s of closed loop (RTI + HPIPM, N = 8) with the arm reaching the elbow."""
    robot = load_robot("panda")
    trajectory = load_trajectory(ROOT / "trajectories" / "reel_insertion_panda.yaml")
    human = load_human_trace(ROOT / "human_traces" / "elbow_hinder.csv")
    cell = CellSettings()
    problem = ControlProblem(
        robot=robot,
        path=trajectory.path,
        timing=trajectory.timing,
        ssm=cell.ssm.parameters(),
        dt=cell.control_period,
    )
    ctrl = NmpcController(problem, MpcSettings(horizon=8, qp_solver="hpipm"))
    qps = []
    original = nmpc._QpLayout.solve

    def spy(self, qp, *args):
        result = original(self, qp, *args)
        qps.append((self, copy.deepcopy(qp), args, result))
        return result

    nmpc._QpLayout.solve = spy
    try:
        run_closed_loop(
            problem,
            ctrl,
            human,
            trajectory.start_configuration(robot),
            latency=cell.sensor_latency,
            gap_policy=cell.gaps.policy(),
            timeout=2.4,
        )
    finally:
        nmpc._QpLayout.solve = original
    return ctrl, qps


def _full_point(layout, qp, W):
    """States from the dynamics rows of the dense A (forward substitution), inputs W."""
    ctrl = layout.ctrl
    N, nx, nw = ctrl.N, ctrl.nx, ctrl.nw
    A = np.zeros((layout.nrows, layout.nz))
    rows = np.array(layout.A_sparsity.row())
    cols = np.repeat(np.arange(layout.nz), np.diff(np.array(layout.A_sparsity.colind())))
    A[rows, cols] = qp.a
    z = np.zeros(layout.nz)
    z[:nx] = qp.lbx[:nx]
    for k in range(N):
        xk, g0 = k * (nx + nw), layout.row_offsets[k]
        z[xk + nx : xk + nx + nw] = W[k]
        gap = slice(g0, g0 + nx)
        z[xk + nx + nw : xk + 2 * nx + nw] = (
            A[gap, xk : xk + nx + nw] @ z[xk : xk + nx + nw] - qp.lba[gap]
        )
    return A, z


def test_daqp_and_hpipm_agree_on_recorded_qps(recorded):
    """On every recorded QP (HPIPM's are the controller's): DAQP's inputs are feasible to 1e-9,
    its cost is at most HPIPM's + 1e-9 relative (DAQP solves the QP exactly; HPIPM stops at
    its residual tolerances), and the executed command u_0, alpha_0 agrees within 2e-4 rad/s
    and 1e-5. The command tolerance is loose because the QP is flat: W_alpha = 1e4 against
    W_u = 0.1 lets u move by ~1e-4 rad/s for a cost change of 1e-7 (seen: 8.6e-5 rad/s, with
    DAQP's cost the lower and IPOPT at tol 1e-10 on HPIPM's side)."""
    ctrl, qps = recorded
    layout = qps[0][0]
    assert all(entry[0] is layout for entry in qps), "one layout (fixed human capsules)"
    nx, nw, n = ctrl.nx, ctrl.nw, ctrl.n
    structure = OcpStructure(ctrl.N, nx, nw, tuple(layout.ng[: ctrl.N]))
    solver = nmpc.condensed_solver(structure, layout.A_sparsity, layout.h, layout.g, nmpc._INF)
    w_cols = np.concatenate([k * (nx + nw) + nx + np.arange(nw) for k in range(ctrl.N)])
    worst_u = worst_alpha = 0.0
    active_ssm = 0
    solved = [entry for entry in qps if entry[3][1] == "ok"]
    # HPIPM stops at its iteration limit on a few QPs with the period-bound rows of stage 0
    # (issue 9); the controller then executes the certified fallback. Compare where it solved.
    assert len(solved) >= 0.9 * len(qps), (len(solved), len(qps))
    for _, qp, _, (W_h, _) in solved:
        result = solver.solve(qp.a, qp.lba, qp.uba, qp.lbx, qp.ubx)
        assert result.status == "ok"
        A, z = _full_point(layout, qp, result.W)
        g_rows = A @ z
        lo, hi = np.maximum(qp.lba, -nmpc._INF), np.minimum(qp.uba, nmpc._INF)
        assert np.all(g_rows >= lo - 1e-9) and np.all(g_rows <= hi + 1e-9)
        assert np.all(z >= qp.lbx - 1e-9) and np.all(z <= qp.ubx + 1e-9)
        active_ssm += int(np.sum(np.isclose(g_rows, hi, atol=1e-9) & (qp.lba <= -nmpc._INF)))

        def cost(W):
            w = W.ravel()
            return 0.5 * np.dot(layout.h[w_cols] * w, w) + np.dot(layout.g[w_cols], w)

        assert cost(result.W) <= cost(W_h) + 1e-9 * abs(cost(W_h))
        worst_u = max(worst_u, float(np.max(np.abs(result.W[0, :n] - W_h[0, :n]))))
        worst_alpha = max(worst_alpha, abs(result.W[0, n] - W_h[0, n]))
    assert active_ssm > 0, "no SSM row active: the recording does not test the constraints"
    assert worst_u < 2e-4 and worst_alpha < 1e-5, (worst_u, worst_alpha)


def test_warm_start_needs_fewer_iterations_than_cold_solves(recorded):
    """Kept between steps, the DAQP model starts from the previous working set: over the
    recorded QPs it needs fewer iterations in total than solving each QP from scratch."""
    ctrl, qps = recorded
    layout = qps[0][0]
    structure = OcpStructure(ctrl.N, ctrl.nx, ctrl.nw, tuple(layout.ng[: ctrl.N]))
    warm = nmpc.condensed_solver(structure, layout.A_sparsity, layout.h, layout.g, nmpc._INF)
    cold = nmpc.condensed_solver(structure, layout.A_sparsity, layout.h, layout.g, nmpc._INF)
    warm_iterations = cold_iterations = 0
    for _, qp, _, _ in qps:
        warm_iterations += warm.solve(qp.a, qp.lba, qp.uba, qp.lbx, qp.ubx).iterations
        cold._model = None  # a fresh DAQP workspace: no working set to start from
        cold_iterations += cold.solve(qp.a, qp.lba, qp.uba, qp.lbx, qp.ubx).iterations
    assert warm_iterations < cold_iterations / 2, (warm_iterations, cold_iterations)


def test_daqp_failure_gives_safe_stop_after_a_cold_retry(recorded, monkeypatch):
    """When DAQP reports a failure (also on the retry), the controller returns the baseline's
    certified command with DAQP's status in its own, and the next step starts cold."""
    ctrl, qps = recorded
    problem = ctrl.problem
    daqp_ctrl = NmpcController(problem, MpcSettings(horizon=8))
    assert daqp_ctrl.settings.qp_solver == "daqp", "DAQP is the default back end"
    _, qp, _, _ = qps[100]
    calls = []

    def failing(self, *args):
        calls.append(1)
        return QpSolution(None, "qp_failed: daqp exitflag -4", 0)

    t = 100 * problem.dt
    q, s = qp.lbx[: ctrl.n], float(qp.lbx[ctrl.n])
    human = load_human_trace(ROOT / "human_traces" / "elbow_hinder.csv")
    cell = CellSettings()
    measurement = human.measure(t, cell.sensor_latency, cell.gaps.policy())
    assert daqp_ctrl.command(t, q, s, measurement).status == "ok"
    monkeypatch.setattr(CondensedDaqp, "solve", failing)
    command = daqp_ctrl.command(t, q, s, measurement)
    # The NMPC then executes the baseline's certified command (issue 9), naming the failure.
    assert command.status == "fallback (qp_failed: daqp exitflag -4)"
    reference = ScalingController(problem).command(t, q, s, measurement)
    np.testing.assert_array_equal(command.u, reference.u)
    assert command.alpha == reference.alpha
    assert len(calls) == 2, "one retry from the cold guess"
    assert daqp_ctrl._guess_U is None
