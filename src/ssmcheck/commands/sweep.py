"""``ssmcheck sweep PROJECT --grid sweep.yaml``: a parameter grid over a project, on Dask.

Exit codes (docs/design.md#reports): 0 every point PASS, 1 a FAIL or INCOMPLETE point, 2 a usage
or input error (project or sweep file, unreachable scheduler) or an ERROR point, 3 internal error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

Scheduler = Annotated[
    str | None,
    typer.Option(
        "--scheduler",
        help="Dask scheduler tcp://HOST:PORT (default: $DASK_SCHEDULER_ADDRESS, else a local "
        "process cluster).",
    ),
]


def register(app: typer.Typer) -> None:
    """Attach the top-level ``sweep`` command to the main app."""
    app.command("sweep")(sweep)


def sweep(
    project: Annotated[
        Path | None,
        typer.Argument(
            help="Project file (default: ./ssmcheck.yaml; none there is an error).",
            show_default=False,
        ),
    ] = None,
    grid: Annotated[
        Path,
        typer.Option("--grid", help="Sweep file: grid: {dotted.key: [values]} and/or points:."),
    ] = Path("sweep.yaml"),
    out: Annotated[
        Path, typer.Option("--out", help="Results folder (re-runs compute only missing points).")
    ] = Path("reports/sweep"),
    scheduler: Scheduler = None,
    workers: Annotated[
        int | None, typer.Option("--workers", help="Local cluster processes (default: cores).")
    ] = None,
    retries: Annotated[
        int, typer.Option("--retries", help="Attempts after the first for a crashing point.")
    ] = 2,
    retry_errors: Annotated[
        bool, typer.Option("--retry-errors", help="Recompute points recorded as ERROR.")
    ] = False,
    every: Annotated[
        int, typer.Option("--progress-every", help="Without a terminal: a line per N points.")
    ] = 10,
) -> None:
    """Simulate + verify every point of a settings grid; write sweep.parquet and the report.

    Points already complete in --out are not recomputed. Runs on a local Dask process
    cluster, or on the cluster of --scheduler / $DASK_SCHEDULER_ADDRESS (docs/sweeps.md).

    \b
    Example:
      ssmcheck sweep ssmcheck.yaml --grid sweep.yaml --out reports/sweep --workers 2
    """
    from rich.console import Console

    from ssmcheck.commands.check import _project_path
    from ssmcheck.report import exit_code_for
    from ssmcheck.sweep import run_sweep

    outcome = run_sweep(
        _project_path(project),
        grid,
        out_dir=out,
        scheduler=scheduler,
        workers=workers,
        retries=retries,
        retry_errors=retry_errors,
        progress_every=every,
    )
    console = Console()
    counts = outcome.table["verdict"].value_counts().to_dict() if len(outcome.table) else {}
    console.print(
        f"sweep: {len(outcome.tasks)} point(s), {outcome.computed} computed, "
        f"{outcome.skipped} already complete: "
        + ", ".join(f"{n} {v}" for v, n in sorted(counts.items())),
        highlight=False,
    )
    for path in outcome.reports:
        console.print(f"  {path}", highlight=False)
    console.print(f"  {outcome.out_dir / 'sweep.parquet'}", highlight=False)
    raise SystemExit(exit_code_for(list(outcome.results)))
