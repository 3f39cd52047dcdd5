"""The run file: one Parquet row per control sample plus JSON metadata (schema v1).

Row ``k`` holds the state at ``t_k`` (``s``, ``q.<joint>``, end-effector pose, path error) and
the command held over ``[t_k, t_k + dt)`` (``alpha``, ``u.<joint>``), the solver status and
solve time of that command, and per robot capsule ``<c>`` the closest human capsule as the
*controller* saw it: ``cap.<c>.human``, ``cap.<c>.d`` [m], ``cap.<c>.v_h`` [m/s],
``cap.<c>.v_max`` [m/s], ``cap.<c>.v_rh`` [m/s]. These logged SSM values are for plots only;
the verifier recomputes everything from the inputs. The last row is the final state with a
zero command.

Required columns: ``t`` [s], ``s`` [m], ``alpha`` [-], ``q.<joint>`` [rad], ``u.<joint>``
[rad/s] (joint names exactly as in the URDF), ``solver_status`` (str), ``solve_time`` [s].

The Parquet schema metadata key ``ssmcheck`` holds JSON (see :class:`RunMetadata`): tool
version, controller, every parameter and, for each input file, its path and SHA-256.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import BaseModel, ConfigDict, ValidationError

from ssmcheck.errors import RunFileError

SCHEMA_VERSION = 1
METADATA_KEY = b"ssmcheck"
SOLVER_OK = "ok"


class InputFile(BaseModel):
    """An input file as used by the run: path (absolute) and SHA-256 of its bytes."""

    model_config = ConfigDict(extra="forbid")
    path: str
    sha256: str


class RunMetadata(BaseModel):
    """Everything ``verify`` needs to reload the inputs and check the run."""

    model_config = ConfigDict(extra="forbid")
    schema_version: int = SCHEMA_VERSION
    tool_version: str
    controller: str  # "mpc" | "scaling" | "nominal"
    status: str  # "complete" | "incomplete"
    dt: float  # control period [s]
    robot: str  # catalog name or URDF path as given
    task_frame: str
    joint_names: list[str]
    base_pose: list[list[float]]  # T_cell_base 4x4 [m]
    joint_limits: dict[str, list[float]]  # joint -> [q_min, q_max, qdot_max] as used
    limit_overrides: dict[str, dict[str, float]] = {}  # joint -> {lower, upper, velocity}
    capsules_file: InputFile | None = None  # explicit capsule YAML, if one was given
    capsules: list[dict[str, Any]]  # {label, link, joint_id, p0, p1, radius}; joint frame [m]
    urdf: InputFile
    trajectory: InputFile
    trajectory_csv: InputFile | None = None
    human: InputFile
    human_options: dict[str, Any] = {}  # skeleton / transform used to load the human file
    cell: dict[str, Any]  # CellSettings.model_dump()
    controller_settings: dict[str, Any] = {}
    tolerances: dict[str, float]  # tol_p [m], tol_o [rad], tol_v [m/s], tol_q consistency
    nominal_duration: float  # [s]
    scenario: str = ""


@dataclass(frozen=True)
class Run:
    """A run loaded from disk: the samples and the metadata."""

    table: pd.DataFrame
    metadata: RunMetadata
    source: Path | None = None

    def joint_matrix(self, prefix: str) -> Any:
        """``(K, n)`` array of the ``<prefix>.<joint>`` columns in joint order."""
        return self.table[[f"{prefix}.{j}" for j in self.metadata.joint_names]].to_numpy(float)


def required_columns(joint_names: list[str]) -> list[str]:
    """Columns every run file must have, in order."""
    return (
        ["t", "s", "alpha"]
        + [f"q.{j}" for j in joint_names]
        + [f"u.{j}" for j in joint_names]
        + ["solver_status", "solve_time"]
    )


def write_run(path: Path, table: pd.DataFrame, metadata: RunMetadata) -> None:
    """Write a run to Parquet (atomically: a temporary file then a rename)."""
    missing = [c for c in required_columns(metadata.joint_names) if c not in table.columns]
    if missing:
        raise ValueError(f"run table lacks required columns {missing}")
    arrow = pa.Table.from_pandas(table, preserve_index=False)
    meta = dict(arrow.schema.metadata or {})
    meta[METADATA_KEY] = metadata.model_dump_json().encode()
    arrow = arrow.replace_schema_metadata(meta)
    from ssmcheck.io.atomic import write_atomic

    write_atomic(path, lambda f: pq.write_table(arrow, f), field="--output", mkdir=True)


def read_run(path: Path) -> Run:
    """Read and validate a run file; every problem is a one-line RunFileError."""
    from ssmcheck.io.excerpt import excerpt
    from ssmcheck.io.limits import env_name, limit, read_bytes

    path = Path(path)
    if not path.exists():
        raise RunFileError("run file not found", file=path, fix="check the path")
    data = read_bytes(path, "run", error=RunFileError, what="run file")
    try:
        parquet = pq.ParquetFile(pa.BufferReader(data))
        unpacked = sum(
            parquet.metadata.row_group(i).total_byte_size
            for i in range(parquet.metadata.num_row_groups)
        )
        if unpacked > limit("run"):  # a compression bomb
            raise RunFileError(
                f"run file unpacks to {unpacked} bytes, above the limit",
                file=path,
                fix=f"raise {env_name('run')} if the run is genuine",
            )
        arrow = parquet.read()
    except (pa.ArrowException, OSError) as error:
        raise RunFileError(
            f"not a readable Parquet file ({type(error).__name__})",
            file=path,
            fix="re-create it with `ssmcheck simulate`",
        ) from error
    raw = (arrow.schema.metadata or {}).get(METADATA_KEY)
    if raw is None:
        raise RunFileError(
            "no 'ssmcheck' metadata in the Parquet schema",
            file=path,
            field="metadata",
            fix="only run files written by `ssmcheck simulate` can be verified",
        )
    try:
        data = json.loads(raw)
    except json.JSONDecodeError as error:
        raise RunFileError(
            "metadata is not valid JSON",
            file=path,
            field="metadata",
            fix="re-create it with `ssmcheck simulate`",
        ) from error
    if not isinstance(data, dict) or data.get("schema_version") != SCHEMA_VERSION:
        version = data.get("schema_version") if isinstance(data, dict) else None
        raise RunFileError(
            f"unsupported run schema version {excerpt(version)}",
            file=path,
            field="metadata.schema_version",
            fix=f"this ssmcheck reads version {SCHEMA_VERSION}",
        )
    try:
        metadata = RunMetadata.model_validate(data)
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise RunFileError(first["msg"], file=path, field=f"metadata.{where}") from error
    table = arrow.to_pandas()
    missing = [c for c in required_columns(metadata.joint_names) if c not in table.columns]
    if missing:
        raise RunFileError(
            f"missing column(s) {', '.join(missing)}",
            file=path,
            field="columns",
            fix="the file is not a complete ssmcheck run",
        )
    return Run(table=table, metadata=metadata, source=path)
