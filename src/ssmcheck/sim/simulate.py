"""``simulate``: load the inputs, run a controller closed loop, write the run file."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from ssmcheck import __version__
from ssmcheck.cell import CellSettings
from ssmcheck.control.nmpc import MpcSettings, NmpcController
from ssmcheck.control.problem import ControlProblem
from ssmcheck.control.scaling import ScalingController
from ssmcheck.errors import ProjectError, TrajectoryError, UsageError
from ssmcheck.human import load_human_trace
from ssmcheck.path import load_trajectory
from ssmcheck.robot.capsules import capsule_labels
from ssmcheck.robot.model import JointLimit, RobotModel, file_sha256, load_robot
from ssmcheck.sim.closed_loop import LoopResult, run_closed_loop
from ssmcheck.sim.run_file import InputFile, RunMetadata, write_run

ControllerName = Literal["mpc", "scaling", "nominal"]
CONTROLLERS: tuple[str, ...] = ("mpc", "scaling", "nominal")
# Verification tolerances written into the run: tol_p [m] path position, tol_o [rad] path
# orientation, tol_s [m] completion; tol_v [m/s] comes from the cell's SSM settings.
DEFAULT_TOLERANCES = {"tol_p": 1e-3, "tol_o": 0.01, "tol_s": 1e-6}


@dataclass(frozen=True)
class SimulationRequest:
    """Everything that defines one simulated scenario."""

    robot: str  # catalog name or URDF path
    trajectory: Path
    human: Path
    cell: CellSettings = field(default_factory=CellSettings)
    controller: ControllerName = "mpc"
    mpc: MpcSettings = field(default_factory=MpcSettings)
    human_options: dict[str, Any] = field(default_factory=dict)
    scenario: str = ""
    capsules_file: Path | None = None
    tolerances: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_TOLERANCES))
    limits: dict[str, JointLimit] = field(default_factory=dict)  # URDF limit overrides


@dataclass(frozen=True)
class SimulationOutcome:
    """What a simulation produced."""

    run_path: Path
    table: pd.DataFrame
    metadata: RunMetadata
    loop: LoopResult


def build_controller(problem: ControlProblem, name: str, mpc: MpcSettings):
    """The controller called ``name`` (``mpc``, ``scaling`` or ``nominal``)."""
    if name == "mpc":
        return NmpcController(problem, mpc)
    if name == "scaling":
        return ScalingController(problem)
    if name == "nominal":
        return ScalingController(problem, respect_human=False)
    raise UsageError(
        f"unknown controller {name!r}", field="--controller", fix=f"use {', '.join(CONTROLLERS)}"
    )


def simulate(
    request: SimulationRequest,
    output: Path,
    *,
    planned_csv: Path | None = None,
    on_step=None,
    robot: RobotModel | None = None,
) -> SimulationOutcome:
    """Run one scenario and write the run file ``output`` (Parquet).

    ``robot`` may be preloaded (e.g. to reuse its fitted capsules); it must have been loaded
    with ``request.robot``, ``request.limits`` and the cell's base pose, since the run file
    records those — not the object — for the verifier to reload.
    """
    from ssmcheck.io.atomic import check_writable

    cell = request.cell
    check_writable(Path(output).parent, field="--output")  # before the simulation, not after
    if planned_csv is not None:
        check_writable(Path(planned_csv).parent, field="--planned-csv")
    trajectory = load_trajectory(request.trajectory)
    nominal = float(trajectory.timing.nominal_duration)
    timeout = cell.timeout_factor * nominal + 1.0  # [s]
    _check_budget(request, timeout, cell.control_period)
    if robot is None or trajectory.task_frame != robot.task_frame:
        robot = load_robot(
            request.robot,
            task_frame=trajectory.task_frame,
            base_pose=cell.robot_base.matrix(),
            limits=request.limits,
            capsules=request.capsules_file or "fit",
        )
    q0 = trajectory.start_configuration(robot)
    human = load_human_trace(request.human, **request.human_options)
    problem = ControlProblem(
        robot=robot,
        path=trajectory.path,
        timing=trajectory.timing,
        ssm=cell.ssm.parameters(),
        dt=cell.control_period,
        human=cell.gaps.assumptions(),
    )
    controller = build_controller(problem, request.controller, request.mpc)
    loop = run_closed_loop(
        problem,
        controller,
        human,
        q0,
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=timeout,
        on_step=on_step,
    )
    metadata = RunMetadata(
        tool_version=__version__,
        controller=request.controller,
        status="complete" if loop.complete else "incomplete",
        dt=cell.control_period,
        robot=str(request.robot),
        task_frame=robot.task_frame,
        joint_names=list(robot.joint_names),
        base_pose=np.asarray(robot.base_pose).tolist(),
        joint_limits={
            j: [float(robot.q_min[i]), float(robot.q_max[i]), float(robot.qdot_max[i])]
            for i, j in enumerate(robot.joint_names)
        },
        capsules=[
            {
                "label": label,
                "link": c.link,
                "joint_id": int(c.joint_id),
                "p0": np.asarray(c.p0, float).tolist(),
                "p1": np.asarray(c.p1, float).tolist(),
                "radius": float(c.radius),
            }
            for label, c in zip(
                capsule_labels([c.link for c in robot.capsules]), robot.capsules, strict=True
            )
        ],
        limit_overrides={
            joint: {k: float(v) for k, v in dataclasses.asdict(limit).items() if v is not None}
            for joint, limit in request.limits.items()
        },
        capsules_file=_input(request.capsules_file) if request.capsules_file else None,
        urdf=InputFile(path=str(robot.urdf_path), sha256=robot.urdf_sha256),
        trajectory=_input(request.trajectory),
        trajectory_csv=_input(trajectory.csv_path) if trajectory.csv_path else None,
        human=_input(request.human),
        human_options=dict(request.human_options),
        cell=cell.model_dump(mode="json"),
        controller_settings=request.mpc.as_dict(),
        tolerances={**DEFAULT_TOLERANCES, **request.tolerances, "tol_v": cell.ssm.tol_v},
        nominal_duration=nominal,
        scenario=request.scenario,
    )
    write_run(output, loop.table, metadata)
    if planned_csv is not None:
        write_planned_csv(planned_csv, loop.table, robot.joint_names)
    return SimulationOutcome(run_path=Path(output), table=loop.table, metadata=metadata, loop=loop)


def write_planned_csv(path: Path, table: pd.DataFrame, joint_names) -> None:
    """The planned joint trajectory for a robot program: ``t`` [s], ``q.*`` [rad], ``u.*``."""
    columns = ["t"] + [f"q.{j}" for j in joint_names] + [f"u.{j}" for j in joint_names]
    from ssmcheck.io.atomic import write_atomic

    text = table[columns].to_csv(index=False, float_format="%.12g", lineterminator="\n")
    write_atomic(path, text, field="--planned-csv", mkdir=True)


def _check_budget(request: SimulationRequest, timeout: float, dt: float) -> None:
    """Refuse a run whose timeout [s] or number of control periods is above the limits."""
    from ssmcheck.io.limits import check_work

    check_work(
        "sim_time",
        timeout,
        error=TrajectoryError,
        problem="the run's timeout = timeout_factor x nominal duration + 1 s",
        file=request.trajectory,
        field="timing",
        fix="raise the nominal speed (sdot_hat) or lower cell.timeout_factor",
    )
    check_work(
        "sim_steps",
        timeout / dt,
        error=ProjectError,
        problem="the run's timeout over the control period",
        field="cell.control_period",
        fix="use a longer control period",
    )


def _input(path: Path) -> InputFile:
    path = Path(path).resolve()
    return InputFile(path=str(path), sha256=file_sha256(path))
