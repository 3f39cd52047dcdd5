"""Capsule geometry used by the simulator and the controllers (the verifier has its own)."""

from ssmcheck.geometry.capsule_distance import (
    NORMAL_EPS,
    CapsuleDistance,
    capsule_distance,
    closest_points_segments,
    pairwise_capsule_distance,
)

__all__ = [
    "NORMAL_EPS",
    "CapsuleDistance",
    "capsule_distance",
    "closest_points_segments",
    "pairwise_capsule_distance",
]
