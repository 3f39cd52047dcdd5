"""``check`` and ``gate``: simulate + verify every scenario of a project, compare with a baseline.

:func:`run_check` runs the scenario matrix of a :class:`~ssmcheck.project.Project` in parallel
on the local cores (one process per scenario, ``concurrent.futures.ProcessPoolExecutor``),
writes each run to ``<out>/runs/<scenario>.parquet`` and the reports ``report.json``,
``report.md``, ``junit.xml`` and ``report.html`` under ``<out>``.

:func:`run_gate` compares the verified scenarios with a baseline summary
(``reports/baseline.json``, schema ``ssmcheck-baseline/1``)::

    {
      "schema": "ssmcheck-baseline/1",
      "tool_version": "0.1.0",
      "project": "ssmcheck.yaml",
      "scenarios": {
        "reel_insertion_panda+nobody@mpc": {
          "execution_time": 6.0,      # [s] simulated time at which s reached s_max
          "nominal_duration": 6.0,    # [s] duration of the timing law alone
          "verdict": "PASS",
          "controller": "mpc"
        }
      }
    }

Gate rules (exit codes per docs/design.md#reports):

- any scenario whose reported verdict is not PASS fails the gate: exit 1 (FAIL, INCOMPLETE)
  or 2 (ERROR);
- a scenario whose execution time exceeds its baseline by more than ``max_regression``
  (relative, default 0.05) fails the gate: exit 1. Execution time is simulated time, so it is
  deterministic and a small threshold is meaningful;
- a scenario absent from the baseline is reported ``new`` and does not fail (it must still
  PASS); a baseline scenario absent from the project is reported ``removed`` and does not fail
  (the project file change is visible in review); a run faster than the baseline by more than
  the threshold is reported ``faster`` (refresh the baseline to lock the gain in);
- a missing or malformed baseline file is an input error (exit 2), unless the baseline is being
  updated;
- ``update=True`` rewrites the baseline from the results, only when every scenario PASSes;
  the gate then succeeds whatever the regressions (the new numbers are the new reference).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from ssmcheck import __version__
from ssmcheck.errors import EXIT_OK, EXIT_VIOLATION, InputError, ProjectError
from ssmcheck.project import Project, Scenario
from ssmcheck.report import exit_code_for, scenario_verdict, write_reports
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = [
    "BASELINE_SCHEMA",
    "GateOutcome",
    "GateRow",
    "default_report_specs",
    "read_baseline",
    "render_gate_markdown",
    "run_check",
    "run_gate",
    "run_scenario",
    "run_sweep_matrix",
    "validate_max_regression",
    "write_baseline",
]

BASELINE_SCHEMA = "ssmcheck-baseline/1"
REPORT_FILES = {
    "json": "report.json",
    "markdown": "report.md",
    "junit": "junit.xml",
    "html": "report.html",
}


def default_report_specs(out_dir: Path) -> list[str]:
    """``FORMAT:PATH`` specs of the four reports ``check`` always writes under ``out_dir``."""
    return [f"{fmt}:{Path(out_dir) / name}" for fmt, name in REPORT_FILES.items()]


def run_scenario(project: Project, scenario: Scenario, run_path: Path) -> VerificationResult:
    """Simulate one scenario to ``run_path`` and verify the run independently.

    An input error (bad trajectory, human trace, unusable run) becomes an ERROR result so
    that the other scenarios' reports are still written; anything else propagates.
    """
    from ssmcheck.sim.simulate import SimulationRequest, simulate
    from ssmcheck.verify import error_result, verify_run

    request = SimulationRequest(
        robot=project.robot,
        trajectory=scenario.trajectory,
        human=scenario.human,
        cell=project.cell,
        controller=scenario.controller,  # type: ignore[arg-type]
        mpc=project.mpc,
        human_options=dict(scenario.human_options),
        scenario=scenario.name,
        capsules_file=project.capsules,
        tolerances=dict(project.tolerances),
        limits=dict(project.joint_limits),
    )
    try:
        simulate(request, run_path)
        from ssmcheck.requirement import requirement_of

        return verify_run(run_path, requirement=requirement_of(project))
    except InputError as error:
        return error_result(run_path, error, scenario.name)


def _timed_scenario(
    project: Project, scenario: Scenario, run_path: Path
) -> tuple[VerificationResult, float]:
    """:func:`run_scenario` and its wall time [s], measured where it runs (in the worker)."""
    start = time.perf_counter()
    result = run_scenario(project, scenario, run_path)
    return result, time.perf_counter() - start


def run_check(
    project: Project,
    *,
    jobs: int | None = None,
    out_dir: Path = Path("reports"),
    reports: Sequence[str] = (),
    on_result: Callable[[VerificationResult, int, int, float], None] | None = None,
) -> list[VerificationResult]:
    """Simulate and verify every scenario of ``project``; write the runs and the reports.

    Args:
        project: the validated project.
        jobs: worker processes; default ``min(cores, scenarios)``. ``1`` runs in-process.
        out_dir: runs go to ``out_dir/runs/<scenario>.parquet``, reports to ``out_dir``.
        reports: extra ``FORMAT:PATH`` report specs besides the four default ones.
        on_result: called as ``on_result(result, done, total, seconds)`` when a scenario
            finishes; ``seconds`` is its wall time [s] (simulation + verification).

    Returns:
        One result per scenario, in the project's order.

    Raises:
        UsageError: ``jobs < 1`` or a report spec is invalid (before any simulation).
    """
    from ssmcheck.errors import UsageError
    from ssmcheck.report import parse_report_spec

    out_dir = Path(out_dir)
    specs = default_report_specs(out_dir) + list(reports)
    for spec in specs:
        parse_report_spec(spec)
    scenarios = list(project.scenarios)
    if jobs is None:
        jobs = min(os.cpu_count() or 1, len(scenarios))
    if jobs < 1:
        raise UsageError(f"--jobs must be >= 1, got {jobs}", field="--jobs")
    from ssmcheck.io.atomic import check_writable

    runs = check_writable(out_dir / "runs", field="--out")  # read-only or full: exit 2 now
    paths = [runs / f"{s.name}.parquet" for s in scenarios]
    results: list[VerificationResult | None] = [None] * len(scenarios)
    done = 0
    if jobs == 1 or len(scenarios) == 1:
        for i, (scenario, path) in enumerate(zip(scenarios, paths, strict=True)):
            results[i], seconds = _timed_scenario(project, scenario, path)
            done += 1
            if on_result is not None:
                on_result(results[i], done, len(scenarios), seconds)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {
                pool.submit(_timed_scenario, project, s, p): i
                for i, (s, p) in enumerate(zip(scenarios, paths, strict=True))
            }
            for future in as_completed(futures):
                i = futures[future]
                results[i], seconds = future.result()
                done += 1
                if on_result is not None:
                    on_result(results[i], done, len(scenarios), seconds)
    final = [r for r in results if r is not None]
    write_reports(final, specs, title=f"ssmcheck compliance report: {project.path.name}")
    return final


def run_sweep_matrix(
    project: Project,
    grid: Path,
    *,
    out_dir: Path = Path("reports"),
    reports: Sequence[str] = (),
    scheduler: str | None = None,
) -> list[VerificationResult]:
    """The gate's matrix from a sweep file: every point of ``grid`` (``ssmcheck.sweep``), run
    into ``out_dir/sweep``, with the same reports as :func:`run_check` under ``out_dir``."""
    from ssmcheck.report import parse_report_spec
    from ssmcheck.sweep import run_sweep

    specs = default_report_specs(Path(out_dir)) + list(reports)
    for spec in specs:
        parse_report_spec(spec)
    outcome = run_sweep(project, grid, out_dir=Path(out_dir) / "sweep", scheduler=scheduler)
    results = list(outcome.results)
    write_reports(results, specs, title=f"ssmcheck sweep gate: {Path(grid).name}")
    return results


@dataclass(frozen=True)
class GateRow:
    """The gate's view of one scenario."""

    scenario: str
    verdict: str  # reported verdict, or "" for a removed scenario
    execution_time: float | None  # [s] this run
    baseline_time: float | None  # [s] baseline
    change: float | None  # [-] relative change of the execution time
    status: str  # ok | regressed | faster | new | removed | not-pass

    @property
    def fails(self) -> bool:
        """True when this row fails the gate."""
        return self.status in ("regressed", "not-pass")


