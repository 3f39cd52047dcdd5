"""Short vs long NMPC horizon (paper Fig. 2): only a longer horizon gets past a joint-limit trap.

Scenario: the bundled reel insertion (Panda TCP (0.40, 0, 0.40) -> (0.70, 0, 0.40) m at
0.05 m/s, nominal 6 s, ``q0`` with ``q1 = q3 = q5 = 0``), nobody in the cell, and reduced
joint ranges as a cell integrator might configure them (e.g. for cable routing):
``panda_joint4 <= -1.85 rad`` and ``panda_joint6 <= 2.25 rad`` (URDF: -0.0698 and 3.7525).
Without them the insertion only moves joints 2, 4 and 6, in the arm's vertical plane.

Mechanism. Both joints rise along the path. Once q6 is at its limit (t = 4.67 s) and then q4
(t = 4.95 s, s = 0.247 m), the arm is still in its plane and has only joint 2 left in that
plane. Joints 1, 3 and 5 only move the TCP sideways (7 not at all). So *no* joint velocity makes
progress along the path: the one-step problem is a dead end (checked below by an LP on
pinocchio's Jacobian: largest first-order ``alpha`` = 0). The way out is to turn the arm out
of its plane first (joint 5 turns at its 2.61 rad/s limit to about 1.4 rad either way), after
which joints 1/3/5 can move the TCP along the path. That move gains nothing in the step it is
made, so N = 1 never makes it. It stops with ``alpha = 0, u = 0`` and stays there until the
timeout (4 x 6 s + 1 s = 25 s): INCOMPLETE. With N >= 2 the QP, linearised along the predicted
trajectory, pays for the reconfiguration because a later stage gains from it. A longer
horizon starts it earlier and brakes less.

Measured (RTI + HPIPM, dt = 0.01 s). Leaving the plane means max(|q1|, |q3|, |q5|) > 1e-3 rad;
min alpha is taken before the last step:

| N  | outcome                              | leaves plane | min alpha | q4 at limit | wall |
|----|--------------------------------------|--------------|-----------|-------------|------|
| 1  | stuck from 4.95 s at s = 0.247 m     | never        | 0         | 4.95 s      | 6 s  |
| 2  | complete at 6.09 s                   | 4.98 s       | 0.041     | 4.99 s      | 0.6 s|
| 8  | complete at 6.03 s                   | 4.92 s       | 0.52      | 5.01 s      | 1 s  |
| 20 | complete at 6.01 s                   | 4.80 s       | 0.78      | 5.12 s      | 2 s  |

Limits of the reproduction (honest notes):
- The trap relies on the arm being *exactly* in its plane. Starting 1e-6 rad out of it (q3),
  N = 1 also gets through (it nearly stops, min alpha 0.002). The bundled ``q0`` is exactly
  planar, and so is every state of the N = 1 run (|q1|, |q3|, |q5| <= 1e-12).
- With N >= 2 the side the arm turns to is decided by rounding-level asymmetry (1e-16 rad),
  which the multi-stage RTI amplifies. Either side works by symmetry.
- At the double-limit state the QP fails for every horizon (HPIPM status 1/2; the feasible
  set has no interior). So the long horizon has to get *around* the trap; it could not get
  *out* of it. The executed command is then the safe stop, which is also the correct answer
  there.
- ``simulate`` does not yet record limit overrides in the run metadata, so ``verify_run``
  checks the URDF limits (and says so in its messages). The tightened limits are checked
  here directly on the logged ``q`` and ``u``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.optimize import linprog

from ssmcheck.control.nmpc import MpcSettings
from ssmcheck.robot.model import JointLimit, load_robot
from ssmcheck.sim.simulate import SimulationRequest, simulate
from ssmcheck.verify.result import Verdict
from ssmcheck.verify.verifier import verify_run

ROOT = Path(__file__).resolve().parents[1]
TRAJECTORY = ROOT / "trajectories" / "reel_insertion_panda.yaml"
NOBODY = ROOT / "human_traces" / "nobody.csv"
Q4_MAX = -1.85  # [rad] reduced upper limit of panda_joint4 (URDF: -0.0698)
Q6_MAX = 2.25  # [rad] reduced upper limit of panda_joint6 (URDF: 3.7525)
LIMITS = {"panda_joint4": JointLimit(upper=Q4_MAX), "panda_joint6": JointLimit(upper=Q6_MAX)}
S_MAX = 0.30  # [m] path length, from the trajectory file
SDOT_HAT = 0.05  # [m/s] nominal path speed, from the trajectory file
NOMINAL = S_MAX / SDOT_HAT  # [s] 6 s
TIMEOUT = 4.0 * NOMINAL + 1.0  # [s] default cell.timeout_factor = 4, plus 1 s
DT = 0.01  # [s] default control period
TANGENT = np.array([1.0, 0.0, 0.0])  # unit path direction (+x), from the trajectory file
OUT_OF_PLANE = [0, 2, 4]  # panda_joint1, 3, 5: zero while the arm stays in its plane

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def robot():
    """The Panda with the reduced ranges of joints 4 and 6."""
    return load_robot("panda", task_frame="panda_hand_tcp", limits=LIMITS)


@pytest.fixture(scope="module")
def runs(robot, tmp_path_factory):
    """Simulate and verify each horizon once for the module: ``(table, status, result)``."""
    folder = tmp_path_factory.mktemp("horizon")
    cache: dict = {}

    def get(horizon: int):
        if horizon not in cache:
            request = SimulationRequest(
                robot="panda",
                trajectory=TRAJECTORY,
                human=NOBODY,
                controller="mpc",
                mpc=MpcSettings(horizon=horizon),
                scenario=f"joint-limit-trap-N{horizon}",
                limits=LIMITS,
            )
            out = folder / f"N{horizon}.parquet"
            outcome = simulate(request, out, robot=robot)
            # The run records the overrides, so the verifier checks the reduced ranges.
            assert outcome.metadata.limit_overrides == {
                "panda_joint4": {"upper": Q4_MAX},
                "panda_joint6": {"upper": Q6_MAX},
            }
            cache[horizon] = (outcome.table, outcome.metadata.status, verify_run(out))
        return cache[horizon]

    return get


def _q(table, robot) -> np.ndarray:
    return table[[f"q.{j}" for j in robot.joint_names]].to_numpy()


def _u(table, robot) -> np.ndarray:
    return table[[f"u.{j}" for j in robot.joint_names]].to_numpy()


def _assert_reduced_limits(table, robot) -> None:
    """Every logged q inside the reduced ranges, every u inside the speed limits."""
    q, u = _q(table, robot), _u(table, robot)
    assert np.all(q <= robot.q_max + 1e-9) and np.all(q >= robot.q_min - 1e-9)
    assert np.all(np.abs(u) <= robot.qdot_max + 1e-9)


def _max_first_order_alpha(robot, q: np.ndarray) -> float:
    """Largest alpha in [0, 1] of any one-step command from q (LP, pinocchio Jacobian).

    Finds u, alpha with ``J_p(q) u = alpha sdot_hat x'`` (the path direction),
    ``|u| <= qdot_max`` and ``q + dt u`` inside the joint ranges.
    """
    data = robot.model.createData()
    J = pin.computeFrameJacobian(
        robot.model, data, q, robot.task_frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    n = len(q)
    cost = np.zeros(n + 1)
    cost[-1] = -1.0  # maximise alpha
    A_eq = np.hstack([J, -SDOT_HAT * TANGENT[:, None]])
    upper = np.minimum(robot.qdot_max, (robot.q_max - q) / DT)
    lower = np.maximum(-robot.qdot_max, (robot.q_min - q) / DT)
    bounds = [*zip(lower, upper, strict=True), (0.0, 1.0)]
    result = linprog(cost, A_eq=A_eq, b_eq=np.zeros(3), bounds=bounds)
    assert result.status == 0, result.message
    return float(result.x[-1])


def test_short_horizon_stuck_in_the_joint_limit_trap(runs, robot):
    """N = 1 drives q6 and then q4 into their reduced limits with the arm in its plane. From
    there no one-step command makes progress (LP: largest alpha ~ 0). It stands still
    (alpha = 0, u = 0) from about 4.95 s to the 25 s timeout, and ends INCOMPLETE at
    s = 0.247 m of 0.30 m with no violation."""
    table, status, result = runs(1)
    assert status == "incomplete"
    assert table["t"].iloc[-1] == pytest.approx(TIMEOUT, abs=DT / 2)
    s_end = float(table["s"].iloc[-1])
    assert 0.2 < s_end < S_MAX - 0.03, s_end

    rows = table.iloc[:-1]
    moving = (rows["alpha"].to_numpy() > 0) | (np.abs(_u(rows, robot)).max(axis=1) > 0)
    last_move = float(rows["t"].to_numpy()[np.flatnonzero(moving).max()])
    assert last_move < NOMINAL, f"still moving at {last_move} s"  # then still for > 19 s

    q = _q(table, robot)
    assert np.abs(q[:, OUT_OF_PLANE]).max() <= 1e-9, "the arm left its plane"
    q_end = q[-1]
    assert q_end[3] == pytest.approx(Q4_MAX, abs=1e-6)
    assert q_end[5] == pytest.approx(Q6_MAX, abs=1e-6)
    assert _max_first_order_alpha(robot, q_end) <= 1e-6

    assert result.verdict is Verdict.INCOMPLETE, result.messages
    assert not result.violations, [str(v) for v in result.violations[:3]]
    _assert_reduced_limits(table, robot)


@pytest.mark.parametrize("horizon", [8, 20])
def test_long_horizon_turns_out_of_the_plane_and_completes(runs, robot, horizon):
    """N = 8 and N = 20 start turning the arm out of its plane before q4 reaches its limit.
    They never stop (min alpha >= 0.3 before the last step; measured 0.52 / 0.78) and finish
    within 0.1 s of the nominal 6 s. The verifier says PASS and the reduced joint ranges
    hold at every sample."""
    table, status, result = runs(horizon)
    assert status == "complete"
    assert table["t"].iloc[-1] <= NOMINAL + 0.1
    assert table["s"].iloc[-1] == pytest.approx(S_MAX, abs=1e-6)

    q = _q(table, robot)
    t = table["t"].to_numpy()
    off_plane = np.abs(q[:, OUT_OF_PLANE]).max(axis=1) > 1e-3
    q4_at_limit = q[:, 3] >= Q4_MAX - 1e-6
    assert off_plane.any() and q4_at_limit.any()
    assert t[np.flatnonzero(off_plane)[0]] < t[np.flatnonzero(q4_at_limit)[0]]
    assert np.abs(q[:, 4]).max() > 1.0, "joint 5 should carry the reconfiguration"

    rows = table.iloc[:-1]
    before_end = rows[rows["t"] < rows["t"].iloc[-1] - DT / 2]
    assert before_end["alpha"].min() >= 0.3, before_end["alpha"].min()

    assert result.verdict is Verdict.PASS, [str(v) for v in result.violations[:3]]
    _assert_reduced_limits(table, robot)
