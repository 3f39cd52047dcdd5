"""Link capsules: fitted to a robot's collision geometry (cached on disk) or given explicitly.

A capsule is a segment ``[p0, p1]`` swept by a ball of radius ``r``; it is stored in the frame
of the pinocchio joint that moves it, so that its cell-frame position is ``oMi[joint_id]``
applied to ``p0`` and ``p1``.

Which links get capsules (``capsules="fit"``):
    One capsule per *moving* link that has collision geometry, enclosing the union of all of
    that link's collision objects. A link is moving when a joint of the task chain moves it,
    including links locked onto such a joint (the Panda's hand and fingers ride on joint 7 and
    each get their own capsule). Links fixed to the universe (the robot base, e.g.
    ``panda_link0``) never move and get no fitted capsule; links without collision geometry
    (``panda_link8``, ``panda_hand_tcp``) get none either.

How a link is fitted (algorithm version :data:`FIT_ALGORITHM`):
    - a lone cylinder: the capsule on the cylinder's axis with its radius and its end-face
      centres as endpoints (segment length = cylinder length);
    - a lone sphere: the degenerate capsule ``p0 = p1 = centre`` with the sphere's radius;
    - a lone box: the minimum-volume capsule whose axis is the box's longest axis
      (:func:`box_capsule` derives it);
    - anything else (meshes, several objects): every object becomes balls (mesh vertices and
      box corners with radius 0, a sphere as itself, a cylinder as two balls of its radius at
      its end-face centres) and :func:`enclosing_capsule` encloses them all.
    Mesh vertices are those of the collision geometry pinocchio loaded, in which the URDF
    ``<mesh scale>`` is already applied.

Cache:
    Fitted capsules are stored in the link frame as JSON under ``cache_dir`` (default
    :func:`default_cache_dir`), keyed by a SHA-256 of the URDF bytes, the bytes of every
    mesh file, the fitted link names and :data:`FIT_ALGORITHM`. A second load reads the JSON;
    an unreadable or mismatching cache file is refitted and rewritten, and an unwritable
    cache folder only costs the refit.

Explicit capsules (a YAML file, link frame, metres)::

    - {link: panda_link4, p0: [0, 0, -0.05], p1: [0, 0, 0.05], radius: 0.09}
    - {link: panda_link4, p0: [-0.08, 0.09, 0], p1: [0, 0.09, 0], radius: 0.07}

    # or, as a mapping:
    capsules: [ ... as above ... ]
    fit_others: true   # default

Each link named in the file gets exactly the capsules listed for it (any number, also for a
base link), replacing its fitted capsule; with ``fit_others: true`` (the default, and always
for the plain list form) every other moving link keeps its fitted capsule, with
``fit_others: false`` only the listed capsules exist.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
import yaml
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from ssmcheck.errors import InputError, RobotModelError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_bytes, read_text

if TYPE_CHECKING:
    from ssmcheck.robot.model import RobotModel

FIT_ALGORITHM = "ssmcheck-capsule-fit/2"
"""Version of the fitting algorithm; part of the cache key (bump it when the fit changes)."""

_CACHE_FORMAT = "ssmcheck-capsule-cache/1"


@dataclass(frozen=True, eq=False)
class Capsule:
    """A segment swept by a ball, rigidly attached to one joint of ``robot.model``.

    Attributes:
        link: URDF link name the capsule belongs to.
        joint_id: pinocchio joint index (in ``robot.model``) that moves it; 0 = fixed base.
        p0: (3,) segment endpoint [m] in the frame of joint ``joint_id`` (read-only).
        p1: (3,) other segment endpoint [m] in the same frame (read-only).
        radius: ball radius [m].
    """

    link: str
    joint_id: int
    p0: np.ndarray
    p1: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        """Normalise the endpoints to read-only float arrays and validate all fields."""
        for name in ("p0", "p1"):
            point = np.array(getattr(self, name), dtype=float)
            if point.shape != (3,) or not np.all(np.isfinite(point)):
                raise RobotModelError(
                    f"capsule of link {excerpt(self.link)}: {name} must be 3 finite numbers [m]",
                    field=f"capsules.{name}",
                )
            point.setflags(write=False)
            object.__setattr__(self, name, point)
        radius = float(self.radius)
        if not (math.isfinite(radius) and radius >= 0.0):
            raise RobotModelError(
                f"capsule of link {excerpt(self.link)}: radius {radius} must be finite and >= 0 "
                "[m]",
                field="capsules.radius",
            )
        object.__setattr__(self, "radius", radius)
        object.__setattr__(self, "joint_id", int(self.joint_id))

    @property
    def length(self) -> float:
        """Segment length ``|p1 - p0|`` [m] (0 for a sphere)."""
        return float(np.linalg.norm(self.p1 - self.p0))

    def __eq__(self, other: object) -> bool:
        """Exact equality of every field (endpoints compared element-wise)."""
        if not isinstance(other, Capsule):
            return NotImplemented
        return (
            self.link == other.link
            and self.joint_id == other.joint_id
            and bool(np.array_equal(self.p0, other.p0))
            and bool(np.array_equal(self.p1, other.p1))
            and self.radius == other.radius
        )

    def __hash__(self) -> int:
        """Hash consistent with :meth:`__eq__`."""
        return hash((self.link, self.joint_id, self.p0.tobytes(), self.p1.tobytes(), self.radius))


# --------------------------------------------------------------------------------------------
# Geometry of one fit: balls (centre, radius) -> enclosing capsule
# --------------------------------------------------------------------------------------------


def box_capsule(half_extents: Sequence[float]) -> tuple[np.ndarray, np.ndarray, float]:
    """Minimum-volume capsule enclosing a box, with its axis on the box's longest axis.

    In the box frame, let ``A`` be the longest half-extent and ``rho = sqrt(B^2 + C^2)`` the
    half-diagonal of the cross-section. The capsule is centred on the box; with half-segment
    ``h`` and radius ``r`` the binding points are the 8 corners (axial ``A``, radial ``rho``),
    so ``(A - h)^2 + rho^2 = r^2``. Writing ``s = A - h = sqrt(r^2 - rho^2)``, the volume
    ``V = 2 pi r^2 (A - s) + 4/3 pi r^3`` has ``dV/dr -> -inf`` at ``r = rho`` and is
    stationary where ``2 A s - 3 s^2 - rho^2 + 2 s r = 0``; that root lies in ``(0, A]``
    because ``rho^2 <= 2 A^2``. A box that is a segment (``rho = 0``) gives ``r = 0``.

    Args:
        half_extents: the box's half sizes along its x, y, z axes [m].

    Returns:
        ``(p0, p1, r)`` in the box frame [m].
    """
    half = np.asarray(half_extents, dtype=float)
    axis = int(np.argmax(half))
    A = float(half[axis])
    rho = float(math.hypot(*np.delete(half, axis)))
    if rho == 0.0:
        s = 0.0
    else:
        from scipy.optimize import brentq

        def stationarity(s: float) -> float:
            return 2 * A * s - 3 * s * s - rho * rho + 2 * s * math.hypot(s, rho)

        s = float(brentq(stationarity, 0.0, A, xtol=1e-15, rtol=4 * np.finfo(float).eps))
    radius = math.hypot(s, rho)
    p1 = np.zeros(3)
    p1[axis] = A - s
    return -p1, p1, radius


def enclosing_capsule(
    centers: np.ndarray, radii: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, float]:
    """A capsule that encloses every ball ``(centers[i], radii[i])`` (points: radius 0).

    Candidate axes: the principal axes of the centres (PCA), the axis of trimesh's minimum
    cylinder, and the coordinate axes. For each axis the line passes through the centre of
    the smallest circle enclosing the projected balls (discs sampled on their rims); the
    radius is the largest radial reach ``rho_i + r_i``; each endpoint is then shrunk as far as
    its hemispherical cap still encloses every ball
    (``t1 = max_i t_i - sqrt((r - r_i)^2 - rho_i^2)``, likewise ``t0``).
    The candidate of least volume wins. Enclosure holds by construction for any axis.

    Args:
        centers: (k, 3) ball centres [m].
        radii: (k,) ball radii [m]; default all 0.

    Returns:
        ``(p0, p1, r)`` in the frame of ``centers`` [m].
    """
    centers = np.asarray(centers, dtype=float).reshape(-1, 3)
    radii = np.zeros(len(centers)) if radii is None else np.asarray(radii, dtype=float)
    if len(centers) == 0:
        raise ValueError("no geometry to enclose")
    centers, radii = _reduce_to_hull(centers, radii)
    best: tuple[float, np.ndarray, np.ndarray, float] | None = None
    for axis in _candidate_axes(centers):
        p0, p1, radius = _capsule_along(centers, radii, axis)
        volume = math.pi * radius**2 * float(np.linalg.norm(p1 - p0)) + 4 / 3 * math.pi * radius**3
        if best is None or volume < best[0]:
            best = (volume, p0, p1, radius)
    assert best is not None
    return best[1], best[2], best[3]


def _reduce_to_hull(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop radius-0 points inside their convex hull (they cannot bind a convex enclosure)."""
    points = radii == 0
    if points.sum() < 5:
        return centers, radii
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(centers[points])
    except (QhullError, ValueError):  # flat or degenerate point set: keep every point
        return centers, radii
    kept = centers[points][hull.vertices]
    return (
        np.vstack([kept, centers[~points]]),
        np.concatenate([np.zeros(len(kept)), radii[~points]]),
    )


