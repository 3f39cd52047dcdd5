"""Robot–human pair geometry for the controllers: distances, normals, eq. (6) bounds.

Shared by the NMPC and the baseline. Uses :mod:`ssmcheck.geometry` for capsule distances;
the verifier has its own implementation on purpose.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ssmcheck.geometry.capsule_distance import pairwise_capsule_distance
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
) -> PairGeometry:
    """Pair geometry for robot capsules ``(..., R, 3)`` and human capsules ``(..., S, 3)``.

    ``human_margin`` [m] is added to every human radius (controller-side robustness to
    prediction error); the human point velocity at the closest point is interpolated between
    the segment's endpoint velocities (rigid-segment assumption).
    """
    result = pairwise_capsule_distance(
        robot_p0, robot_p1, robot_radius, human_p0, human_p1, human_radius + human_margin
    )
    sb = result.sb[..., None]
    v_point = (1.0 - sb) * human_v0[..., None, :, :] + sb * human_v1[..., None, :, :]
    v_h = human_approach_speed(result.normal, v_point, params)
    v_max = max_approach_speed(result.distance, v_h, params)
    return PairGeometry(
        d=np.asarray(result.distance),
        normal=np.asarray(result.normal),
        sigma=np.asarray(result.sa),
        v_h=np.asarray(v_h),
        v_max=np.asarray(v_max),
    )
