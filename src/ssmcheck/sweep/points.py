"""Sweep points: one parameter set x one project scenario, content-addressed by SHA-256.

A point's project is the project file with the parameter set's dotted keys written into the
document and validated again by :func:`ssmcheck.project.project_from_document` (so a bad value
is refused with the same rules as in ``ssmcheck.yaml``, named ``grid.<key>`` in the sweep
file). ``controller`` replaces every scenario's controller; ``trajectory.speed_scale`` runs a
derived trajectory file (:mod:`ssmcheck.sweep.speed_scale`).

The key of a point is the SHA-256 of a canonical JSON document of everything its result
depends on: the tool version and a digest of ssmcheck's own source files, every setting of
the effective project (cell, MPC, tolerances, joint limits, robot — files by their content
hash), the scenario's trajectory, human trace and options (by content hash), the controller
and the speed scale. Equal keys mean equal inputs, so a re-run skips them.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import math
import warnings
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from ssmcheck import __version__
from ssmcheck.errors import ProjectError
from ssmcheck.project import Project, Scenario, project_from_document
from ssmcheck.sweep.grid import ParameterSet, SweepGrid
from ssmcheck.sweep.speed_scale import scaled_trajectory
from ssmcheck.yaml_file import read_yaml

__all__ = ["KEY_SCHEMA", "PointTask", "build_points", "code_digest", "content_key"]

KEY_SCHEMA = "ssmcheck-sweep-point/1"


@dataclasses.dataclass(frozen=True)
class PointTask:
    """What a worker needs to compute one point (picklable)."""

    key: str  # SHA-256 hex of all inputs and settings
    name: str  # "<scenario> [<parameter label>]": the point's name in reports and baselines
    parameters: ParameterSet
    project: Project  # effective project of this parameter set
    scenario: Scenario  # with the swept controller and the (derived) trajectory
    trajectory: str  # stem of the project's trajectory file (for grouping)
    human: str  # stem of the human trace
    speed_scale: float  # [-]
    derived: tuple[tuple[str, str], ...] = ()  # (absolute path, text) of derived input files


def build_points(project: Project, grid: SweepGrid, inputs_dir: Path) -> list[PointTask]:
    """Every point of ``grid`` over the scenarios of ``project``, in order, duplicates merged.

    Args:
        project: the loaded project (its file is re-read to apply the overrides).
        grid: the validated sweep file.
        inputs_dir: folder of derived input files (speed-scaled trajectories).

    Raises:
        ProjectError: a swept value the project rules refuse (names ``grid.<key>``).
    """
    document = read_yaml(project.path)
    points: dict[str, PointTask] = {}
    for parameters in grid.parameter_sets:
        effective = _effective_project(document, project, parameters, grid.path)
        controller = parameters.get("controller")
        scale = _speed_scale(parameters.get("trajectory.speed_scale", 1.0), grid.path)
        for scenario in effective.scenarios:
            derived: tuple[tuple[str, str], ...] = ()
            trajectory = scenario.trajectory
            if scale != 1.0:
                trajectory, derived = scaled_trajectory(scenario.trajectory, scale, inputs_dir)
            chosen = controller or scenario.controller
            name = scenario.name
            if controller:
                name = f"{name.rsplit('@', 1)[0]}@{controller}"
            swept = parameters.without("controller")
            label = f"{name} [{swept.label}]" if swept.values else name
            run_scenario = dataclasses.replace(
                scenario, name=label, trajectory=trajectory, controller=chosen
            )
            key = content_key(effective, scenario, chosen, scale)
            if key in points:
                continue  # two parameter sets with the same effective settings
            points[key] = PointTask(
                key=key,
                name=label,
                parameters=parameters,
                project=effective,
                scenario=run_scenario,
                trajectory=scenario.trajectory.stem,
                human=scenario.human.stem,
                speed_scale=scale,
                derived=derived,
            )
    return list(points.values())


def _effective_project(
    document: object, project: Project, parameters: ParameterSet, grid_path: Path
) -> Project:
    """The project with ``parameters`` written into its document, validated again."""
    overrides = [
        (k, v) for k, v in parameters.values if k not in ("controller", "trajectory.speed_scale")
    ]
    if not overrides:
        return project
    doc = copy.deepcopy(document) if isinstance(document, dict) else {}
    for key, value in overrides:
        _set_dotted(doc, key.split("."), value)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # T_r advice: reported once per sweep, not per set
            return project_from_document(doc, project.path)
    except ProjectError as error:
        swept = [k for k, _ in overrides if (error.field or "").startswith(k)]
        field = f"grid.{swept[0]}" if swept else error.field
        raise ProjectError(
            f"{error.problem} (parameter set {parameters.label})",
            file=grid_path,
            field=field,
            fix=error.fix,
        ) from error


def _set_dotted(doc: dict, parts: list[str], value: Any) -> None:
    node = doc
    for part in parts[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = {}
            node[part] = child
        node = child
    node[parts[-1]] = value


def _speed_scale(value: Any, grid_path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise ProjectError(
            f"speed scale must be a number > 0, got {value!r}",
            file=grid_path,
            field="grid.trajectory.speed_scale",
            fix="e.g. [0.5, 1.0, 1.5] (nominal path speed x scale)",
        )
    if not math.isfinite(value):
        raise ProjectError(
            "speed scale must be finite", file=grid_path, field="grid.trajectory.speed_scale"
        )
    return float(value)


def content_key(project: Project, scenario: Scenario, controller: str, speed_scale: float) -> str:
    """SHA-256 hex of everything the point's result depends on (module docstring)."""
    settings = {
        f.name: getattr(project, f.name)
        for f in dataclasses.fields(project)
        if f.name not in ("path", "scenarios", "max_regression")
    }
    document = {
        "schema": KEY_SCHEMA,
        "tool_version": __version__,
        "code": code_digest(),
        "project": _canonical(settings),
        "robot_urdf": _robot_digest(project.robot),
        "trajectory": _canonical(scenario.trajectory),
        "trajectory_csv": _trajectory_csv_digest(scenario.trajectory),
        "human": _canonical(scenario.human),
        "human_options": _canonical(dict(scenario.human_options)),
        "controller": controller,
        "speed_scale": repr(float(speed_scale)),
    }
    text = json.dumps(document, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@functools.cache
def code_digest() -> str:
    """SHA-256 over ssmcheck's own ``.py`` files (path and bytes): a code change is a new key."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for file in sorted(root.rglob("*.py")):
        digest.update(file.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(file.read_bytes())
    return digest.hexdigest()


def _file_digest(path: Path) -> str:
    """SHA-256 of a regular file, read in chunks (special files refused, never opened)."""
    from ssmcheck.io import refuse_special

    refuse_special(Path(path), error=ProjectError, what="input file")
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def _robot_digest(robot: str) -> str | None:
    from ssmcheck.errors import InputError
    from ssmcheck.robot.model import resolve_urdf

    try:
        return _file_digest(resolve_urdf(robot)[1])
    except (InputError, OSError):
        return None  # an unusable robot becomes an ERROR point; its name is still in the key


def _trajectory_csv_digest(path: Path) -> str | None:
    """Digest of the timed CSV a trajectory YAML references (it is an input too)."""
    try:
        document = read_yaml(path)
    except ProjectError:
        return None
    csv = document.get("path", {}).get("csv") if isinstance(document, dict) else None
    if not isinstance(csv, str):
        return None
    file = Path(path).parent / csv
    return _file_digest(file) if file.is_file() else None


def _canonical(value: Any) -> Any:
    """A JSON-able, order-independent form; files are replaced by their content hash."""
    if isinstance(value, BaseModel):
        return value.model_dump(mode="json")
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Path):
        return (
            {"file": value.name, "sha256": _file_digest(value)} if value.is_file() else str(value)
        )
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str) and Path(value).is_absolute() and Path(value).is_file():
        return {"file": Path(value).name, "sha256": _file_digest(Path(value))}
    return value
