"""``ssmcheck verify RUN.parquet``: check every sample of a run against its original inputs.

Exit codes (docs/design.md#reports): 0 PASS, 1 FAIL or INCOMPLETE, 2 unusable run or input
(one-line error on stderr; a run with zero samples is never a PASS), 3 internal error.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    """Attach the top-level ``verify`` command to the main app."""
    app.command("verify")(verify)


def verify(
    run: Annotated[Path, typer.Argument(help="Run file (Parquet) written by `ssmcheck simulate`.")],
    allow_changed_inputs: Annotated[
        bool,
        typer.Option(
            "--allow-changed-inputs",
            help="Verify even when an input file's SHA-256 differs from the one the run "
            "recorded (reported as a warning).",
        ),
    ] = False,
    report: Annotated[
        list[str] | None,
        typer.Option(
            "--report",
            metavar="FORMAT:PATH",
            help="Also write a report (json, markdown, junit, html); repeatable. Written "
            "whatever the verdict.",
        ),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the JSON report on stdout instead of tables.")
    ] = False,
    project: Annotated[
        Path | None,
        typer.Option(
            "--project",
            help="Verify against the requirement this project file declares (cell, "
            "tolerances, robot, limits, capsules, the scenario's human); every field of the "
            "run's metadata that differs fails the `requirements` check.",
        ),
    ] = None,
    cell: Annotated[
        Path | None,
        typer.Option(
            "--cell",
            help="Verify against the cell parameters this file declares (SSM constants, "
            "latency, control period, gaps, base pose, tol_v).",
        ),
    ] = None,
) -> None:
    """Independently verify a run: eq. (6) on every capsule pair, path, limits, log.

    \b
    Example:
      ssmcheck verify runs/elbow.parquet --project ssmcheck.yaml --report html:elbow.html

    Without --project or --cell the run is checked against its own declared parameters,
    and every report says so.
    """
    from ssmcheck.console import make_console
    from ssmcheck.errors import SsmcheckError, UsageError
    from ssmcheck.report import (
        exit_code_for,
        parse_report_spec,
        print_summary,
        render_json,
        write_reports,
    )
    from ssmcheck.verify import error_result, verify_run

    if project is not None and cell is not None:
        raise UsageError(
            "--project and --cell are exclusive",
            field="--cell",
            fix="give the project file (it holds the cell) or the cell file, not both",
        )
    specs = list(report or [])
    for spec in specs:
        parse_report_spec(spec)  # a malformed --report is a usage error before any work
    try:
        from ssmcheck.requirement import requirement_from_cell, requirement_from_project

        requirement = (
            requirement_from_project(project)
            if project is not None
            else requirement_from_cell(cell)
            if cell is not None
            else None
        )
        result = verify_run(run, allow_changed_inputs=allow_changed_inputs, requirement=requirement)
    except SsmcheckError as error:
        if specs:
            write_reports([error_result(run, error)], specs)
        raise
    if specs:
        write_reports([result], specs)
    if as_json:
        typer.echo(render_json([result]), nl=False)
    else:
        print_summary([result], make_console())
    # SystemExit, not typer.Exit: under ``app(standalone_mode=False)`` (``ssmcheck.cli.main``)
    # click turns typer.Exit into a return value, which would lose the code.
    raise SystemExit(exit_code_for([result]))
