"""Robot model: a URDF turned into a pinocchio model of the task chain, in the cell frame.

``load_robot`` is the one way in. It accepts a URDF path or a name from
:mod:`ssmcheck.robot.catalog`, refuses floating bases and mimic joints on the task chain,
treats continuous joints as revolute without position limits, locks every joint that does not
move the task frame (e.g. the Panda's fingers), applies the base pose ``T_cell_base`` to the
model so that every placement pinocchio computes is in the cell frame, and attaches link
capsules.
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from ssmcheck.errors import RobotModelError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_text
from ssmcheck.io.native import captured_stderr
from ssmcheck.io.paths import project_roots, refuse_special
from ssmcheck.robot.catalog import named_robot_urdf, share_directory
from ssmcheck.robot.urdf_checks import check_meshes, check_numbers


@dataclass(frozen=True)
class JointLimit:
    """Override for one joint: position [rad or m] and velocity [rad/s or m/s] limits."""

    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None


@dataclass(frozen=True, eq=False)
class RobotModel:
    """A velocity-controlled arm (``qdot = u``) with its task frame, limits and capsules.

    Attributes:
        name: robot name (catalog name or URDF file stem).
        urdf_path: the URDF the model was built from.
        urdf_sha256: SHA-256 of the URDF file content.
        model: pinocchio model of the task chain (locked joints removed), base pose applied.
        collision_model: pinocchio collision geometry of the reduced model.
        task_frame: name of the end-effector (task) frame.
        task_frame_id: its pinocchio frame index.
        joint_names: URDF names of the actuated joints, in ``q`` order.
        q_min, q_max: joint position limits [rad] (``±inf`` for continuous joints).
        qdot_max: joint speed limits [rad/s]; the admissible range is ``[-qdot_max, qdot_max]``.
        base_pose: ``T_cell_base`` as a 4x4 homogeneous matrix [m].
        capsules: link capsules (see :mod:`ssmcheck.robot.capsules`).
        locked_joints: names of URDF joints locked at their neutral value.
    """

    name: str
    urdf_path: Path
    urdf_sha256: str
    model: pin.Model
    collision_model: pin.GeometryModel
    task_frame: str
    task_frame_id: int
    joint_names: tuple[str, ...]
    q_min: np.ndarray
    q_max: np.ndarray
    qdot_max: np.ndarray
    base_pose: np.ndarray
    capsules: tuple = field(default=())
    locked_joints: tuple[str, ...] = ()

    @property
    def nq(self) -> int:
        """Number of actuated joints."""
        return self.model.nq

    def task_pose(self, q: np.ndarray) -> pin.SE3:
        """Task-frame pose in the cell frame for configuration ``q`` [rad]."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, np.asarray(q, dtype=float))
        return data.oMf[self.task_frame_id].copy()

    def with_capsules(self, capsules: Sequence) -> RobotModel:
        """A copy of this model carrying the given capsules."""
        import dataclasses

        return dataclasses.replace(self, capsules=tuple(capsules))


def file_sha256(path: str | Path) -> str:
    """SHA-256 hex digest of a file's bytes (streamed; never a special file)."""
    refuse_special(path, error=RobotModelError)
    try:
        with open(path, "rb") as handle:
            return hashlib.file_digest(handle, "sha256").hexdigest()
    except OSError as error:
        raise RobotModelError(
            f"cannot read file ({error.strerror})", file=path, fix="check the path"
        ) from error


def resolve_urdf(robot: str | Path) -> tuple[str, Path, str | None]:
    """Map a robot argument to ``(name, urdf_path, default_task_frame)``.

    A value that names an existing file, or ends in ``.urdf`` or ``.xacro``
    (:mod:`ssmcheck.robot.xacro`), is a path; anything else is a catalog name.
    """
    text = str(robot)
    path = Path(text).expanduser()
    if path.suffix.lower() in (".urdf", ".xml", ".xacro") or path.exists() or "/" in text:
        if not path.is_file():
            raise RobotModelError(
                "URDF file not found", file=path, fix="check the path, or use a robot name"
            )
        return path.stem, path.resolve(), None
    entry, urdf = named_robot_urdf(text)
    return entry.name, urdf, entry.task_frame


