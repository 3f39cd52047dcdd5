"""The NMPC's fast paths compute what the straightforward formulation computes (issue 4).

The controller's step was made faster (scalar timing, a lean capsule-distance copy, one
vectorised QP assembly, buffers instead of DM conversions, optional compiled linearisation).
Each fast piece is checked here against an independent, plain reference: :class:`Timing`
itself, ``pairwise_capsule_distance`` of the geometry module, pinocchio, a per-stage loop
that builds the QP row by row, and IPOPT solving the same QP. Failure handling: a failing QP
gives the safe stop, and a corrupted QP result is rejected by the stage-0 checks.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ssmcheck.control.nmpc as nmpc
from ssmcheck.cell import CellSettings
from ssmcheck.control import codegen
from ssmcheck.control.capsule_pairs import pairwise_distances
from ssmcheck.control.capsule_pairs_c import compiled_pairwise_distances
from ssmcheck.control.linearisation import Lineariser
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.control.scalar_timing import ScalarTiming
from ssmcheck.control.scaling import ScalingController
from ssmcheck.control.ssm_geometry import pair_geometry
from ssmcheck.geometry.capsule_distance import pairwise_capsule_distance
from ssmcheck.human import load_human_trace, predict
from ssmcheck.iso15066.ssm import max_approach_speed
from ssmcheck.path import TaskPath, load_trajectory
from ssmcheck.path.timing import constant_timing, csv_timing, toppra_timing
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.closed_loop import run_closed_loop

ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def case():
    """Panda reel insertion, the arm reaching the elbow (v_max = 0 from 1.6 s): 2 s closed loop."""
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
    q0 = trajectory.start_configuration(robot)
    loop = run_closed_loop(
        problem,
        NmpcController(problem),
        human,
        q0,
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=2.0,
    )
    table = loop.table
    q_cols = [f"q.{name}" for name in robot.joint_names]
    states = [
        (float(row["t"]), row[q_cols].to_numpy(float), float(row["s"]))
        for _, row in table.iterrows()
    ]
    return {
        "robot": robot,
        "problem": problem,
        "human": human,
        "cell": cell,
        "states": states[:-1],
        "table": table,
    }


def _measure(case, t):
    cell = case["cell"]
    return case["human"].measure(t, cell.sensor_latency, cell.gaps.policy())


# ------------------------------------------------------------------------ scalar timing
def _timings():
    """Constant, toppra (curved path, rest to rest) and csv profiles."""
    line = TaskPath("position", np.array([[0.4, 0.0, 0.4], [0.7, 0.0, 0.4]]))
    curve = TaskPath(
        "position", np.array([[0.4, 0.0, 0.4], [0.5, 0.1, 0.45], [0.65, 0.05, 0.4], [0.7, 0, 0.5]])
    )
    samples_s = np.array([0.0, 0.05, 0.12, 0.2, 0.3])
    samples_t = np.array([1.0, 1.6, 2.1, 3.4, 4.0])
    return {
        "constant": constant_timing(line.length, 0.05),
        "toppra": toppra_timing(curve, max_speed=0.2, max_acceleration=0.5),
        "csv": csv_timing(samples_s, samples_t),
    }


@pytest.mark.parametrize("kind", ["constant", "toppra", "csv"])
def test_scalar_timing_equals_timing_bit_for_bit(kind):
    """ScalarTiming's sdot_hat, time_at, s_at and advance equal Timing's to the last bit,
    at random points, at every knot, at both ends and outside [0, length]."""
    timing = _timings()[kind]
    fast = ScalarTiming(timing)
    rng = np.random.default_rng(7)
    L, T = timing.length, timing.nominal_duration
    s_values = np.concatenate(
        [rng.uniform(-0.1 * L, 1.1 * L, 300), timing.knots_s, [0.0, L, -1.0, L + 1.0]]
    )
    t_values = np.concatenate(
        [rng.uniform(-0.1 * T, 1.1 * T, 300), timing.knots_t, [0.0, T, -1.0, T + 1.0]]
    )
    for s in s_values:
        assert fast.sdot_hat(s) == float(timing.sdot_hat(s)), f"sdot_hat({s!r})"
        assert fast.time_at(s) == float(timing.time_at(s)), f"time_at({s!r})"
        for alpha in (0.0, 0.37, 1.0):
            expected = float(timing.advance(s, alpha, 0.01))
            assert fast.advance(s, alpha, 0.01) == expected, f"advance({s!r}, {alpha})"
    for t in t_values:
        assert fast.s_at(t) == float(timing.s_at(t)), f"s_at({t!r})"


def test_predict_s_follows_its_definition(case):
    """predict_s is Timing.advance inside the path, and continues at the end speed
    sdot_hat(s_max) past s_max (also for the part of a step that crosses s_max)."""
    p = case["problem"]
    timing, dt = p.timing, p.dt
    s_max = p.s_max
    v_end = float(timing.sdot_hat(s_max))
    for s, alpha in [(0.1, 0.9), (0.0, 1.0), (s_max - 1e-4, 1.0), (s_max, 0.5), (s_max + 0.01, 1)]:
        remaining = float(timing.time_at(s_max) - timing.time_at(min(s, s_max)))
        if s >= s_max:
            expected = s + dt * alpha * v_end
        elif dt * alpha <= remaining:
            expected = float(timing.advance(s, alpha, dt))
        else:
            expected = s_max + (dt * alpha - remaining) * v_end
        assert p.predict_s(s, alpha) == pytest.approx(expected, abs=1e-15), (s, alpha)
        assert p.next_s_fast(s, alpha) == float(timing.advance(s, alpha, dt))


def test_vectorised_task_errors_equal_the_scalar_ones(case):
    """task_errors / task_tangents at K stages equal task_error / task_tangent stage by
    stage, including stages past s_max (end-tangent extension)."""
    p, robot = case["problem"], case["robot"]
    s = np.array([0.0, 0.1, 0.25, p.s_max, p.s_max + 0.003])
    q = [state[1] for state in case["states"][:5]]
    poses = [robot.task_pose(qi) for qi in q]
    positions = np.array([pose.translation for pose in poses])
    rotations = np.array([pose.rotation for pose in poses])
    errors = p.task_errors(positions, rotations, s)
    tangents = p.task_tangents(s)
    for k in range(len(s)):
        np.testing.assert_allclose(
            errors[k], p.task_error(positions[k], rotations[k], s[k]), rtol=0, atol=1e-15
        )
        np.testing.assert_allclose(tangents[k], p.task_tangent(s[k]), rtol=0, atol=1e-15)


# ----------------------------------------------------------------------- capsule pairs
def _capsule_cases():
    """Random, sphere, colinear-touching, crossing, grid-snapped (ties) and NaN capsules."""
    rng = np.random.default_rng(3)
    for trial in range(120):
        N, R, S = rng.integers(1, 4), rng.integers(1, 6), rng.integers(1, 4)
        rp0, rp1 = rng.normal(size=(N, R, 3)), rng.normal(size=(N, R, 3))
        hp0, hp1 = rng.normal(size=(N, S, 3)), rng.normal(size=(N, S, 3))
        kind = trial % 5
        if kind == 1:  # robot capsules that are spheres
            rp1 = rp0.copy()
        elif kind == 2:  # human segments on the robot's first segment (colinear, touching)
            hp0, hp1 = np.repeat(rp0[:, :1], S, axis=1), np.repeat(rp1[:, :1], S, axis=1)
        elif kind == 3:  # a human segment crossing the first robot segment at its midpoint
            mid = 0.5 * (rp0[:, 0] + rp1[:, 0])
            hp0[:, 0] = mid
            hp1[:, 0] = mid + np.cross(rp1[:, 0] - rp0[:, 0], [0.0, 0.0, 1.0])
        elif kind == 4:  # coarse grid: parallel segments and equal candidates
            rp0, rp1, hp0, hp1 = (np.round(x, 0) for x in (rp0, rp1, hp0, hp1))
        if trial % 31 == 0:
            hp0[0, 0, 1] = np.nan
        yield trial, rp0, rp1, rng.uniform(0.0, 0.1, R), hp0, hp1, rng.uniform(0.0, 0.1, (N, S))


def _assert_same_as_geometry_module(distances):
    for trial, rp0, rp1, rr, hp0, hp1, hr in _capsule_cases():
        reference = pairwise_capsule_distance(rp0, rp1, rr, hp0, hp1, hr)
        distance, normal, sa, sb = distances(rp0, rp1, rr, hp0, hp1, hr)
        for name, got, want in (
            ("distance", distance, reference.distance),
            ("normal", normal, reference.normal),
            ("sa", sa, reference.sa),
            ("sb", sb, reference.sb),
        ):
            assert got.shape == want.shape, f"trial {trial}: {name}"
            assert np.array_equal(got, want, equal_nan=True), f"trial {trial}: {name}"


def test_capsule_pairs_equal_geometry_module_bit_for_bit():
    """The controller's lean pairwise distance equals pairwise_capsule_distance exactly
    (distance, normal, both parameters) on random, degenerate, crossing, colinear,
    tie-prone and non-finite capsules."""
    _assert_same_as_geometry_module(pairwise_distances)


@pytest.mark.slow
def test_compiled_capsule_pairs_equal_geometry_module_bit_for_bit(monkeypatch, tmp_path):
    """The gcc-compiled capsule-distance kernel equals pairwise_capsule_distance exactly on
    the same cases (no fused multiply-add, same operation order and tie rule)."""
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        kernel = compiled_pairwise_distances()
    assert kernel is not None
    _assert_same_as_geometry_module(kernel)


def test_capsule_kernel_falls_back_to_numpy_with_warning(monkeypatch, tmp_path):
    """Without the compiler the kernel is not available: a warning names the compiler and
    the controller keeps the numpy distances."""
    monkeypatch.setattr(codegen, "COMPILER", "no-such-compiler-ssmcheck")
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path))
    with pytest.warns(RuntimeWarning, match="capsule-distance kernel.*no-such-compiler"):
        assert compiled_pairwise_distances() is None


# ------------------------------------------------------------------------- lineariser
def test_lineariser_matches_pinocchio_on_consecutive_calls(case):
    """Task pose, task Jacobian (finite differences of pinocchio's FK) and capsule
    endpoints from Lineariser.evaluate match pinocchio, on two consecutive calls with
    different guesses (the numpy buffers are reused correctly)."""
    robot = case["robot"]
    lin = Lineariser(robot, 3, 3)
    rng = np.random.default_rng(0)
    q_base = case["states"][0][1]
    for _ in range(2):
        Q = q_base + 0.2 * rng.normal(size=(3, robot.nq))
        out = lin.evaluate(Q)
        for k in range(3):
            pose = robot.task_pose(Q[k])
            np.testing.assert_allclose(out.position[k], pose.translation, atol=1e-12)
            np.testing.assert_allclose(out.rotation[k], pose.rotation, atol=1e-12)
            h = 1e-7
            fd = np.column_stack(
                [
                    (robot.task_pose(Q[k] + h * e).translation - pose.translation) / h
                    for e in np.eye(robot.nq)
                ]
            )
            np.testing.assert_allclose(out.J_task[k], fd, atol=1e-6)
            data = robot.model.createData()
            pin.forwardKinematics(robot.model, data, Q[k])
            for r, capsule in enumerate(robot.capsules):
                placement = data.oMi[capsule.joint_id]
                for local, got in ((capsule.p0, out.capsule_p0), (capsule.p1, out.capsule_p1)):
                    want = placement.act(np.asarray(local, dtype=float))
                    np.testing.assert_allclose(got[k, r], want, atol=1e-12)


# ---------------------------------------------------------------------------- QP data
def _reference_qp(ctrl: NmpcController, t, q, s, human, U, A, B):
    """The QP of one RTI step built stage by stage and row by row (dense), as formulated
    in the NMPC's docstring, from the problem's scalar functions."""
    p, st = ctrl.problem, ctrl.settings
    N, n, m, dt, R = ctrl.N, ctrl.n, ctrl.m, p.dt, ctrl.R
    nx, nw = n + 1, n + 3
    Q = np.zeros((N + 1, n))
    S = np.zeros(N + 1)
    Q[0], S[0] = q, s
    for k in range(N):
        Q[k + 1] = Q[k] + dt * U[k]
        S[k + 1] = p.predict_s(S[k], A[k])
    lin = ctrl.lineariser.evaluate(Q)
    S_h = human.radius.shape[-1]
    M = min(st.pairs_per_capsule, S_h)
    pred = predict(human, t + dt * np.arange(N))
    rho_h = p.human.v_h_max * (t + dt - human.t[0])  # [m] human reach over the held period
    geo = pair_geometry(
        lin.capsule_p0[:N],
        lin.capsule_p1[:N],
        ctrl.robot_radius,
        pred.p0,
        pred.p1,
        pred.radius,
        pred.v0,
        pred.v1,
        p.ssm,
        st.human_margin + rho_h,
        v_h_floor=np.full((N, S_h), p.human.v_h_max),
    )
    stage0 = _reference_stage0_rows(ctrl, t, q, human, lin, U[0])
    geo_v_max = np.array(geo.v_max)
    geo_v_max[0] = stage0[1]
    rows, lba, uba = [], [], []
    nz = N * (nx + nw) + nx

    def row():
        r = np.zeros(nz)
        rows.append(r)
        return r

    for k in range(N):
        xk, wk, xk1 = k * (nx + nw), k * (nx + nw) + nx, (k + 1) * (nx + nw)
        ds_ds, ds_da = p.predict_s_jacobian(S[k], A[k])
        for i in range(n):  # q_{k+1} = q_k + dt u_k
            r = row()
            r[xk + i], r[wk + i], r[xk1 + i] = 1.0, dt, -1.0
            lba.append(0.0)
            uba.append(0.0)
        r = row()  # s dynamics, linearised
        r[xk + n], r[wk + n], r[xk1 + n] = ds_ds, ds_da, -1.0
        lba.append(ds_ds * S[k] + ds_da * A[k] - S[k + 1])
        uba.append(lba[-1])
        e0 = p.task_error(lin.position[k], lin.rotation[k], S[k])
        e1 = p.task_error(lin.position[k + 1], lin.rotation[k + 1], S[k + 1])
        t0, t1 = p.task_tangent(S[k]), p.task_tangent(S[k + 1])
        J0, J1 = lin.J_task[k], lin.J_task[k + 1]
        for i in range(m):  # e(x_{k+1}) - beta_k e(x_k) = 0, linearised
            r = row()
            r[xk : xk + n] = -J1[i] + B[k] * J0[i]
            r[xk + n] = t1[i] * ds_ds - B[k] * t0[i]
            r[wk : wk + n] = -dt * J1[i]
            r[wk + n] = t1[i] * ds_da
            r[wk + n + 2] = -e0[i]
            z = np.concatenate([Q[k], [S[k]], U[k], [A[k], 0.0, B[k]]])
            value = e1[i] - B[k] * e0[i]
            lba.append(r[xk : xk + nx + nw] @ z - value)
            uba.append(lba[-1])
        for i in range(R):  # SSM rows, most constraining human capsules first
            key = geo_v_max[k, i] + 1e-9 * geo.d[k, i]
            for j in np.argsort(key)[: (S_h if k == 0 else M)]:
                sig = geo.sigma[k, i, j]
                Jc = (1 - sig) * lin.J_p0[k, i] + sig * lin.J_p1[k, i]
                r = row()
                r[wk : wk + n] = stage0[0][i, j] if k == 0 else geo.normal[k, i, j] @ Jc
                if k > 0:
                    r[wk + n + 1] = -1.0
                lba.append(-nmpc._INF)
                uba.append(geo_v_max[k, i, j])
    robot = p.robot
    lbx, ubx = np.zeros(nz), np.zeros(nz)
    lbx[:n] = ubx[:n] = q
    lbx[n] = ubx[n] = s
    s_beyond = p.s_max + (N + 1) * dt * float(
        np.max(p.timing.sdot_hat(np.linspace(0, p.s_max, 200)))
    )
    for k in range(1, N + 1):
        x = k * (nx + nw)
        lbx[x : x + n], ubx[x : x + n] = robot.q_min, robot.q_max
        lbx[x + n], ubx[x + n] = 0.0, (p.s_max if k == 1 else s_beyond)
    for k in range(N):
        w = k * (nx + nw) + nx
        lbx[w : w + n], ubx[w : w + n] = -robot.qdot_max, robot.qdot_max
        lbx[w + n], ubx[w + n] = 0.0, 1.0
        lbx[w + n + 1], ubx[w + n + 1] = 0.0, (0.0 if k == 0 else nmpc._INF)
        lbx[w + n + 2], ubx[w + n + 2] = 0.0, 1.0
    return np.array(rows), np.array(lba), np.array(uba), lbx, ubx


def _reference_stage0_rows(ctrl, t, q, human, lin, u):
    """Stage-0 rows of docs/robust-planner.md, pair by pair with the geometry module's
    distance (v_h = v_h_max): ``(G (R, S, n), h (R, S))``."""
    p = ctrl.problem
    dt, model = p.dt, p.robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    rho_h = p.human.v_h_max * (t + dt - human.t[0])
    R, S_h = ctrl.R, human.radius.shape[-1]
    G, h = np.zeros((R, S_h, ctrl.n)), np.zeros((R, S_h))
    for i, capsule in enumerate(p.robot.capsules):
        chain = [j for j in model.supports[capsule.joint_id] if j > 0]
        U = sum(abs(u[model.joints[j].idx_v]) for j in chain)  # [rad/s]
        ends = (lin.capsule_p0[0, i], lin.capsule_p1[0, i])
        arm = max(np.linalg.norm(e - data.oMi[j].translation) for e in ends for j in chain)
        accel = 2.0 * U**2 * arm * np.exp(U * dt)  # [m/s^2]
        speed = max(np.linalg.norm(lin.J_p0[0, i] @ u), np.linalg.norm(lin.J_p1[0, i] @ u))
        eps = rho_h + dt * speed + 0.5 * accel * dt**2
        for j in range(S_h):
            pair = pairwise_capsule_distance(
                lin.capsule_p0[0, i : i + 1],
                lin.capsule_p1[0, i : i + 1],
                np.zeros(1),
                human.p0[0, j : j + 1],
                human.p1[0, j : j + 1],
                np.zeros(1),
            )
            D, normal, sa = float(pair.distance[0, 0]), pair.normal[0, 0], float(pair.sa[0, 0])
            c = 1.0 - eps / D if D > eps else 1.0  # full cone: the row along n*
            Jc = (1 - sa) * lin.J_p0[0, i] + sa * lin.J_p1[0, i]
            v = Jc @ u
            across = v - (v @ normal) * normal
            g = across / np.linalg.norm(across) if np.linalg.norm(across) > 1e-9 else 0 * v
            G[i, j] = (c * normal + np.sqrt(max(1 - c * c, 0.0)) * g) @ Jc
            d_lo = max(D - ctrl.robot_radius[i] - human.radius[0, j] - eps, 0.0)
            v_max = max_approach_speed(d_lo, p.human.v_h_max, p.ssm)
            h[i, j] = max(v_max - accel * dt, 1e-3)  # the QP's row floor [m/s]
    return G, h


def _capture_qps(monkeypatch):
    """Record (A dense, lba, uba, lbx, ubx) of every QP the controller solves."""
    captured = []
    original = nmpc._QpLayout.solve

    def solve(self, qp, *args):
        dense = np.zeros((self.nrows, self.nz))
        rows = np.array(self.A_sparsity.row())
        cols = np.repeat(np.arange(self.nz), np.diff(np.array(self.A_sparsity.colind())))
        dense[rows, cols] = qp.a
        captured.append((dense, qp.lba.copy(), qp.uba.copy(), qp.lbx.copy(), qp.ubx.copy()))
        return original(self, qp, *args)

    monkeypatch.setattr(nmpc._QpLayout, "solve", solve)
    return captured


def test_qp_data_equal_the_row_by_row_reference(case, monkeypatch):
    """On steps with the human next to the elbow, the vectorised QP (A, row bounds, variable
    bounds) equals a plain per-stage, per-row construction of the same QP to 1e-12, for the
    cold guess and for the shifted warm start."""
    problem = case["problem"]
    ctrl = NmpcController(problem, MpcSettings(horizon=4))
    captured = _capture_qps(monkeypatch)
    for t, q, s in case["states"][170:173]:
        human = _measure(case, t)
        U, A, B = (x.copy() for x in ctrl._initial_guess(q, s))
        ctrl._had_warm_start = False
        first = len(captured)  # the first QP of the step: stage-0 rows around the guess
        command = ctrl.command(t, q, s, human)
        assert command.status == "ok"
        reference = _reference_qp(ctrl, t, q, s, human, U, A, B)
        names = ("A", "lba", "uba", "lbx", "ubx")
        for name, got, want in zip(names, captured[first], reference, strict=True):
            assert got.shape == want.shape, name
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12, err_msg=name)
    assert np.min(captured[-1][2][captured[-1][1] <= -1e7]) == 0.0, "no pair at v_max = 0"


def test_rti_step_equals_ipopt_on_the_same_qp(case):
    """Over consecutive steps near the human, RTI+HPIPM's command equals the command of the
    same SQP step with the QP solved by IPOPT (tol 1e-10) to 2e-6 (HPIPM's tolerance). HPIPM
    is given the QP with x_0 and xi_0 eliminated and a primal warm start, IPOPT the full QP:
    the elimination changes nothing but the solver's path."""
    problem = case["problem"]
    rti = NmpcController(problem, MpcSettings(horizon=6))
    ipopt = NmpcController(problem, MpcSettings(horizon=6, solver="ipopt", max_sqp_iterations=1))
    worst = 0.0
    for t, q, s in case["states"][160:166]:
        human = _measure(case, t)
        a, b = rti.command(t, q, s, human), ipopt.command(t, q, s, human)
        assert a.status == b.status == "ok"
        worst = max(worst, float(np.max(np.abs(a.u - b.u))), abs(a.alpha - b.alpha))
    assert worst < 2e-6, worst


# --------------------------------------------------------------------- failure handling
def test_failing_qp_gives_safe_stop(case, monkeypatch):
    """When HPIPM (qp_solver="hpipm") reports a failure (also on the cold retry), the command
    is the baseline's certified command (issue 9: no silent stop), its status naming the
    solver's, and the next step starts cold."""
    problem = case["problem"]
    ctrl = NmpcController(problem, MpcSettings(horizon=4, qp_solver="hpipm"))
    t, q, s = case["states"][150]
    assert ctrl.command(t, q, s, _measure(case, t)).status == "ok"
    calls = []
    original = nmpc._BufferedCall.__call__

    def failing(self):
        original(self)
        calls.append(1)
        self._stats = {**self._stats, "success": False, "return_status": "MAX_ITER"}

    monkeypatch.setattr(nmpc._BufferedCall, "__call__", failing)
    command = ctrl.command(t, q, s, _measure(case, t))
    assert command.status == "fallback (qp_failed: MAX_ITER)"
    reference = ScalingController(problem).command(t, q, s, _measure(case, t))
    np.testing.assert_array_equal(command.u, reference.u)
    assert command.alpha == reference.alpha
    assert len(calls) == 2, "one retry from the cold guess"
    assert ctrl._guess_U is None


def _corrupt(monkeypatch, change):
    """Let the QP solve, then apply ``change(W)`` to its result."""
    original = nmpc._QpLayout.solve

    def solve(self, *args):
        W, status = original(self, *args)
        return change(W.copy()), status

    monkeypatch.setattr(nmpc._QpLayout, "solve", solve)


@pytest.mark.parametrize(
    ("name", "change", "status"),
    [
        ("nan", lambda W: W.__setitem__((0, 0), np.nan) or W, "qp_nan"),
        ("speed", lambda W: W.__setitem__((0, 1), 10.0) or W, "qp_velocity_bound"),
        ("path", lambda W: W.__setitem__((0, 1), W[0, 1] + 0.5) or W, "qp_path_error"),
    ],
)
def test_stage0_checks_reject_corrupted_steps(case, monkeypatch, name, change, status):
    """A QP result with NaN, a joint speed above its limit, or a step that leaves the path
    by more than path_check_tol is rejected: the baseline's certified command is executed,
    with the check's status in its own."""
    problem = case["problem"]
    ctrl = NmpcController(problem, MpcSettings(horizon=4))
    _corrupt(monkeypatch, change)
    t, q, s = case["states"][165]
    command = ctrl.command(t, q, s, _measure(case, t))
    assert command.status == f"fallback ({status})", name
    reference = ScalingController(problem).command(t, q, s, _measure(case, t))
    np.testing.assert_array_equal(command.u, reference.u)


def test_uncertified_step_is_executed_only_in_its_certified_part(case, monkeypatch):
    """A null-space step (path error stays tiny) that drives the most constraining pair past
    its period bound is not executed whole: the command is lambda (u, alpha) with lambda < 1
    the largest certified scale (docs/robust-planner.md), and the period bound holds for it."""
    problem = case["problem"]
    robot = problem.robot
    t, q, s = case["states"][175]
    human = _measure(case, t)
    probe = NmpcController(problem, MpcSettings(horizon=4))
    assert probe.command(t, q, s, human).status == "ok"
    Q = np.tile(q, (probe.N + 1, 1))
    lin = probe.lineariser.evaluate(Q)
    ssm = probe._ssm_rows(t, human, lin, Q, np.zeros(robot.nq))
    limits = ssm.limits[0]
    i, j = np.unravel_index(np.argmin(limits), limits.shape)
    c = ssm.coefficients[0, i, j]  # the row's u coefficients
    J = lin.J_task[0]
    direction = (np.eye(robot.nq) - np.linalg.pinv(J) @ J) @ c
    u0 = direction * (limits[i, j] + 0.05) / (c @ direction)  # 5 cm/s past the row
    u0 *= min(1.0, 0.5 * float(np.min(robot.qdot_max)) / float(np.max(np.abs(u0))))
    assert not ssm.bound.certified(u0) and c @ u0 > 0
    _corrupt(monkeypatch, lambda W: (W.__setitem__((0, slice(0, robot.nq)), u0), W)[1])
    command = NmpcController(problem, MpcSettings(horizon=4)).command(t, q, s, human)
    lam = ssm.bound.largest_scale(u0)
    assert command.status == "ok" and 0.0 <= lam < 1.0
    np.testing.assert_allclose(command.u, lam * u0, rtol=0, atol=1e-12)
    assert ssm.bound.certified(command.u)


def test_unknown_human_gives_safe_stop(case):
    """A measurement with the human unknown (tracking lost) gives the safe stop without a
    QP."""
    problem = case["problem"]
    ctrl = NmpcController(problem, MpcSettings(horizon=4))
    t, q, s = case["states"][10]
    human = _measure(case, t)
    lost = dataclasses.replace(human, known=np.zeros_like(human.known))
    command = ctrl.command(t, q, s, lost)
    assert command.status == "human_unknown" and command.alpha == 0.0


# ------------------------------------------------------------------------------ codegen
def test_codegen_falls_back_to_vm_with_warning(case, monkeypatch, tmp_path):
    """Without the compiler, compiled=True warns once and evaluates in the virtual machine
    with the same results."""
    monkeypatch.setattr(codegen, "COMPILER", "no-such-compiler-ssmcheck")
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path))
    robot = case["robot"]
    with pytest.warns(RuntimeWarning, match="no-such-compiler-ssmcheck not found"):
        lin = Lineariser(robot, 3, 2, compiled=True)
    assert not lin.compiled
    Q = np.tile(case["states"][0][1], (2, 1))
    np.testing.assert_array_equal(lin.evaluate(Q).J_p0, Lineariser(robot, 3, 2).evaluate(Q).J_p0)


