"""Inverse kinematics for the start configuration ``q0`` (pinocchio, damped least squares).

``solve_ik`` drives the task frame to a target position (position task) or pose (pose task)
from a seed, with joint limits enforced at every step: a joint that reaches a limit is clamped
there and dropped from the next least-squares step while the step would push it further out.
If the seed does not converge, deterministic restarts (fixed random seed) are tried. An
unreachable target raises :class:`TrajectoryError` with the best residual found.

Errors: the position error ``p_des - p`` [m] and the orientation error
``log3(R_des R^T)`` [rad] in the cell frame; the step is
``dq = J^T (J J^T + lambda^2 I)^{-1} e`` with the cell-aligned frame Jacobian and
``lambda = 1e-4 + 0.05 |e|`` (heavier damping far from the target).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from ssmcheck.errors import TrajectoryError

if TYPE_CHECKING:
    from ssmcheck.robot.model import RobotModel

TOL_POSITION = 1e-10  # [m] convergence threshold of the position error
TOL_ORIENTATION = 1e-9  # [rad] convergence threshold of the orientation error
MAX_STEP = 0.2  # [rad] largest joint step per iteration
ITERATIONS = 300  # per attempt
ATTEMPTS = 30  # seed plus restarts


@dataclass(frozen=True)
class IKResult:
    """A configuration and how well it reaches the target.

    Attributes:
        q: joint configuration [rad], within the joint limits.
        position_error: ``|p_des - p(q)|`` [m].
        orientation_error: angle of ``R_des^T R(q)`` [rad] (0 for a position-only target).
        iterations: iterations used over all attempts.
        attempts: seeds tried (1 = the given seed converged).
    """

    q: np.ndarray
    position_error: float
    orientation_error: float
    iterations: int
    attempts: int


def pose_error(
    robot: RobotModel, q: npt.ArrayLike, position: npt.ArrayLike, rotation: npt.ArrayLike | None
) -> tuple[float, float]:
    """``(position error [m], orientation error [rad])`` of the task frame at ``q``.

    The orientation error is 0 when ``rotation`` is None.
    """
    pose = robot.task_pose(np.asarray(q, dtype=float))
    e_p = float(np.linalg.norm(np.asarray(position, dtype=float) - pose.translation))
    if rotation is None:
        return e_p, 0.0
    e_o = float(np.linalg.norm(pin.log3(np.asarray(rotation, dtype=float).T @ pose.rotation)))
    return e_p, e_o


def _limits(robot: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    lo = np.asarray(robot.q_min, dtype=float)
    hi = np.asarray(robot.q_max, dtype=float)
    return lo, hi


def _restart_seeds(robot: RobotModel, count: int) -> np.ndarray:
    lo, hi = _limits(robot)
    lo_s = np.where(np.isfinite(lo), lo, -np.pi)
    hi_s = np.where(np.isfinite(hi), hi, np.pi)
    rng = np.random.default_rng(0)
    return lo_s + (hi_s - lo_s) * rng.random((count, robot.nq))


def _attempt(
    robot: RobotModel,
    data: pin.Data,
    seed: np.ndarray,
    position: np.ndarray,
    rotation: np.ndarray | None,
) -> tuple[np.ndarray, float, float, int]:
    model = robot.model
    frame = robot.task_frame_id
    lo, hi = _limits(robot)
    rows = slice(0, 3) if rotation is None else slice(0, 6)
    q = np.clip(seed, lo, hi)
    e_p = e_o = np.inf
    for iteration in range(1, ITERATIONS + 1):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, frame)
        pose = data.oMf[frame]
        error = np.zeros(6)
        error[:3] = position - pose.translation
        if rotation is not None:
            error[3:] = pin.log3(rotation @ pose.rotation.T)
        e_p = float(np.linalg.norm(error[:3]))
        e_o = float(np.linalg.norm(error[3:]))
        if e_p <= TOL_POSITION and e_o <= TOL_ORIENTATION:
            return q, e_p, e_o, iteration
        jacobian = pin.computeFrameJacobian(
            model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )[rows]
        e = error[rows]
        damping = 1e-4 + 0.05 * float(np.linalg.norm(e))
        free = np.ones(robot.nq, dtype=bool)
        for _ in range(robot.nq):
            J = jacobian[:, free]
            step = np.zeros(robot.nq)
            step[free] = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(len(e)), e)
            largest = float(np.max(np.abs(step)))
            if largest > MAX_STEP:
                step *= MAX_STEP / largest
            # Joints at a limit that the step pushes outwards leave the least-squares step.
            outward = free & (((q <= lo) & (step < 0)) | ((q >= hi) & (step > 0)))
            if not np.any(outward):
                break
            free &= ~outward
            if not np.any(free):
                break
        q = np.clip(q + step, lo, hi)
    return q, e_p, e_o, ITERATIONS


def solve_ik(
    robot: RobotModel,
    position: npt.ArrayLike,
    rotation: npt.ArrayLike | None = None,
    *,
    seed: npt.ArrayLike | None = None,
    source: str | Path | None = None,
    field: str = "q0",
) -> IKResult:
    """Configuration within the joint limits that puts the task frame at the target.

    Args:
        robot: the robot model (its ``task_frame`` is the frame driven to the target).
        position: target position [m], cell frame.
        rotation: target rotation matrix (cell frame), or None for a position-only target.
        seed: starting configuration [rad]; default the middle of the joint ranges.
        source: file named in errors.
        field: field named in errors.

    Returns:
        The first configuration found with errors below 1e-10 m and 1e-9 rad.

    Raises:
        TrajectoryError: no attempt reaches the target (unreachable or outside the limits).
    """
    position = np.asarray(position, dtype=float)
    rotation = None if rotation is None else np.asarray(rotation, dtype=float)
    lo, hi = _limits(robot)
    if seed is None:
        start = np.where(np.isfinite(lo) & np.isfinite(hi), 0.5 * (lo + hi), 0.0)
    else:
        start = np.asarray(seed, dtype=float)
        if start.shape != (robot.nq,):
            raise TrajectoryError(
                f"IK seed has {start.size} values but robot {robot.name!r} has {robot.nq} joints",
                file=source,
                field="ik_seed",
                fix=f"give one value per joint: {', '.join(robot.joint_names)}",
            )
    seeds = np.vstack([start, _restart_seeds(robot, ATTEMPTS - 1)])
    data = robot.model.createData()
    best: tuple[np.ndarray, float, float] | None = None
    total = 0
    for attempt, candidate in enumerate(seeds, start=1):
        q, e_p, e_o, used = _attempt(robot, data, candidate, position, rotation)
        total += used
        if e_p <= TOL_POSITION and e_o <= TOL_ORIENTATION:
            q = np.array(q)
            q.setflags(write=False)
            return IKResult(q, e_p, e_o, total, attempt)
        if best is None or e_p + e_o < best[1] + best[2]:
            best = (q, e_p, e_o)
    assert best is not None
    target = "pose" if rotation is not None else "position"
    raise TrajectoryError(
        f"IK cannot reach the first {target} {np.round(position, 4).tolist()} m with frame "
        f"{robot.task_frame!r} of robot {robot.name!r} within its joint limits (best of "
        f"{ATTEMPTS} attempts: position error {best[1]:.3g} m, orientation error "
        f"{best[2]:.3g} rad)",
        file=source,
        field=field,
        fix="move the first waypoint into the workspace, change its orientation, or give q0",
    )
