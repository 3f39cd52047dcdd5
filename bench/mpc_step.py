"""Benchmark: time per NMPC control step, per QP back end, against the IPOPT reference.

Run: ``python bench/mpc_step.py [--steps 300] [--ipopt-steps 40] [--horizons 1,4,8,16,20,32]
[--json]``. Panda, bundled reel insertion, the scripted arm reaching the elbow (``v_max = 0``
near the elbow from 1.6 s: the constrained case). For every horizon N, in this one process:

- each RTI back end (``daqp``: condensed QP + warm DAQP, the default; ``hpipm``: HPIPM through
  ``casadi.conic``) drives the closed loop for ``--steps`` periods from the start;
- the IPOPT reference (:class:`ssmcheck.control.ipopt_reference.IpoptReference`: one
  warm-started ``nlpsol`` IPOPT solve of the OCP per period, default tolerances) runs the
  closed loop for ``--ipopt-steps`` periods from 1.4 s (the arm arriving at the elbow; the
  loop is driven by the default back end until then).

Every ``command`` call is timed around the call: thread CPU time (``time.thread_time``: what
the step costs, independent of other processes on the machine) and wall time. Printed per
back end: median and p90 of both, the statuses, and the ratio of IPOPT's median CPU time to
the back end's. ``first call`` is the controller's construction plus its first command
(numba kernels and compiled linearisation loaded from their disk caches); the same is
measured once in a fresh Python process (``fresh_process``). ``--json`` prints one JSON
object as the last line::

    {"default_backend": "daqp", "reference": "ipopt",
     "horizons": {"8": {"daqp": {"median_cpu_ms": ..., "p90_cpu_ms": ...,
                                 "median_wall_ms": ..., "p90_wall_ms": ..., "steps": ...,
                                 "first_call_ms": ...},
                        "hpipm": {...}, "ipopt": {...}}, ...},
     "fresh_process": {"imports_s": ..., "build_s": ..., "first_command_s": ...}}

Nothing here is asserted; targets (issue 10): median CPU <= 0.5 ms at N = 8, <= 1.5 ms at
N = 20, >= 30x the IPOPT reference.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ssmcheck.cell import CellSettings
from ssmcheck.control.ipopt_reference import IpoptReference
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import load_human_trace
from ssmcheck.path import load_trajectory
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.closed_loop import run_closed_loop

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_BACKEND = MpcSettings().qp_solver
IPOPT_FROM = 1.4  # [s] the IPOPT reference is timed from here (arm arriving at the elbow)


class _Timed:
    """A controller whose ``command`` calls are timed (thread CPU and wall, [s])."""

    def __init__(self, controllers: list[tuple[float, object]]) -> None:
        self._controllers = controllers  # (start time [s], controller), ascending
        self.cpu: list[float] = []
        self.wall: list[float] = []
        self.statuses: dict[str, int] = {}
        self.segment_names: tuple[str, ...] = ()

    def command(self, t, q, s, human):
        controller = [c for start, c in self._controllers if t >= start - 1e-12][-1]
        controller.segment_names = self.segment_names
        timed = controller is self._controllers[-1][1]
        cpu, wall = time.thread_time(), time.perf_counter()
        command = controller.command(t, q, s, human)
        cpu, wall = time.thread_time() - cpu, time.perf_counter() - wall
        if timed:
            self.cpu.append(cpu)
            self.wall.append(wall)
            self.statuses[command.status] = self.statuses.get(command.status, 0) + 1
        return command


def machine() -> str:
    """CPU model, core count and Python version of this machine."""
    model = platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        names = [
            ln.split(":", 1)[1].strip()
            for ln in cpuinfo.read_text().splitlines()
            if ln.startswith("model name")
        ]
        model = names[0] if names else model
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def _case():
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
    return problem, trajectory.start_configuration(robot), human, cell


def measure(case, controllers, timeout: float) -> tuple[_Timed, float]:
    """Closed loop until ``timeout`` [s] with the controllers switched at their start times."""
    problem, q0, human, cell = case
    timed = _Timed(controllers)
    start = time.perf_counter()
    run_closed_loop(
        problem,
        timed,  # type: ignore[arg-type]
        human,
        q0,
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=timeout,
    )
    return timed, time.perf_counter() - start


def _first_call(case, settings: MpcSettings, cls=NmpcController):
    """``(controller, first-call time [s])``: construction plus one command at t = 0."""
    problem, q0, human, cell = case
    start = time.perf_counter()
    controller = cls(problem, settings)
    controller.command(0.0, q0, 0.0, human.measure(0.0, cell.sensor_latency, cell.gaps.policy()))
    elapsed = time.perf_counter() - start
    return cls(problem, settings), elapsed


_FRESH = """
import time
start = time.process_time()
import sys
sys.path.insert(0, {bench!r})
import mpc_step
from ssmcheck.control.nmpc import MpcSettings, NmpcController
imported = time.process_time()
problem, q0, human, cell = mpc_step._case()
loaded = time.process_time()
controller = NmpcController(problem, MpcSettings(horizon=8))
built = time.process_time()
controller.command(0.0, q0, 0.0, human.measure(0.0, cell.sensor_latency, cell.gaps.policy()))
done = time.process_time()
print(imported - start, built - loaded, done - built)
"""


def fresh_process_first_call() -> dict:
    """CPU time [s], in a new Python process, of the imports, the controller's construction
    (compiled linearisation and numba kernels loaded from their disk caches) and its first
    command at N = 8."""
    script = _FRESH.format(bench=str(Path(__file__).resolve().parent))
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    )
    imports, build, first = (float(x) for x in result.stdout.split()[-3:])
    return {
        "imports_s": round(imports, 3),
        "build_s": round(build, 3),
        "first_command_s": round(first, 3),
    }


def _summary(timed: _Timed, first_call: float) -> dict:
    cpu, wall = np.array(timed.cpu) * 1e3, np.array(timed.wall) * 1e3
    return {
        "median_cpu_ms": round(float(np.median(cpu)), 4),
        "p90_cpu_ms": round(float(np.percentile(cpu, 90)), 4),
        "median_wall_ms": round(float(np.median(wall)), 4),
        "p90_wall_ms": round(float(np.percentile(wall, 90)), 4),
        "steps": len(cpu),
        "first_call_ms": round(first_call * 1e3, 1),
    }


def main() -> None:
    """Run every horizon and back end; print the table (and the JSON line)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=300, help="RTI steps per back end")
    parser.add_argument("--ipopt-steps", type=int, default=40, help="IPOPT reference steps")
    parser.add_argument("--horizons", default="1,4,8,16,20,32", help="comma-separated N")
    parser.add_argument("--backends", default="daqp,hpipm", help="comma-separated QP back ends")
    parser.add_argument("--json", action="store_true", help="print one JSON object last")
    args = parser.parse_args()
    case = _case()
    dt = case[0].dt
    horizons = [int(h) for h in args.horizons.split(",")]
    backends = args.backends.split(",")
    print(f"machine: {machine()}")
    print(
        f"{'N':>3} {'back end':<8} {'CPU med':>8} {'CPU p90':>8} {'wall med':>9} {'wall p90':>9}"
        f" {'steps':>6} {'1st call':>9} {'IPOPT/x':>8}  statuses   [ms]"
    )
    fresh = fresh_process_first_call()
    print(
        f"fresh process, N = 8, CPU: imports {fresh['imports_s']:.2f} s, controller "
        f"{fresh['build_s']:.2f} s, first command {fresh['first_command_s'] * 1e3:.0f} ms"
    )
    report: dict = {"default_backend": DEFAULT_BACKEND, "reference": "ipopt", "horizons": {}}
    report["fresh_process"] = fresh
    for horizon in horizons:
        results: dict[str, dict] = {}
        statuses: dict[str, dict] = {}
        for backend in backends:
            settings = MpcSettings(horizon=horizon, qp_solver=backend)
            controller, first = _first_call(case, settings)
            timed, _ = measure(case, [(0.0, controller)], args.steps * dt)
            results[backend], statuses[backend] = _summary(timed, first), timed.statuses
        driver = NmpcController(case[0], MpcSettings(horizon=horizon))
        reference, first = _first_call(case, MpcSettings(horizon=horizon), IpoptReference)
        timed, _ = measure(
            case, [(0.0, driver), (IPOPT_FROM, reference)], IPOPT_FROM + args.ipopt_steps * dt
        )
        results["ipopt"], statuses["ipopt"] = _summary(timed, first), timed.statuses
        ipopt_cpu = results["ipopt"]["median_cpu_ms"]
        for name, r in results.items():
            ratio = "" if name == "ipopt" else f"{ipopt_cpu / r['median_cpu_ms']:.0f}x"
            print(
                f"{horizon:>3} {name:<8} {r['median_cpu_ms']:>8.3f} {r['p90_cpu_ms']:>8.3f}"
                f" {r['median_wall_ms']:>9.3f} {r['p90_wall_ms']:>9.3f} {r['steps']:>6}"
                f" {r['first_call_ms']:>9.1f} {ratio:>8}  {statuses[name]}",
                flush=True,
            )
        report["horizons"][str(horizon)] = results
    if args.json:
        print(json.dumps(report))


if __name__ == "__main__":
    main()
