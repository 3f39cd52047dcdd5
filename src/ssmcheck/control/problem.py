"""What every controller is given: robot, path, timing, SSM parameters, control period."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial.transform import Rotation

from ssmcheck.control.period_bound import HumanAssumptions
from ssmcheck.control.scalar_timing import ScalarTiming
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
    human: HumanAssumptions = HumanAssumptions(v_h_max=2.0)  # the cell's (gaps.v_h_max, a_h_max)

    @property
    def task_dim(self) -> int:
        """m = 3 (position task) or 6 (pose task)."""
        return 3 if self.path.kind == "position" else 6

    @property
    def s_max(self) -> float:
        """Path length [m]."""
        return float(self.path.length)

    @cached_property
    def _scalar_timing(self) -> ScalarTiming:
        """The timing on Python floats (bitwise the formulas of :class:`Timing`)."""
        return ScalarTiming(self.timing)

    @cached_property
    def _end(self) -> tuple[float, float, float, np.ndarray]:
        """``(s_max [m], sdot_hat(s_max) [m/s], T(s_max) [s], x'_des(s_max))``, computed once."""
        s_max = self.s_max
        return (
            s_max,
            self.sdot_hat(s_max),
            float(self.timing.time_at(s_max)),
            np.asarray(self.path.tangent(s_max)),
        )

    def sdot_hat(self, s: float) -> float:
        """Nominal path speed at ``s`` [m/s]."""
        return float(np.asarray(self.timing.sdot_hat(np.clip(s, 0.0, self.s_max))))

    def next_s(self, s: float, alpha: float) -> float:
        """Path coordinate after one period [m]: exact solution of ``sdot = alpha sdot_hat(s)``
        (:meth:`Timing.advance`), as the run file and the verifier expect."""
        return float(self.timing.advance(s, alpha, self.dt))

    def next_s_fast(self, s: float, alpha: float) -> float:
        """:meth:`next_s` evaluated on Python floats (same value, bit for bit)."""
        return self._scalar_timing.advance(float(s), float(alpha), self.dt)

    def predict_s(self, s: float, alpha: float) -> float:
        """Like :meth:`next_s` but continuing past ``s_max`` at the end speed (prediction only,
        so that the horizon's cost does not slow the robot down before the end).

        Evaluated with :class:`ScalarTiming` (the formulas of :class:`Timing` on floats)."""
        s, alpha = float(s), float(alpha)
        s_max, sdot_end, t_end, _ = self._end
        if s >= s_max:
            return s + self.dt * alpha * sdot_end
        timing = self._scalar_timing
        scaled_time = self.dt * alpha  # nominal time covered in one period [s]
        remaining = t_end - timing.time_at(s)
        if scaled_time <= remaining:
            return timing.advance(s, alpha, self.dt)
        return s_max + (scaled_time - remaining) * sdot_end

    def predict_s_jacobian(self, s: float, alpha: float, h: float = 1e-7) -> tuple[float, float]:
        """``(d s_next / d s, d s_next / d alpha)`` of :meth:`predict_s` (finite differences;
        exact for constant timing)."""
        if self.timing.kind == "constant":
            s_max = self._end[0]
            arc = s if s < s_max else s_max
            return 1.0, self.dt * self._scalar_timing.sdot_hat(arc if arc > 0.0 else 0.0)
        a_lo = max(0.0, alpha - h)
        a_hi = a_lo + h
        d_alpha = (self.predict_s(s, a_hi) - self.predict_s(s, a_lo)) / h
        s_lo = max(0.0, s - h)
        d_s = (self.predict_s(s_lo + h, alpha) - self.predict_s(s_lo, alpha)) / h
        return d_s, d_alpha

    def task_error(self, position: np.ndarray, rotation: np.ndarray, s: float) -> np.ndarray:
        """``x_des(s) - x`` [m] (and the rotation vector of ``R_des R^T`` [rad] for m = 6).

        Past ``s_max`` (predicted stages only) the path continues along its end tangent, so
        that the NMPC's linearisation there is consistent.
        """
        e_p = np.asarray(self.path.position(s)) - position
        if s > self.s_max:
            e_p = e_p + np.asarray(self.path.tangent(self.s_max)) * (s - self.s_max)
        if self.task_dim == 3:
            return e_p
        R_des = np.asarray(self.path.orientation(s))
        e_o = Rotation.from_matrix(R_des @ rotation.T).as_rotvec()
        return np.concatenate([e_p, e_o])

    def task_errors(self, position: np.ndarray, rotation: np.ndarray, s: np.ndarray) -> np.ndarray:
        """:meth:`task_error` at K stages in one call: ``(K, 3)`` positions [m], ``(K, 3, 3)``
        rotations, ``(K,)`` path coordinates [m] -> ``(K, m)``."""
        s = np.asarray(s, dtype=float)
        s_max, _, _, t_end = self._end
        e_p = self.path.position(s) - position
        beyond = s > s_max
        if np.any(beyond):
            e_p = np.where(beyond[:, None], e_p + t_end * (s - s_max)[:, None], e_p)
        if self.task_dim == 3:
            return e_p
        R_des = self.path.orientation(s)
        e_o = Rotation.from_matrix(R_des @ np.swapaxes(rotation, -1, -2)).as_rotvec()
        return np.concatenate([e_p, e_o], axis=-1)

    def task_tangent(self, s: float) -> np.ndarray:
        """``x'_des(s)``: unit position tangent (and dω/ds [rad/m] for m = 6)."""
        t = np.asarray(self.path.tangent(s))
        if self.task_dim == 3:
            return t
        return np.concatenate([t, np.asarray(self.path.angular_tangent(s))])

    def task_tangents(self, s: np.ndarray) -> np.ndarray:
        """:meth:`task_tangent` at K path coordinates ``(K,)`` [m] in one call -> ``(K, m)``."""
        s = np.asarray(s, dtype=float)
        t = self.path.tangent(s)
        if self.task_dim == 3:
            return t
        return np.concatenate([t, self.path.angular_tangent(s)], axis=-1)

    def task_tangent_slope(self, s: float) -> np.ndarray:
        """``x''_des(s)`` (position curvature vector; zero rotational part)."""
        c = np.asarray(self.path.curvature_vector(s))
        if self.task_dim == 3:
            return c
        return np.concatenate([c, np.zeros(3)])
