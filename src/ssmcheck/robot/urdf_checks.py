"""Checks of a URDF before pinocchio sees it: finite numbers, usable axes, confined meshes.

urdfdom prints several lines of C++ diagnostics for a NaN and accepts a joint axis ``0 0 0``
(which pinocchio then normalises to NaN); assimp takes minutes on a 100 MB mesh and names only
its own source file when a mesh is missing. Checked here instead, each with one line naming
the element and the fix:

- every numeric attribute (``xyz``, ``rpy``, limits, inertia, sizes, ``scale``) has its number
  of values (3 for vectors, else 1), all finite;
- every moving joint's ``<axis xyz>`` is non-zero;
- every collision mesh resolves (``package://`` against the package folders, ``file://`` or a
  path relative to the URDF) to a regular file inside the allowed roots and no larger than
  ``SSMCHECK_LIMIT_MESH`` (:mod:`ssmcheck.io.limits`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from ssmcheck.errors import RobotModelError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import env_name, limit
from ssmcheck.io.paths import inside, special_reason

__all__ = ["check_meshes", "check_numbers"]

_NUMERIC = {
    "origin": ("xyz", "rpy"),
    "axis": ("xyz",),
    "limit": ("lower", "upper", "velocity", "effort"),
    "mass": ("value",),
    "inertia": ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "capsule": ("radius", "length"),
    "mesh": ("scale",),
    "mimic": ("multiplier", "offset"),
    "dynamics": ("damping", "friction"),
    "safety_controller": ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"),
}


_MOVING = ("revolute", "continuous", "prismatic")
_COUNT = {"xyz": 3, "rpy": 3, "size": 3, "scale": 3}  # values per attribute; others: 1


def _where(element: ET.Element, parents: dict[ET.Element, ET.Element]) -> str:
    """``joint[name].origin``-style path of an element (names cut to an excerpt)."""
    parts = []
    node: ET.Element | None = element
    while node is not None and node.tag != "robot":
        name = node.get("name")
        parts.append(f"{node.tag}[{excerpt(name, 24, quote=False)}]" if name else node.tag)
        node = parents.get(node)
    return ".".join(reversed(parts))


def check_numbers(urdf_path: Path, root: ET.Element) -> None:
    """Refuse a non-numeric or non-finite attribute and a zero joint axis."""
    parents = {child: parent for parent in root.iter() for child in parent}
    for element in root.iter():
        for attribute in _NUMERIC.get(element.tag, ()):
            text = element.get(attribute)
            if text is None:
                continue
            try:
                values = [float(v) for v in text.split()]
            except ValueError:
                values = None
            count = _COUNT.get(attribute, 1)
            if values is None or len(values) != count or not all(map(math.isfinite, values)):
                raise RobotModelError(
                    f"{attribute}={excerpt(text)} is not {count} finite number(s)",
                    file=urdf_path,
                    field=f"{_where(element, parents)}.{attribute}",
                    fix=f"give {count} finite number(s) (no NaN or inf)",
                )
            joint = parents.get(element)
            moving = joint is not None and joint.get("type") in _MOVING
            if element.tag == "axis" and moving and all(v == 0.0 for v in values):
                raise RobotModelError(
                    "joint axis is 0 0 0",
                    file=urdf_path,
                    field=f"{_where(element, parents)}.xyz",
                    fix="give a non-zero axis, e.g. 0 0 1",
                )


def _candidates(filename: str, urdf_path: Path, package_dirs: Sequence[str]) -> list[Path]:
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        return [Path(d) / rest for d in package_dirs]
    if filename.startswith("file://"):
        return [Path(filename[len("file://") :])]
    path = Path(filename)
    return [path] if path.is_absolute() else [urdf_path.parent / path]


def check_meshes(
    urdf_path: Path, root: ET.Element, package_dirs: Sequence[str], roots: Sequence[Path]
) -> None:
    """Every collision mesh exists inside ``roots``, is a regular file, within the limit."""
    cap = limit("mesh")
    for link in root.findall("link"):
        for mesh in link.findall("collision/geometry/mesh"):
            filename = mesh.get("filename", "")
            field = f"link[{excerpt(link.get('name', '?'), 24, quote=False)}].collision.mesh"
            found = next(
                (p for p in _candidates(filename, urdf_path, package_dirs) if p.exists()), None
            )
            if found is None:
                raise RobotModelError(
                    f"collision mesh {excerpt(filename)} not found",
                    file=urdf_path,
                    field=field,
                    fix="package:// resolves against example-robot-data and the URDF's parent "
                    "folders; other paths against the URDF's folder",
                )
            reason = special_reason(found)
            if reason:
                raise RobotModelError(
                    f"collision mesh {excerpt(filename)} {reason}",
                    file=urdf_path,
                    field=field,
                    fix="give a regular mesh file in the project",
                )
            real = found.resolve()
            if not inside(real, roots):
                raise RobotModelError(
                    f"collision mesh {excerpt(filename)} is outside the project",
                    file=urdf_path,
                    field=field,
                    fix="keep meshes next to the URDF, in the project",
                )
            size = real.stat().st_size
            if size > cap:
                raise RobotModelError(
                    f"collision mesh {excerpt(filename)} is {size / 2**20:.0f} MiB, above the "
                    f"limit of {cap / 2**20:.0f} MiB",
                    file=urdf_path,
                    field=field,
                    fix=f"simplify the mesh (collision meshes need few faces) or raise "
                    f"{env_name('mesh')}",
                )
