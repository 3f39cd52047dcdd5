"""How close a recorded person comes to the robot's nominal motion (``human inspect --robot``).

A mapped recording is only a useful test when the person actually meets the robot. This
runs the task *nominally* (the ``nominal`` controller: ``alpha = 1``, the person ignored), so
the robot motion does not depend on the person, poses the robot capsules at every control
sample ``t_k`` with pinocchio and samples the person at the same times (robot time 0 is
recording time 0, as in ``simulate``), with the cell's gap policy. The result is the closest
approach over the whole motion: the surface distance [m] of the nearest robot capsule /
human capsule pair, when, between which two, and the two closest points.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ssmcheck.cell import CellSettings
from ssmcheck.human.trace import HumanTrace


@dataclass(frozen=True)
class Approach:
    """The closest approach of a person to the nominal robot motion.

    Attributes:
        nominal_duration: duration of the nominal motion [s].
        samples: control samples of the nominal motion.
        overlap: samples at which the person is known (inside the recording, not unknown).
        distance: smallest surface distance [m] (None when the person is never known).
        t: time of it [s].
        robot_capsule: robot capsule label.
        human_segment: human segment name.
        robot_point: (3,) closest point on the robot capsule axis [m], cell frame.
        human_point: (3,) closest point on the human capsule axis [m], cell frame.
        recording: ``(t_first, t_last)`` of the recording [s].
    """

    nominal_duration: float
    samples: int
    overlap: int
    distance: float | None
    t: float | None
    robot_capsule: str | None
    human_segment: str | None
    robot_point: tuple[float, float, float] | None
    human_point: tuple[float, float, float] | None
    recording: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (SI units, in the key names)."""
        return {
            "nominal_duration_s": self.nominal_duration,
            "samples": self.samples,
            "samples_with_person": self.overlap,
            "distance_m": self.distance,
            "t_s": self.t,
            "robot_capsule": self.robot_capsule,
            "human_segment": self.human_segment,
            "robot_point_m": None if self.robot_point is None else list(self.robot_point),
            "human_point_m": None if self.human_point is None else list(self.human_point),
            "recording_s": list(self.recording),
        }


@dataclass(frozen=True)
class ClosestPairs:
    """Per sample k, the nearest robot capsule / human capsule pair (NaN, -1 where none).

    Attributes:
        distance: (K,) surface distance [m].
        robot: (K,) robot capsule index.
        human: (K,) human capsule index.
        robot_point: (K, 3) closest point on the robot capsule axis [m].
        human_point: (K, 3) closest point on the human capsule axis [m].
    """

    distance: np.ndarray
    robot: np.ndarray
    human: np.ndarray
    robot_point: np.ndarray
    human_point: np.ndarray


def closest_pairs(
    robot_p0: np.ndarray,
    robot_p1: np.ndarray,
    robot_radius: np.ndarray,
    human_p0: np.ndarray,
    human_p1: np.ndarray,
    human_radius: np.ndarray,
) -> ClosestPairs:
    """Nearest pair per sample of (K, R, 3) robot and (K, H, 3) human capsules [m]; human
    capsules with NaN endpoints (untracked, unknown) are left out."""
    from ssmcheck.geometry.capsule_distance import pairwise_capsule_distance

    k_count = robot_p0.shape[0]
    out = ClosestPairs(
        np.full(k_count, np.nan),
        np.full(k_count, -1),
        np.full(k_count, -1),
        np.full((k_count, 3), np.nan),
        np.full((k_count, 3), np.nan),
    )
    if robot_p0.shape[1] == 0 or human_p0.shape[1] == 0:
        return out
    d = pairwise_capsule_distance(
        robot_p0, robot_p1, robot_radius, human_p0, human_p1, np.nan_to_num(human_radius)
    )
    dist = np.where(np.isfinite(d.distance), d.distance, np.inf).reshape(k_count, -1)
    best = np.argmin(dist, axis=1)
    ok = np.isfinite(dist[np.arange(k_count), best])
    i, j = np.unravel_index(best, d.distance.shape[1:])
    rows = np.arange(k_count)[ok]
    out.distance[ok] = dist[rows, best[ok]]
    out.robot[ok], out.human[ok] = i[ok], j[ok]
    out.robot_point[ok] = d.ca[rows, i[ok], j[ok]]
    out.human_point[ok] = d.cb[rows, i[ok], j[ok]]
    return out


def closest_approach(
    trace: HumanTrace,
    robot: str | Path,
    trajectory: str | Path,
    cell: CellSettings | None = None,
) -> Approach:
    """Closest approach of ``trace`` to the nominal motion of ``robot`` along ``trajectory``.

    Args:
        trace: the person, in the cell frame.
        robot: catalog name, URDF or xacro path.
        trajectory: task trajectory YAML.
        cell: base pose, control period, gap policy (default: the default cell).

    Raises:
        InputError: unusable robot or trajectory (one line naming file and field).
    """
    from ssmcheck.control.nmpc import MpcSettings
    from ssmcheck.control.problem import ControlProblem
    from ssmcheck.path import load_trajectory
    from ssmcheck.robot.capsules import capsule_endpoints_world, capsule_labels
    from ssmcheck.robot.model import load_robot
    from ssmcheck.sim.closed_loop import run_closed_loop
    from ssmcheck.sim.simulate import build_controller

    cell = cell or CellSettings()
    task = load_trajectory(trajectory)
    model = load_robot(
        robot, task_frame=task.task_frame, base_pose=cell.robot_base.matrix(), capsules="fit"
    )
    problem = ControlProblem(
        robot=model,
        path=task.path,
        timing=task.timing,
        ssm=cell.ssm.parameters(),
        dt=cell.control_period,
    )
    nobody = HumanTrace(np.zeros(1), (), np.zeros((1, 0, 3)), np.zeros((1, 0, 3)), np.zeros(0))
    nominal = float(task.timing.nominal_duration)
    loop = run_closed_loop(
        problem,
        build_controller(problem, "nominal", MpcSettings()),
        nobody,
        task.start_configuration(model),
        latency=cell.sensor_latency,
        gap_policy=cell.gaps.policy(),
        timeout=cell.timeout_factor * nominal + 1.0,
    )
    table = loop.table
    t = table["t"].to_numpy(float)
    q = table[[f"q.{j}" for j in model.joint_names]].to_numpy(float)
    r0, r1 = capsule_endpoints_world(model, q)
    radius = np.array([c.radius for c in model.capsules])
    labels = capsule_labels([c.link for c in model.capsules])
    recording = (float(trace.t[0]), float(trace.t[-1]))
    person = trace.sample(t, cell.gaps.policy())
    known = np.asarray(person.known, dtype=bool)
    base = Approach(float(t[-1]), int(t.size), int(known.sum()), None, None, None, None, None,
                    None, recording)  # fmt: skip
    pairs = closest_pairs(r0, r1, radius, person.p0, person.p1, np.asarray(person.radius))
    if not np.isfinite(pairs.distance).any():
        return base
    k = int(np.nanargmin(pairs.distance))
    return Approach(
        nominal_duration=float(t[-1]),
        samples=int(t.size),
        overlap=int(known.sum()),
        distance=float(pairs.distance[k]),
        t=float(t[k]),
        robot_capsule=labels[pairs.robot[k]],
        human_segment=trace.segments[pairs.human[k]],
        robot_point=tuple(float(v) for v in pairs.robot_point[k]),  # type: ignore[arg-type]
        human_point=tuple(float(v) for v in pairs.human_point[k]),  # type: ignore[arg-type]
        recording=recording,
    )
