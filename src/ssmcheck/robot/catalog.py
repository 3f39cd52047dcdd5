"""Named robots available offline from the ``example-robot-data`` wheel.

The wheel (cmeel build) ships only data files under ``<site-packages>/cmeel.prefix/share``; its
URDFs refer to meshes as ``package://example-robot-data/robots/...``, so that ``share`` folder is
the package directory that resolves them.
"""

from __future__ import annotations

import sysconfig
from dataclasses import dataclass
from pathlib import Path

from ssmcheck.errors import RobotModelError
from ssmcheck.io.excerpt import excerpt


@dataclass(frozen=True)
class NamedRobot:
    """A robot known by name: its URDF inside example-robot-data and a default task frame."""

    name: str
    urdf: str  # path relative to ``share/example-robot-data``
    task_frame: str
    description: str


NAMED_ROBOTS: dict[str, NamedRobot] = {
    r.name: r
    for r in (
        NamedRobot(
            "panda",
            "robots/panda_description/urdf/panda.urdf",
            "panda_hand_tcp",
            "Franka Emika Panda, 7 DoF (fingers locked)",
        ),
        NamedRobot(
            "ur5", "robots/ur_description/urdf/ur5_robot.urdf", "tool0", "Universal Robots UR5"
        ),
        NamedRobot(
            "ur10", "robots/ur_description/urdf/ur10_robot.urdf", "tool0", "Universal Robots UR10"
        ),
        NamedRobot(
            "ur3", "robots/ur_description/urdf/ur3_robot.urdf", "tool0", "Universal Robots UR3"
        ),
        NamedRobot(
            "kinova",
            "robots/kinova_description/robots/kinova.urdf",
            "j2s6s200_end_effector",
            "Kinova Jaco2 j2s6s200, 6 DoF (fingers locked)",
        ),
        NamedRobot("xarm7", "robots/xarm_description/urdf/xarm7.urdf", "link7", "UFactory xArm 7"),
    )
}


def share_directory() -> Path:
    """The folder that holds ``example-robot-data`` (the ``package://`` root)."""
    candidates = [
        Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share",
        Path(sysconfig.get_paths()["platlib"]) / "cmeel.prefix" / "share",
    ]
    for candidate in candidates:
        if (candidate / "example-robot-data").is_dir():
            return candidate
    raise RobotModelError(
        "example-robot-data is not installed",
        field="robot",
        fix="pip install example-robot-data, or pass a URDF path",
    )


def named_robot_urdf(name: str) -> tuple[NamedRobot, Path]:
    """Resolve a robot name to its entry and URDF path; unknown names list the valid ones."""
    entry = NAMED_ROBOTS.get(name.lower())
    if entry is None:
        raise RobotModelError(
            f"unknown robot name {excerpt(name)}",
            field="robot",
            fix=f"use one of {', '.join(sorted(NAMED_ROBOTS))} or a path to a .urdf file",
        )
    return entry, share_directory() / "example-robot-data" / entry.urdf
