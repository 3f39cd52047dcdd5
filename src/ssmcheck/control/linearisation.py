"""CasADi functions that linearise the NMPC constraints around a guess (one call per step).

For every stage of the horizon at once (``Function.map``): task-frame position and rotation,
task Jacobian ``J_T(q)`` (m x n), ``d(J_T(q) u)/dq`` (m x n), the cell-frame endpoints of
every robot capsule and the linear Jacobians of those endpoints as points fixed to their
links. The velocity of any point of a capsule axis is affine in the point (rigid body), so
endpoint Jacobians are enough for the SSM rows: ``J_c = (1 - sigma) J_p0 + sigma J_p1``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ssmcheck.robot.casadi_kinematics import CasadiKinematics
from ssmcheck.robot.model import RobotModel


@dataclass(frozen=True)
class Linearisation:
    """Numeric values at the N stages of the guess (stage axis first)."""

    position: np.ndarray  # (N, 3) task-frame position [m]
    rotation: np.ndarray  # (N, 3, 3) task-frame rotation
    J_task: np.ndarray  # (N, m, n) task Jacobian (linear rows, then angular for m = 6)
    dJu_dq: np.ndarray  # (N, m, n) derivative of J_task(q) u with respect to q
    capsule_p0: np.ndarray  # (N, R, 3) capsule axis start [m]
    capsule_p1: np.ndarray  # (N, R, 3) capsule axis end [m]
    J_p0: np.ndarray  # (N, R, 3, n) linear Jacobian of the axis start
    J_p1: np.ndarray  # (N, R, 3, n) linear Jacobian of the axis end


class Lineariser:
    """Builds the symbolic model once; ``evaluate(Q, U)`` linearises all stages in one call."""

    def __init__(self, robot: RobotModel, task_dim: int, stages: int) -> None:
        self.n = robot.nq
        self.m = task_dim
        self.R = len(robot.capsules)
        self.stages = stages
        kin = CasadiKinematics(robot)
        q = ca.SX.sym("q", self.n)
        u = ca.SX.sym("u", self.n)
        rotation, position = kin.task_pose(q)
        J_full = kin.task_jacobian(q)
        J = J_full[: self.m, :]
        dJu_dq = ca.jacobian(ca.mtimes(J, u), q)
        points0, points1, jac0, jac1 = [], [], [], []
        for capsule in robot.capsules:
            for local, points, jacobians in (
                (capsule.p0, points0, jac0),
                (capsule.p1, points1, jac1),
            ):
                p = kin.point_position(q, capsule.joint_id, ca.DM(np.asarray(local, float)))
                points.append(p)
                jacobians.append(ca.jacobian(p, q))
        empty = ca.SX.zeros(3, 0)
        P0 = ca.horzcat(*points0) if points0 else empty
        P1 = ca.horzcat(*points1) if points1 else empty
        JP0 = ca.vertcat(*jac0) if jac0 else ca.SX.zeros(0, self.n)
        JP1 = ca.vertcat(*jac1) if jac1 else ca.SX.zeros(0, self.n)
        single = ca.Function(
            "linearise",
            [q, u],
            [position, ca.reshape(rotation, 9, 1), J, dJu_dq, P0, P1, JP0, JP1],
        )
        self._mapped = single.map(stages)

    def evaluate(self, Q: np.ndarray, U: np.ndarray) -> Linearisation:
        """Linearise at guesses ``Q`` (N, n) [rad] and ``U`` (N, n) [rad/s]."""
        N, n, m, R = self.stages, self.n, self.m, self.R
        out = self._mapped(Q.T, U.T)
        pos, rot, J, dJ, P0, P1, JP0, JP1 = (o.full() for o in out)
        return Linearisation(
            position=pos.T,
            rotation=rot.T.reshape(N, 3, 3).transpose(0, 2, 1),
            J_task=J.reshape(m, N, n).transpose(1, 0, 2),
            dJu_dq=dJ.reshape(m, N, n).transpose(1, 0, 2),
            capsule_p0=P0.reshape(3, N, R).transpose(1, 2, 0),
            capsule_p1=P1.reshape(3, N, R).transpose(1, 2, 0),
            J_p0=JP0.reshape(R, 3, N, n).transpose(2, 0, 1, 3),
            J_p1=JP1.reshape(R, 3, N, n).transpose(2, 0, 1, 3),
        )
