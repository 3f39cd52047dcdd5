"""The declared requirement a run is verified against, and its comparison with the run.

A run file is evidence: its metadata says what the simulator used, and a PASS against the
run's own parameters only says the run is consistent with itself. The *requirement* is what
the project (``ssmcheck.yaml``) or a cell file declares: the eq. (6) constants, sensing
latency, control period, gap policy (``v_h_max``, ``max_bridge``), the tolerances (capped by
:data:`TOLERANCE_CEILINGS`), and, from a project, the robot, its base pose, joint-limit
overrides, capsules, and per scenario the human file, its skeleton and transform.

:func:`compare` lists every field where the run's metadata differs from the requirement
(the failed check ``requirements``); the verifier then checks the run's motion against the
requirement's values, never the run's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ssmcheck.errors import ProjectError

__all__ = [
    "TOLERANCE_CEILINGS",
    "Mismatch",
    "Requirement",
    "check_tolerances",
    "compare",
    "requirement_from_cell",
    "requirement_from_project",
]

# Hard ceilings no project, cell or run may exceed: tol_v [m/s], tol_p [m], tol_o [rad].
TOLERANCE_CEILINGS: dict[str, float] = {"tol_v": 0.005, "tol_p": 0.005, "tol_o": 0.05}
_NUMBER_TOL = 1e-12  # relative: numbers that differ by less are equal (JSON round trips)


@dataclass(frozen=True)
class Mismatch:
    """One field of the run's metadata that differs from the requirement."""

    field: str
    required: str
    recorded: str

    def describe(self) -> str:
        """One line: the field and both values."""
        return f"{self.field}: the requirement says {self.required}, the run used {self.recorded}"


@dataclass(frozen=True)
class Requirement:
    """What a run must be verified against.

    Attributes:
        source: the project or cell file it was read from.
        cell: :class:`~ssmcheck.cell.CellSettings` (constants, latency, period, gaps, base).
        tolerances: ``tol_p`` [m], ``tol_o`` [rad], ``tol_v`` [m/s] (capped).
        robot: catalog name or absolute URDF path; None when not declared (a cell file).
        joint_limits: joint -> ``JointLimit`` overrides; None when not declared.
        capsules: capsule file (absolute), ``"fit"``, or None when not declared.
        scenarios: scenario name -> ``(trajectory, human, human_options)`` (absolute paths);
            empty when not declared.
    """

    source: Path
    cell: Any
    tolerances: dict[str, float]
    robot: str | None = None
    joint_limits: dict[str, Any] | None = None
    capsules: str | None = None
    scenarios: dict[str, tuple[Path, Path, dict[str, Any]]] = field(default_factory=dict)

    def listing(self) -> list[tuple[str, str]]:
        """``(field, value)`` of the declared requirement, for report headers."""
        return declared_parameters(self.cell.model_dump(mode="json"), self.tolerances)


def declared_parameters(
    cell: dict[str, Any], tolerances: dict[str, float]
) -> list[tuple[str, str]]:
    """``(field, value)`` rows of a cell mapping and tolerances (units in the names)."""
    ssm, gaps = cell.get("ssm", {}), cell.get("gaps", {})
    rows = [
        ("a_max [m/s^2]", ssm.get("a_max")),
        ("T_r [s]", ssm.get("T_r")),
        ("C [m]", ssm.get("C")),
        ("Z_d [m]", ssm.get("Z_d")),
        ("Z_r [m]", ssm.get("Z_r")),
        ("v_h mode", ssm.get("v_h_mode")),
        ("sensor latency [s]", cell.get("sensor_latency")),
        ("control period [s]", cell.get("control_period")),
        ("v_h_max [m/s]", gaps.get("v_h_max")),
        ("max_bridge [s]", gaps.get("max_bridge")),
        ("tol_v [m/s]", tolerances.get("tol_v", ssm.get("tol_v"))),
        ("tol_p [m]", tolerances.get("tol_p")),
        ("tol_o [rad]", tolerances.get("tol_o")),
    ]
    return [
        (name, f"{value:g}" if isinstance(value, float) else str(value)) for name, value in rows
    ]


def check_tolerances(tolerances: dict[str, float], source: Path | str | None, prefix: str) -> None:
    """Refuse a tolerance above its ceiling (:data:`TOLERANCE_CEILINGS`): ProjectError, exit 2."""
    for key, ceiling in TOLERANCE_CEILINGS.items():
        value = tolerances.get(key)
        if value is None:
            continue
        if not (math.isfinite(value) and 0 <= value <= ceiling):
            raise ProjectError(
                f"tolerance {key} = {value!r} is above its ceiling {ceiling:g} (or not a number)",
                file=source,
                field=f"{prefix}{key}",
                fix=f"use a value in [0, {ceiling:g}]; the ceilings are not configurable",
            )


def requirement_from_cell(path: Path) -> Requirement:
    """The requirement of a cell file (``--cell``): cell settings and tolerances only."""
    from ssmcheck.cell import load_cell

    path = Path(path).expanduser().resolve()
    cell = load_cell(path)
    tolerances = {"tol_p": 1e-3, "tol_o": 1e-2, "tol_v": float(cell.ssm.tol_v)}
    check_tolerances(tolerances, path, "ssm.")
    return Requirement(source=path, cell=cell, tolerances=tolerances)


def requirement_from_project(path: Path) -> Requirement:
    """The requirement of a project file (``--project``; what ``check`` and ``gate`` use)."""
    from ssmcheck.project import load_project

    project = load_project(path)
    return requirement_of(project)


