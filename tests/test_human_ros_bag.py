"""Tests of the ROS 2 bag importer (ssmcheck.human.ros_bag) on bags written with rosbags.

Expected positions are derived by hand: linear interpolation between two samples, and the
composition of a parent transform (rotation about z by 90 deg, then a shift) with a child
offset, worked out in each test's docstring.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_run import assert_one_line_exit_2, identity_placement, ssmcheck
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.files import ROS2_BAG, binary_format, read_human_file
from ssmcheck.human.ros_bag import read_ros2_bag
from ssmcheck.human.skeleton import SegmentSpec, Skeleton

T0 = 1_700_000_000 * 10**9  # [ns] an epoch stamp, as drivers write
MS = 1_000_000  # [ns]


def _types():
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    return store, store.types


def _header(types, ns: int, frame: str):
    stamp = types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
    return types["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)


def write_poses(path: Path, bodies: dict[str, list[tuple[int, tuple]]], frame="world", **kw):
    """One PoseStamped topic per body: ``/mocap/<body>/pose`` with (stamp [ns], xyz [m]);
    ``frame``: one frame id, or one per body."""
    from rosbags.rosbag2 import Writer

    store, t = _types()
    with Writer(path, version=9, **kw) as writer:
        for body, samples in bodies.items():
            conn = writer.add_connection(
                f"/mocap/{body}/pose", "geometry_msgs/msg/PoseStamped", typestore=store
            )
            for ns, (x, y, z) in samples:
                where = frame if isinstance(frame, str) else frame[body]
                msg = t["geometry_msgs/msg/PoseStamped"](
                    header=_header(t, ns, where),
                    pose=t["geometry_msgs/msg/Pose"](
                        position=t["geometry_msgs/msg/Point"](x=x, y=y, z=z),
                        orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                    ),
                )
                writer.write(conn, ns, store.serialize_cdr(msg, conn.msgtype))
    return path


def write_tf(path: Path, static: list[tuple], moving: list[tuple[int, list[tuple]]]) -> Path:
    """/tf_static transforms (parent, child, xyz, quat xyzw) and /tf messages per stamp."""
    from rosbags.rosbag2 import Writer

    store, t = _types()

    def stamped(ns, parent, child, xyz, quat):
        return t["geometry_msgs/msg/TransformStamped"](
            header=_header(t, ns, parent),
            child_frame_id=child,
            transform=t["geometry_msgs/msg/Transform"](
                translation=t["geometry_msgs/msg/Vector3"](x=xyz[0], y=xyz[1], z=xyz[2]),
                rotation=t["geometry_msgs/msg/Quaternion"](
                    x=quat[0], y=quat[1], z=quat[2], w=quat[3]
                ),
            ),
        )

    with Writer(path, version=9) as writer:
        tf_static = writer.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=store)
        tf = writer.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=store)
        msg = t["tf2_msgs/msg/TFMessage"](transforms=[stamped(T0, *s) for s in static])
        writer.write(tf_static, T0, store.serialize_cdr(msg, tf_static.msgtype))
        for ns, items in moving:
            msg = t["tf2_msgs/msg/TFMessage"](transforms=[stamped(ns, *s) for s in items])
            writer.write(tf, ns, store.serialize_cdr(msg, tf.msgtype))
    return path


def test_pose_topics_interpolated_onto_the_most_frequent_body(tmp_path: Path) -> None:
    """Grid = stamps of 'hand' (10 ms apart); 'head' sampled 5 ms off is interpolated
    halfway: x = (0 + 0.2) / 2 = 0.1 at 10 ms; outside its span (0 ms) it is untracked."""
    hand = [(T0 + k * 10 * MS, (0.01 * k, 0.0, 1.0)) for k in range(5)]
    head = [(T0 + 5 * MS, (0.0, 0.0, 1.6)), (T0 + 15 * MS, (0.2, 0.0, 1.6))]
    bag = write_poses(tmp_path / "bag", {"right_hand": hand, "head": head})
    rec = read_ros2_bag(bag)
    assert rec.keypoints == ("head", "right_hand") and rec.frame == "world"
    assert_allclose(rec.t, [0.0, 0.01, 0.02, 0.03, 0.04], atol=1e-12)
    assert_allclose(rec.positions[:, 1, 0], [0.0, 0.01, 0.02, 0.03, 0.04])
    assert_allclose(rec.positions[1, 0], [0.1, 0.0, 1.6])
    assert np.isnan(rec.positions[[0, 2, 3, 4], 0]).all()
    assert rec.rate == pytest.approx(100.0)


def test_long_silence_is_a_gap_not_an_interpolation(tmp_path: Path) -> None:
    """Two samples 40 ms apart (4 periods > MAX_BRIDGE_PERIODS = 1.5) are not bridged."""
    hand = [(T0 + k * 10 * MS, (0.0, 0.0, 1.0)) for k in range(5)]
    head = [(T0, (0.0, 0.0, 1.6)), (T0 + 40 * MS, (0.4, 0.0, 1.6))]
    rec = read_ros2_bag(write_poses(tmp_path / "bag", {"hand": hand, "head": head}))
    i = rec.keypoints.index("head")
    assert not np.isnan(rec.positions[[0, 4], i]).any()
    assert np.isnan(rec.positions[1:4, i]).all()


def test_one_dropped_message_is_a_gap(tmp_path: Path) -> None:
    """A body that skips one 100 Hz message (20 ms between its samples, 2 periods) is
    untracked at the frame it missed: the gap policy, not interpolation, decides."""
    hand = [(T0 + k * 10 * MS, (0.0, 0.0, 1.0)) for k in range(5)]
    head = [(T0 + k * 10 * MS, (0.0, 0.0, 1.6)) for k in (0, 1, 3, 4)]
    rec = read_ros2_bag(write_poses(tmp_path / "bag", {"hand": hand, "head": head}))
    i = rec.keypoints.index("head")
    assert np.isnan(rec.positions[2, i]).all()
    assert not np.isnan(rec.positions[[0, 1, 3, 4], i]).any()


def test_mcap_storage_and_single_file(tmp_path: Path) -> None:
    """An MCAP bag reads the same; its .mcap file alone is recognised as a bag too."""
    from rosbags.rosbag2 import StoragePlugin

    hand = [(T0 + k * 10 * MS, (0.1 * k, 0.2, 0.3)) for k in range(3)]
    bag = write_poses(tmp_path / "bag", {"hand": hand}, storage_plugin=StoragePlugin.MCAP)
    (mcap,) = bag.glob("*.mcap")
    assert binary_format(bag) == ROS2_BAG and binary_format(mcap) == ROS2_BAG
    assert_allclose(read_ros2_bag(mcap).positions[2, 0], [0.2, 0.2, 0.3])


def test_tf_tree_composed_to_its_root(tmp_path: Path) -> None:
    """Static world -> person: yaw 90 deg, shift (1, 0, 0). Moving person -> hand (0.5, 0, 0)
    then (0.5, 0.1, 0). Rz(90) maps (x, y, z) to (-y, x, z), so hand in world =
    (1, 0, 0) + (0, 0.5, 0) = (1, 0.5, 0), then (1 - 0.1, 0.5, 0) = (0.9, 0.5, 0)."""
    s = np.sqrt(0.5)
    static = [("world", "person", (1.0, 0.0, 0.0), (0.0, 0.0, s, s))]
    moving = [
        (T0 + 10 * MS, [("person", "hand", (0.5, 0.0, 0.0), (0, 0, 0, 1.0))]),
        (T0 + 20 * MS, [("person", "hand", (0.5, 0.1, 0.0), (0, 0, 0, 1.0))]),
    ]
    bag = write_tf(tmp_path / "bag", static, moving)
    hand = Skeleton((SegmentSpec("hand", "hand", "hand", 0.06),))
    place = {"rotation": {"rpy_deg": [0, 0, 0]}, "translation": [0.0, 0.0, 0.0]}
    kind, trace, rec = read_human_file(bag, skeleton=hand, transform=place)
    assert kind == ROS2_BAG and rec.frame == "world"
    assert rec.keypoints == ("hand", "person")
    assert_allclose(trace.p0[:, 0], [[1.0, 0.5, 0.0], [0.9, 0.5, 0.0]], atol=1e-12)
    assert_allclose(rec.positions[:, 1], [[1.0, 0.0, 0.0]] * 2)


def test_several_tf_trees_need_a_frame(tmp_path: Path) -> None:
    """Two trees (robot and person) are ambiguous without --frame; with it, one is used."""
    moving = [
        (
            T0 + k * MS,
            [
                ("map", "hand", (0.1, 0, 0), (0, 0, 0, 1.0)),
                ("base", "tool", (0, 0, 0.5), (0, 0, 0, 1.0)),
            ],
        )
        for k in (10, 20)
    ]
    bag = write_tf(tmp_path / "bag", [("map", "head", (0, 0, 1.7), (0, 0, 0, 1.0))], moving)
    with pytest.raises(HumanTraceError, match=r"roots \['base', 'map'\]") as info:
        read_ros2_bag(bag)
    assert info.value.field == "/tf" and "--frame" in str(info.value)
    rec = read_ros2_bag(bag, frame="map")
    assert rec.keypoints == ("hand", "head")
    with pytest.raises(HumanTraceError, match="no TF tree has the root 'odom'"):
        read_ros2_bag(bag, frame="odom")


def test_mixed_pose_frames_are_refused(tmp_path: Path) -> None:
    """Bodies in different frames cannot be put together without their relation."""
    one = [(T0, (0.0, 0.0, 0.0))]
    bag = write_poses(
        tmp_path / "bag", {"hand": one, "head": one}, frame={"hand": "world", "head": "camera"}
    )
    with pytest.raises(HumanTraceError, match="several frames") as info:
        read_ros2_bag(bag)
    assert info.value.field == "header.frame_id"


def test_bad_bag_exits_2_naming_the_bag(tmp_path: Path) -> None:
    """A bag directory with a broken metadata.yaml: one line, exit 2, the bag named."""
    bag = write_poses(tmp_path / "bag", {"hand": [(T0, (0.0, 0.0, 0.0))]})
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 99}\n")
    proc = ssmcheck("human", "inspect", str(bag), "--transform", str(identity_placement(tmp_path)))
    assert_one_line_exit_2(proc, str(bag), "bag")