def _parse_urdf(urdf_path: Path) -> tuple[str, ET.Element]:
    from ssmcheck.robot.xacro import expand_xacro, is_xacro

    if is_xacro(urdf_path):
        text = expand_xacro(urdf_path)
    else:
        text = read_text(urdf_path, "urdf", error=RobotModelError, what="URDF")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as error:
        raise RobotModelError(
            f"not valid XML ({error})", file=urdf_path, fix="fix the XML syntax at that line"
        ) from error
    if root.tag != "robot":
        raise RobotModelError(
            f"root element is <{excerpt(root.tag, quote=False)}>, expected <robot>",
            file=urdf_path,
            field="robot",
            fix="give a URDF file (<robot name=...> ... </robot>)",
        )
    return text, root


def _prepare_xml(urdf_path: Path, root: ET.Element) -> tuple[str, set[str], set[str]]:
    """Validate joint types; turn continuous joints into revolute ones.

    Returns the XML to build from, the continuous joint names and the mimic joint names.
    """
    continuous: set[str] = set()
    mimic: set[str] = set()
    links = {link.get("name") for link in root.findall("link")}
    for joint in root.findall("joint"):
        name = joint.get("name", "?")
        kind = joint.get("type")
        if kind in ("floating", "planar"):
            raise RobotModelError(
                f"joint {excerpt(name)} is {kind}: a floating or mobile base is not supported",
                file=urdf_path,
                field=f"joint[{name}].type",
                fix="give a fixed-base arm; place it in the cell with the base pose instead",
            )
        if kind not in ("revolute", "continuous", "prismatic", "fixed"):
            raise RobotModelError(
                f"joint {excerpt(name)} has unknown type {excerpt(kind)}",
                file=urdf_path,
                field=f"joint[{name}].type",
                fix="use revolute, continuous, prismatic or fixed",
            )
        for tag in ("parent", "child"):
            element = joint.find(tag)
            link = None if element is None else element.get("link")
            if link not in links:
                raise RobotModelError(
                    f"joint {excerpt(name)} refers to {tag} link {excerpt(link)}, which is not "
                    "defined",
                    file=urdf_path,
                    field=f"joint[{name}].{tag}",
                    fix=f"define <link name={excerpt(link)}> or correct the name",
                )
        if joint.find("mimic") is not None:
            mimic.add(name)
        if kind == "continuous":
            # pinocchio models continuous joints with (cos, sin) coordinates (nq = 2); ssmcheck
            # keeps q in R^n, so the joint becomes revolute and its position limits infinite.
            continuous.add(name)
            joint.set("type", "revolute")
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit")
                limit.set("effort", "0")
                limit.set("velocity", "0")
            limit.set("lower", str(-4 * math.pi))
            limit.set("upper", str(4 * math.pi))
    return ET.tostring(root, encoding="unicode"), continuous, mimic


def _package_dirs(urdf_path: Path) -> list[str]:
    dirs = [str(share_directory())]
    # ROS convention: package://<pkg>/... resolves in a folder that contains <pkg>.
    dirs += [str(p) for p in urdf_path.parents[:4]]
    return dirs


def _base_pose_matrix(base_pose: np.ndarray | None) -> np.ndarray:
    if base_pose is None:
        return np.eye(4)
    matrix = np.asarray(base_pose, dtype=float)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise RobotModelError("base pose must be a finite 4x4 matrix", field="base_pose")
    rotation = matrix[:3, :3]
    if not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-9) or np.linalg.det(rotation) < 0:
        raise RobotModelError(
            "base pose rotation is not a proper rotation",
            field="base_pose",
            fix="orthonormalise it",
        )
    return matrix


