"""What every controller is given: robot, path, timing, SSM parameters, control period."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ssmcheck.iso15066.ssm import SsmParameters
from ssmcheck.path import TaskPath, Timing
from ssmcheck.robot.model import RobotModel


@dataclass(frozen=True, eq=False)
class ControlProblem:
    """The task and the cell as the controller knows them."""

    robot: RobotModel
    path: TaskPath
    timing: Timing
    ssm: SsmParameters
    dt: float  # control period [s]

    @property
    def task_dim(self) -> int:
        """m = 3 (position task) or 6 (pose task)."""
        return 3 if self.path.kind == "position" else 6

    @property
    def s_max(self) -> float:
        """Path length [m]."""
        return float(self.path.length)

    def sdot_hat(self, s: float) -> float:
        """Nominal path speed at ``s`` [m/s]."""
        return float(np.asarray(self.timing.sdot_hat(np.clip(s, 0.0, self.s_max))))

    def sdot_hat_slope(self, s: float, h: float = 1e-6) -> float:
        """d sdot_hat / ds [1/s] by central differences (zero for constant timing)."""
        if self.timing.kind == "constant":
            return 0.0
        lo, hi = max(0.0, s - h), min(self.s_max, s + h)
        return (self.sdot_hat(hi) - self.sdot_hat(lo)) / (hi - lo) if hi > lo else 0.0

    def next_s(self, s: float, alpha: float) -> float:
        """Euler update of the path coordinate, as the run-file consistency check expects."""
        return min(self.s_max, s + self.dt * alpha * self.sdot_hat(s))

    def task_error(self, position: np.ndarray, rotation: np.ndarray, s: float) -> np.ndarray:
        """``x_des(s) - x`` [m] (and the rotation vector of ``R_des R^T`` [rad] for m = 6)."""
        e_p = np.asarray(self.path.position(s)) - position
        if self.task_dim == 3:
            return e_p
        R_des = np.asarray(self.path.orientation(s))
        e_o = Rotation.from_matrix(R_des @ rotation.T).as_rotvec()
        return np.concatenate([e_p, e_o])

    def task_tangent(self, s: float) -> np.ndarray:
        """``x'_des(s)``: unit position tangent (and dω/ds [rad/m] for m = 6)."""
        t = np.asarray(self.path.tangent(s))
        if self.task_dim == 3:
            return t
        return np.concatenate([t, np.asarray(self.path.angular_tangent(s))])

    def task_tangent_slope(self, s: float) -> np.ndarray:
        """``x''_des(s)`` (position curvature vector; zero rotational part)."""
        c = np.asarray(self.path.curvature_vector(s))
        if self.task_dim == 3:
            return c
        return np.concatenate([c, np.zeros(3)])
