"""Robot–human pair geometry for the controllers: distances, normals, eq. (6) bounds.

Shared by the NMPC and the baseline. Capsule distances by the algorithm of
:mod:`ssmcheck.geometry` (through its lean copy :mod:`ssmcheck.control.capsule_pairs`, equal
bit for bit); the verifier has its own implementation on purpose.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ssmcheck.control.capsule_pairs import pairwise_distances
from ssmcheck.iso15066.ssm import SsmParameters, human_approach_speed, max_approach_speed


@dataclass(frozen=True)
class PairGeometry:
    """All robot capsule x human capsule pairs at one or more instants (leading axes ...)."""

    d: np.ndarray  # (..., R, S) separation [m]
    normal: np.ndarray  # (..., R, S, 3) unit vector robot -> human
    sigma: np.ndarray  # (..., R, S) closest point on the robot segment, p0 + sigma (p1 - p0)
    v_h: np.ndarray  # (..., R, S) human speed towards the robot [m/s]
    v_max: np.ndarray  # (..., R, S) eq. (6) [m/s]


def pair_geometry(
    robot_p0: np.ndarray,
    robot_p1: np.ndarray,
    robot_radius: np.ndarray,
    human_p0: np.ndarray,
    human_p1: np.ndarray,
    human_radius: np.ndarray,
    human_v0: np.ndarray,
    human_v1: np.ndarray,
    params: SsmParameters,
    human_margin: float = 0.0,
    distances: Callable[..., tuple] = pairwise_distances,
    v_h_floor: np.ndarray | None = None,
) -> PairGeometry:
    """Pair geometry for robot capsules ``(..., R, 3)`` and human capsules ``(..., S, 3)``.

    ``human_margin`` [m] is added to every human radius (controller-side robustness to
    prediction error); the human point velocity at the closest point is interpolated between
    the segment's endpoint velocities (rigid-segment assumption). ``distances`` computes
    ``(distance, normal, sa, sb)`` (:func:`~ssmcheck.control.capsule_pairs.pairwise_distances`
    or its compiled twin). ``v_h_floor`` ``(..., S)`` [m/s] is a lower bound on the human
    approach speed per human capsule: :attr:`HumanCapsules.growth`, i.e. ``v_h_max`` for a
    segment held over a tracking gap, whose real speed is unknown (as in the verifier).
    """
    distance, normal, sa, sb = distances(
        np.asarray(robot_p0, dtype=float),
        np.asarray(robot_p1, dtype=float),
        np.asarray(robot_radius, dtype=float),
        np.asarray(human_p0, dtype=float),
        np.asarray(human_p1, dtype=float),
        np.asarray(human_radius, dtype=float) + human_margin,
    )
    sb = sb[..., None]
    v_point = (1.0 - sb) * human_v0[..., None, :, :] + sb * human_v1[..., None, :, :]
    v_h = human_approach_speed(normal, v_point, params)
    if v_h_floor is not None:
        v_h = np.maximum(v_h, np.asarray(v_h_floor, dtype=float)[..., None, :])
    v_max = max_approach_speed(distance, v_h, params)
    return PairGeometry(
        d=np.asarray(distance),
        normal=np.asarray(normal),
        sigma=np.asarray(sa),
        v_h=np.asarray(v_h),
        v_max=np.asarray(v_max),
    )
