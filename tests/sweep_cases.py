"""A tiny sweepable project and fault-injecting point runners for the sweep tests.

The project: the bundled Panda reel-insertion start pose, a 3 cm line at 0.05 m/s (nominal
0.6 s, 61 control samples), against the bundled ``nobody`` and ``elbow_hinder`` traces (the
latter moved 1.5 m away, see :data:`AWAY`).
The runners wrap :func:`ssmcheck.sweep.compute.compute_point`; they are pickled by value
(``cloudpickle.register_pickle_by_value``) so that Dask workers, which cannot import this
test folder, run them.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

REPO = Path(__file__).parents[1]

TRAJECTORY = """\
version: 1
name: short
task_frame: panda_hand_tcp
kind: position
q0: [0.0, -0.4269514441, 0.0, -2.301399793, 0.0, 1.765771976, 0.785]
path:
  waypoints:
    - position: [0.40, 0.00, 0.40]
    - position: [0.43, 0.00, 0.40]
timing:
  kind: constant
  sdot_hat: 0.05
"""


# [m] A person in the cell, 1.5 m to the side of where the scripted trace puts them: the sweep
# tests are about the sweep machinery, so every point must PASS for a reason that does not
# depend on the controller's behaviour near a person (next to the elbow, the certified
# planner stops and a 0.6 s task times out: INCOMPLETE).
AWAY = "[0.0, 1.5, 0.0]"


def make_project(folder: Path, humans: tuple[str, ...] = ("nobody", "elbow_hinder")) -> Path:
    """Write the tiny project into ``folder`` (one scenario group per trace; every trace but
    ``nobody`` placed 1.5 m away, :data:`AWAY`); return its ``ssmcheck.yaml``."""
    (folder / "trajectories").mkdir(parents=True, exist_ok=True)
    (folder / "human_traces").mkdir(exist_ok=True)
    (folder / "trajectories" / "short.yaml").write_text(TRAJECTORY)
    for human in humans:
        shutil.copy(REPO / "human_traces" / f"{human}.csv", folder / "human_traces")
    groups = "".join(
        f"  - trajectories: [trajectories/short.yaml]\n    humans: [human_traces/{h}.csv]\n"
        + (f"    human_options: {{transform: {{translation: {AWAY}}}}}\n" if h != "nobody" else "")
        for h in humans
    )
    project = folder / "ssmcheck.yaml"
    project.write_text(
        "version: 1\nrobot: panda\ncell: {ssm: {T_r: 0.15}}\nmpc: {horizon: 8}\n"
        f"controllers: [mpc]\nscenarios:\n{groups}"
    )
    return project


def make_grid(folder: Path, text: str) -> Path:
    """Write a sweep file; return its path."""
    path = folder / "sweep.yaml"
    path.write_text(text)
    return path


def by_value() -> None:
    """Let cloudpickle ship this module's functions and classes to Dask workers."""
    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])


class KillOnce:
    """Kill the worker process the first time a point whose name contains ``match`` runs."""

    def __init__(self, marker_dir: Path, match: str):
        self.marker_dir = str(marker_dir)
        self.match = match

    def __call__(self, task):
        from ssmcheck.sweep.compute import compute_point

        marker = Path(self.marker_dir) / f"killed-{task.key}"
        if self.match in task.name and not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(1)  # the worker dies mid-point, like a segfault or the OOM killer
        return compute_point(task)


class Faults:
    """Raise on every attempt for the T_r=0.3 point of ``nobody`` (counting attempts in
    ``marker_dir``) and kill the worker on every attempt for the T_r=0.15 point of
    ``elbow_hinder``; compute the others."""

    CRASH = "nobody@mpc [cell.ssm.T_r=0.3]"
    KILL = "elbow_hinder@mpc [cell.ssm.T_r=0.15]"

    def __init__(self, marker_dir: Path):
        self.marker_dir = str(marker_dir)

    def __call__(self, task):
        from ssmcheck.sweep.compute import compute_point

        if self.CRASH in task.name:
            with open(Path(self.marker_dir) / f"attempts-{task.key}", "a") as f:
                f.write("x")
            raise RuntimeError(f"injected crash in {task.name}")
        if self.KILL in task.name:
            os._exit(1)
        return compute_point(task)


class Refuse:
    """A runner that must not be called (the points are all complete)."""

    def __call__(self, task):
        raise AssertionError(f"point {task.name} recomputed")