def _apply_base_pose(model: pin.Model, geometry: pin.GeometryModel, T_cell_base: pin.SE3) -> None:
    """Re-root the model in the cell frame: prepend ``T_cell_base`` to what hangs on universe."""
    for joint_id in range(1, model.njoints):
        if model.parents[joint_id] == 0:
            model.jointPlacements[joint_id] = T_cell_base * model.jointPlacements[joint_id]
    for frame in model.frames:
        if frame.parentJoint == 0 and frame.name != "universe":
            frame.placement = T_cell_base * frame.placement
    for obj in geometry.geometryObjects:
        if obj.parentJoint == 0:
            obj.placement = T_cell_base * obj.placement


def load_robot(
    robot: str | Path,
    *,
    task_frame: str | None = None,
    base_pose: np.ndarray | None = None,
    limits: Mapping[str, JointLimit] | None = None,
    capsules: str | Path | Sequence | None = "fit",
    capsule_cache: Path | None = None,
) -> RobotModel:
    """Load a robot by catalog name or URDF path.

    Args:
        robot: catalog name (``panda``, ``ur10``, ...) or a URDF path.
        task_frame: end-effector frame name; default: the catalog's, else the last link.
        base_pose: ``T_cell_base`` 4x4 [m]; default identity.
        limits: per-joint overrides of the URDF limits.
        capsules: ``"fit"`` (fit to the collision geometry, cached), a capsule YAML file, a
            sequence of capsules, or ``None`` for none.
        capsule_cache: folder for the fitted-capsule cache (default: user cache folder).
    """
    name, urdf_path, default_frame = resolve_urdf(robot)
    _, root = _parse_urdf(urdf_path)
    check_numbers(urdf_path, root)
    check_meshes(
        urdf_path,
        root,
        _package_dirs(urdf_path),
        (*project_roots(urdf_path), share_directory()),
    )
    xml, continuous, mimic = _prepare_xml(urdf_path, root)
    failure: Exception | None = None
    with captured_stderr() as native:  # urdfdom prints its reasons on fd 2, several lines
        try:
            full_model = pin.buildModelFromXML(xml)
        except (RuntimeError, ValueError) as error:
            failure = error
    if failure is not None:
        detail = native.first_line() or str(failure).strip()
        raise RobotModelError(
            f"pinocchio cannot build the model: {excerpt(detail, 80, quote=False)}",
            file=urdf_path,
            fix="fix the URDF element named there",
        ) from failure
    try:
        with captured_stderr() as native:
            full_geometry = pin.buildGeomFromUrdfString(
                full_model, xml, pin.GeometryType.COLLISION, package_dirs=_package_dirs(urdf_path)
            )
    except (RuntimeError, ValueError, OSError) as error:
        lines = [
            line.strip()
            for line in f"{error}\n{native.text}".splitlines()
            if line.strip() and not line.strip().startswith(("From file", "at line", "in "))
        ]
        message = excerpt(lines[0] if lines else repr(error), 80, quote=False)
        raise RobotModelError(
            f"cannot load collision geometry: {message}",
            file=urdf_path,
            fix="check that every mesh filename exists (package:// URIs resolve against "
            "example-robot-data and the URDF's parent folders)",
        ) from error

    frame_name = task_frame or default_frame or _last_link(full_model)
    if not full_model.existFrame(frame_name):
        valid = [f.name for f in full_model.frames if f.type == pin.FrameType.BODY]
        raise RobotModelError(
            f"task frame {excerpt(frame_name)} does not exist",
            file=urdf_path,
            field="task_frame",
            fix=f"choose one of: {', '.join(valid)}",
        )
    chain = _chain_joints(full_model, full_model.getFrameId(frame_name))
    chain_names = {full_model.names[j] for j in chain}
    bad_mimic = sorted(mimic & chain_names)
    if bad_mimic:
        raise RobotModelError(
            f"mimic joint(s) {', '.join(bad_mimic)} move the task frame; mimic joints are not "
            "supported",
            file=urdf_path,
            field="joint.mimic",
            fix="remove the <mimic> tag or choose a task frame before those joints",
        )
    to_lock = [j for j in range(1, full_model.njoints) if j not in chain]
    locked_names = tuple(full_model.names[j] for j in to_lock)
    if to_lock:
        model, geometry = pin.buildReducedModel(
            full_model, full_geometry, to_lock, pin.neutral(full_model)
        )
    else:
        model, geometry = full_model, full_geometry
    if model.nq != model.nv or model.nq == 0:
        raise RobotModelError(
            "the task chain has no actuated joints", file=urdf_path, field="task_frame"
        )

    T_cell_base = _base_pose_matrix(base_pose)
    _apply_base_pose(model, geometry, pin.SE3(T_cell_base[:3, :3], T_cell_base[:3, 3]))

    joint_names = tuple(model.names[j] for j in range(1, model.njoints))
    q_min = np.array(model.lowerPositionLimit, dtype=float)
    q_max = np.array(model.upperPositionLimit, dtype=float)
    qdot_max = np.array(model.velocityLimit, dtype=float)
    for i, joint in enumerate(joint_names):
        if joint in continuous:
            q_min[i], q_max[i] = -np.inf, np.inf
    _apply_limit_overrides(urdf_path, joint_names, q_min, q_max, qdot_max, limits or {})
    for arr in (q_min, q_max, qdot_max):
        arr.setflags(write=False)

    result = RobotModel(
        name=name,
        urdf_path=urdf_path,
        urdf_sha256=file_sha256(urdf_path),
        model=model,
        collision_model=geometry,
        task_frame=frame_name,
        task_frame_id=model.getFrameId(frame_name),
        joint_names=joint_names,
        q_min=q_min,
        q_max=q_max,
        qdot_max=qdot_max,
        base_pose=T_cell_base,
        locked_joints=locked_names,
    )
    if capsules is None:
        return result
    from ssmcheck.robot.capsules import resolve_capsules

    return result.with_capsules(resolve_capsules(result, capsules, cache_dir=capsule_cache))


