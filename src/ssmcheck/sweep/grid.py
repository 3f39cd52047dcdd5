"""The sweep file ``sweep.yaml``: which settings of a project to vary, and over which values.

Example::

    version: 1
    grid:                          # cartesian product of every list
      cell.ssm.T_r: [0.15, 0.3]    # [s] dotted key into the project file's settings
      mpc.horizon: [8, 20]         # [-]
      trajectory.speed_scale: [1.0, 1.5]   # [-] nominal path speed x scale
      controller: [mpc, scaling]
    points:                        # and/or a listed set (crossed with the grid)
      - {cell.ssm.a_max: 3.0, cell.ssm.C: 0.05}
      - {cell.ssm.a_max: 2.0, cell.ssm.C: 0.10}

A key is one of ``cell.<field>[.<field>]`` (:class:`ssmcheck.cell.CellSettings`: ``ssm.T_r``,
``ssm.a_max``, ``ssm.C``, ``ssm.Z_d``, ``ssm.Z_r``, ``sensor_latency``, ``gaps.v_h_max``, ...),
``mpc.<field>`` (:class:`ssmcheck.control.nmpc.MpcSettings`), ``tolerances.tol_p|tol_o``,
``joint_limits.<joint>.lower|upper|velocity``, ``robot``, ``controller`` (replaces the
scenarios' controller) and ``trajectory.speed_scale``. Every parameter set is run against every
scenario of the project (robot x trajectories x human traces). Values are validated with the
project (see :mod:`ssmcheck.sweep.points`); here only keys and shapes.
"""

from __future__ import annotations

import itertools
import json
import typing
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ssmcheck.cell import CellSettings, describe_validation_error
from ssmcheck.errors import ProjectError
from ssmcheck.yaml_file import read_yaml

__all__ = ["SPECIAL_KEYS", "ParameterSet", "SweepGrid", "load_grid"]

SPECIAL_KEYS = ("controller", "robot", "trajectory.speed_scale")
"""Swept keys that are not a setting of the project file's sections."""

_KEY_HELP = (
    "keys are cell.<field> (e.g. cell.ssm.T_r), mpc.<field>, tolerances.tol_p|tol_o, "
    "joint_limits.<joint>.lower|upper|velocity, robot, controller, trajectory.speed_scale"
)


class _SweepFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    version: Literal[1] = 1
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    points: list[dict[str, Any]] = Field(default_factory=list)


@dataclass(frozen=True)
class ParameterSet:
    """One combination of swept values: ``((dotted key, value), ...)`` in the file's order."""

    values: tuple[tuple[str, Any], ...]

    def get(self, key: str, default: Any = None) -> Any:
        """The value of ``key`` in this set, or ``default``."""
        return dict(self.values).get(key, default)

    def without(self, *keys: str) -> ParameterSet:
        """This set with ``keys`` removed (e.g. the controller, to group by it)."""
        return ParameterSet(tuple((k, v) for k, v in self.values if k not in keys))

    @property
    def label(self) -> str:
        """``key=value, ...`` (``project settings`` when nothing is swept)."""
        if not self.values:
            return "project settings"
        return ", ".join(f"{k}={format_value(v)}" for k, v in self.values)


@dataclass(frozen=True)
class SweepGrid:
    """A validated sweep file: the swept keys and every parameter set, in order."""

    path: Path
    keys: tuple[str, ...]
    parameter_sets: tuple[ParameterSet, ...]


def format_value(value: Any) -> str:
    """A swept value as text: strings bare, everything else as compact JSON."""
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"))


def load_grid(path: str | Path) -> SweepGrid:
    """Read and validate ``sweep.yaml``; expand the grid (product) and the listed points.

    Raises:
        ProjectError: unreadable file, invalid YAML, unknown key, an empty value list, a key
            both in ``grid`` and ``points``, or no parameter at all (one line, file and field).
    """
    path = Path(path).expanduser().resolve()
    data = read_yaml(path, what="sweep file")
    if not isinstance(data, dict):
        raise ProjectError(
            "the sweep file must be a mapping with grid: and/or points:",
            file=path,
            fix="e.g. grid: {cell.ssm.T_r: [0.15, 0.3]}",
        )
    try:
        raw = _SweepFile.model_validate(data)
    except ValidationError as error:
        problem, field = describe_validation_error(error)
        raise ProjectError(
            problem, file=path, field=field, fix="top-level keys are version, grid, points"
        ) from error
    if not raw.grid and not raw.points:
        raise ProjectError(
            "nothing to sweep",
            file=path,
            field="grid",
            fix="give grid: {KEY: [values]} and/or points: [{KEY: value}]",
        )
    for key, values in raw.grid.items():
        check_key(key, path, f"grid.{key}")
        if not values:
            raise ProjectError(
                "empty list of values", file=path, field=f"grid.{key}", fix="give >= 1 value"
            )
    point_keys: list[str] = []
    for i, point in enumerate(raw.points):
        if not point:
            raise ProjectError("empty point", file=path, field=f"points.{i}", fix="give KEY: value")
        for key in point:
            check_key(key, path, f"points.{i}.{key}")
            if key in raw.grid:
                raise ProjectError(
                    "key also swept in grid:",
                    file=path,
                    field=f"points.{i}.{key}",
                    fix="sweep each key either in grid: or in points:",
                )
            if key not in point_keys:
                point_keys.append(key)
    grid_keys = list(raw.grid)
    listed = raw.points or [{}]
    sets = []
    for point in listed:
        for combination in itertools.product(*(raw.grid[k] for k in grid_keys)):
            values = [(k, point[k]) for k in point_keys if k in point]
            values += list(zip(grid_keys, combination, strict=True))
            sets.append(ParameterSet(tuple(values)))
    return SweepGrid(path=path, keys=tuple(point_keys + grid_keys), parameter_sets=tuple(sets))


def check_key(key: str, path: Path, field: str) -> None:
    """Raise :class:`ProjectError` unless ``key`` names a sweepable setting."""
    if key in SPECIAL_KEYS:
        return
    head, _, rest = key.partition(".")
    ok = False
    if head == "cell":
        ok = _in_model(CellSettings, rest.split("."))
    elif head == "mpc":
        from ssmcheck.control.nmpc import MpcSettings

        ok = rest in {f.name for f in fields(MpcSettings)}
    elif head == "tolerances":
        ok = rest in ("tol_p", "tol_o")
    elif head == "joint_limits":
        joint, _, limit = rest.rpartition(".")
        ok = bool(joint) and limit in ("lower", "upper", "velocity")
    if not ok:
        raise ProjectError("not a sweepable key", file=path, field=field, fix=_KEY_HELP)


def _in_model(model: type[BaseModel], parts: list[str]) -> bool:
    """True when ``parts`` is a path of field names through nested pydantic models."""
    if not parts or parts[0] not in model.model_fields:
        return False
    annotation = typing.get_type_hints(model)[parts[0]]
    if len(parts) == 1:
        return True
    return (
        isinstance(annotation, type)
        and issubclass(annotation, BaseModel)
        and _in_model(annotation, parts[1:])
    )
