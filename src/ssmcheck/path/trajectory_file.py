"""Task trajectory files: YAML (validated by pydantic) with waypoints or a timed CSV.

The format is documented in ``trajectories/README.md``. Loading never repairs data: unknown or
duplicated keys, NaN, non-increasing times, unnormalised quaternions (tolerance 1e-6 on the
norm), zero-length paths and malformed CSV columns are refused with one line naming the file,
the field and the fix (:class:`~ssmcheck.errors.TrajectoryError`).
"""

from __future__ import annotations

import csv
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from ssmcheck.errors import TrajectoryError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_bytes
from ssmcheck.io.paths import confine, project_roots
from ssmcheck.path.ik import pose_error, solve_ik
from ssmcheck.path.task_path import QUATERNION_NORM_TOLERANCE, TaskPath, check_quaternions
from ssmcheck.path.timing import Timing, constant_timing, csv_timing, toppra_timing
from ssmcheck.yaml_file import DuplicateKeyError, load_yaml_text

if TYPE_CHECKING:
    from ssmcheck.robot.model import RobotModel

FORMAT_VERSION = 1
CSV_POSITION_COLUMNS = ("x", "y", "z")
CSV_QUATERNION_COLUMNS = ("qx", "qy", "qz", "qw")
CSV_COLUMNS = ("t", *CSV_POSITION_COLUMNS, *CSV_QUATERNION_COLUMNS)
LIMIT_TOLERANCE = 1e-9  # [rad] slack on the joint limits when checking a given q0


# --------------------------------------------------------------------------- YAML schema
class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


Vector3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Quaternion = Annotated[list[float], Field(min_length=4, max_length=4)]
PositiveSpeed = Annotated[float, Field(gt=0.0)]


class WaypointModel(_Strict):
    """One waypoint: position [m] and optional orientation (``qx qy qz qw``), cell frame."""

    position: Vector3
    orientation: Quaternion | None = None


class PathModel(_Strict):
    """Exactly one of ``waypoints`` or ``csv`` (a file relative to the YAML)."""

    waypoints: list[WaypointModel] | None = None
    csv: str | None = None

    @model_validator(mode="after")
    def _one_source(self) -> PathModel:
        if (self.waypoints is None) == (self.csv is None):
            raise ValueError("give exactly one of 'waypoints' or 'csv'")
        return self


class ConstantTimingModel(_Strict):
    """Constant nominal path speed ``sdot_hat`` [m/s]."""

    kind: Literal["constant"]
    sdot_hat: PositiveSpeed


class ToppraTimingModel(_Strict):
    """Time-optimal profile under Cartesian limits (SI units)."""

    kind: Literal["toppra"]
    max_speed: PositiveSpeed
    max_acceleration: PositiveSpeed
    max_angular_speed: PositiveSpeed | None = None
    max_angular_acceleration: PositiveSpeed | None = None
    start_speed: Annotated[float, Field(ge=0.0)] = 0.0
    end_speed: Annotated[float, Field(ge=0.0)] = 0.0


class CsvTimingModel(_Strict):
    """The nominal timing of the referenced timed CSV."""

    kind: Literal["csv"]


TimingModel = Annotated[
    ConstantTimingModel | ToppraTimingModel | CsvTimingModel, Field(discriminator="kind")
]


class TrajectoryFileModel(_Strict):
    """Top level of a trajectory YAML file."""

    version: Literal[1] = 1
    name: str | None = None
    description: str | None = None
    task_frame: str
    kind: Literal["position", "pose"]
    q0: list[float] | Literal["ik"]
    ik_seed: list[float] | None = None
    path: PathModel
    timing: TimingModel | None = None

    @field_validator("q0", mode="before")
    @classmethod
    def _q0_shape(cls, value: Any) -> Any:
        if isinstance(value, str):
            if value != "ik":
                raise ValueError(
                    f"{excerpt(value)} is not a joint list; the only word allowed is 'ik'"
                )
            return value
        if not isinstance(value, list) or not value:
            raise ValueError("must be a list of joint positions [rad] or the word 'ik'")
        for i, item in enumerate(value):
            if isinstance(item, bool) or not isinstance(item, int | float):
                raise ValueError(f"entry {i} ({excerpt(item)}) is not a number")
            if not np.isfinite(item):
                raise ValueError(f"entry {i} is {item}, not a finite number")
        return [float(v) for v in value]


