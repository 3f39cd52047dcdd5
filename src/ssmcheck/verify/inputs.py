"""Reload the inputs a run names and make sure they are the ones the run was made from.

Everything the verifier uses comes from the original input files, never from the numbers the
simulator logged: the URDF (robot, limits, capsules), the task trajectory and the human trace
are reloaded from the paths in the run's metadata, and each file's SHA-256 must match the one
recorded (a mismatch is a :class:`~ssmcheck.errors.RunFileError` unless changed inputs are
explicitly allowed, in which case it becomes a message of the result). The run's joints must
be the robot's, and the capsules the simulator logged must be the ones the verifier refits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from ssmcheck.cell import CellSettings
from ssmcheck.errors import RunFileError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.robot.capsules import capsule_labels
from ssmcheck.robot.model import JointLimit, RobotModel, file_sha256, load_robot
from ssmcheck.sim.run_file import InputFile, Run, RunMetadata

__all__ = ["DEFAULT_TOLERANCES", "CAPSULE_TOL", "VerifierInputs", "capsule_labels", "load_inputs"]

DEFAULT_TOLERANCES: dict[str, float] = {
    "tol_p": 1e-3,  # [m] path position error and EE distance to the path curve
    "tol_o": 1e-2,  # [rad] path orientation error (pose tasks)
    "tol_v": 1e-3,  # [m/s] inclusive comparison v_rh <= v_max + tol_v
}
CAPSULE_TOL = 1e-9  # [m] logged vs refitted capsule end points and radii


@dataclass(frozen=True, eq=False)
class VerifierInputs:
    """The reloaded, checked inputs of one run.

    Attributes:
        run: the run (samples and metadata).
        robot: robot model reloaded from the URDF, with limits and capsules.
        capsule_labels: one label per robot capsule (as the run logged them).
        trajectory: the task trajectory (``.path``, ``.timing``).
        human: the human trace.
        cell: the cell settings of the run.
        params: eq. (6) constants, ``tol_v`` from the run's tolerances.
        policy: the human-tracking gap policy.
        gap_grace: how long after ``max_bridge`` a long tracking gap is still a reach region
            before the human counts as unknown [s]: the cell's ``sensor_latency`` plus the
            run's control period ``dt`` (see :meth:`ssmcheck.human.HumanTrace.sample`).
        tolerances: ``tol_p`` [m], ``tol_o`` [rad], ``tol_v`` [m/s] used by the checks.
        messages: warnings for the result (changed inputs, loose tolerances, ...).
        files: role -> path of every input file used.
        requirement: the declared requirement (None: the run's own parameters are the bar).
        mismatches: fields where the run's metadata differs from the requirement.
    """

    run: Run
    robot: RobotModel
    capsule_labels: tuple[str, ...]
    trajectory: Any
    human: Any
    cell: CellSettings
    params: Any
    policy: Any
    gap_grace: float
    tolerances: dict[str, float]
    messages: tuple[str, ...]
    files: dict[str, str]
    requirement: Any = None
    mismatches: tuple = ()


class _Checker:
    """Collects hash checks and messages for one run."""

    def __init__(self, run_path: Path | None, allow_changed: bool) -> None:
        self.run_path = run_path
        self.allow_changed = allow_changed
        self.messages: list[str] = []
        self.files: dict[str, str] = {}

    def file(self, role: str, entry: InputFile, *, path: Path | None = None) -> Path:
        """Path of an input file after checking it exists and has the recorded SHA-256."""
        path = Path(entry.path) if path is None else path
        if not path.is_file():
            raise RunFileError(
                f"{role} input {path} not found (moved or deleted since the run)",
                file=self.run_path,
                field=f"metadata.{role}.path",
                fix="restore the file, or re-run `ssmcheck simulate`",
            )
        digest = file_sha256(path)
        if digest != entry.sha256:
            problem = (
                f"input changed since the run: {role} file {path} has SHA-256 "
                f"{digest[:12]}..., the run recorded {entry.sha256[:12]}..."
            )
            if not self.allow_changed:
                raise RunFileError(
                    problem,
                    file=self.run_path,
                    field=f"metadata.{role}.sha256",
                    fix="re-run `ssmcheck simulate`, or pass --allow-changed-inputs",
                )
            self.messages.append(problem + " (allowed by --allow-changed-inputs)")
        self.files[role] = str(path)
        return path


def _urdf_path(meta: RunMetadata, checker: _Checker) -> Path:
    """The URDF: the recorded path, else the catalog entry of the recorded robot name."""
    recorded = Path(meta.urdf.path)
    if recorded.is_file():
        return checker.file("urdf", meta.urdf)
    from ssmcheck.robot.catalog import NAMED_ROBOTS, named_robot_urdf

    if meta.robot.lower() in NAMED_ROBOTS:
        _, path = named_robot_urdf(meta.robot)
        return checker.file("urdf", meta.urdf, path=path)
    return checker.file("urdf", meta.urdf)


def _tolerances(meta: RunMetadata, run_path: Path | None, messages: list[str]) -> dict[str, float]:
    from ssmcheck.requirement import check_tolerances

    check_tolerances(meta.tolerances, run_path, "metadata.tolerances.")
    check_tolerances(
        {"tol_v": meta.cell.get("ssm", {}).get("tol_v")}, run_path, "metadata.cell.ssm."
    )
    tolerances = dict(DEFAULT_TOLERANCES)
    for key, value in meta.tolerances.items():
        if key not in DEFAULT_TOLERANCES:
            continue  # e.g. tol_q of the simulator; the verifier's own are fixed
        if not (math.isfinite(value) and value >= 0):
            raise RunFileError(
                f"tolerance {key} = {excerpt(value)} must be finite and >= 0",
                file=run_path,
                field=f"metadata.tolerances.{key}",
            )
        tolerances[key] = float(value)
        if value > DEFAULT_TOLERANCES[key]:
            messages.append(
                f"tolerance {key} = {value:g} is looser than the default "
                f"{DEFAULT_TOLERANCES[key]:g}; the checks use the run's value"
            )
    return tolerances


def _compare_capsules(
    meta: RunMetadata, robot: RobotModel, run_path: Path | None
) -> tuple[str, ...]:
    logged = meta.capsules
    fitted = robot.capsules
    field = "metadata.capsules"
    fix = "the capsules the run used differ from the inputs; re-run `ssmcheck simulate`"
    if len(logged) != len(fitted):
        raise RunFileError(
            f"the run logged {len(logged)} robot capsules, the inputs give {len(fitted)}",
            file=run_path,
            field=field,
            fix=fix,
        )
    for i, (entry, capsule) in enumerate(zip(logged, fitted, strict=True)):
        try:
            same = (
                entry["link"] == capsule.link
                and int(entry["joint_id"]) == capsule.joint_id
                and np.allclose(entry["p0"], capsule.p0, rtol=0.0, atol=CAPSULE_TOL)
                and np.allclose(entry["p1"], capsule.p1, rtol=0.0, atol=CAPSULE_TOL)
                and abs(float(entry["radius"]) - capsule.radius) <= CAPSULE_TOL
            )
        except (KeyError, TypeError, ValueError) as error:
            raise RunFileError(
                f"capsule {i} is malformed ({type(error).__name__}: {error})",
                file=run_path,
                field=f"{field}[{i}]",
                fix="expected {label, link, joint_id, p0, p1, radius}",
            ) from error
        if not same:
            raise RunFileError(
                f"capsule {i} (link {excerpt(entry.get('link'))}) differs from the refitted "
                "capsule "
                f"of link {excerpt(capsule.link)}",
                file=run_path,
                field=f"{field}[{i}]",
                fix=fix,
            )
    defaults = capsule_labels([c.link for c in fitted])
    labels = tuple(str(e.get("label") or d) for e, d in zip(logged, defaults, strict=True))
    return labels if len(set(labels)) == len(labels) else defaults


def _compare_limits(meta: RunMetadata, robot: RobotModel, messages: list[str]) -> None:
    for i, joint in enumerate(robot.joint_names):
        used = meta.joint_limits.get(joint)
        mine = (robot.q_min[i], robot.q_max[i], robot.qdot_max[i])
        if used is None or len(used) != 3 or not np.allclose(used, mine, rtol=0, atol=1e-12):
            messages.append(
                f"joint {joint}: the run recorded limits {used}, the URDF and overrides give "
                f"{[float(x) for x in mine]}; the checks use the latter"
            )


def load_inputs(
    run: Run, *, allow_changed_inputs: bool = False, requirement=None
) -> VerifierInputs:
    """Reload and check every input of a run.

    With a ``requirement`` (:class:`ssmcheck.requirement.Requirement`), the checks use the
    requirement's cell, tolerances, robot, base pose, limits, capsules and human options;
    every field where the run's metadata differs is listed in ``mismatches``. Without one,
    the run's own declared parameters are used (their tolerances capped).

    Args:
        run: the run read by :func:`ssmcheck.sim.run_file.read_run`.
        allow_changed_inputs: turn SHA-256 mismatches into messages instead of errors.
        requirement: the declared requirement, or None.

    Returns:
        The inputs.

    Raises:
        RunFileError: an input is missing or changed, the run is of another robot, its
            capsules differ from the refitted ones, or its metadata is unusable.
        InputError: an input file itself is invalid (its own error type).
    """
    from ssmcheck.human import load_human_trace
    from ssmcheck.path import load_trajectory

    meta = run.metadata
    where = run.source
    mismatches: list = []
    if requirement is not None:
        from ssmcheck.requirement import compare

        mismatches = compare(requirement, meta)
        meta = _as_required(meta, requirement)
    checker = _Checker(where, allow_changed_inputs)
    if not (math.isfinite(meta.dt) and meta.dt > 0):
        raise RunFileError(
            f"control period dt = {meta.dt!r} must be finite and > 0",
            file=where,
            field="metadata.dt",
        )
    try:
        cell = (
            requirement.cell if requirement is not None else CellSettings.model_validate(meta.cell)
        )
    except ValidationError as error:
        first = error.errors()[0]
        place = ".".join(str(p) for p in first["loc"])
        raise RunFileError(first["msg"], file=where, field=f"metadata.cell.{place}") from error

    urdf = _urdf_path(meta, checker)
    capsule_spec: str | Path = "fit"
    if requirement is not None and requirement.capsules not in (None, "fit"):
        capsule_spec = Path(requirement.capsules)
        checker.files["capsules_file"] = str(capsule_spec)
    elif requirement is not None and requirement.capsules == "fit":
        capsule_spec = "fit"
    elif meta.capsules_file is not None:
        capsule_spec = checker.file("capsules_file", meta.capsules_file)
    try:
        limits = {
            joint: JointLimit(**{k: float(v) for k, v in override.items()})
            for joint, override in meta.limit_overrides.items()
        }
    except (TypeError, ValueError) as error:
        raise RunFileError(
            f"unusable limit override ({error})",
            file=where,
            field="metadata.limit_overrides",
            fix="each joint maps to {lower, upper, velocity} numbers",
        ) from error
    base_pose = np.asarray(meta.base_pose, dtype=float)
    robot = load_robot(
        urdf,
        task_frame=meta.task_frame,
        base_pose=base_pose,
        limits=limits,
        capsules=capsule_spec,
    )
    if tuple(meta.joint_names) != robot.joint_names:
        raise RunFileError(
            f"the run is of another robot: joints {', '.join(meta.joint_names)}, but "
            f"{robot.name} has {', '.join(robot.joint_names)}",
            file=where,
            field="metadata.joint_names",
            fix="verify the run against the robot it was made with",
        )
    try:
        labels = _compare_capsules(meta, robot, where)
    except RunFileError as error:
        if requirement is None:
            raise
        from ssmcheck.requirement import Mismatch

        mismatches.append(Mismatch("capsules", "the requirement's capsules", error.problem))
        labels = tuple(capsule_labels([c.link for c in robot.capsules]))
    messages = checker.messages
    if requirement is None:
        _compare_limits(meta, robot, messages)

    trajectory_path = checker.file("trajectory", meta.trajectory)
    if meta.trajectory_csv is not None:
        checker.file("trajectory_csv", meta.trajectory_csv)
    trajectory = load_trajectory(trajectory_path)
    if trajectory.task_frame != meta.task_frame:
        raise RunFileError(
            f"the trajectory's task frame {excerpt(trajectory.task_frame)} is not the run's "
            f"{excerpt(meta.task_frame)}",
            file=where,
            field="metadata.task_frame",
            fix="verify the run against the trajectory it was made with",
        )
    human_path = checker.file("human", meta.human)
    try:
        human = load_human_trace(human_path, **meta.human_options)
    except TypeError as error:  # an option load_human_trace does not know
        raise RunFileError(
            f"unusable human options {sorted(meta.human_options)} ({error})",
            file=where,
            field="metadata.human_options",
        ) from error

    if requirement is not None:
        tolerances = {**DEFAULT_TOLERANCES, **requirement.tolerances}
    else:
        tolerances = _tolerances(meta, where, messages)
    params = cell.ssm.parameters()
    if params.tol_v != tolerances["tol_v"]:
        import dataclasses

        params = dataclasses.replace(params, tol_v=tolerances["tol_v"])
    if requirement is None and abs(meta.dt - cell.control_period) > 1e-12:
        messages.append(
            f"the run's dt = {meta.dt:g} s differs from the cell's control period "
            f"{cell.control_period:g} s; the checks use the run's dt"
        )
    return VerifierInputs(
        run=run,
        robot=robot,
        capsule_labels=labels,
        trajectory=trajectory,
        human=human,
        cell=cell,
        params=params,
        policy=cell.gaps.policy(),
        gap_grace=float(cell.sensor_latency) + float(meta.dt),
        tolerances=tolerances,
        messages=tuple(messages),
        files=dict(checker.files),
        requirement=requirement,
        mismatches=tuple(mismatches),
    )


def _as_required(meta: RunMetadata, requirement) -> RunMetadata:
    """The run's metadata with every declared field replaced by the requirement's value (the
    evidence, ``t``, ``q``, ``u``, and the input files, stay the run's)."""
    from ssmcheck.requirement import scenario_of

    update: dict[str, Any] = {
        "cell": requirement.cell.model_dump(mode="json"),
        "base_pose": requirement.cell.robot_base.matrix().tolist(),
        "tolerances": dict(requirement.tolerances),
    }
    if requirement.joint_limits is not None:
        update["limit_overrides"] = {
            joint: {k: float(v) for k, v in vars(limit).items() if v is not None}
            for joint, limit in requirement.joint_limits.items()
        }
    if requirement.robot is not None and requirement.robot != meta.robot:
        path = Path(requirement.robot)
        if not path.is_file():
            from ssmcheck.robot.catalog import NAMED_ROBOTS, named_robot_urdf

            if requirement.robot.lower() in NAMED_ROBOTS:
                path = Path(named_robot_urdf(requirement.robot)[1])
        if path.is_file():
            update["urdf"] = InputFile(path=str(path), sha256=file_sha256(path))
        update["robot"] = requirement.robot
    _, entry = scenario_of(requirement, meta)
    if entry is not None:
        update["human_options"] = dict(entry[2])
    return meta.model_copy(update=update)
