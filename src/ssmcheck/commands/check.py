"""``ssmcheck check`` and ``ssmcheck gate``: the scenario matrix of a project, for CI.

Exit codes (SPEC §8): 0 every scenario PASS (and, for ``gate``, no execution-time regression),
1 a FAIL, INCOMPLETE or regression, 2 a usage or input error (project file, missing baseline)
or an ERROR scenario, 3 internal or solver error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

_PROJECT_HELP = (
    "Project file (default: ./ssmcheck.yaml if present, else the bundled Panda reel insertion)."
)
ProjectArg = Annotated[Path | None, typer.Argument(help=_PROJECT_HELP, show_default=False)]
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


def register(app: typer.Typer) -> None:
    """Attach the top-level ``check`` and ``gate`` commands to the main app."""
    app.command("check")(check)
    app.command("gate")(gate)


def _project_path(project: Path | None) -> Path:
    from ssmcheck.project import PROJECT_FILE, bundled_project_path

    if project is not None:
        return project
    local = Path.cwd() / PROJECT_FILE
    return local if local.is_file() else bundled_project_path()


def _run(project: Path | None, jobs: int | None, out: Path, reports: list[str] | None):
    from rich.console import Console

    from ssmcheck.check import run_check
    from ssmcheck.project import load_project
    from ssmcheck.report import print_summary, scenario_verdict

    loaded = load_project(_project_path(project))
    err = Console(stderr=True)
    err.print(
        f"[bold]ssmcheck[/] {loaded.path}: {len(loaded.scenarios)} scenario(s) -> {out}",
        highlight=False,
    )

    def on_result(result, done: int, total: int) -> None:
        verdict = scenario_verdict(result).verdict.value
        err.print(f"  [{done}/{total}] {result.scenario}: {verdict}", highlight=False)

    results = run_check(
        loaded, jobs=jobs, out_dir=out, reports=list(reports or []), on_result=on_result
    )
    print_summary(results, Console())
    return loaded, results


def check(
    project: ProjectArg = None,
    jobs: Jobs = None,
    out: Out = Path("reports"),
    report: Reports = None,
) -> None:
    """Simulate and verify every scenario of a project; write reports under --out."""
    from ssmcheck.report import exit_code_for

    _, results = _run(project, jobs, out, report)
    # SystemExit, not typer.Exit: under standalone_mode=False typer.Exit would lose the code.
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
) -> None:
    """`check`, then compare execution times with the committed baseline."""
    from ssmcheck.check import (
        read_baseline,
        render_gate_markdown,
        run_gate,
        validate_max_regression,
    )
    from ssmcheck.project import load_project

    loaded = load_project(_project_path(project))
    threshold = loaded.max_regression if max_regression is None else max_regression
    validate_max_regression(threshold)
    baseline_path = baseline or loaded.folder / "reports" / "baseline.json"
    if not update_baseline:
        read_baseline(baseline_path)  # a missing baseline is an error before any simulation
    _, results = _run(loaded.path, jobs, out, report)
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
    typer.echo(markdown, nl=False)
    raise SystemExit(outcome.exit_code)