def _check_consistency(path: Path, spec: TrajectoryFileModel) -> None:
    """Rules across fields (kept out of pydantic so that errors name the right field)."""
    if spec.ik_seed is not None and spec.q0 != "ik":
        raise TrajectoryError(
            "ik_seed is only used with q0: ik",
            file=path,
            field="ik_seed",
            fix="remove ik_seed, or write q0: ik",
        )
    if spec.timing is None and spec.path.csv is None:
        raise TrajectoryError(
            "required for a waypoint path",
            file=path,
            field="timing",
            fix="add timing: {kind: constant, sdot_hat: ...} or {kind: toppra, ...}",
        )
    if isinstance(spec.timing, CsvTimingModel) and spec.path.csv is None:
        raise TrajectoryError(
            "timing kind 'csv' needs a timed CSV path (path.csv)",
            file=path,
            field="timing.kind",
            fix="use kind: constant or toppra for waypoints",
        )


# --------------------------------------------------------------------------- value type
@dataclass(frozen=True, eq=False)
class TaskTrajectory:
    """A loaded task trajectory: path ``x_des(s)``, nominal timing and start configuration.

    Attributes:
        source: the YAML file.
        sha256: SHA-256 of the YAML file's bytes.
        csv_path: the timed CSV the path comes from, or None.
        csv_sha256: SHA-256 of that CSV, or None.
        name: trajectory name (default: file stem).
        description: free text.
        task_frame: name of the robot frame that follows the path.
        kind: ``"position"`` (m = 3) or ``"pose"`` (m = 6).
        path: the arc-length parametrised path.
        timing: nominal path speed profile.
        q0: start configuration [rad] as given, or None when it is solved by IK.
        q0_from_ik: True when the file says ``q0: ik``.
        ik_seed: IK seed [rad], or None (middle of the joint ranges).
        csv_times: sample times of the CSV [s] (as recorded), or None.
    """

    source: Path
    sha256: str
    task_frame: str
    kind: Literal["position", "pose"]
    path: TaskPath
    timing: Timing
    q0: np.ndarray | None
    q0_from_ik: bool
    name: str = ""
    description: str = ""
    ik_seed: np.ndarray | None = None
    csv_path: Path | None = None
    csv_sha256: str | None = None
    csv_times: np.ndarray | None = None

    @property
    def m(self) -> int:
        """Task dimension: 3 (position) or 6 (pose)."""
        return self.path.m

    def start_pose(self) -> tuple[np.ndarray, np.ndarray | None]:
        """First waypoint: position [m] and rotation matrix (None without orientations)."""
        rotation = self.path.orientation(0.0) if self.path.has_orientation else None
        return self.path.position(0.0), rotation

    def start_configuration(
        self, robot: RobotModel, tol_p: float = 1e-3, tol_o: float = 0.01
    ) -> np.ndarray:
        """The start configuration ``q0`` [rad] on ``robot``, checked or solved by IK.

        A given ``q0`` must have ``robot.nq`` values within the joint limits and put the task
        frame on the first waypoint: position within ``tol_p`` [m], and for a pose task
        orientation within ``tol_o`` [rad]. With ``q0: ik`` it is solved from the first pose
        (the orientation is used when the first waypoint has one, also for a position task).

        Raises:
            TrajectoryError: naming the file and field ``q0`` (or ``task_frame``/``ik_seed``).
        """
        if robot.task_frame != self.task_frame:
            raise TrajectoryError(
                f"the trajectory is for frame {excerpt(self.task_frame)} but the robot model's "
                "task "
                f"frame is {robot.task_frame!r}",
                file=self.source,
                field="task_frame",
                fix=f"load the robot with task_frame={excerpt(self.task_frame)}",
            )
        position, rotation = self.start_pose()
        if self.q0 is None:
            result = solve_ik(robot, position, rotation, seed=self.ik_seed, source=self.source)
            return result.q
        q0 = self.q0
        if q0.shape != (robot.nq,):
            raise TrajectoryError(
                f"q0 has {q0.size} values but robot {robot.name!r} has {robot.nq} joints",
                file=self.source,
                field="q0",
                fix=f"give one value per joint: {', '.join(robot.joint_names)}",
            )
        lo, hi = np.asarray(robot.q_min), np.asarray(robot.q_max)
        outside = np.flatnonzero((q0 < lo - LIMIT_TOLERANCE) | (q0 > hi + LIMIT_TOLERANCE))
        if outside.size:
            i = int(outside[0])
            raise TrajectoryError(
                f"q0[{i}] = {q0[i]:.6g} rad is outside the limits [{lo[i]:.6g}, {hi[i]:.6g}] "
                f"of joint {robot.joint_names[i]!r}",
                file=self.source,
                field=f"q0[{i}]",
                fix="give a configuration within the joint limits, or q0: ik",
            )
        check_rotation = rotation if self.kind == "pose" else None
        e_p, e_o = pose_error(robot, q0, position, check_rotation)
        if e_p > tol_p or e_o > tol_o:
            raise TrajectoryError(
                f"q0 does not put {excerpt(self.task_frame)} on the first waypoint: position error "
                f"{e_p:.4g} m (tolerance {tol_p:g}), orientation error {e_o:.4g} rad "
                f"(tolerance {tol_o:g})",
                file=self.source,
                field="q0",
                fix="correct q0 or the first waypoint, or write q0: ik",
            )
        return q0


