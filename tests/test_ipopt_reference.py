"""The IPOPT reference solves the NMPC's OCP (issue 10: the speed reference of the benchmark).

Checked against the controller's own full solve (``solver="ipopt"``: Gauss–Newton SQP iterated
to convergence, each QP by IPOPT at tol 1e-10), which converges to a KKT point of the same
nonlinear program when no SSM row is active (the rows that differ between the two — geometry
frozen at the guess vs re-evaluated per SQP iterate — then do not matter). Next to the elbow,
where SSM rows are active, the reference must honour every stage-0 pair.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ssmcheck.cell import CellSettings
from ssmcheck.control.ipopt_reference import IpoptReference
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import load_human_trace
from ssmcheck.path import TaskPath, load_trajectory
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.closed_loop import run_closed_loop

ROOT = Path(__file__).resolve().parents[1]
N = 6


@pytest.fixture(scope="module")
def setup():
    """Panda, reel insertion, the scripted arm that reaches the elbow at ~1.6 s."""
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
    return problem, human, cell, trajectory.start_configuration(robot)


@pytest.fixture(scope="module")
def case(setup):
    """States of 2 s of RTI closed loop."""
    problem, human, cell, q0 = setup
    loop = run_closed_loop(
        problem,
        NmpcController(problem, MpcSettings(horizon=N)),
        human,
        q0,
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=2.0,
    )
    q_cols = [f"q.{name}" for name in problem.robot.joint_names]
    states = [
        (float(row["t"]), row[q_cols].to_numpy(float), float(row["s"]))
        for _, row in loop.table.iterrows()
    ]
    return problem, human, cell, states


def _stage0_margins(problem, human_measured, t, q, u):
    """Bound minus row value of every stage-0 SSM row at the true state (the RTI's own row
    builder, stage 0 linearised around ``u``)."""
    probe = IpoptReference(problem, MpcSettings(horizon=N))
    Q = np.tile(q, (N + 1, 1))
    ssm = probe._rows(t, human_measured, probe.lineariser.evaluate(Q), Q, u)
    limits = getattr(ssm, "limits", ssm.geometry.v_max)
    return limits[0] - ssm.coefficients[0] @ u


@pytest.mark.slow
@pytest.mark.parametrize("index", [0, 30, 60])
def test_reference_equals_the_converged_sqp_when_no_ssm_row_is_active(case, index):
    """Human far (every stage-0 row inactive, margin > 5 mm/s): the reference's command equals
    the converged SQP's to 1e-5 rad/s and 1e-5 in alpha (IPOPT's default tol 1e-8 on a cost
    of order W_alpha = 1e4; seen: 2.8e-7 and 1.9e-6), with the same status."""
    problem, human, cell, states = case
    t, q, s = states[index]
    measured = human.measure(t, cell.sensor_latency, cell.gaps.policy())
    a = IpoptReference(problem, MpcSettings(horizon=N)).command(t, q, s, measured)
    b = NmpcController(problem, MpcSettings(horizon=N, solver="ipopt")).command(t, q, s, measured)
    assert a.status == b.status
    assert np.min(_stage0_margins(problem, measured, t, q, a.u)) > 5e-3
    assert np.max(np.abs(a.u - b.u)) < 1e-5
    assert abs(a.alpha - b.alpha) < 1e-5


@pytest.mark.slow
def test_reference_honours_active_ssm_rows_warm_started(case):
    """Next to the elbow (v_max = 0 on some pair), five consecutive warm-started reference
    commands keep every stage-0 row within 1e-6 m/s, with a row at its bound (within 2 mm/s:
    the controller's rows may keep a 1 mm/s floor that only the certificate overrides)."""
    problem, human, cell, states = case
    reference = IpoptReference(problem, MpcSettings(horizon=N))
    active = 0
    for t, q, s in states[170:175]:
        measured = human.measure(t, cell.sensor_latency, cell.gaps.policy())
        command = reference.command(t, q, s, measured)
        assert command.status == "ok"
        margins = _stage0_margins(problem, measured, t, q, command.u)
        assert np.min(margins) >= -1e-6
        active += int(np.min(margins) < 2e-3)
    assert reference._had_warm_start, "later commands start from the shifted solution"
    assert active > 0, "no SSM row active: the states do not test the constraints"


def test_pose_tasks_are_refused(setup):
    """The reference supports position tasks only; a pose task is refused at construction."""
    problem = setup[0]

    pose = TaskPath(
        "pose",
        np.array([[0.4, 0.0, 0.4], [0.7, 0.0, 0.4]]),
        orientations=np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]]),
    )
    with pytest.raises(ValueError, match="position tasks"):
        IpoptReference(dataclasses.replace(problem, path=pose), MpcSettings(horizon=2))
