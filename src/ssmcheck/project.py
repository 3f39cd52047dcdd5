"""The project file ``ssmcheck.yaml``: robot, cell, MPC settings and the scenario matrix.

Example (the bundled default at the repository root)::

    version: 1
    robot: panda                  # catalog name or URDF path (relative to this file)
    joint_limits: {panda_joint4: {upper: -1.85}}   # optional URDF limit overrides
    cell: {ssm: {T_r: 0.15}}      # CellSettings (ssmcheck.cell), unknown keys rejected
    mpc: {horizon: 8}             # MpcSettings fields (ssmcheck.control.nmpc)
    controllers: [mpc]            # used by scenarios that do not name a controller
    scenarios:
      - trajectories: [trajectories/reel_insertion_panda.yaml]   # globs, relative to this file
        humans: [human_traces/nobody.csv, human_traces/*_hinder.csv]
    gate: {max_regression: 0.05}  # [-] allowed relative increase of the execution time
    allow_paths: [../shared-data]  # optional: folders outside this one files may come from
    tolerances: {tol_p: 0.001, tol_o: 0.01}   # [m], [rad] path checks (tol_v: cell.ssm)

Each scenario group expands into trajectory x human x controller; every glob must match at
least one file. A scenario is named ``[<group name>.]<trajectory stem>+<human stem>@<controller>``
(the run file name and the key in ``reports/baseline.json``); two scenarios with the same name
are an error. Every error is one line naming the file, the field and the fix.

Every file the project names (robot URDF, capsules, globs, human options) must resolve, links
followed, inside the project folder or a folder of ``allow_paths`` (:mod:`ssmcheck.io.paths`).
"""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from ssmcheck.cell import CellSettings, describe_validation_error, parse_cell, read_yaml
from ssmcheck.control.nmpc import MpcSettings
from ssmcheck.errors import ProjectError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.paths import confine, confined_glob
from ssmcheck.robot.model import JointLimit

__all__ = [
    "PROJECT_FILE",
    "Project",
    "Scenario",
    "bundled_project_path",
    "load_project",
    "project_from_document",
]

PROJECT_FILE = "ssmcheck.yaml"
ControllerName = Literal["mpc", "scaling", "nominal"]
_HUMAN_OPTIONS = ("skeleton", "transform", "frame")


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _mpc_section() -> type[BaseModel]:
    """A pydantic model with the fields, types and defaults of :class:`MpcSettings`."""
    hints = typing.get_type_hints(MpcSettings)
    fields: dict[str, Any] = {
        f.name: (hints[f.name], f.default) for f in dataclasses.fields(MpcSettings)
    }
    return create_model("MpcSection", __config__=ConfigDict(extra="forbid"), **fields)


_MpcSection = _mpc_section()


class ScenarioGroup(_Strict):
    """One entry of ``scenarios:``: trajectory globs x human globs (x controllers)."""

    name: str | None = Field(None, pattern=r"^[A-Za-z0-9_\-]+$")
    trajectories: list[str] = Field(min_length=1)
    humans: list[str] = Field(min_length=1)
    controller: ControllerName | None = None
    human_options: dict[str, Any] = Field(default_factory=dict)


class GateSection(_Strict):
    """``gate:`` settings."""

    max_regression: float = Field(
        0.05, ge=0, description="allowed relative execution-time increase [-]"
    )


class TolerancesSection(_Strict):
    """``tolerances:`` of the path checks (docs/design.md#verification); tol_v is in cell.ssm."""

    tol_p: float = Field(1e-3, gt=0, description="path position tolerance [m]")
    tol_o: float = Field(0.01, gt=0, description="path orientation tolerance [rad]")


class JointLimitSection(_Strict):
    """Override of one joint's URDF limits: position [rad or m], speed [rad/s or m/s]."""

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = Field(None, gt=0)


class ProjectFile(_Strict):
    """The raw document; sections validated by their own models in :func:`load_project`."""

    version: Literal[1] = 1
    robot: str = Field(min_length=1)
    capsules: str | None = None
    joint_limits: dict[str, JointLimitSection] = Field(default_factory=dict)
    cell: dict[str, Any] = Field(default_factory=dict)
    mpc: dict[str, Any] = Field(default_factory=dict)
    controllers: list[ControllerName] = Field(default_factory=lambda: ["mpc"], min_length=1)
    scenarios: list[ScenarioGroup] = Field(min_length=1)
    gate: GateSection = GateSection()
    tolerances: TolerancesSection = TolerancesSection()
    allow_paths: list[str] = Field(default_factory=list)


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One cell of the matrix: what ``ssmcheck check`` simulates and verifies."""

    name: str
    trajectory: Path  # absolute
    human: Path  # absolute
    controller: str
    human_options: dict[str, Any] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass(frozen=True)
class Project:
    """A validated project: every path absolute, the scenario matrix expanded."""

    path: Path  # the project file, absolute
    robot: str  # catalog name or absolute URDF path
    capsules: Path | None
    cell: CellSettings
    mpc: MpcSettings
    scenarios: tuple[Scenario, ...]
    max_regression: float  # [-]
    tolerances: dict[str, float] = dataclasses.field(default_factory=dict)  # tol_p, tol_o
    joint_limits: dict[str, JointLimit] = dataclasses.field(default_factory=dict)
    roots: tuple[Path, ...] = ()  # folders referenced files may be in (project + allow_paths)

    @property
    def folder(self) -> Path:
        """The folder the project's relative paths are resolved against."""
        return self.path.parent


