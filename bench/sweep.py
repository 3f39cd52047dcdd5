"""Benchmark of ``ssmcheck sweep``: points per second on 1 and 2 local workers, in one run.

Builds (in a temporary folder) the tiny project of the sweep tests (``tests/sweep_cases.py``:
Panda, a 3 cm line at 0.05 m/s = 61 samples, traces ``nobody`` and ``elbow_hinder``) and a
grid of ``T_r`` values giving ``--points`` points. For each worker count it starts a
``distributed.LocalCluster`` (as ``ssmcheck sweep`` does), imports the simulator and the
verifier on every worker (warm-up, not timed), then times the submission of all points to the
last result (wall clock), and reads each worker's resident memory afterwards. Reported:
points/s per worker count (median of ``--repeats``), scaling efficiency
``rate(2) / (2 rate(1))``, CPU seconds per point (worker process CPU time, which other load
on the machine does not inflate), the CPU-bound rate ``workers / CPU s per point`` (what the
workers would reach on cores of their own), and memory per worker [MiB]. The load average at
the start is printed: above the core count, the wall-clock rates measure the contention.

    .venv/bin/python bench/sweep.py [--points 8] [--repeats 1]

On a shared machine the 2-worker figure depends on what else runs: compare within one run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from sweep_cases import make_grid, make_project  # noqa: E402


def _warm() -> None:
    import ssmcheck.check  # noqa: F401
    import ssmcheck.sim.simulate  # noqa: F401
    import ssmcheck.verify.verifier  # noqa: F401


def _rss() -> int:
    import psutil

    return psutil.Process().memory_info().rss


def measure(tasks, workers: int, folder: Path) -> tuple[float, float, list[float]]:
    """(points/s, CPU s per point, worker RSS [MiB]) of one timed batch on ``workers``."""
    from ssmcheck.sweep.execute import open_client, run_points

    outcomes = []
    with open_client(None, workers, retries=0) as client:
        client.wait_for_workers(workers)
        client.run(_warm)
        start = time.perf_counter()
        run_points(client, tasks, lambda task, outcome: outcomes.append(outcome), retries=0)
        elapsed = time.perf_counter() - start
        memory = [rss / 2**20 for rss in client.run(_rss).values()]
    bad = [o.result.verdict for o in outcomes if o.result.verdict != "PASS"]
    assert not bad and len(outcomes) == len(tasks), f"points did not all PASS: {bad}"
    cpu = statistics.fmean(o.cpu_seconds for o in outcomes)
    return len(tasks) / elapsed, cpu, memory


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=8, help="points per batch (even)")
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()

    from ssmcheck.project import load_project
    from ssmcheck.sweep.grid import load_grid
    from ssmcheck.sweep.points import build_points

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        project = load_project(make_project(folder))
        values = ", ".join(f"{0.15 + 0.01 * i:.2f}" for i in range(max(1, args.points // 2)))
        grid = load_grid(make_grid(folder, f"grid: {{cell.ssm.T_r: [{values}]}}\n"))
        tasks = build_points(project, grid, folder / "inputs")
        load = os.getloadavg()[0]
        print(
            f"{len(tasks)} points (0.6 s runs, 61 samples, NMPC), {args.repeats} repeat(s); "
            f"load average {load:.1f} on {os.cpu_count()} cores"
        )
        rates: dict[int, list[float]] = {1: [], 2: []}
        cpus: dict[int, list[float]] = {1: [], 2: []}
        for _ in range(args.repeats):
            for workers in (1, 2):
                rate, cpu, memory = measure(tasks, workers, folder)
                rates[workers].append(rate)
                cpus[workers].append(cpu)
                print(
                    f"  {workers} worker(s): {rate:.3f} points/s, {cpu:.2f} CPU s/point "
                    f"(CPU-bound {workers / cpu:.2f} points/s), "
                    f"memory per worker {', '.join(f'{m:.0f}' for m in memory)} MiB"
                )
        r1, r2 = statistics.median(rates[1]), statistics.median(rates[2])
        print(
            f"median: 1 worker {r1:.3f} points/s, 2 workers {r2:.3f} points/s, "
            f"speed-up {r2 / r1:.2f}x, scaling efficiency {r2 / (2 * r1):.0%}; CPU-bound "
            f"efficiency {statistics.median(cpus[1]) / statistics.median(cpus[2]):.0%}"
        )


if __name__ == "__main__":
    main()
