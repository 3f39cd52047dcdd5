"""Forward kinematics of a run with pinocchio: joint frames, their velocities and the EE pose.

The verifier's own kinematics path (docs/design.md#verification): plain pinocchio on the model
reloaded from the URDF, never the CasADi model of the controller. For every sample ``k`` we run
``pin.forwardKinematics(model, data, q_k, u_k)`` and read, for each joint that carries a
capsule, its placement in the cell frame and its spatial velocity in the
``LOCAL_WORLD_ALIGNED`` frame (linear velocity of the joint origin and angular velocity, both
in cell coordinates). A point ``c`` fixed to that joint's link then moves at
``v_joint + omega x (c - o_joint)`` under the command ``u_k``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["RunKinematics", "capsule_segments", "point_velocity", "run_kinematics"]


@dataclass(frozen=True)
class RunKinematics:
    """Kinematics at every sample of a run (``K`` samples, ``J`` joints of interest).

    Attributes:
        joint_ids: pinocchio joint indices, in the order of the ``J`` axis.
        origin: joint frame origins in the cell frame [m], (K, J, 3).
        rotation: joint frame orientations in the cell frame [-], (K, J, 3, 3).
        linear: velocity of each joint origin under ``u_k`` [m/s], (K, J, 3).
        angular: angular velocity of each joint frame under ``u_k`` [rad/s], (K, J, 3).
        ee_position: task-frame position in the cell frame [m], (K, 3).
        ee_rotation: task-frame orientation in the cell frame [-], (K, 3, 3).
    """

    joint_ids: tuple[int, ...]
    origin: np.ndarray
    rotation: np.ndarray
    linear: np.ndarray
    angular: np.ndarray
    ee_position: np.ndarray
    ee_rotation: np.ndarray


SPOT_TOL = 1e-9  # [m], [m/s], [-]: batched kinematics vs pinocchio at the spot checks
SPOT_CHECKS = 3  # samples re-evaluated with pinocchio itself (first, middle, last)


def run_kinematics(
    model: pin.Model, task_frame_id: int, q: np.ndarray, u: np.ndarray, joint_ids: tuple[int, ...]
) -> RunKinematics:
    """Evaluate the kinematics at every sample.

    Batched (:class:`~ssmcheck.verify.fk.BatchFk`) when the model has only revolute joints,
    with :data:`SPOT_CHECKS` samples recomputed by ``pin.forwardKinematics`` and compared
    (a disagreement beyond :data:`SPOT_TOL` is an internal error, ``RuntimeError``);
    otherwise one ``pin.forwardKinematics`` per sample.

    Args:
        model: pinocchio model (base pose already applied: placements are in the cell frame).
        task_frame_id: frame index of the end effector.
        q: joint positions [rad], (K, n).
        u: joint velocity commands [rad/s], (K, n).
        joint_ids: joints whose frames and velocities are wanted.

    Returns:
        The kinematics; rows with non-finite ``q`` or ``u`` are NaN.
    """
    from ssmcheck.verify.fk import BatchFk, supports

    if not supports(model):
        return _pinocchio_kinematics(model, task_frame_id, q, u, joint_ids)
    K = q.shape[0]
    finite = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(u), axis=1)
    rows = np.flatnonzero(finite)
    frame = model.frames[task_frame_id]
    parent = int(frame.parentJoint)
    wanted = tuple(joint_ids) + (parent,)
    fk = BatchFk.from_model(model)
    o, R, v, w = fk.evaluate(q[rows], u[rows], wanted)
    J = len(joint_ids)
    out = {
        "origin": np.full((K, J, 3), np.nan),
        "rotation": np.full((K, J, 3, 3), np.nan),
        "linear": np.full((K, J, 3), np.nan),
        "angular": np.full((K, J, 3), np.nan),
    }
    for key, value in zip(out, (o, R, v, w), strict=True):
        out[key][rows] = value[:, :J]
    ee_position = np.full((K, 3), np.nan)
    ee_rotation = np.full((K, 3, 3), np.nan)
    M = frame.placement
    ee_position[rows] = o[:, J] + R[:, J] @ np.asarray(M.translation)
    ee_rotation[rows] = R[:, J] @ np.asarray(M.rotation)
    kin = RunKinematics(tuple(joint_ids), ee_position=ee_position, ee_rotation=ee_rotation, **out)
    if rows.size:
        spots = np.unique(rows[[0, rows.size // 2, -1]])[:SPOT_CHECKS]
        ref = _pinocchio_kinematics(model, task_frame_id, q[spots], u[spots], joint_ids)
        for name in ("origin", "rotation", "linear", "angular", "ee_position", "ee_rotation"):
            error = np.max(np.abs(getattr(kin, name)[spots] - getattr(ref, name)), initial=0.0)
            if not error <= SPOT_TOL:
                raise RuntimeError(
                    f"internal cross-check: batched kinematics disagree with pinocchio on "
                    f"{name} by {error:.3g} (tolerance {SPOT_TOL:g})"
                )
    return kin


def _pinocchio_kinematics(
    model: pin.Model, task_frame_id: int, q: np.ndarray, u: np.ndarray, joint_ids: tuple[int, ...]
) -> RunKinematics:
    """One ``pin.forwardKinematics`` per sample (the reference path)."""
    K = q.shape[0]
    J = len(joint_ids)
    origin = np.full((K, J, 3), np.nan)
    rotation = np.full((K, J, 3, 3), np.nan)
    linear = np.full((K, J, 3), np.nan)
    angular = np.full((K, J, 3), np.nan)
    ee_position = np.full((K, 3), np.nan)
    ee_rotation = np.full((K, 3, 3), np.nan)
    data = model.createData()
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    finite = np.all(np.isfinite(q), axis=1) & np.all(np.isfinite(u), axis=1)
    for k in np.flatnonzero(finite):
        pin.forwardKinematics(model, data, q[k], u[k])
        for i, j in enumerate(joint_ids):
            placement = data.oMi[j]
            origin[k, i] = placement.translation
            rotation[k, i] = placement.rotation
            motion = pin.getVelocity(model, data, j, frame)
            linear[k, i] = motion.linear
            angular[k, i] = motion.angular
        ee = pin.updateFramePlacement(model, data, task_frame_id)
        ee_position[k] = ee.translation
        ee_rotation[k] = ee.rotation
    return RunKinematics(
        joint_ids=tuple(joint_ids),
        origin=origin,
        rotation=rotation,
        linear=linear,
        angular=angular,
        ee_position=ee_position,
        ee_rotation=ee_rotation,
    )


def capsule_segments(
    kin: RunKinematics, joint_index: np.ndarray, p0: np.ndarray, p1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """End points of the robot capsules in the cell frame at every sample.

    Args:
        kin: run kinematics.
        joint_index: for each of the ``R`` capsules, its index into ``kin.joint_ids``, (R,).
        p0, p1: capsule end points in their joint frame [m], (R, 3).

    Returns:
        ``(P0, P1)`` [m], each (K, R, 3).
    """
    o = kin.origin[:, joint_index]  # (K, R, 3)
    rot = kin.rotation[:, joint_index]  # (K, R, 3, 3)
    P0 = o + np.einsum("krij,rj->kri", rot, p0)
    P1 = o + np.einsum("krij,rj->kri", rot, p1)
    return P0, P1


def point_velocity(kin: RunKinematics, joint_index: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Velocity of points fixed to the capsules' links [m/s].

    Args:
        kin: run kinematics for samples ``k``.
        joint_index: capsule -> index into ``kin.joint_ids``, (R,).
        points: points in the cell frame [m], (K, R, ..., 3); axis 1 follows ``joint_index``.

    Returns:
        ``v_joint + omega x (point - o_joint)`` [m/s], shape of ``points``.
    """
    extra = points.ndim - 3
    index = (slice(None), joint_index) + (None,) * extra
    o = kin.origin[index]
    v = kin.linear[index]
    w = kin.angular[index]
    return v + np.cross(w, points - o)
