"""Robot model: URDF loading, named robots, joint limits, link capsules, CasADi kinematics.

``CasadiKinematics`` is imported lazily, so that code which only needs pinocchio (the
verifier) does not import CasADi through this package.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ssmcheck.robot.capsules import (
    Capsule,
    capsule_endpoints_world,
    capsule_in_link_frame,
    default_cache_dir,
    fit_capsules,
    read_capsule_file,
    resolve_capsules,
)
from ssmcheck.robot.catalog import NAMED_ROBOTS, NamedRobot, named_robot_urdf
from ssmcheck.robot.model import JointLimit, RobotModel, load_robot

if TYPE_CHECKING:
    from ssmcheck.robot.casadi_kinematics import CasadiKinematics

__all__ = [
    "NAMED_ROBOTS",
    "Capsule",
    "CasadiKinematics",
    "JointLimit",
    "NamedRobot",
    "RobotModel",
    "capsule_endpoints_world",
    "capsule_in_link_frame",
    "default_cache_dir",
    "fit_capsules",
    "load_robot",
    "named_robot_urdf",
    "read_capsule_file",
    "resolve_capsules",
]


def __getattr__(name: str) -> Any:
    """Import ``CasadiKinematics`` on first use."""
    if name == "CasadiKinematics":
        from ssmcheck.robot.casadi_kinematics import CasadiKinematics

        return CasadiKinematics
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