@dataclass(frozen=True)
class GateOutcome:
    """Result of :func:`run_gate`."""

    exit_code: int
    rows: tuple[GateRow, ...]
    max_regression: float  # [-]
    baseline_path: Path
    updated: bool  # the baseline file was rewritten
    messages: tuple[str, ...]


def read_baseline(path: Path) -> dict[str, dict]:
    """The ``scenarios`` mapping of a baseline file.

    Raises:
        ProjectError: the file is missing, not JSON, or not of schema ``ssmcheck-baseline/1``.
    """
    path = Path(path)
    fix = "create it with `ssmcheck gate --update-baseline`"
    from ssmcheck.io.limits import read_bytes

    if not path.exists():
        raise ProjectError("baseline file not found", file=path, fix=fix)
    raw = read_bytes(path, "json", error=ProjectError, what="baseline")
    try:
        data = json.loads(raw)
    except UnicodeDecodeError as error:
        raise ProjectError("baseline is not UTF-8 text", file=path, fix=fix) from error
    except json.JSONDecodeError as error:
        raise ProjectError(
            f"invalid JSON at line {error.lineno}", file=path, fix=f"repair it or {fix}"
        ) from error
    if not isinstance(data, dict) or data.get("schema") != BASELINE_SCHEMA:
        raise ProjectError(
            f"not an ssmcheck baseline (schema must be '{BASELINE_SCHEMA}')",
            file=path,
            field="schema",
            fix=fix,
        )
    scenarios = data.get("scenarios")
    if not isinstance(scenarios, dict):
        raise ProjectError("'scenarios' must be a mapping", file=path, field="scenarios", fix=fix)
    for name, entry in scenarios.items():
        value = entry.get("execution_time") if isinstance(entry, dict) else None
        if not isinstance(value, int | float) or isinstance(value, bool) or not value > 0:
            raise ProjectError(
                "execution_time must be a number > 0 [s]",
                file=path,
                field=f"scenarios.{name}.execution_time",
                fix=fix,
            )
    return scenarios


