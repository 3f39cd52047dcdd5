"""``ssmcheck init [DIR]``: scaffold a cell repository (project file, trajectory, CI workflow)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def register(app: typer.Typer) -> None:
    """Attach the top-level ``init`` command to the main app."""
    app.command("init")(init)


def init(
    folder: Annotated[
        Path, typer.Argument(help="Folder of the cell repository (created if missing).")
    ] = Path("."),
    ci: Annotated[
        str, typer.Option("--ci", help="CI workflow to add: github, gitlab, both or none.")
    ] = "github",
    force: Annotated[
        bool, typer.Option("--force", help="Overwrite files of a previous scaffold.")
    ] = False,
) -> None:
    """Scaffold a cell repository: ssmcheck.yaml, a trajectory, a CI workflow.

    Writes a commented ssmcheck.yaml, trajectories/reel_insertion_panda.yaml, two recorded
    humans (nobody; a person at the elbow) and the CI workflow pinned to this ssmcheck.
    Existing files are never overwritten without --force.

    \b
    Example:
      ssmcheck init mycell --ci gitlab
    """
    from ssmcheck.scaffold import scaffold_cell

    written = scaffold_cell(folder, ci=ci, overwrite=force)
    for path in written:
        typer.echo(f"wrote {path}")
    steps = [] if folder.resolve() == Path.cwd().resolve() else [f"cd {folder}"]
    steps += [
        "ssmcheck check                   # simulate + verify every scenario",
        "ssmcheck gate --update-baseline  # record reports/baseline.json, then commit it",
    ]
    typer.echo("next: edit ssmcheck.yaml (cell parameters, scenarios), then")
    for step in steps:
        typer.echo(f"  {step}")
