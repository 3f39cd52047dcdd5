"""``ssmcheck trajectory``: inspect task trajectory files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from ssmcheck.console import make_console
from ssmcheck.path.trajectory_file import inspect_trajectory

app = typer.Typer(
    help="Task trajectories (path + nominal timing).",
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_TABLE_ROWS = 20  # waypoints shown in the terminal table; --json lists all
_UNITS = {
    "sdot_hat": "m/s",
    "max_sdot_hat": "m/s",
    "max_speed": "m/s",
    "max_acceleration": "m/s²",
    "max_angular_speed": "rad/s",
    "max_angular_acceleration": "rad/s²",
    "start_speed": "m/s",
    "end_speed": "m/s",
}


@app.command("inspect")
def inspect(
    file: Annotated[Path, typer.Argument(help="Trajectory YAML file.")],
    robot: Annotated[
        str | None,
        typer.Option(
            "--robot", help="Robot name or URDF: check the given q0, or solve q0: ik by IK."
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON for machines.")] = False,
) -> None:
    """Path length, nominal duration, waypoints, task kind, frame and start configuration.

    \b
    Example:
      ssmcheck trajectory inspect trajectories/reel_insertion_panda.yaml --robot panda
    """
    summary = inspect_trajectory(file, robot=robot)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    _print(summary)


def _fmt(values: list[float], digits: int = 4) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def _print(summary: dict) -> None:
    console = make_console()
    timing = summary["timing"]
    overview = Table(title=f"trajectory {summary['name']}", show_header=False)
    overview.add_column("property", style="bold")
    overview.add_column("value")
    overview.add_row("file", escape(summary["file"]))
    if summary["csv"]:
        overview.add_row("timed CSV", escape(summary["csv"]["file"]))
    if summary["description"]:
        overview.add_row("description", escape(summary["description"]))
    overview.add_row("task kind", f"{summary['task_kind']} (m = {summary['m']})")
    overview.add_row("task frame", escape(summary["task_frame"]))
    overview.add_row("path length", f"{summary['length']:.6f} m")
    overview.add_row("timing", timing["kind"])
    for key, value in timing.items():
        if key in ("kind", "nominal_duration"):
            continue
        overview.add_row(f"  {key}", f"{value:g} {_UNITS.get(key, '')}".rstrip())
    overview.add_row("nominal duration", f"{timing['nominal_duration']:.4f} s")
    q0 = summary["q0"]
    if q0["value"] is None:
        overview.add_row("q0", "ik (give --robot to solve it)")
    else:
        label = "q0 (IK)" if q0["source"] == "ik" else "q0"
        overview.add_row(label, escape(_fmt(q0["value"], 6) + " rad"))
    if "robot" in q0:
        overview.add_row("  robot", escape(q0["robot"]))
        overview.add_row("  position error", f"{q0['position_error']:.3e} m")
        if q0["orientation_error"] is not None:
            overview.add_row("  orientation error", f"{q0['orientation_error']:.3e} rad")
    console.print(overview)

    waypoints = summary["waypoints"]
    timed = bool(waypoints) and "t" in waypoints[0]
    table = Table(title=f"waypoints ({len(waypoints)})")
    table.add_column("#", justify="right")
    if timed:
        table.add_column(escape("t [s]"), justify="right")
    table.add_column(escape("s [m]"), justify="right")
    table.add_column(escape("position [m]"))
    table.add_column("orientation qx qy qz qw")
    shown: list[tuple[int, dict] | tuple[None, None]] = list(enumerate(waypoints))
    if len(shown) > _TABLE_ROWS:
        half = _TABLE_ROWS // 2
        shown = [*shown[:half], (None, None), *shown[-half:]]
    for index, waypoint in shown:
        if waypoint is None:
            hidden = len(waypoints) - 2 * (_TABLE_ROWS // 2)
            table.add_row(
                "…", *([""] if timed else []), "", f"{hidden} more (--json lists all)", ""
            )
            continue
        orientation = waypoint["orientation_xyzw"]
        table.add_row(
            str(index),
            *([f"{waypoint['t']:.3f}"] if timed else []),
            f"{waypoint['s']:.4f}",
            escape(_fmt(waypoint["position"])),
            "—" if orientation is None else escape(_fmt(orientation)),
        )
    console.print(table)


def register(root: typer.Typer) -> None:
    """Attach the ``trajectory`` group to the root app."""
    root.add_typer(app, name="trajectory")