# --------------------------------------------------------------------------- loading
def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _read_yaml(path: Path, text: str) -> dict:
    try:
        document = load_yaml_text(text)
    except DuplicateKeyError as error:
        mark = error.problem_mark
        raise TrajectoryError(
            f"duplicated key {excerpt(error.key)} (first at line {error.first_line}); YAML "
            "would keep "
            "only the last",
            file=path,
            field=f"line {mark.line + 1}, column {mark.column + 1}",
            fix="keep one of them",
        ) from error
    except RecursionError as error:  # deeply nested flow collections
        raise TrajectoryError(
            "YAML nested too deeply", file=path, fix="flatten the document"
        ) from error
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else None
        problem = getattr(error, "problem", None) or str(error).splitlines()[0]
        raise TrajectoryError(
            f"invalid YAML: {excerpt(problem, 60)}",
            file=path,
            field=where,
            fix="fix the YAML syntax there",
        ) from error
    if document is None:
        raise TrajectoryError(
            "the file is empty", file=path, fix="see trajectories/README.md for the format"
        )
    if not isinstance(document, dict):
        raise TrajectoryError(
            f"expected a mapping of keys at the top level, got {type(document).__name__}",
            file=path,
            fix="see trajectories/README.md for the format",
        )
    return document


def _field_name(loc: tuple) -> str:
    parts: list[str] = []
    for i, item in enumerate(loc):
        if isinstance(item, int):
            parts[-1:] = [f"{parts[-1]}[{item}]"] if parts else [f"[{item}]"]
        elif i > 0 and loc[i - 1] == "timing" and item in ("constant", "toppra", "csv"):
            continue  # tag of the discriminated union
        elif item in ("list[float]", "literal['ik']") or item.startswith("function-"):
            continue
        else:
            parts.append(str(item))
    return ".".join(parts) or "(top level)"


def _allowed_keys(loc: tuple, document: dict) -> list[str]:
    """Keys valid at the mapping that holds ``loc[-1]``."""
    model: Any = TrajectoryFileModel
    parent = [p for p in loc[:-1] if not isinstance(p, int)]
    for key in parent:
        if key in ("constant", "toppra", "csv"):
            continue  # tag of the timing union
        if key == "timing":
            kind = document.get("timing", {}).get("kind") if isinstance(document, dict) else None
            model = {
                "constant": ConstantTimingModel,
                "toppra": ToppraTimingModel,
                "csv": CsvTimingModel,
            }.get(kind, ConstantTimingModel)
        elif key == "path":
            model = PathModel
        elif key == "waypoints":
            model = WaypointModel
        else:
            return []
    return list(model.model_fields)


def _validation_error(path: Path, error: ValidationError, document: dict) -> TrajectoryError:
    first = error.errors()[0]
    loc = tuple(first["loc"])
    field = _field_name(loc)
    more = error.error_count() - 1
    suffix = f" (+{more} more problem{'s' if more > 1 else ''})" if more else ""
    kind = first["type"]
    if kind == "extra_forbidden":
        allowed = _allowed_keys(loc, document)
        return TrajectoryError(
            f"unknown key {excerpt(loc[-1])}{suffix}",
            file=path,
            field=field,
            fix=f"valid keys here: {', '.join(allowed)}" if allowed else "remove it",
        )
    if kind == "missing":
        return TrajectoryError(
            f"required field is missing{suffix}",
            file=path,
            field=field,
            fix="see trajectories/README.md for the format",
        )
    message = first["msg"].removeprefix("Value error, ")
    value = first.get("input")
    if kind in ("finite_number", "float_type", "float_parsing") and not isinstance(value, dict):
        message = f"{message}, got {excerpt(repr(value))}"
    return TrajectoryError(
        f"{message}{suffix}", file=path, field=field, fix="see trajectories/README.md"
    )


