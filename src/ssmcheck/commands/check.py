"""``ssmcheck check``, ``gate`` and ``demo``: the scenario matrix of a project, for CI.

Exit codes (``docs/design.md#reports``): 0 every scenario PASS (and, for ``gate``, no execution-time
regression), 1 a FAIL, INCOMPLETE or regression, 2 a usage or input error (no or a bad project
file, missing baseline) or an ERROR scenario, 3 internal or solver error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ssmcheck.commands.sweep import Scheduler
from ssmcheck.resources import PROJECT_FILE

ProjectArg = Annotated[
    Path | None,
    typer.Argument(
        help=f"Project file (default: ./{PROJECT_FILE}; none there is an error).",
        show_default=False,
    ),
]
Jobs = Annotated[
    int | None,
    typer.Option("--jobs", "-j", help="Parallel scenarios (default: min(cores, scenarios))."),
]
Out = Annotated[Path, typer.Option("--out", help="Folder for runs/ and the four reports.")]
Reports = Annotated[
    list[str] | None,
    typer.Option(
        "--report",
        metavar="FORMAT:PATH",
        help="An extra report (json, markdown, junit, html); repeatable.",
    ),
]
Quiet = Annotated[
    bool, typer.Option("--quiet", "-q", help="One line per scenario and the verdict.")
]
Verbose = Annotated[
    bool,
    typer.Option("--verbose", "-v", help="Checks and worst violations of every scenario."),
]
Json = Annotated[
    bool, typer.Option("--json", help="Print the JSON report on stdout (progress on stderr).")
]


def register(app: typer.Typer) -> None:
    """Attach the top-level ``check``, ``gate`` and ``demo`` commands to the main app."""
    app.command("check")(check)
    app.command("gate")(gate)
    app.command("demo")(demo)


def _project_path(project: Path | None) -> Path:
    """The project file to run: the argument, else ``./ssmcheck.yaml``, else a usage error."""
    from ssmcheck.errors import UsageError

    if project is not None:
        return project
    local = Path.cwd() / PROJECT_FILE
    if local.is_file():
        return local
    raise UsageError(
        f"no {PROJECT_FILE} in {Path.cwd()}",
        field="PROJECT",
        fix="run in the cell repository, pass the project file "
        f"(ssmcheck check path/{PROJECT_FILE}), create one with `ssmcheck init`, "
        "or try the bundled example with `ssmcheck demo`",
    )


def _run(loaded, jobs, out, reports, mode):
    from ssmcheck.check import run_check
    from ssmcheck.io.atomic import check_writable
    from ssmcheck.report.progress import CheckOutput

    check_writable(out, field="--out")  # read-only or full: exit 2 before any simulation

    output = CheckOutput(mode, project=loaded)
    output.start(out)
    results = run_check(
        loaded, jobs=jobs, out_dir=out, reports=list(reports or []), on_result=output.progress
    )
    output.finish(results, Path(out))
    return results


def _mode(quiet: bool, verbose: bool, as_json: bool) -> str:
    from ssmcheck.errors import UsageError

    if sum((quiet, verbose, as_json)) > 1:
        raise UsageError(
            "--quiet, --verbose and --json exclude each other", field="--quiet", fix="pick one"
        )
    return "quiet" if quiet else "verbose" if verbose else "json" if as_json else "normal"


def check(
    project: ProjectArg = None,
    jobs: Jobs = None,
    out: Out = Path("reports"),
    report: Reports = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
    as_json: Json = False,
) -> None:
    """Simulate and verify every scenario of a project; write the reports.

    Writes runs/<scenario>.parquet, report.json, report.md, junit.xml and report.html
    under --out, whatever the verdict. On GitHub Actions it also writes ::error annotations
    and appends the Markdown report to the job summary.

    \b
    Example:
      ssmcheck check ssmcheck.yaml --out reports --jobs 2
    """
    mode = _mode(quiet, verbose, as_json)
    path = _project_path(project)  # before the library is imported: a wrong folder fails fast

    from ssmcheck.project import load_project
    from ssmcheck.report import exit_code_for

    results = _run(load_project(path), jobs, out, report, mode)
    # SystemExit, not typer.Exit: under standalone_mode=False typer.Exit would lose the code.
    raise SystemExit(exit_code_for(results))


def demo(
    jobs: Jobs = None,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for the demo's runs and reports.")
    ] = Path("ssmcheck-demo"),
    quiet: Quiet = False,
    verbose: Verbose = False,
    as_json: Json = False,
) -> None:
    """Run the bundled example project (Panda reel insertion).

    The example is the project ssmcheck ships with (its ssmcheck.yaml, trajectories and
    recorded humans); reports go to --out. Start your own with `ssmcheck init`.

    \b
    Example:
      ssmcheck demo --out /tmp/ssmcheck-demo
    """
    from ssmcheck.project import load_project
    from ssmcheck.report import exit_code_for
    from ssmcheck.resources import example_root

    mode = _mode(quiet, verbose, as_json)
    results = _run(load_project(example_root() / PROJECT_FILE), jobs, out, None, mode)
    raise SystemExit(exit_code_for(results))


def gate(
    project: ProjectArg = None,
    baseline: Annotated[
        Path | None,
        typer.Option(
            "--baseline", help="Baseline JSON (default: reports/baseline.json next to the project)."
        ),
    ] = None,
    max_regression: Annotated[
        float | None,
        typer.Option(
            "--max-regression",
            help="Allowed relative execution-time increase (default: the project's gate, 0.05).",
        ),
    ] = None,
    update_baseline: Annotated[
        bool,
        typer.Option("--update-baseline", help="Rewrite the baseline (only if all PASS)."),
    ] = False,
    jobs: Jobs = None,
    out: Out = Path("reports"),
    report: Reports = None,
    quiet: Quiet = False,
    verbose: Verbose = False,
    as_json: Json = False,
    sweep: Annotated[
        Path | None,
        typer.Option(
            "--sweep",
            help="Use the points of this sweep file as the matrix (baseline default: "
            "reports/baseline.<sweep file stem>.json).",
        ),
    ] = None,
    scheduler: Scheduler = None,
) -> None:
    """check (or a sweep, --sweep), then compare execution times with the baseline.

    Fails (exit 1) on a non-PASS scenario or an execution-time regression beyond the allowed
    one; writes gate.md under --out.

    \b
    Examples:
      ssmcheck gate ssmcheck.yaml --out reports
      ssmcheck gate --update-baseline      # after an intended change; commit the baseline
      ssmcheck gate ssmcheck.yaml --sweep sweep.yaml   # every point of a sweep (docs/sweeps.md)
    """
    mode = _mode(quiet, verbose, as_json)
    path = _project_path(project)  # before the library is imported: a wrong folder fails fast

    from ssmcheck.check import (
        read_baseline,
        render_gate_markdown,
        run_gate,
        validate_max_regression,
    )
    from ssmcheck.project import load_project
    from ssmcheck.report.github import append_step_summary

    loaded = load_project(path)
    threshold = loaded.max_regression if max_regression is None else max_regression
    validate_max_regression(threshold)
    name = f"baseline.{sweep.stem}.json" if sweep else "baseline.json"
    baseline_path = baseline or loaded.folder / "reports" / name
    if not update_baseline:
        read_baseline(baseline_path)  # a missing baseline is an error before any simulation
    if sweep is not None:
        from ssmcheck.check import run_sweep_matrix

        results = run_sweep_matrix(
            loaded, sweep, out_dir=out, reports=list(report or []), scheduler=scheduler
        )
    else:
        results = _run(loaded, jobs, out, report, mode)
    outcome = run_gate(
        results,
        baseline_path,
        threshold,
        update_baseline,
        project=loaded.path.name,
    )
    markdown = render_gate_markdown(outcome)
    gate_md = Path(out) / "gate.md"
    from ssmcheck.io.atomic import write_atomic

    write_atomic(gate_md, markdown, field="--out", mkdir=True)
    append_step_summary(markdown)
    if mode == "quiet":  # the verdict line and why ("## ssmcheck gate: FAILED", regressions)
        typer.echo(markdown.splitlines()[0].removeprefix("## "))
        for message in outcome.messages:
            typer.echo(f"  {message}")
    elif mode != "json":
        typer.echo(markdown, nl=False)
    raise SystemExit(outcome.exit_code)