def write_baseline(path: Path, results: Sequence[VerificationResult], project: str = "") -> None:
    """Write the baseline of ``results`` (all PASS, with summaries) atomically."""
    entries = {}
    for r in sorted(results, key=lambda r: r.scenario):
        assert r.summary is not None  # guaranteed by run_gate: only PASS results get here
        entries[r.scenario] = {
            "execution_time": round(float(r.summary.execution_time), 6),
            "nominal_duration": round(float(r.summary.nominal_duration), 6),
            "verdict": scenario_verdict(r).verdict.value,
            "controller": r.controller,
        }
    document = {
        "schema": BASELINE_SCHEMA,
        "tool_version": __version__,
        "project": project,
        "scenarios": entries,
    }
    from ssmcheck.io.atomic import write_atomic

    write_atomic(path, json.dumps(document, indent=2) + "\n", field="--baseline", mkdir=True)


def validate_max_regression(value: float) -> None:
    """Raise :class:`~ssmcheck.errors.UsageError` unless ``value`` is finite and >= 0 [-]."""
    from ssmcheck.errors import UsageError

    if not (value >= 0 and value < float("inf")):
        raise UsageError(
            f"must be a finite number >= 0, got {value}",
            field="--max-regression",
            fix="e.g. 0.05 for 5 %",
        )


