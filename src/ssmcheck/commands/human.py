"""``ssmcheck human``: inspect and convert recorded human motion (canonical CSV, Vicon, Motive
CSV, C3D, ROS 2 bags)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ssmcheck.errors import UsageError
from ssmcheck.human.files import convert_human_trace
from ssmcheck.human.gaps import GapPolicy
from ssmcheck.human.inspect import TraceSummary, inspect_human_file
from ssmcheck.human.transform import RigidTransform

human_app = typer.Typer(
    help="Recorded human motion: inspect a trace, convert it to the canonical CSV.",
    no_args_is_help=True,
)

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]

SkeletonOpt = Annotated[
    Path | None,
    typer.Option(
        "--skeleton",
        help="Skeleton YAML (keypoint recordings: Vicon, Motive, C3D, bag): keypoints -> "
        "capsules, radii [m].",
    ),
]
FrameOpt = Annotated[
    str | None,
    typer.Option("--frame", help="ROS 2 bag with several TF trees: root frame of the person."),
]
TransformOpt = Annotated[
    Path | None,
    typer.Option("--transform", help="Mocap -> cell transform YAML (rotation, translation [m])."),
]
RpyOpt = Annotated[
    Vec3 | None,
    typer.Option(
        "--rpy-deg",
        help="Rotation mocap -> cell as roll pitch yaw [deg], R = Rz Ry Rx.",
    ),
]
QuatOpt = Annotated[
    Vec4 | None,
    typer.Option("--quat-wxyz", help="Rotation mocap -> cell as a unit quaternion w x y z."),
]
TranslationOpt = Annotated[
    Vec3 | None,
    typer.Option("--translation", help="Origin of the mocap frame in the cell frame x y z [m]."),
]


def _transform(
    file: Path | None, rpy: Vec3 | None, quat: Vec4 | None, translation: Vec3 | None
) -> RigidTransform | Path | None:
    """The transform the options ask for (None: the format's default)."""
    inline = rpy is not None or quat is not None or translation is not None
    if file is not None and inline:
        raise UsageError(
            "--transform cannot be combined with --rpy-deg/--quat-wxyz/--translation",
            field="--transform",
            fix="give the transform either as a YAML file or as options",
        )
    if rpy is not None and quat is not None:
        raise UsageError(
            "--rpy-deg and --quat-wxyz both given",
            field="--rpy-deg",
            fix="give the rotation once",
        )
    if not inline:
        return file
    shift = translation if translation is not None else (0.0, 0.0, 0.0)
    if quat is not None:
        return RigidTransform.from_quaternion(quat, shift)
    return RigidTransform.from_rpy(rpy if rpy is not None else (0.0, 0.0, 0.0), shift, degrees=True)


def _xyz(values: tuple[float, float, float] | None) -> str:
    return "-" if values is None else "(" + ", ".join(f"{v:.3f}" for v in values) + ")"


def _print_summary(summary: TraceSummary, max_gaps: int = 20) -> None:
    from rich.table import Table

    from ssmcheck.console import make_console

    console = make_console()
    table = Table(title=f"human trace {summary.file}", show_header=False)
    table.add_column("property")
    table.add_column("value")
    table.add_row("format", summary.format)
    table.add_row("frames", str(summary.frames))
    table.add_row("rate", "-" if summary.rate is None else f"{summary.rate:g} Hz")
    table.add_row(
        "time",
        f"{summary.start:.3f} s .. {summary.end:.3f} s (duration {summary.duration:.3f} s)",
    )
    table.add_row(
        "segments",
        ", ".join(f"{n} ({r:g} m)" for n, r in summary.segments) or "none (nobody in the cell)",
    )
    if summary.keypoints:
        table.add_row("keypoints", ", ".join(summary.keypoints))
    if summary.blank_rows is not None:
        table.add_row("rows with blank cells", str(summary.blank_rows))
    table.add_row("frames with an untracked segment", str(summary.untracked_frames))
    table.add_row(
        "gaps",
        f"{len(summary.gaps)}: {summary.bridged_count} bridged ({summary.bridged_time:.3f} s), "
        f"{summary.unknown_count} human unknown ({summary.unknown_time:.3f} s) "
        f"[v_h_max {summary.policy.v_h_max:g} m/s, max_bridge {summary.policy.max_bridge:g} s]",
    )
    table.add_row(
        "extent (endpoints)", f"min {_xyz(summary.extent_min)} max {_xyz(summary.extent_max)} m"
    )
    table.add_row(
        "envelope (with radii)",
        f"min {_xyz(summary.envelope_min)} max {_xyz(summary.envelope_max)} m",
    )
    if summary.peak_speed is not None:
        table.add_row(
            "peak endpoint speed",
            f"{summary.peak_speed:.2f} m/s ({summary.peak_speed_segment} "
            f"at {summary.peak_speed_time:.2f} s)",
        )
    console.print(table)
    if summary.gaps:
        gaps = Table(title="gaps")
        for col in ("start [s]", "end [s]", "duration [s]", "frames", "segments", "treatment"):
            gaps.add_column(col)
        for gap in summary.gaps[:max_gaps]:
            gaps.add_row(
                f"{gap.start:.3f}",
                f"{gap.end:.3f}",
                f"{gap.duration:.3f}",
                f"{gap.frames} ({gap.first_frame}..{gap.last_frame})",
                ", ".join(gap.segments),
                "bridged" if gap.bridged else "human unknown",
            )
        console.print(gaps)
        if len(summary.gaps) > max_gaps:
            console.print(f"... and {len(summary.gaps) - max_gaps} more gaps (see --json)")


def _print_approach(approach) -> None:
    """The closest approach to the nominal motion, one line each."""
    first, last = approach.recording
    typer.echo(
        f"nominal robot motion {approach.nominal_duration:.2f} s ({approach.samples} samples); "
        f"person known at {approach.overlap} of them (recording {first:.2f} .. {last:.2f} s)"
    )
    if approach.distance is None:
        typer.echo("closest approach: none (the person is never in the cell during the motion)")
        return
    typer.echo(
        f"closest approach: {approach.distance:.3f} m at t = {approach.t:.2f} s between "
        f"{approach.robot_capsule} and {approach.human_segment} "
        f"(robot {_xyz(approach.robot_point)}, person {_xyz(approach.human_point)} m)"
    )


@human_app.command("inspect")
def inspect(
    file: Annotated[
        Path,
        typer.Argument(help="Canonical CSV, Vicon 'Objects' or Motive CSV, C3D, ROS 2 bag."),
    ],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
    skeleton: SkeletonOpt = None,
    transform: TransformOpt = None,
    rpy_deg: RpyOpt = None,
    quat_wxyz: QuatOpt = None,
    translation: TranslationOpt = None,
    v_h_max: Annotated[
        float, typer.Option("--v-h-max", help="Human speed assumed inside gaps [m/s].")
    ] = GapPolicy.v_h_max,
    max_bridge: Annotated[
        float, typer.Option("--max-bridge", help="Longest gap bridged conservatively [s].")
    ] = GapPolicy.max_bridge,
    frame: FrameOpt = None,
    robot: Annotated[
        str | None,
        typer.Option("--robot", help="With --trajectory: robot (name, URDF or xacro)."),
    ] = None,
    trajectory: Annotated[
        Path | None,
        typer.Option(
            "--trajectory", help="With --robot: print the closest approach to its nominal motion."
        ),
    ] = None,
    cell: Annotated[
        Path | None, typer.Option("--cell", help="With --robot: cell YAML (base pose, period).")
    ] = None,
) -> None:
    """Format, rate, duration, segments, gaps and extent of a human trace; with --robot and
    --trajectory also its closest approach to the robot's nominal motion.

    \b
    Example:
      ssmcheck human inspect human_traces/handover_0.csv --json
    """
    if (robot is None) != (trajectory is None) or (cell is not None and robot is None):
        raise UsageError(
            "--robot and --trajectory (and --cell) go together",
            field="--robot" if robot is None else "--trajectory",
            fix="give both --robot and --trajectory to see the closest approach",
        )
    placement = _transform(transform, rpy_deg, quat_wxyz, translation)
    policy = GapPolicy(v_h_max=v_h_max, max_bridge=max_bridge)
    summary = inspect_human_file(
        file, skeleton=skeleton, transform=placement, policy=policy, frame=frame
    )
    approach = None
    if robot is not None and trajectory is not None:
        from ssmcheck.cell import load_cell
        from ssmcheck.human.files import load_human_trace
        from ssmcheck.sim.approach import closest_approach

        trace = load_human_trace(file, skeleton=skeleton, transform=placement, frame=frame)
        approach = closest_approach(trace, robot, trajectory, load_cell(cell))
    if as_json:
        data = summary.to_dict()
        if approach is not None:
            data["closest_approach"] = approach.to_dict()
        typer.echo(json.dumps(data, indent=2))
    else:
        _print_summary(summary)
        if approach is not None:
            _print_approach(approach)


@human_app.command("convert")
def convert(
    src: Annotated[Path, typer.Argument(help="Input trace (any format `inspect` reads).")],
    dst: Annotated[Path, typer.Argument(help="Output canonical CSV.")],
    skeleton: SkeletonOpt = None,
    transform: TransformOpt = None,
    rpy_deg: RpyOpt = None,
    quat_wxyz: QuatOpt = None,
    translation: TranslationOpt = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing output.")] = False,
    frame: FrameOpt = None,
) -> None:
    """Write a human trace as canonical CSV (the input is never modified).

    \b
    Example:
      ssmcheck human convert human_traces/raw/HumanRobotHandover_0.csv human_traces/handover.csv
    """
    trace = convert_human_trace(
        src,
        dst,
        skeleton=skeleton,
        transform=_transform(transform, rpy_deg, quat_wxyz, translation),
        frame=frame,
        overwrite=force,
    )
    typer.echo(
        f"wrote {dst}: {trace.frame_count} frames, {len(trace.segments)} segments, "
        f"{trace.duration:.3f} s"
    )


def register(app: typer.Typer) -> None:
    """Attach the ``human`` command group."""
    app.add_typer(human_app, name="human")
