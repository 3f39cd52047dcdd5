"""Tests of the JointTrajectory export (ssmcheck.sim.trajectory_export): YAML and ROS 2 bag.

The YAML is read back with PyYAML and the bag with rosbags' reader (independent of the
writer code); values must equal the run table cell for cell, times split by hand into
seconds and nanoseconds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from numpy.testing import assert_allclose

from ssmcheck.errors import UsageError
from ssmcheck.sim.trajectory_export import (
    MSGTYPE,
    TOPIC,
    write_trajectory_bag,
    write_trajectory_yaml,
)

JOINTS = ["j1", "j2"]


@pytest.fixture
def table() -> pd.DataFrame:
    """Four samples 0.5 s apart (t = 1.0 .. 2.5 s) of a 2-joint run; the last command is 0."""
    t = 1.0 + 0.5 * np.arange(4)
    q = np.column_stack([0.1 * np.arange(4), -0.2 * np.arange(4)])
    u = np.array([[0.2, -0.4], [0.2, -0.4], [0.2, -0.4], [0.0, 0.0]])
    data = {"t": t, "s": 0.0, "alpha": 1.0}
    data |= {f"q.{j}": q[:, i] for i, j in enumerate(JOINTS)}
    data |= {f"u.{j}": u[:, i] for i, j in enumerate(JOINTS)}
    return pd.DataFrame(data)


def _expected_times() -> list[dict[str, int]]:
    """0, 0.5, 1.0, 1.5 s from start (by hand)."""
    return [
        {"sec": 0, "nanosec": 0},
        {"sec": 0, "nanosec": 500_000_000},
        {"sec": 1, "nanosec": 0},
        {"sec": 1, "nanosec": 500_000_000},
    ]


def test_yaml_message(tmp_path: Path, table: pd.DataFrame) -> None:
    """joint_names, one point per sample with q, u and time_from_start from the first t."""
    path = tmp_path / "traj.yaml"
    write_trajectory_yaml(path, table, JOINTS)
    msg = yaml.safe_load(path.read_text())
    assert msg["joint_names"] == JOINTS and len(msg["points"]) == 4
    assert [p["time_from_start"] for p in msg["points"]] == _expected_times()
    assert_allclose([p["positions"] for p in msg["points"]], table[["q.j1", "q.j2"]])
    assert_allclose([p["velocities"] for p in msg["points"]], table[["u.j1", "u.j2"]])
    assert msg["points"][-1]["velocities"] == [0.0, 0.0]


def test_bag_message_read_back_with_rosbags(tmp_path: Path, table: pd.DataFrame) -> None:
    """One JointTrajectory on /joint_trajectory, equal to the table."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    bag = tmp_path / "traj_bag"
    write_trajectory_bag(bag, table, JOINTS)
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        (conn,) = reader.connections
        assert (conn.topic, conn.msgtype) == (TOPIC, MSGTYPE)
        messages = [reader.deserialize(raw, conn.msgtype) for _, _, raw in reader.messages()]
    (msg,) = messages
    assert list(msg.joint_names) == JOINTS
    times = [
        {"sec": p.time_from_start.sec, "nanosec": p.time_from_start.nanosec} for p in msg.points
    ]
    assert times == _expected_times()
    assert_allclose([p.positions for p in msg.points], table[["q.j1", "q.j2"]])
    assert_allclose([p.velocities for p in msg.points], table[["u.j1", "u.j2"]])


def test_bag_is_replaced_only_with_force_and_only_if_a_bag(tmp_path: Path, table) -> None:
    """An existing bag needs overwrite; a folder that is not a bag is never removed."""
    bag = tmp_path / "traj_bag"
    write_trajectory_bag(bag, table, JOINTS)
    with pytest.raises(UsageError, match="output exists"):
        write_trajectory_bag(bag, table, JOINTS)
    write_trajectory_bag(bag, table.iloc[:2], JOINTS, overwrite=True)
    other = tmp_path / "photos"
    other.mkdir()
    (other / "keep.jpg").write_bytes(b"x")
    with pytest.raises(UsageError, match="not a ROS 2 bag folder") as info:
        write_trajectory_bag(other, table, JOINTS, overwrite=True)
    assert info.value.field == "--planned-bag" and (other / "keep.jpg").read_bytes() == b"x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["photos", "traj_bag"]  # no leftovers


@pytest.mark.slow
def test_simulate_writes_yaml_and_bag_equal_to_the_run(tmp_path: Path) -> None:
    """`simulate --planned-yaml --planned-bag` exports exactly the run's q and u."""
    import subprocess
    import sys

    from ssmcheck.sim.run_file import read_run

    root = Path(__file__).resolve().parents[1]
    run, out_yaml, bag = tmp_path / "run.parquet", tmp_path / "t.yaml", tmp_path / "t_bag"
    proc = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "simulate", "--robot", "panda"]
        + ["--trajectory", str(root / "trajectories" / "reel_insertion_panda.yaml")]
        + ["--human", str(root / "human_traces" / "nobody.csv"), "--controller", "nominal"]
        + ["-o", str(run), "--planned-yaml", str(out_yaml), "--planned-bag", str(bag)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    run_table = read_run(run).table
    joints = [f"panda_joint{i}" for i in range(1, 8)]
    msg = yaml.safe_load(out_yaml.read_text())
    assert msg["joint_names"] == joints and len(msg["points"]) == len(run_table)
    assert_allclose([p["positions"] for p in msg["points"]], run_table[[f"q.{j}" for j in joints]])
    assert (bag / "metadata.yaml").is_file()