@pytest.mark.slow
def test_compiled_linearisation_equals_vm_and_is_cached(case, monkeypatch, tmp_path):
    """The gcc-compiled linearisation gives the virtual machine's values to 1e-12 (in fact
    bit for bit: no fused multiply-add), on consecutive calls; the library lands in
    $SSMCHECK_CACHE_DIR/codegen and a second controller reuses it without rebuilding."""
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path))
    robot = case["robot"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compiled = Lineariser(robot, 3, 5, compiled=True)
    assert compiled.compiled
    libraries = list((tmp_path / "codegen").glob("*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    vm = Lineariser(robot, 3, 5)
    rng = np.random.default_rng(5)
    for _ in range(2):
        Q = case["states"][0][1] + 0.3 * rng.normal(size=(5, robot.nq))
        a, b = compiled.evaluate(Q), vm.evaluate(Q)
        for name in ("position", "rotation", "J_task", "capsule_p0", "capsule_p1", "J_p0"):
            np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-12)
    again = Lineariser(robot, 3, 5, compiled=True)
    assert again.compiled
    assert libraries[0].stat().st_mtime_ns == stamp
    assert len(list((tmp_path / "codegen").glob("*.so"))) == 1
    # And the controller with compiled=True commands what the VM controller commands.
    problem = case["problem"]
    t, q, s = case["states"][180]
    human = _measure(case, t)
    fast = NmpcController(problem, MpcSettings(horizon=4, compiled=True))
    slow = NmpcController(problem, MpcSettings(horizon=4, compiled=False))
    a_cmd, b_cmd = fast.command(t, q, s, human), slow.command(t, q, s, human)
    np.testing.assert_array_equal(a_cmd.u, b_cmd.u)


def test_pair_geometry_takes_v_h_max_for_held_segments():
    """A held human segment (growth = v_h_max = 2 m/s, zero velocity) is judged with
    v_h = 2 m/s, as the verifier does: v_max equals eq. (6) at that speed, while a tracked
    segment at rest (floor 0) keeps v_h = 0."""
    from ssmcheck.control.ssm_geometry import pair_geometry
    from ssmcheck.iso15066.ssm import SsmParameters, max_approach_speed

    params = SsmParameters()
    robot_p0 = np.array([[0.0, 0.0, 0.0]])
    robot_p1 = np.array([[0.0, 0.0, 0.1]])
    # Two human spheres 0.5 m and 0.6 m away along +x, radius 0; robot radius 0.
    human = np.array([[0.5, 0.0, 0.0], [0.6, 0.0, 0.0]])
    zeros = np.zeros((2, 3))
    geometry = pair_geometry(
        robot_p0, robot_p1, np.zeros(1), human, human, np.zeros(2), zeros, zeros, params,
        v_h_floor=np.array([2.0, 0.0]),
    )  # fmt: skip
    np.testing.assert_allclose(geometry.v_h[0], [2.0, 0.0])
    np.testing.assert_allclose(
        geometry.v_max[0],
        [max_approach_speed(0.5, 2.0, params), max_approach_speed(0.6, 0.0, params)],
        rtol=1e-12,
    )
