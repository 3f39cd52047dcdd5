"""The speed-and-separation check, eq. (6), for every robot capsule x human capsule pair.

At each sample ``k`` and for each pair (robot capsule ``i``, human capsule ``j``):

* closest points ``c_r``, ``c_h`` of the two segments (:mod:`.segments`), separation
  ``d = max(0, |c_h - c_r| - r_i - r_j)`` and normal ``n = (c_h - c_r) / |c_h - c_r|``;
* ``v_rh = n . v(c_r)``, the velocity of ``c_r`` as a point fixed to its link under ``u_k``;
* ``v_h`` from the velocity ``(1 - sigma) v0 + sigma v1`` of the human's closest point
  (``sigma`` its segment parameter), by :func:`~ssmcheck.iso15066.ssm.human_approach_speed`;
* ``v_max`` by eq. (6), and a violation where ``v_rh > v_max + tol_v``.

Where the two segments touch (``|c_h - c_r| < 1e-12`` m) the normal is undefined; the check
then takes the worst direction for both speeds, ``v_rh = |v(c_r)|`` and ``v_h = |c_h'|``
(``d = 0`` there, so ``v_max = 0`` whenever ``C + Z_d + Z_r > 0``).

Every violation found by (6) is confirmed with the forward form: the robot approaching at
``v_rh - tol_v > 0`` needs ``required_separation(v_rh - tol_v, v_h) > d``. Both forms must
agree except within 1e-9 m/s of the bound; the check counts a pair as violated when either
form says so and reports any disagreement (it would indicate a numerical defect).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ssmcheck.iso15066.ssm import (
    SsmParameters,
    human_approach_speed,
    max_approach_speed,
    required_separation,
)
from ssmcheck.verify.kinematics import RunKinematics, capsule_segments, point_velocity
from ssmcheck.verify.segments import segment_closest_points

__all__ = ["RobotCapsules", "SsmEvaluation", "evaluate_ssm"]

TOUCH_EPS = 1e-12  # [m] centre distance below which the normal is undefined
FORMS_AGREE = 1e-9  # [m/s] margin within which (6) and its forward form may disagree
CHUNK = 512  # samples per vectorised block (bounds memory to a few tens of MB)


@dataclass(frozen=True)
class RobotCapsules:
    """Robot capsules as arrays (``R`` capsules).

    Attributes:
        labels: capsule labels.
        joint_index: index of each capsule's joint into ``RunKinematics.joint_ids``, (R,).
        p0, p1: segment end points in the joint frame [m], (R, 3).
        radius: radii [m], (R,).
    """

    labels: tuple[str, ...]
    joint_index: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    radius: np.ndarray


@dataclass(frozen=True)
class SsmEvaluation:
    """Outcome of the SSM check over a run (``K`` samples, ``R`` robot, ``S`` human capsules).

    Per-sample arrays are NaN where the sample was not checked.

    Attributes:
        checked: (K,) True where the human was known and the row finite.
        distance: (K, R) separation to the nearest human capsule [m].
        margin: (K, R) smallest ``v_max + tol_v - v_rh`` over the human capsules [m/s].
        v_max: (K, R) ``v_max`` of that worst-margin pair [m/s].
        v_rh: (K, R) ``v_rh`` of that pair [m/s].
        worst_human: (K, R) index of the human capsule of that pair (-1 if unchecked).
        violations: (V, 3) int rows ``(k, i, j)`` of every violated pair, time-ordered.
        violation_values: (V, 4) ``(v_rh, v_max, d, v_h)`` of those pairs.
        forms_disagree: number of pairs where (6) and the forward form disagreed.
        closest_sample: sample index of the smallest separation (-1 if none checked).
        robot_segments: (K, R, 2, 3) robot capsule segments in the cell frame [m].
    """

    checked: np.ndarray
    distance: np.ndarray
    margin: np.ndarray
    v_max: np.ndarray
    v_rh: np.ndarray
    worst_human: np.ndarray
    violations: np.ndarray
    violation_values: np.ndarray
    forms_disagree: int
    closest_sample: int
    robot_segments: np.ndarray


def _unit(x: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    return np.where(norm > 0.0, x / np.where(norm > 0.0, norm, 1.0), 0.0)


def evaluate_ssm(
    kin: RunKinematics,
    robot: RobotCapsules,
    human_p0: np.ndarray,
    human_p1: np.ndarray,
    human_radius: np.ndarray,
    human_v0: np.ndarray,
    human_v1: np.ndarray,
    checked: np.ndarray,
    params: SsmParameters,
) -> SsmEvaluation:
    """Check eq. (6) for every pair at every checked sample.

    Args:
        kin: run kinematics (K samples).
        robot: robot capsules.
        human_p0, human_p1: human segment end points [m], (K, S, 3).
        human_radius: human capsule radii (grown in bridged gaps) [m], (K, S).
        human_v0, human_v1: end point velocities [m/s], (K, S, 3).
        checked: (K,) samples to check (human known, row finite).
        params: eq. (6) constants and ``tol_v``.

    Returns:
        The evaluation.
    """
    K = kin.origin.shape[0]
    R = len(robot.labels)
    P0, P1 = capsule_segments(kin, robot.joint_index, robot.p0, robot.p1)
    shape = (K, R)
    distance = np.full(shape, np.nan)
    margin = np.full(shape, np.nan)
    v_max_w = np.full(shape, np.nan)
    v_rh_w = np.full(shape, np.nan)
    worst_h = np.full(shape, -1, dtype=int)
    found: list[np.ndarray] = []
    values: list[np.ndarray] = []
    disagree = 0
    rows = np.flatnonzero(checked)
    S = human_p0.shape[1]
    if S > 0:
        for start in range(0, rows.size, CHUNK):
            ks = rows[start : start + CHUNK]
            c = segment_closest_points(
                P0[ks][:, :, None], P1[ks][:, :, None], human_p0[ks][:, None], human_p1[ks][:, None]
            )  # (k, R, S)
            d = np.maximum(
                0.0, c.distance - robot.radius[None, :, None] - human_radius[ks][:, None, :]
            )
            chunk_kin = RunKinematics(
                joint_ids=kin.joint_ids,
                origin=kin.origin[ks],
                rotation=kin.rotation[ks],
                linear=kin.linear[ks],
                angular=kin.angular[ks],
                ee_position=kin.ee_position[ks],
                ee_rotation=kin.ee_rotation[ks],
            )
            v_r = point_velocity(chunk_kin, robot.joint_index, c.ca)  # (k, R, S, 3)
            sigma = c.t[..., None]
            v_hp = (1.0 - sigma) * human_v0[ks][:, None] + sigma * human_v1[ks][:, None]
            touching = (c.distance < TOUCH_EPS)[..., None]
            n = _unit(c.cb - c.ca)
            n_r = np.where(touching, _unit(v_r), n)  # worst direction for the robot
            n_h = np.where(touching, -_unit(v_hp), n)  # worst direction for the human
            v_rh = np.einsum("...i,...i->...", n_r, v_r)
            v_h = human_approach_speed(n_h, v_hp, params)
            v_max = max_approach_speed(d, v_h, params)
            m = v_max + params.tol_v - v_rh
            inverse = ~(m >= 0.0)  # NaN counts as violated
            excess = v_rh - params.tol_v
            forward = (excess > 0.0) & (required_separation(excess, v_h, params) > d)
            disagree += int(np.count_nonzero((inverse != forward) & ~(np.abs(m) <= FORMS_AGREE)))
            violated = inverse | forward
            m_sort = np.where(np.isnan(m), -np.inf, m)
            j = np.argmin(m_sort, axis=2)  # (k, R) worst pair per robot capsule
            take = j[..., None]
            distance[ks] = np.min(d, axis=2)
            margin[ks] = np.take_along_axis(m, take, axis=2)[..., 0]
            v_max_w[ks] = np.take_along_axis(v_max, take, axis=2)[..., 0]
            v_rh_w[ks] = np.take_along_axis(v_rh, take, axis=2)[..., 0]
            worst_h[ks] = j
            kk, ii, jj = np.nonzero(violated)
            if kk.size:
                found.append(np.column_stack([ks[kk], ii, jj]))
                values.append(
                    np.column_stack(
                        [v_rh[kk, ii, jj], v_max[kk, ii, jj], d[kk, ii, jj], v_h[kk, ii, jj]]
                    )
                )
    violations = np.concatenate(found) if found else np.zeros((0, 3), dtype=int)
    violation_values = np.concatenate(values) if values else np.zeros((0, 4))
    per_sample = (
        np.where(np.isnan(distance), np.inf, distance).min(axis=1) if R else np.full(K, np.inf)
    )
    closest = int(np.argmin(per_sample)) if np.isfinite(per_sample).any() else -1
    return SsmEvaluation(
        checked=checked,
        distance=distance,
        margin=margin,
        v_max=v_max_w,
        v_rh=v_rh_w,
        worst_human=worst_h,
        violations=violations,
        violation_values=violation_values,
        forms_disagree=disagree,
        closest_sample=closest,
        robot_segments=np.stack([P0, P1], axis=2),
    )
