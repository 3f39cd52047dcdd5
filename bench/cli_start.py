"""Benchmark of the CLI start-up: ``ssmcheck --help`` and other light commands (issue 10).

Each command runs ``--repeats`` times in a fresh interpreter (``python -m ssmcheck ...``);
the script prints the median and p90 wall time and the median CPU time of the child (user +
system, from ``resource.getrusage(RUSAGE_CHILDREN)``), and the ratio of each median wall time
to the bare interpreter start (``python -c pass``) measured in the same run, so a loaded
machine shows up in the reference too. Target: ``--help`` <= 0.3 s wall. Also reports which
heavy modules (numpy, scipy, casadi, pinocchio) each command imported.

    .venv/bin/python bench/cli_start.py [--repeats 15] [--json]

With ``--json`` the last line is one JSON object
``{"reference_ms": ..., "commands": {"--help": {"median_wall_ms": ..., "p90_wall_ms": ...,
"median_cpu_ms": ..., "ratio_to_python": ..., "heavy_imports": [...]}, ...}}``.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time

COMMANDS: dict[str, list[str]] = {
    "--help": ["--help"],
    "--version": ["--version"],
    "check --help": ["check", "--help"],
    "check (no project: exit 2)": ["check"],
    "init DIR": ["init", "{tmp}/cell-{i}"],
    "robot list": ["robot", "list"],
}
HEAVY = ("numpy", "scipy", "casadi", "pinocchio")
PROBE = (
    "import sys, runpy\nsys.argv = ['ssmcheck', *{argv!r}]\n"
    "try:\n    runpy.run_module('ssmcheck', run_name='__main__')\nexcept SystemExit:\n    pass\n"
    "print('HEAVY=' + ','.join(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy!r})),"
    " file=sys.stderr)\n"
)


def _time(argv: list[str], cwd: str) -> tuple[float, float]:
    """Wall and CPU time [s] of one child process run in ``cwd``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False, cwd=cwd)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def _heavy(argv: list[str], cwd: str) -> list[str]:
    code = PROBE.format(argv=argv, heavy=set(HEAVY))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd)
    line = next((x for x in done.stderr.splitlines() if x.startswith("HEAVY=")), "HEAVY=?")
    return [m for m in line.removeprefix("HEAVY=").split(",") if m]


def _p90(values: list[float]) -> float:
    return statistics.quantiles(values, n=10)[-1] if len(values) > 1 else values[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--json", action="store_true", help="Print one JSON object last.")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        # in an empty folder: `check` must find no ssmcheck.yaml there
        reference = [_time([sys.executable, "-c", "pass"], tmp)[0] for _ in range(args.repeats)]
        ref = statistics.median(reference)
        print(f"python -c pass: median {1e3 * ref:.0f} ms wall ({args.repeats} runs)")
        print(f"{'command':30} {'median':>9} {'p90':>9} {'cpu':>9} {'x python':>9}  heavy imports")
        out: dict[str, dict] = {}
        for label, template in COMMANDS.items():
            walls, cpus = [], []
            for i in range(args.repeats):
                argv = [a.format(tmp=tmp, i=i) for a in template]
                wall, cpu = _time([sys.executable, "-m", "ssmcheck", *argv], tmp)
                walls.append(wall)
                cpus.append(cpu)
            heavy = _heavy([a.format(tmp=tmp, i="probe") for a in template], tmp)
            row = {
                "median_wall_ms": 1e3 * statistics.median(walls),
                "p90_wall_ms": 1e3 * _p90(walls),
                "median_cpu_ms": 1e3 * statistics.median(cpus),
                "ratio_to_python": statistics.median(walls) / ref,
                "heavy_imports": heavy,
            }
            out[label] = row
            print(
                f"{label:30} {row['median_wall_ms']:7.0f}ms {row['p90_wall_ms']:7.0f}ms "
                f"{row['median_cpu_ms']:7.0f}ms {row['ratio_to_python']:9.2f}  "
                f"{', '.join(heavy) or '-'}"
            )
    if args.json:
        print(json.dumps({"reference_ms": 1e3 * ref, "commands": out}))


if __name__ == "__main__":
    sys.exit(main())
