"""Generate the scripted human traces of the paper's experiments (Sec. IV-B) for the bundled
reel insertion (``trajectories/reel_insertion_panda.yaml``: the Panda TCP moves from
(0.40, 0, 0.40) m to (0.70, 0, 0.40) m in 6 s; the elbow stays near (0.0..0.1, 0, 0.65) m).

Run ``python human_traces/make_scripted.py`` to regenerate; the CSVs are committed. Each
person is an arm (upper arm, forearm, hand capsules) moving piecewise linearly between
keyframes, sampled at 100 Hz. Positions in the cell frame [m], times [s].
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ssmcheck.human import HumanTrace, write_canonical_csv

RATE = 100.0  # [Hz]
HERE = Path(__file__).parent
ARM_RADII = {"upper_arm": 0.06, "forearm": 0.05, "hand": 0.05}  # [m]


def arm_trace(keyframes: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]], end: float):
    """Arm capsules from keyframes ``(t, shoulder, elbow, hand)``, linear in between."""
    # The recording starts 1 s before the task so the first measurements (delayed by the
    # sensor latency) exist at t = 0.
    t = np.round(np.arange(-1.0, end + 1e-9, 1.0 / RATE), 10)
    key_t = np.array([k[0] for k in keyframes])
    joints = np.array([np.stack(k[1:]) for k in keyframes])  # (F, 3 joints, 3)
    flat = joints.reshape(len(keyframes), -1)
    points = np.stack([np.interp(t, key_t, flat[:, i]) for i in range(flat.shape[1])], axis=1)
    points = points.reshape(len(t), 3, 3)
    shoulder, elbow, hand = points[:, 0], points[:, 1], points[:, 2]
    hand_tip = hand + 0.08 * _unit(hand - elbow)
    p0 = np.stack([shoulder, elbow, hand], axis=1)
    p1 = np.stack([elbow, hand, hand_tip], axis=1)
    return HumanTrace(
        t=t,
        segments=tuple(ARM_RADII),
        p0=p0,
        p1=p1,
        radius=np.array(list(ARM_RADII.values())),
    )


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def nobody() -> HumanTrace:
    """Experiment 1: nobody in the cell."""
    t = np.arange(-1.0, 30.0 + 1e-9, 1.0)
    return HumanTrace(
        t=t,
        segments=(),
        p0=np.zeros((len(t), 0, 3)),
        p1=np.zeros((len(t), 0, 3)),
        radius=np.zeros(0),
    )


def elbow() -> HumanTrace:
    """Experiment 2/3: an arm reaches in next to the robot's elbow, away from the TCP path."""
    far = (np.array([0.10, 1.00, 1.10]), np.array([0.10, 0.85, 0.85]), np.array([0.10, 0.75, 0.70]))
    near = (
        np.array([0.10, 0.70, 1.05]),
        np.array([0.12, 0.45, 0.85]),
        np.array([0.14, 0.24, 0.70]),
    )
    keys = [(-1.0, *far), (0.8, *far), (1.8, *near), (7.0, *near), (8.0, *far), (30.0, *far)]
    return arm_trace(keys, 30.0)


def end_effector() -> HumanTrace:
    """Experiment 4: a hand enters the TCP path ahead of the tool, stays, then leaves."""
    far = (np.array([0.60, 1.00, 1.00]), np.array([0.60, 0.85, 0.75]), np.array([0.60, 0.75, 0.55]))
    near = (
        np.array([0.62, 0.55, 0.80]),
        np.array([0.62, 0.30, 0.55]),
        np.array([0.62, 0.12, 0.42]),
    )
    keys = [(-1.0, *far), (1.0, *far), (2.0, *near), (5.0, *near), (6.0, *far), (30.0, *far)]
    return arm_trace(keys, 30.0)


def dart() -> HumanTrace:
    """Gate demo: an arm darts at the elbow (about 3.7 m/s over 0.15 s), faster than a
    constant-velocity prediction with 50 ms latency can follow."""
    far = (np.array([0.10, 1.00, 1.10]), np.array([0.10, 0.85, 0.85]), np.array([0.10, 0.75, 0.70]))
    near = (
        np.array([0.10, 0.70, 1.05]),
        np.array([0.12, 0.45, 0.85]),
        np.array([0.14, 0.16, 0.70]),
    )
    keys = [(-1.0, *far), (1.5, *far), (1.65, *near), (7.0, *near), (8.0, *far), (30.0, *far)]
    return arm_trace(keys, 30.0)


def main() -> None:
    """Write the scripted traces next to this script."""
    note = "scripted by human_traces/make_scripted.py for trajectories/reel_insertion_panda.yaml"
    for name, trace in (
        ("nobody", nobody()),
        ("elbow_hinder", elbow()),
        ("ee_hinder", end_effector()),
        ("dart_elbow", dart()),
    ):
        write_canonical_csv(trace, HERE / f"{name}.csv", comments=[note], overwrite=True)


if __name__ == "__main__":
    main()