def run_gate(
    results: Sequence[VerificationResult],
    baseline_path: Path,
    max_regression: float = 0.05,
    update: bool = False,
    *,
    project: str = "",
) -> GateOutcome:
    """Compare verified scenarios with the baseline (rules in the module docstring).

    Args:
        results: one verified run per scenario.
        baseline_path: the baseline JSON file.
        max_regression: allowed relative increase of the execution time [-] (0.05 = 5 %).
        update: rewrite the baseline from ``results`` when every scenario PASSes.
        project: project file name recorded in a rewritten baseline.

    Returns:
        The rows, the exit code (0 pass, 1 regression/FAIL/INCOMPLETE, 2 ERROR) and messages.

    Raises:
        ProjectError: the baseline is missing or malformed and ``update`` is false.
        UsageError: ``max_regression`` is negative or not finite.
    """
    validate_max_regression(max_regression)
    baseline_path = Path(baseline_path)
    messages: list[str] = []
    if update and not baseline_path.exists():
        baseline: dict[str, dict] = {}
    else:
        try:
            baseline = read_baseline(baseline_path)
        except ProjectError:
            if not update:
                raise
            baseline = {}
            messages.append(f"{baseline_path}: unreadable baseline replaced")
    rows: list[GateRow] = []
    for r in results:
        verdict = scenario_verdict(r).verdict
        time = float(r.summary.execution_time) if r.summary is not None else None
        entry = baseline.get(r.scenario)
        base = float(entry["execution_time"]) if entry is not None else None
        change = (time - base) / base if time is not None and base is not None else None
        if verdict is not Verdict.PASS:
            status = "not-pass"
        elif base is None:
            status = "new"
        elif change is not None and change > max_regression:
            status = "regressed"
        elif change is not None and change < -max_regression:
            status = "faster"
        else:
            status = "ok"
        rows.append(GateRow(r.scenario, verdict.value, time, base, change, status))
    present = {r.scenario for r in results}
    for name in sorted(set(baseline) - present):
        base = float(baseline[name]["execution_time"])
        rows.append(GateRow(name, "", None, base, None, "removed"))

    verdict_code = exit_code_for(results)
    regressed = [row for row in rows if row.status == "regressed"]
    updated = False
    if update:
        if verdict_code == EXIT_OK:
            write_baseline(baseline_path, results, project)
            updated = True
            messages.append(f"baseline rewritten: {baseline_path}")
            code = EXIT_OK
        else:
            messages.append("baseline NOT updated: every scenario must PASS first")
            code = verdict_code
    else:
        code = verdict_code if verdict_code != EXIT_OK else (EXIT_VIOLATION if regressed else 0)
    for row in rows:
        if row.status == "regressed":
            messages.append(
                f"{row.scenario}: execution time {row.execution_time:.3f} s is "
                f"{100 * row.change:+.1f} % against the baseline {row.baseline_time:.3f} s "
                f"(allowed +{100 * max_regression:.1f} %)"
            )
        elif row.status == "new" and not updated:
            messages.append(f"{row.scenario}: not in the baseline (new); not compared")
        elif row.status == "removed":
            messages.append(f"{row.scenario}: in the baseline but not in the project (removed)")
    return GateOutcome(
        exit_code=code,
        rows=tuple(rows),
        max_regression=max_regression,
        baseline_path=baseline_path,
        updated=updated,
        messages=tuple(messages),
    )


def render_gate_markdown(outcome: GateOutcome) -> str:
    """A Markdown table of the gate comparison (for a CI job summary)."""
    from ssmcheck.report.markdown import escape_markdown

    result = "passed" if outcome.exit_code == EXIT_OK else "FAILED"
    lines = [
        f"## ssmcheck gate: {result}",
        "",
        f"Baseline {escape_markdown(outcome.baseline_path)}, allowed execution-time regression "
        f"+{100 * outcome.max_regression:.1f} %.",
        "",
        "| scenario | verdict | execution [s] | baseline [s] | change | gate |",
        "|---|---|---:|---:|---:|---|",
    ]
    for row in outcome.rows:
        lines.append(
            f"| {escape_markdown(row.scenario)} | {row.verdict or '-'} | "
            f"{_num(row.execution_time)} | "
            f"{_num(row.baseline_time)} | "
            f"{'-' if row.change is None else f'{100 * row.change:+.1f} %'} | {row.status} |"
        )
    if outcome.messages:
        lines += ["", *[f"- {escape_markdown(m)}" for m in outcome.messages]]
    return "\n".join(lines) + "\n"


def _num(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"