def _last_link(model: pin.Model) -> str:
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY]
    return bodies[-1].name


def _chain_joints(model: pin.Model, frame_id: int) -> set[int]:
    """Joint indices on the path from the root to ``frame_id`` (excluding the universe)."""
    chain: set[int] = set()
    joint = model.frames[frame_id].parentJoint
    while joint > 0:
        chain.add(joint)
        joint = model.parents[joint]
    return chain


def _apply_limit_overrides(
    urdf_path: Path,
    joint_names: tuple[str, ...],
    q_min: np.ndarray,
    q_max: np.ndarray,
    qdot_max: np.ndarray,
    limits: Mapping[str, JointLimit],
) -> None:
    for joint, override in limits.items():
        if joint not in joint_names:
            raise RobotModelError(
                f"limit override for unknown joint {excerpt(joint)}",
                field="limits",
                fix=f"use one of: {', '.join(joint_names)}",
            )
        i = joint_names.index(joint)
        if override.lower is not None:
            q_min[i] = override.lower
        if override.upper is not None:
            q_max[i] = override.upper
        if override.velocity is not None:
            qdot_max[i] = override.velocity
    for i, joint in enumerate(joint_names):
        if not q_min[i] < q_max[i]:
            raise RobotModelError(
                f"joint {excerpt(joint)} has lower limit {q_min[i]} >= upper limit {q_max[i]}",
                file=urdf_path,
                field=f"joint[{joint}].limit",
                fix="correct the URDF <limit> or override the limits",
            )
        if not (np.isfinite(qdot_max[i]) and qdot_max[i] > 0):
            raise RobotModelError(
                f"joint {excerpt(joint)} has no usable velocity limit ({qdot_max[i]})",
                file=urdf_path,
                field=f"joint[{joint}].limit.velocity",
                fix="set a positive velocity in the URDF <limit> or override it",
            )