def requirement_of(project) -> Requirement:
    """The requirement a loaded :class:`~ssmcheck.project.Project` declares."""
    tolerances = {**project.tolerances, "tol_v": float(project.cell.ssm.tol_v)}
    check_tolerances({"tol_v": tolerances["tol_v"]}, project.path, "cell.ssm.")
    check_tolerances({k: tolerances[k] for k in ("tol_p", "tol_o")}, project.path, "tolerances.")
    return Requirement(
        source=project.path,
        cell=project.cell,
        tolerances=tolerances,
        robot=project.robot,
        joint_limits=dict(project.joint_limits),
        capsules=str(project.capsules) if project.capsules else "fit",
        scenarios={
            s.name: (s.trajectory, s.human, dict(s.human_options)) for s in project.scenarios
        },
    )


def _same(required: Any, recorded: Any) -> bool:
    if isinstance(required, bool) or isinstance(recorded, bool):
        return required == recorded
    if isinstance(required, (int, float)) and isinstance(recorded, (int, float)):
        return abs(float(required) - float(recorded)) <= _NUMBER_TOL * max(
            1.0, abs(float(required))
        )
    if isinstance(required, dict) and isinstance(recorded, dict):
        keys = set(required) | set(recorded)
        return all(_same(required.get(k), recorded.get(k)) for k in keys)
    if isinstance(required, (list, tuple)) and isinstance(recorded, (list, tuple)):
        return len(required) == len(recorded) and all(
            _same(a, b) for a, b in zip(required, recorded, strict=True)
        )
    return required == recorded


def _flat(prefix: str, value: Any) -> dict[str, Any]:
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for key in sorted(value):
            out.update(_flat(f"{prefix}.{key}", value[key]))
        return out
    return {prefix: value}


def _text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if value is None:
        return "(none)"
    return repr(value) if isinstance(value, str) else str(value)


def _same_path(a: str | Path | None, b: str | Path | None) -> bool:
    if a is None or b is None:
        return a is b
    try:
        return Path(a).resolve() == Path(b).resolve()
    except (OSError, ValueError):
        return str(a) == str(b)


def scenario_of(requirement: Requirement, meta) -> tuple[str, tuple | None]:
    """The project scenario a run belongs to: by name, else by (trajectory, human) files."""
    if meta.scenario in requirement.scenarios:
        return meta.scenario, requirement.scenarios[meta.scenario]
    for name, entry in requirement.scenarios.items():
        trajectory, human, _ = entry
        if _same_path(trajectory, meta.trajectory.path) and _same_path(human, meta.human.path):
            return name, entry
    return meta.scenario, None


def compare(requirement: Requirement, meta) -> list[Mismatch]:
    """Every field where the run's metadata (``RunMetadata``) differs from the requirement."""
    found: list[Mismatch] = []
    required_cell = _flat("cell", requirement.cell.model_dump(mode="json"))
    recorded_cell = _flat("cell", dict(meta.cell))
    for key in sorted(set(required_cell) | set(recorded_cell)):
        if key == "cell.timeout_factor":
            continue  # when a run gives up, not what it must satisfy
        a, b = required_cell.get(key), recorded_cell.get(key)
        if not _same(a, b):
            found.append(Mismatch(key, _text(a), _text(b)))
    if not _same(requirement.cell.control_period, meta.dt):
        found.append(Mismatch("dt", _text(requirement.cell.control_period), _text(meta.dt)))
    base = requirement.cell.robot_base.matrix()
    if not np.allclose(base, np.asarray(meta.base_pose, float), rtol=0, atol=1e-9):
        found.append(Mismatch("base_pose", str(base.round(6).tolist()), str(meta.base_pose)))
    for key, value in requirement.tolerances.items():
        recorded = meta.tolerances.get(key)
        if not _same(value, recorded):
            found.append(Mismatch(f"tolerances.{key}", _text(value), _text(recorded)))
    if requirement.robot is not None and not (
        requirement.robot == meta.robot or _same_path(requirement.robot, meta.urdf.path)
    ):
        found.append(Mismatch("robot", _text(requirement.robot), _text(meta.robot)))
    if requirement.joint_limits is not None:
        required_limits = {
            joint: {k: v for k, v in vars(limit).items() if v is not None}
            for joint, limit in requirement.joint_limits.items()
        }
        recorded_limits = {
            joint: {k: v for k, v in values.items() if v is not None}
            for joint, values in meta.limit_overrides.items()
        }
        if not _same(required_limits, recorded_limits):
            found.append(Mismatch("joint_limits", _text(required_limits), _text(recorded_limits)))
    if requirement.capsules is not None:
        recorded = meta.capsules_file.path if meta.capsules_file is not None else "fit"
        same = (requirement.capsules == recorded == "fit") or (
            "fit" not in (requirement.capsules, recorded)
            and _same_path(requirement.capsules, recorded)
        )
        if not same:
            found.append(Mismatch("capsules", _text(requirement.capsules), _text(recorded)))
    if requirement.scenarios:
        name, entry = scenario_of(requirement, meta)
        if entry is None:
            found.append(
                Mismatch(
                    "scenario",
                    f"one of the project's {len(requirement.scenarios)} scenarios",
                    f"{name!r} ({Path(meta.trajectory.path).name} + {Path(meta.human.path).name})",
                )
            )
        else:
            trajectory, human, options = entry
            if not _same_path(trajectory, meta.trajectory.path):
                found.append(Mismatch("trajectory", str(trajectory), meta.trajectory.path))
            if not _same_path(human, meta.human.path):
                found.append(Mismatch("human", str(human), meta.human.path))
            for key in sorted(set(options) | set(meta.human_options)):
                a, b = options.get(key), meta.human_options.get(key)
                both_paths = isinstance(a, str) and isinstance(b, str)
                if not (_same_path(a, b) if both_paths else _same(a, b)):
                    found.append(Mismatch(f"human_options.{key}", _text(a), _text(b)))
    return found