def _candidate_axes(centers: np.ndarray) -> list[np.ndarray]:
    axes = [np.eye(3)[i] for i in range(3)]
    if len(centers) >= 2:
        _, _, vt = np.linalg.svd(centers - centers.mean(axis=0), full_matrices=False)
        axes += [row for row in vt]
    if len(centers) >= 4:
        import trimesh

        try:
            cylinder = trimesh.bounds.minimum_cylinder(centers)
            axes.append(np.asarray(cylinder["transform"], dtype=float)[:3, 2])
        except Exception:  # noqa: BLE001 - degenerate point sets: the other axes remain
            pass
    return [a / np.linalg.norm(a) for a in axes if np.linalg.norm(a) > 0.5]


def _capsule_along(
    centers: np.ndarray, radii: np.ndarray, axis: np.ndarray
) -> tuple[np.ndarray, np.ndarray, float]:
    """The tightest-radius capsule with direction ``axis`` enclosing the balls."""
    helper = np.eye(3)[int(np.argmin(np.abs(axis)))]
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    planar = np.column_stack([centers @ e1, centers @ e2])
    balls = radii > 0
    if balls.any():  # a ball projects to a disc: let 16 points of its rim steer the centre
        angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
        rim = np.column_stack([np.cos(angles), np.sin(angles)])
        discs = planar[balls][:, None, :] + radii[balls][:, None, None] * rim[None, :, :]
        center2d = _circle_center(np.vstack([planar[~balls], discs.reshape(-1, 2)]))
    else:
        center2d = _circle_center(planar)
    origin = center2d[0] * e1 + center2d[1] * e2
    relative = centers - origin
    t = relative @ axis
    rho = np.linalg.norm(relative - np.outer(t, axis), axis=1)
    radius = float(np.max(rho + radii))
    slack = np.sqrt(np.clip((radius - radii) ** 2 - rho**2, 0.0, None))
    t1 = float(np.max(t - slack))
    t0 = float(np.min(t + slack))
    if t0 > t1:  # every ball fits in one sphere centred anywhere in [t1, t0]
        t0 = t1 = 0.5 * (t0 + t1)
    return origin + t0 * axis, origin + t1 * axis, radius