def _read_csv(csv_path: Path, field: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, str]:
    """Read a timed CSV: ``(t [s], positions [m], quaternions xyzw or None, sha256)``."""
    data = read_bytes(csv_path, "trajectory_csv", error=TrajectoryError, what="CSV", field=field)
    if b"\x00" in data:
        raise TrajectoryError(
            "the CSV contains NUL bytes (binary, not text)", file=csv_path, fix="give a text CSV"
        )
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise TrajectoryError("the CSV is not UTF-8 text", file=csv_path) from error

    lines = [
        (number, line)
        for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise TrajectoryError(
            "the CSV is empty", file=csv_path, fix="write a header line: t,x,y,z[,qx,qy,qz,qw]"
        )
    rows = list(csv.reader([line for _, line in lines]))
    header_line = lines[0][0]
    header = [name.strip() for name in rows[0]]
    for name in header:
        if name not in CSV_COLUMNS:
            raise TrajectoryError(
                f"unknown column {excerpt(name)}",
                file=csv_path,
                field=f"line {header_line} (header)",
                fix=f"columns are {', '.join(CSV_COLUMNS)} (t in s, x y z in m, quaternion "
                "scalar-last)",
            )
    duplicated = sorted({name for name in header if header.count(name) > 1})
    if duplicated:
        raise TrajectoryError(
            f"column {excerpt(duplicated[0])} appears more than once",
            file=csv_path,
            field=f"line {header_line} (header)",
        )
    missing = [name for name in ("t", *CSV_POSITION_COLUMNS) if name not in header]
    if missing:
        raise TrajectoryError(
            f"missing column(s) {', '.join(missing)}",
            file=csv_path,
            field=f"line {header_line} (header)",
            fix="the header needs t,x,y,z (and optionally qx,qy,qz,qw)",
        )
    quaternion_present = [name for name in CSV_QUATERNION_COLUMNS if name in header]
    if quaternion_present and len(quaternion_present) != 4:
        absent = [name for name in CSV_QUATERNION_COLUMNS if name not in header]
        raise TrajectoryError(
            f"incomplete quaternion: column(s) {', '.join(absent)} missing",
            file=csv_path,
            field=f"line {header_line} (header)",
            fix="give all of qx,qy,qz,qw (scalar last) or none",
        )

    values = np.empty((len(rows) - 1, len(header)))
    for r, ((number, _), row) in enumerate(zip(lines[1:], rows[1:], strict=True)):
        if len(row) != len(header):
            raise TrajectoryError(
                f"{len(row)} values, the header has {len(header)} columns",
                file=csv_path,
                field=f"line {number}",
                fix="every row needs one value per column",
            )
        for c, (name, cell) in enumerate(zip(header, row, strict=True)):
            where = f"line {number}, column {name}"
            if not cell.strip():
                raise TrajectoryError(
                    "empty cell", file=csv_path, field=where, fix="give a number in SI units"
                )
            try:
                number_value = float(cell)
            except ValueError as error:
                raise TrajectoryError(
                    f"{excerpt(cell.strip())} is not a number",
                    file=csv_path,
                    field=where,
                    fix="give a number in SI units",
                ) from error
            if not np.isfinite(number_value):
                raise TrajectoryError(
                    f"{excerpt(cell.strip())} is not a finite number (NaN or infinity)",
                    file=csv_path,
                    field=where,
                    fix="give a finite number in SI units",
                )
            values[r, c] = number_value
    if len(values) < 2:
        raise TrajectoryError(
            f"the CSV has {len(values)} data row(s); a path needs at least 2",
            file=csv_path,
        )
    column = {name: values[:, header.index(name)] for name in header}
    t = column["t"]
    step = np.diff(t)
    bad = np.flatnonzero(~(step > 0.0))
    if bad.size:
        i = int(bad[0]) + 1
        raise TrajectoryError(
            f"t = {t[i]:.9g} s is not after the previous row's t = {t[i - 1]:.9g} s "
            "(times must increase strictly)",
            file=csv_path,
            field=f"line {lines[i + 1][0]}, column t",
            fix="sort the rows by time and remove duplicated timestamps",
        )
    positions = np.column_stack([column[name] for name in CSV_POSITION_COLUMNS])
    quaternions = None
    if quaternion_present:
        quaternions = np.column_stack([column[name] for name in CSV_QUATERNION_COLUMNS])
        norms = np.linalg.norm(quaternions, axis=1)
        off = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_NORM_TOLERANCE)
        if off.size:
            i = int(off[0])
            raise TrajectoryError(
                f"quaternion has norm {norms[i]:.9g}, not 1 "
                f"(tolerance {QUATERNION_NORM_TOLERANCE:g})",
                file=csv_path,
                field=f"line {lines[i + 1][0]}, columns qx qy qz qw",
                fix="write unit quaternions, scalar last",
            )
    chords = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    still = np.flatnonzero(chords < 1e-9)
    if still.size:
        i = int(still[0]) + 1
        raise TrajectoryError(
            "position repeats the previous row's (the robot does not move along the path); a "
            "path cannot hold a dwell",
            file=csv_path,
            field=f"line {lines[i + 1][0]}, columns x y z",
            fix="remove the repeated rows; model waiting outside the trajectory",
        )
    return t, positions, quaternions, _sha256(data)


