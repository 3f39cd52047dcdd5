"""``run_sweep``: every point of a sweep file over a project, computed once, on Dask."""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd
from rich.console import Console

from ssmcheck.project import Project, load_project
from ssmcheck.sweep.compute import PointOutcome, compute_point
from ssmcheck.sweep.grid import SweepGrid, load_grid
from ssmcheck.sweep.points import PointTask, build_points
from ssmcheck.sweep.record import figures, result_from_dict, result_to_dict
from ssmcheck.sweep.speed_scale import write_derived
from ssmcheck.sweep.store import SweepStore
from ssmcheck.sweep.table import build_table, write_table
from ssmcheck.verify.result import VerificationResult

__all__ = ["SweepResult", "run_sweep"]


@dataclass(frozen=True)
class SweepResult:
    """Outcome of :func:`run_sweep`."""

    out_dir: Path
    grid: SweepGrid
    tasks: tuple[PointTask, ...]
    results: tuple[VerificationResult, ...]  # one per task, same order; scenario = point name
    table: pd.DataFrame
    computed: int  # points computed by this invocation
    skipped: int  # points already complete in out_dir
    reports: tuple[Path, ...]
    warnings: tuple[str, ...]


def run_sweep(
    project: Project | str | Path,
    grid: SweepGrid | str | Path,
    *,
    out_dir: Path,
    scheduler: str | None = None,
    workers: int | None = None,
    retries: int = 2,
    retry_errors: bool = False,
    console: Console | None = None,
    progress_every: int = 10,
    runner: Callable[[PointTask], PointOutcome] = compute_point,
) -> SweepResult:
    """Compute the points of ``grid`` over ``project`` that ``out_dir`` does not hold yet.

    Args:
        project: the project (or its file).
        grid: the sweep file (or its path).
        out_dir: results folder (layout in :mod:`ssmcheck.sweep.store`).
        scheduler: ``tcp://HOST:PORT`` of a Dask scheduler; None: ``$DASK_SCHEDULER_ADDRESS``
            or a local process cluster of ``workers`` processes (default: every core).
        retries: attempts after the first for a point that raises or kills its worker.
        retry_errors: recompute points recorded as ERROR by an earlier run.
        console: progress output (default stderr).
        progress_every: without a terminal, a progress line every this many points.
        runner: the per-point function (default: simulate + verify).

    Returns:
        Every point's result, the table (also written to ``out_dir/sweep.parquet``) and the
        report paths (``sweep.md``, ``sweep.html``).

    Raises:
        ProjectError: the project or the sweep file is invalid (before anything runs).
        UsageError: the scheduler cannot be reached, or an option is out of range.
    """
    from ssmcheck.sweep.execute import open_client, run_points
    from ssmcheck.sweep.progress import SweepProgress
    from ssmcheck.sweep.report import write_sweep_reports

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if not isinstance(project, Project):
            project = load_project(project)
        if not isinstance(grid, SweepGrid):
            grid = load_grid(grid)
    store = SweepStore(Path(out_dir).resolve())
    tasks = build_points(project, grid, store.inputs)
    notes = [str(w.message) for w in caught]
    records: dict[str, dict] = {}
    for task in tasks:
        record = store.load(task.key)
        if record is not None and not (retry_errors and record["figures"]["verdict"] == "ERROR"):
            records[task.key] = record
    missing = [t for t in tasks if t.key not in records]
    for task in missing:
        write_derived(task.derived)

    def finished(task: PointTask, outcome: PointOutcome) -> None:
        record = _record(task, outcome, store)
        store.save(record, outcome.run_bytes)
        records[task.key] = record
        notes.extend(outcome.warnings)
        progress.advance(record["figures"]["verdict"])

    progress = SweepProgress(
        len(missing), console, every=progress_every, skipped=len(tasks) - len(missing)
    )
    try:
        with progress:
            if missing:
                with open_client(scheduler, workers, retries) as client:
                    run_points(client, missing, finished, retries=retries, runner=runner)
    finally:  # also after an interruption: the table and reports of what is complete
        for task in tasks:  # a point saved just before the interruption is complete too
            if task.key not in records and (record := store.load(task.key)) is not None:
                records[task.key] = record
        done = [t for t in tasks if t.key in records]
        table = build_table([records[t.key] for t in done], grid.keys)
        write_table(table, store.table_path)
        results = tuple(_result(records[t.key], store) for t in done)
        notes = list(dict.fromkeys(notes))
        reports = write_sweep_reports(table, grid, project, store.root, notes)
    return SweepResult(
        out_dir=store.root,
        grid=grid,
        tasks=tuple(tasks),
        results=results,
        table=table,
        computed=len(missing),
        skipped=len(tasks) - len(missing),
        reports=tuple(reports),
        warnings=tuple(notes),
    )


def _record(task: PointTask, outcome: PointOutcome, store: SweepStore) -> dict:
    result = replace(outcome.result, scenario=task.name, run_path="")
    run_file = f"runs/{task.key}.parquet" if outcome.run_bytes else ""
    return {
        "key": task.key,
        "name": task.name,
        "label": task.parameters.without("controller").label,
        "parameters": [list(kv) for kv in task.parameters.values],
        "trajectory": task.trajectory,
        "human": task.human,
        "controller": task.scenario.controller,
        "robot": task.project.robot,
        "speed_scale": task.speed_scale,
        "figures": figures(result),
        "seconds": outcome.seconds,
        "cpu_seconds": outcome.cpu_seconds,
        "worker": outcome.worker,
        "warnings": list(outcome.warnings),
        "run_file": run_file,
        "computed_at": datetime.now(UTC).isoformat(timespec="seconds"),
        "result": result_to_dict(result),
    }


def _result(record: dict, store: SweepStore) -> VerificationResult:
    result = result_from_dict(record["result"])
    run = str(store.root / record["run_file"]) if record["run_file"] else ""
    return replace(result, run_path=run)