def _circle_center(planar: np.ndarray) -> np.ndarray:
    """Centre of the smallest circle enclosing 2-D points (trimesh), bounding-box fallback."""
    unique = np.unique(np.round(planar, 12), axis=0)
    if len(unique) >= 4:
        import trimesh

        try:
            center, _ = trimesh.nsphere.minimum_nsphere(unique)
            center = np.asarray(center, dtype=float)
            if center.shape == (2,) and np.all(np.isfinite(center)):
                return center
        except Exception:  # noqa: BLE001 - collinear points etc.: fall back below
            pass
    return 0.5 * (planar.min(axis=0) + planar.max(axis=0))


# --------------------------------------------------------------------------------------------
# Robot collision geometry -> per-link fits
# --------------------------------------------------------------------------------------------


def _se3_apply(placement: pin.SE3, points: np.ndarray) -> np.ndarray:
    return points @ placement.rotation.T + placement.translation


def _moving_link_geometry(robot: RobotModel) -> dict[str, list[pin.GeometryObject]]:
    """Collision objects grouped by the moving link (BODY frame) they belong to."""
    model = robot.model
    groups: dict[str, list[pin.GeometryObject]] = {}
    for obj in robot.collision_model.geometryObjects:
        frame = _geometry_frame(model, obj)
        if frame.parentJoint == 0:
            continue
        groups.setdefault(frame.name, []).append(obj)
    order = {f.name: i for i, f in enumerate(model.frames)}
    return dict(sorted(groups.items(), key=lambda item: order[item[0]]))


