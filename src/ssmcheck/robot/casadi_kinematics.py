"""Symbolic forward kinematics and Jacobians in CasADi, built from the pinocchio model.

The ``pin`` wheel has no CasADi bindings, so the chain is rebuilt here from
``model.jointPlacements``, ``model.parents`` and each joint's axis:

    oMi[j] = oMi[parent(j)] * jointPlacements[j] * M_j(q_j)

with ``M_j`` a rotation about (revolute) or a translation along (prismatic) the joint axis.
The base pose is part of the model's root placements, so every result is in the cell frame.
Jacobians are built column by column from the joint axes (geometric Jacobian): for a point
``p`` moved by joint ``k`` with world axis ``z_k`` through ``o_k``, the linear column is
``z_k x (p - o_k)`` (revolute) or ``z_k`` (prismatic), the angular column ``z_k`` or 0.

Every method accepts an SX, MX or DM column vector ``q`` (n x 1) and returns expressions of
the same kind; the ready-made :class:`casadi.Function` attributes are for numeric use.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from ssmcheck.errors import RobotModelError

if TYPE_CHECKING:
    from ssmcheck.robot.model import RobotModel

_REVOLUTE_AXES = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
_PRISMATIC_AXES = {"JointModelPX": 0, "JointModelPY": 1, "JointModelPZ": 2}

Expr = Any  # a casadi SX, MX or DM expression


@dataclass(frozen=True)
class _JointSpec:
    """One joint of the chain, numerically: where it sits on its parent and how it moves."""

    parent: int
    rotation: np.ndarray  # (3, 3) rotation of jointPlacements[j]
    translation: np.ndarray  # (3,) [m] translation of jointPlacements[j]
    revolute: bool
    axis: np.ndarray  # (3,) unit axis in the joint frame
    aligned: int  # 0/1/2 for an axis along x/y/z, -1 otherwise
    index: int  # index of the joint's coordinate in q


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class CasadiKinematics:
    """CasADi forward kinematics of a :class:`~ssmcheck.robot.model.RobotModel`.

    Attributes:
        robot: the robot the expressions are built for.
        nq: number of joint coordinates ``n``.
    """

    def __init__(self, robot: RobotModel) -> None:
        """Read the chain from ``robot.model``; unsupported joint types raise RobotModelError."""
        self.robot = robot
        model = robot.model
        self.nq = int(model.nq)
        joints: list[_JointSpec | None] = [None]
        for j in range(1, model.njoints):
            joint = model.joints[j]
            kind = joint.shortname()
            if kind in _REVOLUTE_AXES or kind in _PRISMATIC_AXES:
                aligned = _REVOLUTE_AXES.get(kind, _PRISMATIC_AXES.get(kind))
                assert aligned is not None
                axis = np.eye(3)[aligned]
            elif kind in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
                aligned = -1
                axis = np.array(joint.extract().axis, dtype=float).reshape(3)
                axis = axis / np.linalg.norm(axis)
            else:
                raise RobotModelError(
                    f"joint {model.names[j]!r} has pinocchio type {kind}, which the CasADi "
                    "kinematics does not support",
                    field=f"joint[{model.names[j]}].type",
                    fix="use revolute, continuous, prismatic or fixed joints",
                )
            if joint.nq != 1 or joint.nv != 1:
                raise RobotModelError(
                    f"joint {model.names[j]!r} has {joint.nq} coordinates; only 1-DoF joints "
                    "are supported",
                    field=f"joint[{model.names[j]}].type",
                )
            placement = model.jointPlacements[j]
            joints.append(
                _JointSpec(
                    parent=int(model.parents[j]),
                    rotation=np.array(placement.rotation),
                    translation=np.array(placement.translation),
                    revolute=kind.startswith("JointModelR"),
                    axis=axis,
                    aligned=aligned,
                    index=int(joint.idx_q),
                )
            )
        self._joints = joints
        frame = model.frames[robot.task_frame_id]
        self._task_joint = int(frame.parentJoint)
        self._task_rotation = np.array(frame.placement.rotation)
        self._task_translation = np.array(frame.placement.translation)

    # ---------------------------------------------------------------------------------------
    # Symbolic building blocks
    # ---------------------------------------------------------------------------------------

    def _check_q(self, q: Expr) -> Expr:
        if isinstance(q, np.ndarray | list | tuple):
            q = ca.DM(np.asarray(q, dtype=float).reshape(-1, 1))
        if q.shape != (self.nq, 1):
            raise ValueError(f"q must be a {self.nq}x1 vector, got shape {q.shape}")
        return q

    def joint_poses(self, q: Expr) -> list[tuple[Expr, Expr]]:
        """``(R, p)`` of every joint frame in the cell frame; index 0 is the universe.

        Args:
            q: joint positions (n x 1) [rad or m].

        Returns:
            list over joint ids of (3x3 rotation, 3x1 position [m]).
        """
        q = self._check_q(q)
        poses: list[tuple[Expr, Expr]] = [(ca.DM.eye(3), ca.DM.zeros(3, 1))]
        for spec in self._joints[1:]:
            assert spec is not None
            R_parent, p_parent = poses[spec.parent]
            R_a = ca.mtimes(R_parent, ca.DM(spec.rotation))  # rotation before the joint motion
            p = p_parent + ca.mtimes(R_parent, ca.DM(spec.translation))
            qj = q[spec.index]
            if spec.revolute:
                R = self._rotate(R_a, spec, ca.cos(qj), ca.sin(qj))
            else:
                R = R_a
                p = p + ca.mtimes(R_a, ca.DM(spec.axis)) * qj
            poses.append((R, p))
        return poses

    @staticmethod
    def _rotate(R_a: Expr, spec: _JointSpec, c: Expr, s: Expr) -> Expr:
        """``R_a @ Rot(axis, q)`` with ``c = cos q``, ``s = sin q``."""
        if spec.aligned >= 0:
            i = spec.aligned
            j, k = (i + 1) % 3, (i + 2) % 3
            columns: list[Expr] = [None, None, None]
            columns[i] = R_a[:, i]
            columns[j] = c * R_a[:, j] + s * R_a[:, k]
            columns[k] = -s * R_a[:, j] + c * R_a[:, k]
            return ca.horzcat(*columns)
        K = _skew(spec.axis)  # Rodrigues: Rot = I + s K + (1 - c) K^2
        return R_a + s * ca.mtimes(R_a, ca.DM(K)) + (1 - c) * ca.mtimes(R_a, ca.DM(K @ K))

    def joint_pose(self, q: Expr, joint_id: int) -> tuple[Expr, Expr]:
        """Pose ``(R 3x3, p 3x1 [m])`` of joint ``joint_id``'s frame in the cell frame."""
        self._check_joint(joint_id)
        return self.joint_poses(q)[joint_id]

    def task_pose(self, q: Expr) -> tuple[Expr, Expr]:
        """Pose ``(R 3x3, p 3x1 [m])`` of the task frame (frame placement included)."""
        R_j, p_j = self.joint_pose(q, self._task_joint)
        R = ca.mtimes(R_j, ca.DM(self._task_rotation))
        p = p_j + ca.mtimes(R_j, ca.DM(self._task_translation))
        return R, p

    def point_position(self, q: Expr, joint_id: int, p_local: Expr) -> Expr:
        """Cell-frame position (3x1 [m]) of a point given in joint ``joint_id``'s frame [m]."""
        R, p = self.joint_pose(q, joint_id)
        return p + ca.mtimes(R, self._point(p_local))

    def _point(self, p_local: Expr) -> Expr:
        if isinstance(p_local, np.ndarray | list | tuple):
            return ca.DM(np.asarray(p_local, dtype=float).reshape(3, 1))
        if p_local.shape != (3, 1):
            raise ValueError(f"p_local must be 3x1, got shape {p_local.shape}")
        return p_local

    def _check_joint(self, joint_id: int) -> None:
        if not 0 <= joint_id < len(self._joints):
            raise ValueError(f"joint_id {joint_id} is not in 0..{len(self._joints) - 1}")

    def _jacobian(
        self, poses: list[tuple[Expr, Expr]], joint_id: int, point: Expr
    ) -> tuple[Expr, Expr]:
        """Linear (3xn) and angular (3xn) Jacobian, cell frame, of ``point`` moved by joint_id."""
        linear: list[Expr] = [ca.DM.zeros(3, 1)] * self.nq
        angular: list[Expr] = [ca.DM.zeros(3, 1)] * self.nq
        k = joint_id
        while k > 0:
            spec = self._joints[k]
            assert spec is not None
            R_k, p_k = poses[k]
            z = ca.mtimes(R_k, ca.DM(spec.axis))
            if spec.revolute:
                linear[spec.index] = ca.cross(z, point - p_k)
                angular[spec.index] = z
            else:
                linear[spec.index] = z
            k = spec.parent
        return ca.horzcat(*linear), ca.horzcat(*angular)

    def point_jacobian(self, q: Expr, joint_id: int, p_local: Expr) -> Expr:
        """Linear Jacobian (3xn) of a point fixed to joint ``joint_id``'s link, cell frame.

        Args:
            q: joint positions (n x 1) [rad or m].
            joint_id: pinocchio joint index that moves the point (0: fixed, Jacobian 0).
            p_local: the point in that joint's frame (3x1) [m]; may be symbolic.

        Returns:
            ``J`` with ``pdot = J qdot`` [m/s].
        """
        self._check_joint(joint_id)
        poses = self.joint_poses(q)
        R, p = poses[joint_id]
        point = p + ca.mtimes(R, self._point(p_local))
        return self._jacobian(poses, joint_id, point)[0]

    def task_jacobian(self, q: Expr) -> Expr:
        """Task-frame Jacobian (6xn), cell frame: linear [m/s] on top, angular [rad/s] below.

        This is pinocchio's frame Jacobian in ``LOCAL_WORLD_ALIGNED``.
        """
        poses = self.joint_poses(q)
        R_j, p_j = poses[self._task_joint]
        point = p_j + ca.mtimes(R_j, ca.DM(self._task_translation))
        linear, angular = self._jacobian(poses, self._task_joint, point)
        return ca.vertcat(linear, angular)

    # ---------------------------------------------------------------------------------------
    # Ready-made numeric functions
    # ---------------------------------------------------------------------------------------

    @cached_property
    def fk_task(self) -> ca.Function:
        """``fk_task(q) -> (R 3x3, p 3x1 [m])``: task-frame pose in the cell frame."""
        q = ca.SX.sym("q", self.nq)
        R, p = self.task_pose(q)
        return ca.Function("fk_task", [q], [R, p], ["q"], ["R", "p"])

    @cached_property
    def jac_task(self) -> ca.Function:
        """``jac_task(q) -> J (6xn)``: task Jacobian, linear on top, cell frame."""
        q = ca.SX.sym("q", self.nq)
        return ca.Function("jac_task", [q], [self.task_jacobian(q)], ["q"], ["J"])

    @cached_property
    def capsule_points(self) -> ca.Function:
        """``capsule_points(q) -> (P0 3xC, P1 3xC [m])``: all robot capsule endpoints, cell frame.

        Column ``c`` belongs to ``robot.capsules[c]``.
        """
        q = ca.SX.sym("q", self.nq)
        poses = self.joint_poses(q)
        P0, P1 = [], []
        for capsule in self.robot.capsules:
            R, p = poses[capsule.joint_id]
            P0.append(p + ca.mtimes(R, ca.DM(capsule.p0)))
            P1.append(p + ca.mtimes(R, ca.DM(capsule.p1)))
        empty = ca.SX.zeros(3, 0)
        return ca.Function(
            "capsule_points",
            [q],
            [ca.horzcat(*P0) if P0 else empty, ca.horzcat(*P1) if P1 else empty],
            ["q"],
            ["P0", "P1"],
        )
