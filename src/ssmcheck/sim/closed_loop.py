"""Time-stepped closed loop: controller, zero-order hold, delayed human, run log.

The model is in docs/design.md#simulation.

At ``t_k = k dt`` the controller gets ``(q_k, s_k)`` and the human measured at
``t_k - latency`` (sample-and-hold of the recording, no look-ahead), returns ``(u_k,
alpha_k)``, held over ``[t_k, t_{k+1})``: ``q_{k+1} = q_k + dt u_k`` (exact for ``qdot = u``)
and ``s_{k+1} = s_k + dt alpha_k sdot_hat(s_k)``. The run ends when ``s`` reaches ``s_max``
(complete) or at the timeout (incomplete).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ssmcheck.control.base import Command, Controller
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import GapPolicy, HumanTrace
from ssmcheck.robot.capsules import capsule_labels

COMPLETION_TOL = 1e-6  # [m] s_max - s below which the task counts as complete


@dataclass(frozen=True)
class LoopResult:
    """The logged samples and whether the task completed."""

    table: pd.DataFrame
    complete: bool
    steps: int
    wall_time: float  # [s] total controller time (sum of solve times)


def run_closed_loop(
    problem: ControlProblem,
    controller: Controller,
    human: HumanTrace,
    q0: np.ndarray,
    *,
    latency: float,
    gap_policy: GapPolicy,
    timeout: float,
    on_step: Callable[[float], None] | None = None,
) -> LoopResult:
    """Simulate until completion or ``timeout`` [s]; one logged row per control sample."""
    robot = problem.robot
    n = robot.nq
    dt = problem.dt
    labels = capsule_labels([c.link for c in robot.capsules])
    controller.segment_names = tuple(human.segments)
    q = np.array(q0, dtype=float)
    s = 0.0
    rows: list[dict] = []
    total_solve = 0.0
    max_steps = int(np.ceil(timeout / dt))
    complete = False
    k = 0
    while True:
        t = k * dt
        if problem.s_max - s <= COMPLETION_TOL:
            complete = True
        if complete or k >= max_steps:
            final = Command.safe_stop(n, "final")
            rows.append(_row(problem, labels, t, q, s, final))
            break
        measurement = human.measure(t, latency, gap_policy)
        command = controller.command(t, q, s, measurement)
        total_solve += command.solve_time
        rows.append(_row(problem, labels, t, q, s, command))
        q = q + dt * command.u
        s = problem.next_s_fast(s, command.alpha)  # = next_s bit for bit, on floats
        k += 1
        if on_step is not None:
            on_step(s)
    table = pd.DataFrame(rows)
    return LoopResult(table=table, complete=complete, steps=k, wall_time=total_solve)


def _row(problem: ControlProblem, labels, t: float, q: np.ndarray, s: float, cmd: Command):
    robot = problem.robot
    pose = robot.task_pose(q)
    row: dict = {"t": t, "s": s, "alpha": float(cmd.alpha)}
    for name, value in zip(robot.joint_names, q, strict=True):
        row[f"q.{name}"] = float(value)
    for name, value in zip(robot.joint_names, cmd.u, strict=True):
        row[f"u.{name}"] = float(value)
    row["solver_status"] = cmd.status
    row["solve_time"] = float(cmd.solve_time)
    x, y, z = pose.translation
    row.update({"ee.x": x, "ee.y": y, "ee.z": z})
    error = problem.task_error(pose.translation, pose.rotation, s)
    row["path_error"] = float(np.linalg.norm(error[:3]))
    if problem.task_dim == 6:
        row["orientation_error"] = float(np.linalg.norm(error[3:]))
    for label, pair in zip(labels, cmd.pairs, strict=False):
        row[f"cap.{label}.human"] = pair.human
        row[f"cap.{label}.d"] = pair.d
        row[f"cap.{label}.v_h"] = pair.v_h
        row[f"cap.{label}.v_max"] = pair.v_max
        row[f"cap.{label}.v_rh"] = pair.v_rh
    return row
