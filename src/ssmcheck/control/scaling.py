"""The baseline of Pupa et al. 2021 ([12], docs/design.md#baseline) and the nominal controller.

Both follow the path with the minimum-norm joint velocity
``qdot_nom = J_T^+(q) (x'_des(s) sdot_hat + K_p e)`` — no use of redundancy — and scale it
by one factor: ``u = alpha qdot_nom``. The baseline takes the largest ``alpha`` in [0, 1] with
``alpha n_rh J_c qdot_nom <= v_max`` for every robot x human capsule pair (the human
predicted to ``t`` at constant velocity, as the NMPC's stage 0) and within the joint limits;
the nominal controller ignores the human (it gives the nominal execution time).
"""

from __future__ import annotations

import time

import numpy as np

from ssmcheck.control.base import STATUS_HUMAN_UNKNOWN, STATUS_OK, Command, PairLog
from ssmcheck.control.linearisation import Lineariser
from ssmcheck.control.nmpc import human_segment_names
from ssmcheck.control.period_bound import ChainGeometry, PeriodBound
from ssmcheck.control.problem import ControlProblem
from ssmcheck.human import HumanCapsules


class ScalingController:
    """Trajectory scaling: ``u = alpha J^+ (x' sdot_hat + K_p e)`` (``respect_human=False``
    gives the nominal controller)."""

    def __init__(
        self, problem: ControlProblem, *, K_p: float = 20.0, respect_human: bool = True
    ) -> None:
        self.problem = problem
        self.K_p = K_p  # [1/s]
        self.respect_human = respect_human
        self.name = "scaling" if respect_human else "nominal"
        self.lineariser = Lineariser(problem.robot, problem.task_dim, 1)
        self.robot_radius = np.array([c.radius for c in problem.robot.capsules], dtype=float)
        self.segment_names: tuple[str, ...] = ()  # human segment names, for the log only
        self.chain = ChainGeometry(problem.robot)

    def nominal_velocity(self, q: np.ndarray, s: float):
        """``qdot_nom`` [rad/s] and the linearisation at ``q``."""
        p = self.problem
        lin = self.lineariser.evaluate(q[None, :], np.zeros((1, p.robot.nq)))
        e = p.task_error(lin.position[0], lin.rotation[0], s)
        target = p.task_tangent(s) * p.sdot_hat(s) + self.K_p * e
        return np.linalg.pinv(lin.J_task[0], rcond=1e-10) @ target, lin

    def command(self, t: float, q: np.ndarray, s: float, human: HumanCapsules) -> Command:
        """Largest admissible scaling of the nominal joint velocity."""
        start = time.perf_counter()
        p = self.problem
        n = p.robot.nq
        if self.respect_human and not bool(np.all(human.known)):
            return Command.safe_stop(n, STATUS_HUMAN_UNKNOWN, time.perf_counter() - start)
        q = np.asarray(q, float)
        qdot, lin = self.nominal_velocity(q, s)
        alpha = min(1.0, _limit_scale(qdot, p.robot.qdot_max))
        alpha = min(alpha, _position_scale(q, qdot, p.dt, p.robot.q_min, p.robot.q_max))
        sdot = p.sdot_hat(s)
        if sdot > 0:
            alpha = min(alpha, max(0.0, (p.s_max - s) / (p.dt * sdot)))
        pairs: tuple[PairLog, ...] = ()
        S_h = human.radius.shape[-1] if human.radius.ndim == 2 else 0
        if S_h and len(self.robot_radius):
            bound = PeriodBound.build(
                t,
                p.dt,
                lin.capsule_p0[0],
                lin.capsule_p1[0],
                self.robot_radius,
                lin.J_p0[0],
                lin.J_p1[0],
                self.chain,
                q,
                human,
                p.human,
                p.ssm,
            )
            if self.respect_human and alpha > 0:
                alpha *= bound.largest_scale(alpha * qdot)
            names = human_segment_names(human, self.segment_names)
            pairs = bound.pair_logs(alpha * qdot, names)
        alpha = float(np.clip(alpha, 0.0, 1.0))
        u = alpha * qdot if alpha > 0 else np.zeros(n)
        return Command(u, alpha, STATUS_OK, time.perf_counter() - start, pairs)


def _limit_scale(qdot: np.ndarray, qdot_max: np.ndarray) -> float:
    """Largest factor keeping ``|factor qdot| <= qdot_max``."""
    speed = np.abs(qdot)
    moving = speed > 0
    return float(np.min(qdot_max[moving] / speed[moving])) if np.any(moving) else 1.0


def _position_scale(q, qdot, dt, q_min, q_max) -> float:
    """Largest factor keeping ``q + dt factor qdot`` within the joint limits."""
    factor = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(qdot > 0, (q_max - q) / (dt * qdot), np.inf)
        down = np.where(qdot < 0, (q_min - q) / (dt * qdot), np.inf)
    factor = min(factor, float(np.min(up)), float(np.min(down)))
    return max(0.0, factor)
