"""``ssmcheck simulate``: one closed-loop run written to a Parquet run file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from ssmcheck.errors import UsageError
from ssmcheck.io.excerpt import excerpt


def simulate_command(
    robot: Annotated[str, typer.Option("--robot", help="Robot name (panda, ur10, ...) or URDF.")],
    trajectory: Annotated[Path, typer.Option("--trajectory", help="Task trajectory YAML.")],
    human: Annotated[Path, typer.Option("--human", help="Human trace (canonical CSV or Vicon).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Run file to write (.parquet).")],
    cell: Annotated[Path | None, typer.Option("--cell", help="Cell parameters YAML.")] = None,
    controller: Annotated[
        str, typer.Option("--controller", help="mpc | scaling | nominal")
    ] = "mpc",
    horizon: Annotated[int | None, typer.Option("--horizon", help="NMPC horizon N.")] = None,
    solver: Annotated[str | None, typer.Option("--solver", help="rti | ipopt")] = None,
    compiled: Annotated[
        bool, typer.Option("--compiled", help="Compile the NMPC kinematics with gcc (cached).")
    ] = False,
    planned_csv: Annotated[
        Path | None, typer.Option("--planned-csv", help="Also write t, q, u as CSV.")
    ] = None,
    planned_yaml: Annotated[
        Path | None,
        typer.Option(
            "--planned-yaml", help="Also write the motion as a JointTrajectory message (YAML)."
        ),
    ] = None,
    planned_bag: Annotated[
        Path | None,
        typer.Option(
            "--planned-bag", help="Also write the motion as a ROS 2 bag (JointTrajectory)."
        ),
    ] = None,
    joint_limits: Annotated[
        Path | None,
        typer.Option(
            "--joint-limits", help="YAML: joint -> {lower, upper, velocity} URDF overrides."
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing output.")] = False,
) -> None:
    """Run the NMPC (or the baseline) closed loop against recorded human motion.

    \b
    Example:
      ssmcheck simulate --robot panda --trajectory trajectories/reel_insertion_panda.yaml
        --human human_traces/elbow_hinder.csv -o runs/elbow.parquet
    """
    import dataclasses

    from ssmcheck.cell import load_cell
    from ssmcheck.control.nmpc import MpcSettings
    from ssmcheck.project import load_joint_limits
    from ssmcheck.sim.simulate import CONTROLLERS, SimulationRequest, simulate

    if controller not in CONTROLLERS:
        raise UsageError(
            f"unknown controller {excerpt(controller)}",
            field="--controller",
            fix=f"use one of {', '.join(CONTROLLERS)}",
        )
    protected = {p.resolve() for p in (trajectory, human) if p.exists()}
    if cell is not None and cell.exists():
        protected.add(cell.resolve())
    targets = (
        (output, "--output"),
        (planned_csv, "--planned-csv"),
        (planned_yaml, "--planned-yaml"),
        (planned_bag, "--planned-bag"),
    )
    for target, option in targets:
        if target is None:
            continue
        if target.resolve() in protected:
            raise UsageError(
                "refusing to overwrite an input file",
                file=target,
                field=option,
                fix="choose another output path",
            )
        if target.exists() and not force:
            raise UsageError(
                "output exists", file=target, field=option, fix="pass --force to overwrite"
            )
    settings = MpcSettings()
    changes = {}
    if horizon is not None:
        changes["horizon"] = horizon
    if solver is not None:
        changes["solver"] = solver
    if compiled:
        changes["compiled"] = True
    if changes:
        settings = dataclasses.replace(settings, **changes)
    request = SimulationRequest(
        robot=robot,
        trajectory=trajectory,
        human=human,
        cell=load_cell(cell),
        controller=controller,  # type: ignore[arg-type]
        mpc=settings,
        scenario=f"{trajectory.stem}+{human.stem}",
        limits=load_joint_limits(joint_limits) if joint_limits else {},
    )
    console = Console(stderr=True)
    with Progress(
        TextColumn("[bold]simulate[/] {task.description}"),
        BarColumn(),
        TextColumn("s = {task.completed:.3f} m"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as progress:
        task = progress.add_task(controller, total=None)

        def on_step(s: float) -> None:
            progress.update(task, completed=s)

        outcome = simulate(request, output, planned_csv=planned_csv, on_step=on_step)
    if planned_yaml is not None or planned_bag is not None:
        from ssmcheck.sim.trajectory_export import write_trajectory_bag, write_trajectory_yaml

        joints = outcome.metadata.joint_names
        if planned_yaml is not None:
            write_trajectory_yaml(planned_yaml, outcome.table, joints)
        if planned_bag is not None:
            write_trajectory_bag(planned_bag, outcome.table, joints, overwrite=force)
    table = outcome.table
    meta = outcome.metadata
    duration = float(table["t"].iloc[-1])
    typer.echo(
        f"{meta.status}: {len(table)} samples, execution {duration:.2f} s "
        f"(nominal {meta.nominal_duration:.2f} s), min alpha {table['alpha'].iloc[:-1].min():.3f}"
        f" -> {output}"
    )


def register(app: typer.Typer) -> None:
    """Attach ``simulate`` to the root app."""
    app.command("simulate")(simulate_command)