def _geometry_frame(model: pin.Model, obj: pin.GeometryObject) -> pin.Frame:
    if not 0 <= obj.parentFrame < model.nframes:
        raise RobotModelError(f"collision object {excerpt(obj.name)} has no link frame")
    frame = model.frames[obj.parentFrame]
    if frame.parentJoint != obj.parentJoint:
        raise RobotModelError(
            f"collision object {excerpt(obj.name)} is attached to joint {obj.parentJoint} but its "
            f"link {excerpt(frame.name)} to joint {frame.parentJoint}"
        )
    return frame


def _fit_link(
    link: str, objects: Sequence[pin.GeometryObject], frames: Mapping[str, pin.Frame]
) -> tuple[np.ndarray, np.ndarray, float]:
    """Fit one capsule, in the link frame [m], to the union of a link's collision objects."""
    import coal

    T_joint_link = frames[link].placement
    shapes = [(obj, T_joint_link.actInv(obj.placement)) for obj in objects]
    if len(shapes) == 1:
        obj, T_link_geom = shapes[0]
        geometry = obj.geometry
        if isinstance(geometry, coal.Cylinder | coal.Capsule):
            ends = np.array([[0, 0, -geometry.halfLength], [0, 0, geometry.halfLength]])
            p0, p1 = _se3_apply(T_link_geom, ends)
            return p0, p1, float(geometry.radius)
        if isinstance(geometry, coal.Sphere):
            center = T_link_geom.translation.copy()
            return center, center.copy(), float(geometry.radius)
        if isinstance(geometry, coal.Box):
            p0, p1, radius = box_capsule(geometry.halfSide)
            p0, p1 = _se3_apply(T_link_geom, np.array([p0, p1]))
            return p0, p1, radius
    centers: list[np.ndarray] = []
    radii: list[np.ndarray] = []
    for obj, T_link_geom in shapes:
        c, r = _object_balls(link, obj)
        centers.append(_se3_apply(T_link_geom, c))
        radii.append(r)
    return enclosing_capsule(np.vstack(centers), np.concatenate(radii))


def _object_balls(link: str, obj: pin.GeometryObject) -> tuple[np.ndarray, np.ndarray]:
    """A collision object as balls (centres in the object frame [m], radii [m])."""
    import coal

    geometry = obj.geometry
    if isinstance(geometry, coal.BVHModelBase):
        points = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
    elif isinstance(geometry, coal.ConvexBase):
        points = np.asarray(geometry.points(), dtype=float).reshape(-1, 3)
    elif isinstance(geometry, coal.Box):
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        points = signs * np.asarray(geometry.halfSide, dtype=float)
    elif isinstance(geometry, coal.Sphere):
        return np.zeros((1, 3)), np.array([float(geometry.radius)])
    elif isinstance(geometry, coal.Cylinder | coal.Capsule):
        ends = np.array([[0, 0, -geometry.halfLength], [0, 0, geometry.halfLength]])
        return ends, np.full(2, float(geometry.radius))
    else:
        raise RobotModelError(
            f"link {excerpt(link)}: cannot fit a capsule to collision geometry of type "
            f"{type(geometry).__name__}",
            field=f"link[{link}].collision",
            fix="give explicit capsules for this link in a capsule YAML file",
        )
    if len(points) == 0:
        raise RobotModelError(
            f"link {excerpt(link)}: collision mesh {excerpt(obj.meshPath)} has no vertices",
            field=f"link[{link}].collision",
            fix="check the mesh file or give explicit capsules for this link",
        )
    return points, np.zeros(len(points))


# --------------------------------------------------------------------------------------------
# Cache
# --------------------------------------------------------------------------------------------


