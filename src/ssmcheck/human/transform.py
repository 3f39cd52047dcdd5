"""Rigid transform from the motion-capture frame to the cell frame.

A point ``p_mocap`` [m] becomes ``p_cell = R @ p_mocap + translation``. The rotation is given
as a unit quaternion ``(w, x, y, z)`` or as roll-pitch-yaw angles in the URDF/ROS convention
(fixed axes: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``).

The default transform (used for the bundled recordings) rotates by +90 deg about the vertical:
the Vicon recordings have +z up and the person facing +y; after the rotation the person faces
-x, i.e. stands in front of a robot whose base is at the cell origin and whose workspace lies
at +x. Heights are kept (the mocap origin is at about the height of the table the robot stands
on) and the person is moved 0.65 m further along +x. See ``human_traces/README.md``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ssmcheck.errors import HumanTraceError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.yaml_file import read_yaml

_UNIT_TOL = 1e-6  # [-] tolerance on |q| = 1 and on R^T R = I


def _cos_sin_deg(angle_deg: float) -> tuple[float, float]:
    """Cosine and sine of an angle in degrees, exact for multiples of 90 deg."""
    quarter = angle_deg / 90.0
    if quarter == round(quarter):
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(round(quarter)) % 4]
    rad = math.radians(angle_deg)
    return math.cos(rad), math.sin(rad)


def _rpy_matrix(cs: Sequence[tuple[float, float]]) -> np.ndarray:
    """``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` from ``(cos, sin)`` of roll, pitch, yaw."""
    (cr, sr), (cp, sp), (cy, sy) = cs
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


@dataclass(frozen=True, eq=False)
class RigidTransform:
    """Pose of the motion-capture frame in the cell frame.

    Attributes:
        rotation: (3, 3) rotation matrix mocap -> cell [-].
        translation: (3,) origin of the mocap frame in the cell frame [m].
    """

    rotation: np.ndarray
    translation: np.ndarray

    def __post_init__(self) -> None:
        rot = np.array(self.rotation, dtype=float)
        trans = np.array(self.translation, dtype=float)
        if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
            raise HumanTraceError("rotation must be a finite 3x3 matrix", field="rotation")
        if trans.shape != (3,) or not np.all(np.isfinite(trans)):
            raise HumanTraceError(
                "translation must be 3 finite numbers [m]",
                field="translation",
                fix="give translation: [x, y, z] in metres",
            )
        if not np.allclose(rot.T @ rot, np.eye(3), atol=_UNIT_TOL) or np.linalg.det(rot) < 0:
            raise HumanTraceError("rotation is not a proper rotation matrix", field="rotation")
        rot.setflags(write=False)
        trans.setflags(write=False)
        object.__setattr__(self, "rotation", rot)
        object.__setattr__(self, "translation", trans)

    @classmethod
    def identity(cls) -> RigidTransform:
        """The mocap frame is the cell frame."""
        return cls(np.eye(3), np.zeros(3))

    @classmethod
    def from_quaternion(
        cls, wxyz: npt.ArrayLike, translation: npt.ArrayLike = (0.0, 0.0, 0.0)
    ) -> RigidTransform:
        """Build from a unit quaternion ``(w, x, y, z)`` and a translation [m]."""
        q = np.asarray(wxyz, dtype=float)
        if q.shape != (4,) or not np.all(np.isfinite(q)):
            raise HumanTraceError(
                "quaternion must be 4 finite numbers", field="rotation.quaternion_wxyz"
            )
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > _UNIT_TOL:
            raise HumanTraceError(
                f"quaternion is not normalised (|q| = {norm:.9g})",
                field="rotation.quaternion_wxyz",
                fix=f"use {np.round(q / norm, 12).tolist()} or give rpy_deg instead"
                if norm > 0
                else "a quaternion cannot be zero",
            )
        w, x, y, z = q
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        return cls(rot, np.asarray(translation, dtype=float))

    @classmethod
    def from_rpy(
        cls,
        rpy: npt.ArrayLike,
        translation: npt.ArrayLike = (0.0, 0.0, 0.0),
        *,
        degrees: bool = False,
    ) -> RigidTransform:
        """Build from roll, pitch, yaw (``R = Rz(yaw) Ry(pitch) Rx(roll)``) and a translation.

        Args:
            rpy: roll, pitch, yaw [rad], or [deg] with ``degrees=True`` (exact for multiples
                of 90 deg).
            translation: origin of the mocap frame in the cell frame [m].
            degrees: angles are in degrees.
        """
        angles = np.asarray(rpy, dtype=float)
        if angles.shape != (3,) or not np.all(np.isfinite(angles)):
            raise HumanTraceError("rpy must be 3 finite numbers", field="rotation.rpy")
        if degrees:
            cs = [_cos_sin_deg(float(a)) for a in angles]
        else:
            cs = [(math.cos(a), math.sin(a)) for a in angles]
        return cls(_rpy_matrix(cs), np.asarray(translation, dtype=float))

    def apply(self, points: npt.ArrayLike) -> np.ndarray:
        """Map points (..., 3) [m] from the mocap frame to the cell frame (NaN stays NaN)."""
        p = np.asarray(points, dtype=float)
        return p @ self.rotation.T + self.translation

    def to_mapping(self) -> dict[str, Any]:
        """The transform as a YAML-ready mapping (rotation as a 3x3 matrix)."""
        return {
            "unit": "m",
            "rotation": {"matrix": self.rotation.tolist()},
            "translation": self.translation.tolist(),
        }

    def describe(self) -> str:
        """One line, e.g. for a provenance comment."""
        rows = ";".join(",".join(repr(float(v)) for v in row) for row in self.rotation)
        trans = ",".join(repr(float(v)) for v in self.translation)
        return f"R=[{rows}] t=[{trans}] m"


DEFAULT_TRANSFORM = RigidTransform.from_rpy((0.0, 0.0, 90.0), (0.65, 0.0, 0.0), degrees=True)
"""Mocap -> cell transform used for the bundled recordings (see the module docstring)."""


_ROTATION_KEYS = ("quaternion_wxyz", "rpy", "rpy_deg", "matrix")
_LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}  # -> [m]
MAX_TRANSLATION = 50.0
"""Farthest placement of the mocap origin from the cell origin [m] (beyond: a unit mix-up)."""


def transform_from_mapping(data: Any, *, file: str | Path | None = None) -> RigidTransform:
    """Build a transform from a mapping as read from YAML.

    Format::

        unit: m                               # length unit of translation: m, cm or mm
        translation: [x, y, z]                # [unit], default [0, 0, 0]
        rotation:                             # exactly one of:
          quaternion_wxyz: [w, x, y, z]       # unit quaternion
          rpy_deg: [roll, pitch, yaw]         # [deg], R = Rz(yaw) Ry(pitch) Rx(roll)
          rpy: [roll, pitch, yaw]             # [rad]
          matrix: [[...], [...], [...]]       # rotation matrix

    ``unit`` defaults to ``m``; a translation farther than :data:`MAX_TRANSLATION` from the
    cell origin is refused as a likely unit mix-up.

    Raises:
        HumanTraceError: unknown keys or unit, wrong lengths, non-unit quaternion, a
            translation beyond :data:`MAX_TRANSLATION`.
    """
    if not isinstance(data, Mapping):
        raise HumanTraceError(
            "transform must be a mapping with 'rotation' and 'translation'",
            file=file,
            fix="see human_traces/README.md for the format",
        )
    unknown = sorted(set(map(str, data)) - {"rotation", "translation", "unit"})
    if unknown:
        raise HumanTraceError(
            f"unknown key(s) {unknown}",
            file=file,
            fix="use only 'rotation', 'translation' and 'unit'",
        )
    unit = data.get("unit", "m")
    if unit not in _LENGTH_UNITS:
        raise HumanTraceError(
            f"unknown length unit {excerpt(unit)}", file=file, field="unit", fix="use m, cm or mm"
        )
    translation = _vector(data.get("translation", [0.0, 0.0, 0.0]), 3, "translation", file)
    translation = translation * _LENGTH_UNITS[unit]
    if np.linalg.norm(translation) > MAX_TRANSLATION:
        raise HumanTraceError(
            f"translation is {np.linalg.norm(translation):.4g} m from the cell origin",
            file=file,
            field="translation",
            fix=f"a cell spans metres: state the unit of the numbers (unit: mm) "
            f"or correct them (at most {MAX_TRANSLATION:g} m)",
        )
    rotation = data.get("rotation", {"matrix": np.eye(3).tolist()})
    if not isinstance(rotation, Mapping) or len(rotation) != 1:
        raise HumanTraceError(
            "rotation must have exactly one of " + ", ".join(_ROTATION_KEYS),
            file=file,
            field="rotation",
            fix="e.g. rotation: {rpy_deg: [0, 0, 90]}",
        )
    ((kind, value),) = rotation.items()
    field = f"rotation.{kind}"
    try:
        if kind == "quaternion_wxyz":
            return RigidTransform.from_quaternion(_vector(value, 4, field, file), translation)
        if kind == "rpy_deg":
            return RigidTransform.from_rpy(
                _vector(value, 3, field, file), translation, degrees=True
            )
        if kind == "rpy":
            return RigidTransform.from_rpy(_vector(value, 3, field, file), translation)
        if kind == "matrix":
            rows = value if isinstance(value, list) and len(value) == 3 else None
            if rows is None:
                raise HumanTraceError("matrix must be 3 rows of 3 numbers", file=file, field=field)
            mat = np.array([_vector(r, 3, field, file) for r in rows])
            return RigidTransform(mat, translation)
    except HumanTraceError as error:
        if error.file is None and file is not None:
            raise HumanTraceError(error.problem, file=file, field=field, fix=error.fix) from error
        raise
    raise HumanTraceError(
        f"unknown rotation kind {excerpt(kind)}",
        file=file,
        field="rotation",
        fix="use one of " + ", ".join(_ROTATION_KEYS),
    )


def _vector(value: Any, n: int, field: str, file: str | Path | None) -> np.ndarray:
    """A list of ``n`` finite numbers, or a HumanTraceError naming ``field``."""
    ok = isinstance(value, list | tuple) and len(value) == n
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    if not ok or not np.all(np.isfinite(np.asarray(value, dtype=float))):
        raise HumanTraceError(
            f"expected a list of {n} finite numbers, got {excerpt(value)}", file=file, field=field
        )
    return np.asarray(value, dtype=float)


def load_transform(path: str | Path) -> RigidTransform:
    """Read a transform YAML file (format in :func:`transform_from_mapping`).

    Raises:
        HumanTraceError: unreadable file, invalid YAML or invalid content.
    """
    data = read_yaml(path, error=HumanTraceError, what="transform file")
    return transform_from_mapping(data, file=path)
