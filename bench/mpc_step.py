"""Benchmark: time per control step of the NMPC, RTI + HPIPM against the IPOPT full solve.

Run: ``python bench/mpc_step.py [--steps 300] [--ipopt-steps 60] [--no-compiled]``. Panda,
bundled reel insertion, the scripted arm next to the elbow (the constrained case). For N = 8
and N = 20 the same closed loop runs in this process with RTI + HPIPM, the linearisation in
CasADi's virtual machine (``VM``) and compiled to C with gcc (``compiled``,
``MpcSettings(compiled=True)``; built once and cached, see ``ssmcheck.control.codegen``), and
with the IPOPT full solve. Printed: median and p90 of the controller's time per step
(``Command.solve_time``: linearisation, QP build, solve and checks — Python overhead
included), the IPOPT/RTI ratio of the medians, and the real-time factor of the whole
simulation (simulated seconds per wall-clock second). Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ssmcheck.cell import CellSettings
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import load_human_trace
from ssmcheck.path import load_trajectory
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.closed_loop import run_closed_loop

ROOT = Path(__file__).resolve().parents[1]


def measure(
    robot, trajectory, human, cell, horizon: int, solver: str, steps: int, compiled: bool = False
):
    """Closed loop for ``steps`` periods; returns (solve times [s], wall time [s], sim [s])."""
    problem = ControlProblem(
        robot=robot,
        path=trajectory.path,
        timing=trajectory.timing,
        ssm=cell.ssm.parameters(),
        dt=cell.control_period,
    )
    settings = MpcSettings(horizon=horizon, solver=solver, compiled=compiled)
    controller = NmpcController(problem, settings)
    start = time.perf_counter()
    loop = run_closed_loop(
        problem,
        controller,
        human,
        trajectory.start_configuration(robot),
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=steps * cell.control_period,
    )
    wall = time.perf_counter() - start
    rows = loop.table.iloc[:-1]
    statuses = rows["solver_status"].value_counts().to_dict()
    return rows["solve_time"].to_numpy(), wall, loop.steps * cell.control_period, statuses


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="RTI steps per horizon")
    parser.add_argument("--ipopt-steps", type=int, default=60, help="IPOPT steps per horizon")
    parser.add_argument(
        "--no-compiled", action="store_true", help="skip the gcc-compiled linearisation"
    )
    args = parser.parse_args()
    robot = load_robot("panda")
    trajectory = load_trajectory(ROOT / "trajectories" / "reel_insertion_panda.yaml")
    human = load_human_trace(ROOT / "human_traces" / "elbow_hinder.csv")
    cell = CellSettings()
    # Start where the arm is next to the elbow: skip nothing, the first 3 s include its arrival.
    print(
        f"{'N':>3} {'solver':<22} {'median [ms]':>12} {'p90 [ms]':>10} {'steps':>6} "
        f"{'RT factor':>10}  statuses"
    )
    variants = [("rti", False, args.steps, "RTI+HPIPM (VM)")]
    if not args.no_compiled:
        variants.append(("rti", True, args.steps, "RTI+HPIPM (compiled)"))
    variants.append(("ipopt", False, args.ipopt_steps, "IPOPT full"))
    for horizon in (8, 20):
        results = {}
        for solver, compiled, steps, label in variants:
            times, wall, simulated, statuses = measure(
                robot, trajectory, human, cell, horizon, solver, steps, compiled
            )
            median, p90 = np.median(times) * 1e3, np.percentile(times, 90) * 1e3
            results[label] = median
            print(
                f"{horizon:>3} {label:<22} {median:>12.3f} {p90:>10.3f} {len(times):>6} "
                f"{simulated / wall:>10.2f}  {statuses}"
            )
        for label, median in results.items():
            if label != "IPOPT full":
                ratio = results["IPOPT full"] / median
                print(f"{horizon:>3} ratio IPOPT / {label} (medians): {ratio:.1f}x")


if __name__ == "__main__":
    main()