def _rethrow(error: TrajectoryError, path: Path, field: str | None = None) -> TrajectoryError:
    return TrajectoryError(error.problem, file=path, field=field or error.field, fix=error.fix)


def _waypoint_arrays(
    path: Path, waypoints: list[WaypointModel]
) -> tuple[np.ndarray, np.ndarray | None]:
    """Positions ``(k, 3)`` [m] and normalised quaternions ``(k, 4)`` (or None) of waypoints."""
    positions = np.array([w.position for w in waypoints], dtype=float)
    given = [w.orientation is not None for w in waypoints]
    if not any(given):
        return positions, None
    if not all(given):
        i = given.index(not given[0])
        raise TrajectoryError(
            "some waypoints have an orientation and others do not",
            file=path,
            field=f"path.waypoints[{i}].orientation",
            fix="give an orientation on every waypoint or on none",
        )
    quaternions = np.array([w.orientation for w in waypoints], dtype=float)
    try:
        return positions, check_quaternions(quaternions, "path.waypoints")
    except TrajectoryError as error:
        row = (error.field or "").removeprefix("path.waypoints")
        raise _rethrow(error, path, f"path.waypoints{row}.orientation") from error


def _build_timing(
    path: Path,
    spec: ConstantTimingModel | ToppraTimingModel | CsvTimingModel | None,
    task_path: TaskPath,
    csv_times: np.ndarray | None,
) -> Timing:
    """The nominal timing the file asks for (a CSV path defaults to its own times)."""
    try:
        if isinstance(spec, ConstantTimingModel):
            return constant_timing(task_path.length, spec.sdot_hat)
        if isinstance(spec, ToppraTimingModel):
            return toppra_timing(
                task_path,
                max_speed=spec.max_speed,
                max_acceleration=spec.max_acceleration,
                max_angular_speed=spec.max_angular_speed,
                max_angular_acceleration=spec.max_angular_acceleration,
                start_speed=spec.start_speed,
                end_speed=spec.end_speed,
            )
        assert csv_times is not None  # guaranteed by _check_consistency
        return csv_timing(task_path.waypoint_s, csv_times)
    except TrajectoryError as error:
        raise _rethrow(error, path) from error


