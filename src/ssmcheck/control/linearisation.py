"""CasADi functions that linearise the NMPC constraints around a guess (one call per step).

For every stage of the horizon at once (``Function.map``): task-frame position and rotation,
task Jacobian ``J_T(q)`` (m x n), optionally ``d(J_T(q) u)/dq`` (m x n), the cell-frame
endpoints of every robot capsule and the linear Jacobians of those endpoints as points fixed
to their links. The velocity of any point of a capsule axis is affine in the point (rigid
body), so endpoint Jacobians are enough for the SSM rows: ``J_c = (1 - sigma) J_p0 + sigma
J_p1``.

All values of one stage come out as one column of a single output matrix (one conversion to
numpy per call), and the expression graph is built with common-subexpression elimination
(the capsule points repeat the forward kinematics of their links): the same operations on
the same inputs, evaluated once. ``compiled=True`` generates C for the mapped function and
builds it with gcc (:mod:`ssmcheck.control.codegen`, cached on disk); without gcc it falls
back to CasADi's virtual machine with a warning.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ssmcheck.control.codegen import compile_function
from ssmcheck.robot.casadi_kinematics import CasadiKinematics
from ssmcheck.robot.model import RobotModel


@dataclass(frozen=True)
class Linearisation:
    """Numeric values at the N stages of the guess (stage axis first)."""

    position: np.ndarray  # (N, 3) task-frame position [m]
    rotation: np.ndarray  # (N, 3, 3) task-frame rotation
    J_task: np.ndarray  # (N, m, n) task Jacobian (linear rows, then angular for m = 6)
    dJu_dq: np.ndarray | None  # (N, m, n) d(J_task(q) u)/dq, or None when not requested
    capsule_p0: np.ndarray  # (N, R, 3) capsule axis start [m]
    capsule_p1: np.ndarray  # (N, R, 3) capsule axis end [m]
    J_p0: np.ndarray  # (N, R, 3, n) linear Jacobian of the axis start
    J_p1: np.ndarray  # (N, R, 3, n) linear Jacobian of the axis end


class Lineariser:
    """Builds the symbolic model once; ``evaluate(Q, U)`` linearises all stages in one call.

    Args:
        robot: the robot model.
        task_dim: m = 3 (position task) or 6 (pose task).
        stages: number of stages evaluated per call.
        with_dJu_dq: also compute ``d(J_T(q) u)/dq`` (no controller needs it today).
        compiled: evaluate generated, gcc-compiled C instead of CasADi's virtual machine.
    """

    def __init__(
        self,
        robot: RobotModel,
        task_dim: int,
        stages: int,
        *,
        with_dJu_dq: bool = False,
        compiled: bool = False,
    ) -> None:
        self.n = robot.nq
        self.m = task_dim
        self.R = len(robot.capsules)
        self.stages = stages
        self.with_dJu_dq = with_dJu_dq
        n, m, R = self.n, self.m, self.R
        kin = CasadiKinematics(robot)
        q = ca.SX.sym("q", n)
        u = ca.SX.sym("u", n)
        rotation, position = kin.task_pose(q)
        J = kin.task_jacobian(q)[:m, :]
        points0: list[ca.SX] = []
        points1: list[ca.SX] = []
        jac0: list[ca.SX] = []
        jac1: list[ca.SX] = []
        for capsule in robot.capsules:
            for local, points, jacobians in (
                (capsule.p0, points0, jac0),
                (capsule.p1, points1, jac1),
            ):
                p = kin.point_position(q, capsule.joint_id, ca.DM(np.asarray(local, float)))
                points.append(p)
                jacobians.append(ca.vec(ca.jacobian(p, q)))
        # One column per stage: [position 3 | vec(R) 9 | vec(J) m n | P0 3R | P1 3R |
        # vec(J_p0) 3nR | vec(J_p1) 3nR | vec(dJu_dq) m n] (vec: column-major).
        blocks = [position, ca.vec(rotation), ca.vec(J), *points0, *points1, *jac0, *jac1]
        sizes = [3, 9, m * n, 3 * R, 3 * R, 3 * n * R, 3 * n * R]
        inputs = [q]
        if with_dJu_dq:
            blocks.append(ca.vec(ca.jacobian(ca.mtimes(J, u), q)))
            sizes.append(m * n)
            inputs.append(u)
        self._offsets = np.concatenate([[0], np.cumsum(sizes)])
        flat = ca.densify(ca.vertcat(*blocks))  # the buffer below writes nonzeros only
        single = ca.Function("ssmcheck_linearise", inputs, [flat], {"cse": True})
        self.vm_function = single.map(stages)
        self.compiled = False
        mapped = self.vm_function
        if compiled:
            # One stage is compiled and mapped over the stages by CasADi: one library per robot
            # and task, whatever the horizon (a compile takes ~2 s).
            built = compile_function(single)
            if built is not None:
                mapped = built.map(stages)
                self.compiled = True
        # Evaluation through a FunctionBuffer bound to numpy arrays: no DM conversion. A
        # (rows, cols) CasADi matrix is column-major, i.e. a C-ordered (cols, rows) array.
        self._function = mapped
        self._q_in = np.zeros((stages, n))
        self._u_in = np.zeros((stages, n))
        self._out = np.zeros((stages, int(self._offsets[-1])))
        self._buffer, self._trigger = mapped.buffer()
        self._buffer.set_arg(0, memoryview(self._q_in))  # type: ignore[call-arg, arg-type]
        if with_dJu_dq:
            self._buffer.set_arg(1, memoryview(self._u_in))  # type: ignore[call-arg, arg-type]
        self._buffer.set_res(0, memoryview(self._out))  # type: ignore[call-arg, arg-type]

    def evaluate(self, Q: np.ndarray, U: np.ndarray | None = None) -> Linearisation:
        """Linearise at guesses ``Q`` (N, n) [rad] (and ``U`` (N, n) [rad/s] for dJu_dq)."""
        N, n, m, R = self.stages, self.n, self.m, self.R
        self._q_in[...] = Q
        if self.with_dJu_dq:
            if U is None:
                raise ValueError("this Lineariser computes dJu_dq: pass U")
            self._u_in[...] = U
        self._trigger()
        flat = self._out.copy()  # (N, F); the returned arrays outlive the next call
        o = self._offsets
        return Linearisation(
            position=flat[:, o[0] : o[1]],
            rotation=flat[:, o[1] : o[2]].reshape(N, 3, 3).transpose(0, 2, 1),
            J_task=flat[:, o[2] : o[3]].reshape(N, n, m).transpose(0, 2, 1),
            dJu_dq=(
                flat[:, o[7] : o[8]].reshape(N, n, m).transpose(0, 2, 1)
                if self.with_dJu_dq
                else None
            ),
            capsule_p0=flat[:, o[3] : o[4]].reshape(N, R, 3),
            capsule_p1=flat[:, o[4] : o[5]].reshape(N, R, 3),
            J_p0=flat[:, o[5] : o[6]].reshape(N, R, n, 3).transpose(0, 1, 3, 2),
            J_p1=flat[:, o[6] : o[7]].reshape(N, R, n, 3).transpose(0, 1, 3, 2),
        )
