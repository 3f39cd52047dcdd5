"""ISO/TS 15066 collaborative operation: speed and separation monitoring, eq. (6)."""

from ssmcheck.iso15066.ssm import (
    HumanSpeedMode,
    SsmParameters,
    human_approach_speed,
    is_compliant,
    max_approach_speed,
    required_separation,
    robot_approach_speed,
)

__all__ = [
    "HumanSpeedMode",
    "SsmParameters",
    "human_approach_speed",
    "is_compliant",
    "max_approach_speed",
    "required_separation",
    "robot_approach_speed",
]
