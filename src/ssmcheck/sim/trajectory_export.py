"""The planned joint motion as a ROS 2 ``trajectory_msgs/msg/JointTrajectory``: YAML or bag.

One trajectory point per control sample of the run: ``positions`` = ``q_k`` [rad] (the state
at ``t_k``), ``velocities`` = ``u_k`` [rad/s] (the command held over ``[t_k, t_k + dt)``; zero
at the last point), ``time_from_start`` = ``t_k - t_0`` split into whole seconds and
nanoseconds (rounded to 1 ns). ``joint_names`` are the URDF names, in ``q`` order.

- YAML (:func:`write_trajectory_yaml`): the message as ``ros2 topic pub`` and
  ``rosidl`` message YAML write it (``header``, ``joint_names``, ``points``).
- Bag (:func:`write_trajectory_bag`): a ROS 2 bag (sqlite3, rosbag2 format 9) written with
  ``rosbags`` holding that one message on :data:`TOPIC`, stamped ``header.stamp = 0``
  ("start now", the JointTrajectory convention), recorded at time 0.

A ROS trajectory controller interpolates between the points (splines through positions and
velocities); between two samples the verified motion is the zero-order hold of ``u_k``, so
what the controller executes matches it at the samples, not in between. Stream ``u`` at the
control period for the motion exactly as verified.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from ssmcheck.errors import UsageError
from ssmcheck.io.atomic import write_atomic

MSGTYPE = "trajectory_msgs/msg/JointTrajectory"
TOPIC = "/joint_trajectory"
"""Topic of the message in the bag (remap at playback for a controller's command topic)."""


def _samples(table: pd.DataFrame, joint_names: Sequence[str]):
    t = table["t"].to_numpy(float)
    q = table[[f"q.{j}" for j in joint_names]].to_numpy(float)
    u = table[[f"u.{j}" for j in joint_names]].to_numpy(float)
    ns = np.rint((t - t[0]) * 1e9).astype(np.int64)  # [ns] time from start
    return ns, q, u


def trajectory_message(table: pd.DataFrame, joint_names: Sequence[str]) -> dict[str, Any]:
    """The JointTrajectory as plain data (the YAML form), from a run table."""
    ns, q, u = _samples(table, joint_names)
    points = [
        {
            "positions": [float(x) for x in q[k]],
            "velocities": [float(x) for x in u[k]],
            "accelerations": [],
            "effort": [],
            "time_from_start": {"sec": int(ns[k] // 10**9), "nanosec": int(ns[k] % 10**9)},
        }
        for k in range(ns.size)
    ]
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
        "joint_names": list(joint_names),
        "points": points,
    }


def write_trajectory_yaml(path: Path, table: pd.DataFrame, joint_names: Sequence[str]) -> None:
    """Write the JointTrajectory message as YAML (atomically)."""
    text = (
        "# ssmcheck planned motion, trajectory_msgs/msg/JointTrajectory: positions [rad], "
        "velocities [rad/s] (held command), time_from_start\n"
        + yaml.safe_dump(
            trajectory_message(table, joint_names),
            sort_keys=False,
            default_flow_style=None,
            width=100,
        )
    )
    write_atomic(path, text, field="--planned-yaml", mkdir=True)


def write_trajectory_bag(
    path: Path, table: pd.DataFrame, joint_names: Sequence[str], *, overwrite: bool = False
) -> None:
    """Write a ROS 2 bag (a folder) holding the JointTrajectory on :data:`TOPIC`.

    The bag is written next to ``path`` under a temporary name and renamed into place. An
    existing ``path`` is replaced only with ``overwrite`` and only if it is a bag folder
    (it has a ``metadata.yaml``), so that a mistyped path never removes another folder.

    Raises:
        UsageError: ``path`` exists (without ``overwrite``, or it is not a bag folder).
    """
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    if path.exists():
        if not overwrite:
            raise UsageError(
                "output exists", file=path, field="--planned-bag", fix="pass --force to overwrite"
            )
        if not (path.is_dir() and (path / "metadata.yaml").is_file()):
            raise UsageError(
                "refusing to replace something that is not a ROS 2 bag folder",
                file=path,
                field="--planned-bag",
                fix="give a new folder name for the bag",
            )
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    ns, q, u = _samples(table, joint_names)
    duration = types["builtin_interfaces/msg/Duration"]
    points = [
        types["trajectory_msgs/msg/JointTrajectoryPoint"](
            positions=q[k].copy(),
            velocities=u[k].copy(),
            accelerations=np.zeros(0),
            effort=np.zeros(0),
            time_from_start=duration(sec=int(ns[k] // 10**9), nanosec=int(ns[k] % 10**9)),
        )
        for k in range(ns.size)
    ]
    header = types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=0, nanosec=0), frame_id=""
    )
    message = types[MSGTYPE](header=header, joint_names=list(joint_names), points=points)
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    bag = staging / path.name
    try:
        with Writer(bag, version=9) as writer:
            connection = writer.add_connection(TOPIC, MSGTYPE, typestore=store)
            writer.write(connection, 0, store.serialize_cdr(message, MSGTYPE))
        if path.exists():
            shutil.rmtree(path)
        bag.replace(path)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