def default_cache_dir() -> Path:
    """Capsule cache folder: ``$SSMCHECK_CACHE_DIR/capsules``, else ``~/.cache/ssmcheck/capsules``.

    ``$XDG_CACHE_HOME`` replaces ``~/.cache`` when set.
    """
    root = os.environ.get("SSMCHECK_CACHE_DIR")
    if root:
        return Path(root).expanduser() / "capsules"
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "ssmcheck" / "capsules"


def capsule_cache_key(robot: RobotModel, links: Sequence[str]) -> str:
    """SHA-256 of the URDF bytes (xacro: of its expansion), every mesh file's bytes, the fitted
    links and the algorithm."""
    from ssmcheck.robot.xacro import expand_xacro, is_xacro

    digest = hashlib.sha256()
    digest.update(FIT_ALGORITHM.encode())
    digest.update(b"\0urdf\0")
    if is_xacro(robot.urdf_path):  # the expansion covers every included file
        digest.update(expand_xacro(robot.urdf_path).encode())
    else:
        digest.update(Path(robot.urdf_path).read_bytes())
    mesh_paths = sorted(
        {
            obj.meshPath
            for obj in robot.collision_model.geometryObjects
            if obj.meshPath and os.path.isfile(obj.meshPath)
        }
    )
    for mesh_path in mesh_paths:
        digest.update(b"\0mesh\0")
        digest.update(Path(mesh_path).read_bytes())
    digest.update(b"\0links\0" + "\0".join(links).encode())
    return digest.hexdigest()


_LinkFit = tuple[np.ndarray, np.ndarray, float]


def _read_cache(path: Path, key: str, links: Sequence[str]) -> dict[str, _LinkFit] | None:
    try:
        content = json.loads(read_bytes(path, "json"))
        if content["format"] != _CACHE_FORMAT or content["key"] != key:
            return None
        fits = {
            entry["link"]: (
                np.array(entry["p0"], dtype=float),
                np.array(entry["p1"], dtype=float),
                float(entry["radius"]),
            )
            for entry in content["capsules"]
        }
    except (InputError, ValueError, KeyError, TypeError):  # a bad cache only costs a refit
        return None
    if sorted(fits) != sorted(links) or any(
        p0.shape != (3,) or p1.shape != (3,) for p0, p1, _ in fits.values()
    ):
        return None
    return fits


def _write_cache(path: Path, key: str, robot: RobotModel, fits: Mapping[str, _LinkFit]) -> None:
    content = {
        "format": _CACHE_FORMAT,
        "algorithm": FIT_ALGORITHM,
        "key": key,
        "urdf": str(robot.urdf_path),
        "frame": "link",
        "capsules": [
            {"link": link, "p0": p0.tolist(), "p1": p1.tolist(), "radius": radius}
            for link, (p0, p1, radius) in fits.items()
        ],
    }
    from ssmcheck.io.atomic import OutputError, write_atomic

    try:
        write_atomic(path, json.dumps(content, indent=1), mkdir=True)
    except OutputError:  # a read-only or full cache folder only costs a refit next time
        pass


def fit_capsules(robot: RobotModel, cache_dir: Path | None = None) -> tuple[Capsule, ...]:
    """One fitted capsule per moving link with collision geometry (cached; see module doc)."""
    groups = _moving_link_geometry(robot)
    links = list(groups)
    if not links:
        return ()
    frames = {f.name: f for f in robot.model.frames if f.type == pin.FrameType.BODY}
    key = capsule_cache_key(robot, links)
    path = Path(cache_dir if cache_dir is not None else default_cache_dir()) / f"{key}.json"
    fits = _read_cache(path, key, links)
    if fits is None:
        fits = {link: _fit_link(link, groups[link], frames) for link in links}
        _write_cache(path, key, robot, fits)
    return tuple(_from_link_frame(robot, link, *fits[link]) for link in links)


# --------------------------------------------------------------------------------------------
# Explicit capsules
# --------------------------------------------------------------------------------------------


class CapsuleEntry(BaseModel):
    """One explicit capsule: link name, endpoints in the LINK frame [m], radius [m]."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    link: str
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float

    @field_validator("p0", "p1")
    @classmethod
    def _finite_point(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        if not all(math.isfinite(v) for v in value):
            raise ValueError("coordinates must be finite [m]")
        return value

    @field_validator("radius")
    @classmethod
    def _valid_radius(cls, value: float) -> float:
        if not (math.isfinite(value) and value >= 0):
            raise ValueError("radius must be finite and >= 0 [m]")
        return value


class CapsuleFile(BaseModel):
    """A capsule YAML file: the explicit capsules and whether other links keep fitted ones."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    capsules: list[CapsuleEntry]
    fit_others: bool = True


