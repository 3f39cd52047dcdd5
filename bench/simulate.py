"""Benchmark: ``ssmcheck simulate`` on the elbow scenario, real-time factor at the CLI.

Run: ``python bench/simulate.py [--repeat 3]``. Panda, bundled reel insertion (6 s nominal),
the scripted arm next to the elbow, default cell and controller (NMPC, DAQP back end, N = 8).
Measured, best of ``--repeat``:

- the command as a user runs it (``python -m ssmcheck simulate ... -o run.parquet``): wall
  time and CPU time of the child process (start-up, imports, loading, simulation, writing);
- :func:`ssmcheck.sim.simulate.simulate` in this process (after the imports and a first
  call that loads the caches): wall and CPU time of the simulation itself, i.e. the command
  after its start-up.

Printed: the simulated task time and the real-time factors (simulated seconds per second of
wall time). Target (issue 10): >= 10x after start-up, i.e. the 6 s task in <= 0.6 s. Nothing
here is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ssmcheck.cell import CellSettings
from ssmcheck.sim.simulate import SimulationRequest, simulate

ROOT = Path(__file__).resolve().parents[1]
TRAJECTORY = ROOT / "trajectories" / "reel_insertion_panda.yaml"
HUMAN = ROOT / "human_traces" / "elbow_hinder.csv"


def _cli(output: Path) -> tuple[float, float]:
    """Wall and CPU time [s] of one ``ssmcheck simulate`` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "ssmcheck", "simulate", "--robot", "panda", "--trajectory",
         str(TRAJECTORY), "--human", str(HUMAN), "-o", str(output), "--force"],
        check=True, capture_output=True, env={**os.environ, "NO_COLOR": "1"},
    )  # fmt: skip
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _in_process(output: Path) -> tuple[float, float, float]:
    """Wall, CPU [s] and the simulated duration [s] of ``simulate()`` in this process."""
    request = SimulationRequest(
        robot="panda",
        trajectory=TRAJECTORY,
        human=HUMAN,
        cell=CellSettings(),
        controller="mpc",
        scenario="bench",
    )
    start, cpu = time.perf_counter(), time.process_time()
    outcome = simulate(request, output)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return wall, cpu, outcome.loop.steps * CellSettings().control_period


def main() -> None:
    """Print the measurements (and one JSON line with --json)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        output = Path(folder) / "run.parquet"
        _in_process(output)  # loads the caches (capsules, compiled kernels)
        runs = [_in_process(output) for _ in range(args.repeat)]
        cli = [_cli(output) for _ in range(args.repeat)]
    wall, cpu, task = min(runs)
    cli_wall, cli_cpu = min(cli)
    print(f"simulated task: {task:.2f} s (elbow scenario, NMPC N = 8)")
    print(
        f"simulate() in process: wall {wall:.3f} s, CPU {cpu:.3f} s -> {task / wall:.1f}x real time"
    )
    print(
        f"ssmcheck simulate (CLI): wall {cli_wall:.3f} s, CPU {cli_cpu:.3f} s -> "
        f"{task / cli_wall:.1f}x real time (start-up included)"
    )
    if args.json:
        print(json.dumps({"task_s": task, "in_process": {"wall_s": wall, "cpu_s": cpu},
                          "cli": {"wall_s": cli_wall, "cpu_s": cli_cpu}}))  # fmt: skip


if __name__ == "__main__":
    main()
