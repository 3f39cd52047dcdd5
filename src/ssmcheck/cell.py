"""Cell parameters: ISO/TS 15066 SSM constants, sensing, control period, placements.

Read from a YAML file (``--cell FILE`` or the project file's ``cell:`` section), validated by
pydantic with unknown keys rejected. Every length is in metres, every time in seconds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from scipy.spatial.transform import Rotation

from ssmcheck.errors import ProjectError
from ssmcheck.yaml_file import read_yaml


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SsmSettings(_Strict):
    """Eq. (6) constants (docs/design.md#ssm)."""

    a_max: float = Field(3.0, gt=0, description="maximum robot deceleration [m/s^2]")
    T_r: float = Field(0.15, ge=0, description="reaction time [s]")
    C: float = Field(0.05, ge=0, description="intrusion distance [m]")
    Z_d: float = Field(0.05, ge=0, description="human position uncertainty [m]")
    Z_r: float = Field(0.02, ge=0, description="robot position uncertainty [m]")
    v_h_mode: Literal["measured", "constant"] = "measured"
    v_h_constant: float = Field(1.6, ge=0, description="assumed human speed [m/s] (ISO 13855)")
    tol_v: float = Field(1e-3, ge=0, description="comparison tolerance on v_rh [m/s]")

    def parameters(self):
        """The :class:`ssmcheck.iso15066.ssm.SsmParameters` value."""
        from ssmcheck.iso15066.ssm import SsmParameters

        return SsmParameters(**self.model_dump())


class GapSettings(_Strict):
    """How human-tracking gaps are treated (docs/design.md#verification)."""

    v_h_max: float = Field(2.0, gt=0, description="human speed assumed in a gap [m/s]")
    max_bridge: float = Field(0.1, ge=0, description="longest gap bridged conservatively [s]")
    a_h_max: float | None = Field(
        None,
        gt=0,
        description="bound on the rate of change of the human velocity [m/s^2]; None: the "
        "controllers credit no measured velocity (v_h = v_h_max), docs/robust-planner.md",
    )

    def policy(self):
        """The :class:`ssmcheck.human.GapPolicy` value."""
        from ssmcheck.human import GapPolicy

        return GapPolicy(v_h_max=self.v_h_max, max_bridge=self.max_bridge)

    def assumptions(self):
        """The :class:`ssmcheck.control.period_bound.HumanAssumptions` of the controllers."""
        from ssmcheck.control.period_bound import HumanAssumptions

        return HumanAssumptions(v_h_max=self.v_h_max, a_h_max=self.a_h_max)


class Placement(_Strict):
    """A rigid transform: translation [m] and rotation (roll-pitch-yaw [rad] or quaternion)."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] | None = None
    quat_wxyz: tuple[float, float, float, float] | None = None

    @model_validator(mode="after")
    def _one_rotation(self) -> Placement:
        if self.rpy is not None and self.quat_wxyz is not None:
            raise ValueError("give either rpy or quat_wxyz, not both")
        if self.quat_wxyz is not None and abs(np.linalg.norm(self.quat_wxyz) - 1.0) > 1e-6:
            raise ValueError("quat_wxyz must have unit norm (tolerance 1e-6)")
        return self

    def matrix(self) -> np.ndarray:
        """4x4 homogeneous matrix [m]."""
        T = np.eye(4)
        if self.quat_wxyz is not None:
            w, x, y, z = self.quat_wxyz
            T[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
        elif self.rpy is not None:
            T[:3, :3] = Rotation.from_euler("xyz", self.rpy).as_matrix()
        T[:3, 3] = self.xyz
        return T


class CellSettings(_Strict):
    """Everything about the cell that is not the robot, the path or the human motion."""

    ssm: SsmSettings = SsmSettings()
    sensor_latency: float = Field(0.02, ge=0, description="human tracking latency [s]")
    control_period: float = Field(0.01, gt=0, description="controller period dt [s]")
    timeout_factor: float = Field(4.0, ge=1, description="timeout = factor x nominal [-]")
    gaps: GapSettings = GapSettings()
    robot_base: Placement = Placement()

    def check_reaction_time(self) -> str | None:
        """Warning text when T_r does not cover sensor latency plus one control period."""
        needed = self.sensor_latency + self.control_period
        if self.ssm.T_r + 1e-12 < needed:
            return (
                f"T_r = {self.ssm.T_r} s does not cover sensor latency + one control period "
                f"= {needed} s (docs/design.md#ssm)"
            )
        return None


def load_cell(path: Path | None) -> CellSettings:
    """Read a cell file; ``None`` gives the defaults. Errors name the file and the field."""
    if path is None:
        return CellSettings()
    return parse_cell(read_yaml(path), path)


def parse_cell(data: object, source: Path | str) -> CellSettings:
    """Validate a mapping (e.g. a section of the project file) as cell settings."""
    try:
        cell = CellSettings.model_validate(data or {})
    except ValidationError as error:
        problem, field = describe_validation_error(error)
        raise ProjectError(
            problem, file=source, field=field, fix="see the fields of ssmcheck.cell.CellSettings"
        ) from error
    # T_r too short for latency + period is a failed check of the verifier (reaction_time),
    # not a warning here; a tolerance above its ceiling is refused (exit 2).
    from ssmcheck.requirement import check_tolerances

    check_tolerances({"tol_v": cell.ssm.tol_v}, source, "ssm.")
    return cell


def describe_validation_error(error: ValidationError) -> tuple[str, str | None]:
    """``(problem, field)`` of the first pydantic error, for a one-line message."""
    first = error.errors()[0]
    field = ".".join(str(p) for p in first["loc"]) or None
    problem = "unknown key" if first["type"] == "extra_forbidden" else first["msg"]
    count = len(error.errors())
    if count > 1:
        problem += f" (and {count - 1} more problem{'s' if count > 2 else ''})"
    return problem, field