def _validation_message(error: ValidationError) -> tuple[str, str]:
    first = error.errors()[0]
    location = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in first["loc"])
    more = error.error_count() - 1
    problem = first["msg"] + (f" (and {more} more error(s))" if more else "")
    return location.lstrip(".") or "capsules", problem


def read_capsule_file(path: str | Path) -> CapsuleFile:
    """Parse and validate a capsule YAML file (plain list or mapping form)."""
    from ssmcheck.yaml_file import load_yaml_text

    path = Path(path)
    text = read_text(path, "yaml", error=RobotModelError, what="capsule file")
    try:
        data = load_yaml_text(text)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise RobotModelError(
            f"not valid YAML{where}", file=path, fix="fix the YAML syntax"
        ) from error
    if isinstance(data, list):
        data = {"capsules": data}
    try:
        return CapsuleFile.model_validate(data)
    except ValidationError as error:
        field, problem = _validation_message(error)
        raise RobotModelError(
            problem,
            file=path,
            field=field,
            fix="each capsule is {link, p0: [x, y, z], p1: [x, y, z], radius} in metres",
        ) from error


def _from_link_frame(
    robot: RobotModel,
    link: str,
    p0: np.ndarray,
    p1: np.ndarray,
    radius: float,
    source: str | Path | None = None,
) -> Capsule:
    """Capsule from endpoints in the link frame [m]; unknown links list the valid ones."""
    model = robot.model
    frame_id = model.getFrameId(link, pin.FrameType.BODY)
    if frame_id >= model.nframes:
        valid = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        raise RobotModelError(
            f"unknown link {excerpt(link)}",
            file=source,
            field="capsules.link",
            fix=f"use one of: {', '.join(valid)}",
        )
    frame = model.frames[frame_id]
    ends = _se3_apply(frame.placement, np.array([p0, p1], dtype=float))
    return Capsule(link=link, joint_id=frame.parentJoint, p0=ends[0], p1=ends[1], radius=radius)


def capsule_in_link_frame(robot: RobotModel, capsule: Capsule) -> tuple[np.ndarray, np.ndarray]:
    """The endpoints of ``capsule`` in its link frame [m] (the form capsule YAML files use)."""
    frame = robot.model.frames[robot.model.getFrameId(capsule.link, pin.FrameType.BODY)]
    ends = _se3_apply(frame.placement.inverse(), np.array([capsule.p0, capsule.p1]))
    return ends[0], ends[1]


def _merge(
    robot: RobotModel,
    explicit: Sequence[Capsule],
    fit_others: bool,
    cache_dir: Path | None,
) -> tuple[Capsule, ...]:
    named = {c.link for c in explicit}
    fitted = fit_capsules(robot, cache_dir) if fit_others else ()
    order = {f.name: i for i, f in enumerate(robot.model.frames)}
    pool = [c for c in fitted if c.link not in named] + list(explicit)
    # stable sort: model frame order, the file's order within a link
    return tuple(sorted(pool, key=lambda c: order[c.link]))


def _check_capsule(robot: RobotModel, capsule: Capsule) -> Capsule:
    model = robot.model
    frame_id = model.getFrameId(capsule.link, pin.FrameType.BODY)
    if frame_id >= model.nframes:
        valid = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        raise RobotModelError(
            f"unknown link {excerpt(capsule.link)}",
            field="capsules.link",
            fix=f"use one of: {', '.join(valid)}",
        )
    expected = model.frames[frame_id].parentJoint
    if capsule.joint_id != expected:
        raise RobotModelError(
            f"capsule of link {excerpt(capsule.link)} has joint_id {capsule.joint_id}, but the "
            "link "
            f"moves with joint {expected} ({model.names[expected]})",
            field="capsules.joint_id",
        )
    return capsule