def load_trajectory(path: str | Path) -> TaskTrajectory:
    """Load and validate a trajectory YAML file (and the CSV it references).

    Raises:
        TrajectoryError: anything wrong with the file, one line naming file and field.
    """
    path = Path(path)
    data = read_bytes(path, "trajectory", error=TrajectoryError, what="trajectory file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise TrajectoryError(
            "the file is not UTF-8 text", file=path, fix="save it as UTF-8"
        ) from error
    document = _read_yaml(path, text)
    try:
        spec = TrajectoryFileModel.model_validate(document)
    except ValidationError as error:
        raise _validation_error(path, error, document) from error
    _check_consistency(path, spec)

    csv_path: Path | None = None
    csv_sha: str | None = None
    csv_times: np.ndarray | None = None
    if spec.path.waypoints is not None:
        positions, quaternions = _waypoint_arrays(path, spec.path.waypoints)
    else:
        csv_path = confine(
            str(spec.path.csv),
            base=path.parent,
            roots=project_roots(path),
            file=path,
            field="path.csv",
            error=TrajectoryError,
            what="CSV",
        )
        csv_times, positions, quaternions, csv_sha = _read_csv(csv_path, "path.csv")
    if spec.kind == "pose" and quaternions is None:
        raise TrajectoryError(
            "a pose task needs an orientation on every waypoint",
            file=path,
            field="path.csv" if csv_path else "path.waypoints",
            fix="add orientation: [qx, qy, qz, qw] (CSV: columns qx,qy,qz,qw), or use kind: "
            "position",
        )
    try:
        task_path = TaskPath(kind=spec.kind, waypoints=positions, orientations=quaternions)
    except TrajectoryError as error:
        where = f"{error.field} (from {csv_path.name})" if csv_path else error.field
        raise _rethrow(error, path, where) from error
    timing = _build_timing(path, spec.timing, task_path, csv_times)

    q0 = ik_seed = None
    if spec.q0 != "ik":
        q0 = np.array(spec.q0, dtype=float)
        q0.setflags(write=False)
    if spec.ik_seed is not None:
        ik_seed = np.array(spec.ik_seed, dtype=float)
        ik_seed.setflags(write=False)
    if csv_times is not None:
        csv_times.setflags(write=False)
    return TaskTrajectory(
        source=path,
        sha256=_sha256(data),
        task_frame=spec.task_frame,
        kind=spec.kind,
        path=task_path,
        timing=timing,
        q0=q0,
        q0_from_ik=spec.q0 == "ik",
        name=spec.name or path.stem,
        description=spec.description or "",
        ik_seed=ik_seed,
        csv_path=csv_path,
        csv_sha256=csv_sha,
        csv_times=csv_times,
    )


# --------------------------------------------------------------------------- inspection
def inspect_trajectory(path: str | Path, robot: str | Path | None = None) -> dict:
    """JSON-ready summary of a trajectory file; with ``robot``, ``q0`` checked or solved.

    Args:
        path: trajectory YAML.
        robot: catalog name or URDF path; the robot is loaded with the trajectory's task frame.

    Returns:
        A dict with the file hashes, task kind, frame, path length [m], timing and nominal
        duration [s], waypoints (``s`` [m], position [m], quaternion xyzw) and ``q0``.
    """
    trajectory = load_trajectory(path)
    task_path, timing = trajectory.path, trajectory.timing
    orientations = task_path.orientations
    waypoints = [
        {
            "s": float(s),
            "position": [float(v) for v in p],
            "orientation_xyzw": None if orientations is None else [float(v) for v in q],
            **({} if trajectory.csv_times is None else {"t": float(trajectory.csv_times[i])}),
        }
        for i, (s, p, q) in enumerate(
            zip(
                task_path.waypoint_s,
                task_path.waypoints,
                orientations if orientations is not None else [None] * len(task_path.waypoints),
                strict=True,
            )
        )
    ]
    q0: dict[str, Any] = {
        "source": "ik" if trajectory.q0_from_ik else "given",
        "value": None if trajectory.q0 is None else [float(v) for v in trajectory.q0],
    }
    if robot is not None:
        from ssmcheck.robot.model import load_robot

        model = load_robot(robot, task_frame=trajectory.task_frame, capsules=None)
        q = trajectory.start_configuration(model)
        position, rotation = trajectory.start_pose()
        e_p, e_o = pose_error(model, q, position, rotation)
        q0 |= {
            "robot": model.name,
            "joint_names": list(model.joint_names),
            "value": [float(v) for v in q],
            "position_error": e_p,
            "orientation_error": e_o if rotation is not None else None,
        }
    return {
        "file": str(trajectory.source),
        "sha256": trajectory.sha256,
        "csv": None
        if trajectory.csv_path is None
        else {"file": str(trajectory.csv_path), "sha256": trajectory.csv_sha256},
        "name": trajectory.name,
        "description": trajectory.description,
        "task_kind": trajectory.kind,
        "m": trajectory.m,
        "task_frame": trajectory.task_frame,
        "length": task_path.length,
        "timing": {
            "kind": timing.kind,
            "nominal_duration": timing.nominal_duration,
            "max_sdot_hat": timing.max_sdot_hat,
            **dict(timing.parameters),
        },
        "waypoints": waypoints,
        "q0": q0,
    }