def load_joint_limits(path: Path) -> dict[str, JointLimit]:
    """Read a YAML mapping ``joint -> {lower, upper, velocity}`` of URDF limit overrides."""
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ProjectError(
            "expected a mapping joint -> {lower, upper, velocity}", file=path, field="joint_limits"
        )
    limits = {}
    for joint, values in data.items():
        try:
            section = JointLimitSection.model_validate(values)
        except ValidationError as error:
            problem, field = describe_validation_error(error)
            raise ProjectError(problem, file=path, field=f"{joint}.{field}") from error
        limits[str(joint)] = JointLimit(**section.model_dump())
    return limits


def bundled_project_path() -> Path:
    """The bundled example project (Panda reel insertion against the bundled human traces)."""
    from ssmcheck.resources import example_root

    return example_root() / PROJECT_FILE


def load_project(path: str | Path) -> Project:
    """Read and validate a project file and expand its scenario matrix.

    Args:
        path: the ``ssmcheck.yaml`` file.

    Raises:
        ProjectError: unreadable file, invalid YAML, unknown key, bad value, a glob that
            matches nothing, a robot that is neither a catalog name nor a file, or two
            scenarios with the same name (one line, naming file, field and fix).
    """
    path = Path(path).expanduser().resolve()
    if path.is_dir():
        path = path / PROJECT_FILE
    return project_from_document(read_yaml(path), path)


def project_from_document(data: object, path: Path) -> Project:
    """Validate an already-read project document whose relative paths resolve against
    ``path.parent`` (e.g. the file with overrides applied, as ``ssmcheck sweep`` does).

    Raises:
        ProjectError: as :func:`load_project`, naming ``path``.
    """
    path = Path(path)
    if not isinstance(data, dict):
        raise ProjectError(
            "the project file must be a mapping",
            file=path,
            fix="start from the bundled ssmcheck.yaml",
        )
    try:
        raw = ProjectFile.model_validate(data)
    except ValidationError as error:
        problem, field = describe_validation_error(error)
        raise ProjectError(problem, file=path, field=field, fix=_fix_for(field)) from error
    folder = path.parent
    roots = _roots(raw.allow_paths, folder, path)
    cell = _cell(raw.cell, path)
    return Project(
        path=path,
        robot=_robot(raw.robot, folder, path, roots),
        capsules=_file(raw.capsules, folder, path, "capsules", roots) if raw.capsules else None,
        cell=cell,
        mpc=_mpc(raw.mpc, path),
        scenarios=_expand(raw, folder, path, roots),
        max_regression=raw.gate.max_regression,
        tolerances=raw.tolerances.model_dump(),
        joint_limits={j: JointLimit(**v.model_dump()) for j, v in raw.joint_limits.items()},
        roots=roots,
    )


def _roots(allow: list[str], folder: Path, path: Path) -> tuple[Path, ...]:
    """The project folder and the existing folders of ``allow_paths``."""
    roots = [folder]
    for i, value in enumerate(allow):
        candidate = (folder / Path(value).expanduser()).resolve()
        if not candidate.is_dir():
            raise ProjectError(
                f"{excerpt(value)} is not a folder",
                file=path,
                field=f"allow_paths.{i}",
                fix="list existing folders, relative to the project file",
            )
        roots.append(candidate)
    return tuple(roots)


def _fix_for(field: str | None) -> str:
    top = (field or "").split(".")[0]
    known = ", ".join(ProjectFile.model_fields)
    if top in ProjectFile.model_fields:
        return "see the example in ssmcheck/project.py or the bundled ssmcheck.yaml"
    return f"top-level keys are {known}"


def _cell(section: dict[str, Any], path: Path) -> CellSettings:
    try:
        CellSettings.model_validate(section)
    except ValidationError as error:
        problem, field = describe_validation_error(error)
        raise ProjectError(
            problem, file=path, field=f"cell.{field}", fix="see the fields of ssmcheck.cell"
        ) from error
    return parse_cell(section, path)  # also warns when T_r is too short