def resolve_capsules(
    robot: RobotModel, spec: Any, cache_dir: Path | None = None
) -> tuple[Capsule, ...]:
    """The capsules a capsule specification stands for.

    Args:
        robot: the loaded robot (capsules are expressed in its joint frames).
        spec: ``"fit"`` (fitted, cached), a path to a capsule YAML file (explicit capsules,
            merged with fitted ones unless ``fit_others: false``), a sequence of
            :class:`Capsule` (used exactly as given) or of mappings
            ``{link, p0, p1, radius}`` in the link frame (used exactly as given), or ``None``.
        cache_dir: folder of the fitted-capsule cache (default :func:`default_cache_dir`).

    Raises:
        RobotModelError: unreadable/invalid capsule file, unknown link, unfittable geometry.
    """
    if spec is None:
        return ()
    if isinstance(spec, str) and spec == "fit":
        return fit_capsules(robot, cache_dir)
    if isinstance(spec, str | Path):
        content = read_capsule_file(spec)
        explicit = [
            _from_link_frame(robot, e.link, np.array(e.p0), np.array(e.p1), e.radius, spec)
            for e in content.capsules
        ]
        return _merge(robot, explicit, content.fit_others, cache_dir)
    if isinstance(spec, Sequence):
        result = []
        for i, item in enumerate(spec):
            if isinstance(item, Capsule):
                result.append(_check_capsule(robot, item))
            elif isinstance(item, Mapping):
                try:
                    entry = CapsuleEntry.model_validate(item)
                except ValidationError as error:
                    field, problem = _validation_message(error)
                    raise RobotModelError(problem, field=f"capsules[{i}].{field}") from error
                result.append(
                    _from_link_frame(
                        robot, entry.link, np.array(entry.p0), np.array(entry.p1), entry.radius
                    )
                )
            else:
                raise RobotModelError(
                    f"capsule {i} is a {type(item).__name__}",
                    field=f"capsules[{i}]",
                    fix="give Capsule objects or {link, p0, p1, radius} mappings",
                )
        return tuple(result)
    raise RobotModelError(
        f"unsupported capsule specification {excerpt(spec)}",
        field="capsules",
        fix='use "fit", a capsule YAML path, a list of capsules, or None',
    )


# --------------------------------------------------------------------------------------------
# Cell-frame endpoints
# --------------------------------------------------------------------------------------------


def capsule_endpoints_world(robot: RobotModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Capsule endpoints in the cell frame [m] by pinocchio forward kinematics.

    Args:
        robot: the robot, with its capsules.
        q: joint positions [rad or m], shape (n,) or (K, n) for K samples.

    Returns:
        ``(P0, P1)`` of shape (C, 3), or (K, C, 3) for a batch of configurations.
    """
    q = np.asarray(q, dtype=float)
    batch = q.reshape(-1, robot.nq) if q.ndim == 2 else q.reshape(1, -1)
    if batch.shape[1] != robot.nq:
        raise ValueError(f"q has {batch.shape[1]} joints, the robot has {robot.nq}")
    capsules = robot.capsules
    joints = np.array([c.joint_id for c in capsules], dtype=int)
    local = np.array([[c.p0, c.p1] for c in capsules], dtype=float).reshape(-1, 2, 3)
    data = robot.model.createData()
    P = np.empty((len(batch), len(capsules), 2, 3))
    for k, qk in enumerate(batch):
        pin.forwardKinematics(robot.model, data, qk)
        R = np.array([data.oMi[int(j)].rotation for j in joints]).reshape(-1, 3, 3)
        p = np.array([data.oMi[int(j)].translation for j in joints]).reshape(-1, 3)
        P[k] = np.einsum("cij,cej->cei", R, local) + p[:, None, :]
    if q.ndim == 2:
        return P[:, :, 0], P[:, :, 1]
    return P[0, :, 0], P[0, :, 1]


def capsule_labels(links: Sequence[str]) -> tuple[str, ...]:
    """Capsule labels used in run files and reports: the link name, suffixed ``#i`` when a
    link has several capsules (shared by the simulator and the verifier)."""
    counts = {link: list(links).count(link) for link in links}
    seen: dict[str, int] = {}
    labels = []
    for link in links:
        if counts[link] == 1:
            labels.append(link)
        else:
            labels.append(f"{link}#{seen.get(link, 0)}")
            seen[link] = seen.get(link, 0) + 1
    return tuple(labels)
