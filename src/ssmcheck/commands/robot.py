"""``ssmcheck robot``: inspect a robot model (joints, limits, task frame, capsules), list robots."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import typer

if TYPE_CHECKING:
    from ssmcheck.robot.model import RobotModel

robot_app = typer.Typer(
    help="Inspect robot models: named robots or URDF files.",
    no_args_is_help=True,
)


def register(app: typer.Typer) -> None:
    """Attach the ``robot`` command group to the main app."""
    app.add_typer(robot_app, name="robot")


def _limit(value: float) -> float | None:
    """JSON has no infinity: an unbounded limit is ``null``."""
    return float(value) if math.isfinite(value) else None


def _robot_summary(robot: RobotModel) -> dict[str, Any]:
    """Everything ``inspect`` shows, as plain JSON-ready data (capsules in the link frame)."""
    from ssmcheck.robot.capsules import capsule_in_link_frame

    model = robot.model
    joints = []
    for i, name in enumerate(robot.joint_names):
        joint = model.joints[model.getJointId(name)]
        prismatic = joint.shortname().startswith("JointModelP")
        continuous = not (math.isfinite(robot.q_min[i]) or math.isfinite(robot.q_max[i]))
        joints.append(
            {
                "name": name,
                "type": "prismatic" if prismatic else ("continuous" if continuous else "revolute"),
                "lower": _limit(robot.q_min[i]),
                "upper": _limit(robot.q_max[i]),
                "velocity": float(robot.qdot_max[i]),
                "unit": "m" if prismatic else "rad",
            }
        )
    frame = model.frames[robot.task_frame_id]
    capsules = []
    for capsule in robot.capsules:
        p0, p1 = capsule_in_link_frame(robot, capsule)
        capsules.append(
            {
                "link": capsule.link,
                "joint": model.names[capsule.joint_id],
                "p0": [round(float(v), 9) for v in p0],
                "p1": [round(float(v), 9) for v in p1],
                "radius": round(capsule.radius, 9),
            }
        )
    return {
        "name": robot.name,
        "urdf": str(robot.urdf_path),
        "urdf_sha256": robot.urdf_sha256,
        "dof": robot.nq,
        "task_frame": robot.task_frame,
        "task_frame_joint": model.names[frame.parentJoint],
        "base_pose": np.asarray(robot.base_pose).tolist(),
        "joints": joints,
        "locked_joints": list(robot.locked_joints),
        "capsule_frame": "link",
        "capsules": capsules,
    }


def _number(value: float | None, digits: int = 4) -> str:
    return "unbounded" if value is None else f"{value:.{digits}f}"


def _vector(values: list[float]) -> str:
    return " ".join(f"{round(v, 3) + 0.0:.3f}" for v in values)  # + 0.0 drops "-0.000"


@robot_app.command("inspect")
def inspect(
    robot: Annotated[str, typer.Argument(help="Robot name (see `ssmcheck robot list`) or URDF.")],
    frame: Annotated[
        str | None, typer.Option("--frame", help="Task (end-effector) frame; default per robot.")
    ] = None,
    capsules: Annotated[
        Path | None,
        typer.Option("--capsules", help="Capsule YAML file overriding fitted capsules."),
    ] = None,
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead.")] = False,
) -> None:
    """Show joints with limits, the task frame and the link capsules of a robot.

    \b
    Example:
      ssmcheck robot inspect panda --json
    """
    from ssmcheck.robot.model import load_robot

    model = load_robot(robot, task_frame=frame, capsules=capsules if capsules else "fit")
    summary = _robot_summary(model)
    if json_output:
        typer.echo(json.dumps(summary, indent=2))
        return

    from rich.table import Table

    from ssmcheck.console import make_console

    console = make_console()
    console.print(
        f"[bold]{summary['name']}[/bold]: {summary['dof']} DoF\nURDF: {summary['urdf']}\n"
        f"task frame: [bold]{summary['task_frame']}[/bold] (on {summary['task_frame_joint']})"
        + (f"\nlocked: {', '.join(summary['locked_joints'])}" if summary["locked_joints"] else "")
    )
    if not np.allclose(model.base_pose, np.eye(4)):
        console.print(f"base pose T_cell_base: {summary['base_pose']}")
    joints = Table(title="Joints")
    for column in ("#", "joint", "type", "lower", "upper", "max speed"):
        joints.add_column(column, justify="right" if column in ("#", "lower", "upper") else "left")
    for i, joint in enumerate(summary["joints"], start=1):
        unit = joint["unit"]
        joints.add_row(
            str(i),
            joint["name"],
            joint["type"],
            _number(joint["lower"]),
            _number(joint["upper"]),
            f"{joint['velocity']:.3f} {unit}/s",
        )
    console.print(joints)
    table = Table(title=f"Capsules ({len(summary['capsules'])}) in link frames [m]")
    for column in ("link", "p0 x y z", "p1 x y z", "radius"):
        table.add_column(column, no_wrap=True)
    for capsule in summary["capsules"]:
        table.add_row(
            capsule["link"],
            _vector(capsule["p0"]),
            _vector(capsule["p1"]),
            f"{capsule['radius']:.4f}",
        )
    console.print(table)


@robot_app.command("list")
def list_robots(
    json_output: Annotated[bool, typer.Option("--json", help="Print JSON instead.")] = False,
) -> None:
    """List the robots available by name (offline, from example-robot-data).

    \b
    Example:
      ssmcheck robot list
    """
    from ssmcheck.errors import RobotModelError
    from ssmcheck.robot.catalog import NAMED_ROBOTS, share_directory

    try:
        share: Path | None = share_directory() / "example-robot-data"
    except RobotModelError:
        share = None
    rows: list[dict[str, Any]] = [
        {
            "name": entry.name,
            "description": entry.description,
            "task_frame": entry.task_frame,
            "available": share is not None and (share / entry.urdf).is_file(),
        }
        for entry in sorted(NAMED_ROBOTS.values(), key=lambda e: e.name)
    ]
    if json_output:
        typer.echo(json.dumps(rows, indent=2))
        return
    from rich.table import Table

    from ssmcheck.console import make_console

    table = Table(title="Named robots")
    for column in ("name", "description", "default task frame", "available"):
        table.add_column(column)
    for row in rows:
        table.add_row(
            row["name"], row["description"], row["task_frame"], "yes" if row["available"] else "no"
        )
    make_console().print(table)