def _robot(robot: str, folder: Path, path: Path, roots: tuple[Path, ...]) -> str:
    from ssmcheck.robot.catalog import NAMED_ROBOTS

    if robot in NAMED_ROBOTS:
        return robot
    candidate = (folder / robot).expanduser()
    if candidate.exists() or candidate.is_symlink():
        return str(_file(robot, folder, path, "robot", roots))
    raise ProjectError(
        f"{excerpt(robot)} is neither a robot name nor a URDF file",
        file=path,
        field="robot",
        fix=f"use one of {', '.join(sorted(NAMED_ROBOTS))} or a URDF path relative to {folder}",
    )


def _file(value: str, folder: Path, path: Path, field: str, roots: tuple[Path, ...]) -> Path:
    return confine(value, base=folder, roots=roots, file=path, field=field, error=ProjectError)


def _mpc(section: dict[str, Any], path: Path) -> MpcSettings:
    try:
        values = _MpcSection.model_validate(section).model_dump()
    except ValidationError as error:
        problem, field = describe_validation_error(error)
        fields = ", ".join(f.name for f in dataclasses.fields(MpcSettings))
        raise ProjectError(
            problem, file=path, field=f"mpc.{field}", fix=f"mpc keys are {fields}"
        ) from error
    try:
        return MpcSettings(**values)
    except ProjectError as error:
        raise ProjectError(error.problem, file=path, field=error.field, fix=error.fix) from error


def _glob(pattern: str, folder: Path, path: Path, field: str, roots: tuple[Path, ...]):
    if not pattern.strip():
        raise ProjectError("empty glob", file=path, field=field, fix="name a file or a pattern")
    matches = confined_glob(
        pattern, base=folder, roots=roots, file=path, field=field, error=ProjectError
    )
    if not matches:
        raise ProjectError(
            f"glob {excerpt(pattern)} matches no file",
            file=path,
            field=field,
            fix=f"paths and globs are relative to {folder}",
        )
    return matches


def _human_options(
    options: dict[str, Any], folder: Path, path: Path, field: str, roots: tuple[Path, ...]
):
    """``skeleton``: a YAML path; ``transform``: a YAML path or an inline mapping; ``frame``:
    the TF root frame of a ROS 2 bag (a name)."""
    from ssmcheck.errors import HumanTraceError
    from ssmcheck.human.transform import transform_from_mapping

    out: dict[str, Any] = {}
    for key, value in options.items():
        if key not in _HUMAN_OPTIONS:
            raise ProjectError(
                "unknown key",
                file=path,
                field=f"{field}.{key}",
                fix=f"human_options keys are {', '.join(_HUMAN_OPTIONS)}",
            )
        if key == "frame" and isinstance(value, str):
            out[key] = value
            continue
        if isinstance(value, str):
            out[key] = str(_file(value, folder, path, f"{field}.{key}", roots))
            continue
        if key == "transform" and isinstance(value, dict):
            try:
                transform_from_mapping(value, file=path)
            except HumanTraceError as error:
                raise ProjectError(
                    error.problem, file=path, field=f"{field}.{key}", fix=error.fix
                ) from error
            out[key] = value
            continue
        kinds = "a YAML file path or a mapping" if key == "transform" else "a YAML file path"
        raise ProjectError(
            f"expected {kinds}, got a {type(value).__name__}",
            file=path,
            field=f"{field}.{key}",
            fix="see human_options in the ssmcheck.project docstring",
        )
    return out


def _expand(
    raw: ProjectFile, folder: Path, path: Path, roots: tuple[Path, ...]
) -> tuple[Scenario, ...]:
    scenarios: dict[str, Scenario] = {}
    for g, group in enumerate(raw.scenarios):
        where = f"scenarios.{g}"
        trajectories = _unique(
            p
            for i, pattern in enumerate(group.trajectories)
            for p in _glob(pattern, folder, path, f"{where}.trajectories.{i}", roots)
        )
        humans = _unique(
            p
            for i, pattern in enumerate(group.humans)
            for p in _glob(pattern, folder, path, f"{where}.humans.{i}", roots)
        )
        options = _human_options(group.human_options, folder, path, f"{where}.human_options", roots)
        controllers = (
            [group.controller] if group.controller else list(dict.fromkeys(raw.controllers))
        )
        prefix = f"{group.name}." if group.name else ""
        for trajectory in trajectories:
            for human in humans:
                for controller in controllers:
                    name = f"{prefix}{trajectory.stem}+{human.stem}@{controller}"
                    if name in scenarios:
                        raise ProjectError(
                            f"scenario '{name}' appears twice",
                            file=path,
                            field=where,
                            fix="give the scenario groups distinct `name:`s or remove the repeat",
                        )
                    scenarios[name] = Scenario(name, trajectory, human, controller, options)
    return tuple(scenarios.values())


def _unique(paths) -> list[Path]:
    return list(dict.fromkeys(paths))
