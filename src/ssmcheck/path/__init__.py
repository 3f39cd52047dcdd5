"""Task trajectories: files, the path ``x_des(s)``, nominal timing and the start configuration."""

from ssmcheck.path.ik import IKResult, pose_error, solve_ik
from ssmcheck.path.task_path import TaskPath
from ssmcheck.path.timing import Timing, constant_timing, csv_timing, toppra_timing
from ssmcheck.path.trajectory_file import TaskTrajectory, inspect_trajectory, load_trajectory

__all__ = [
    "IKResult",
    "TaskPath",
    "TaskTrajectory",
    "Timing",
    "constant_timing",
    "csv_timing",
    "inspect_trajectory",
    "load_trajectory",
    "pose_error",
    "solve_ik",
    "toppra_timing",
]
