"""Importer for ROS 2 bags (sqlite3 or MCAP), read with ``rosbags`` (no ROS installation).

Two kinds of message carry a person:

- ``geometry_msgs/msg/PoseStamped``, one topic per tracked body (what mocap drivers such as
  vrpn or natnet publish): the keypoint is named after the topic, its last component that is
  not ``pose`` (``/mocap/right_hand/pose`` -> ``right_hand``). Every such topic must use the
  same ``header.frame_id``.
- ``tf2_msgs/msg/TFMessage`` on ``/tf`` and ``/tf_static`` (skeleton trackers): every child
  frame is a keypoint, positioned in the root of its TF tree by composing the transforms up
  the tree. A bag with several trees needs ``frame`` (the root to use); frames of other trees
  are left out.

Times are ``header.stamp`` [s] (not the recording time), relative to the first frame. Each
keypoint has its own stamps; the frames of the recording are the stamps of the keypoint
seen most often, and every other keypoint (and every moving parent transform) is
interpolated linearly (rotations by slerp) between its two samples around each frame — only
when those two samples are at most :data:`MAX_BRIDGE_PERIODS` frame periods apart and the
frame lies between them. Elsewhere the keypoint is untracked (NaN): a gap, as for an
occlusion. Positions are metres (the ROS convention, REP 103).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.keypoints import KeypointRecording, median_rate
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import limit
from ssmcheck.io.paths import refuse_special

POSE = "geometry_msgs/msg/PoseStamped"
TF = "tf2_msgs/msg/TFMessage"
MAX_BRIDGE_PERIODS = 1.5
"""Longest interval between two samples [frame periods] over which a keypoint is interpolated:
neighbouring samples of a body published with an offset, never across a dropped message
(that is a gap, for the gap policy to bridge conservatively or to call the human unknown)."""
_FIX = "record the person as geometry_msgs/PoseStamped per body or as tf2_msgs/TFMessage frames"


def is_ros2_bag(path: Path, head: bytes) -> bool:
    """A bag directory (with ``metadata.yaml``), an MCAP file or a rosbag2 sqlite3 file."""
    if path.is_dir():
        return (path / "metadata.yaml").is_file()
    return head.startswith(b"\x89MCAP") or (
        head.startswith(b"SQLite format 3\0") and path.suffix == ".db3"
    )


@dataclass
class _Series:
    """Samples of one quantity over time: stamps [ns], positions [m], rotations (or None)."""

    stamps: np.ndarray
    position: np.ndarray
    rotation: Rotation | None = None
    static: bool = False


def _stamp_ns(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _keypoint_name(topic: str) -> str:
    parts = [p for p in topic.split("/") if p and p != "pose"]
    return parts[-1] if parts else topic


def _series(samples: list[tuple[int, np.ndarray, np.ndarray | None]], static: bool) -> _Series:
    samples.sort(key=lambda s: s[0])
    stamps = np.array([s[0] for s in samples], dtype=np.int64)
    keep = np.concatenate([np.diff(stamps) > 0, [True]])  # a repeated stamp: keep the last
    stamps = stamps[keep]
    pos = np.array([s[1] for s in samples])[keep]
    quats = [s[2] for s in samples]
    rot = None
    if quats[0] is not None:
        q = np.array(quats)[keep]
        norm = np.linalg.norm(q, axis=1)
        if not np.all(np.abs(norm - 1.0) < 1e-3):
            raise HumanTraceError(
                "a TF rotation is not a unit quaternion "
                f"(|q| = {norm[np.argmax(abs(norm - 1))]:.3g})",
                field="transform.rotation",
                fix="the tracker must publish normalised quaternions",
            )
        rot = Rotation.from_quat(q)  # scipy order x, y, z, w
    return _Series(stamps, pos, rot, static)


def _sample(series: _Series, grid: np.ndarray, bridge_ns: float):
    """Position (G, 3) [m], rotation (or None) and validity (G,) of ``series`` at ``grid`` [ns]."""
    g = grid.size
    if series.static:
        ok = np.ones(g, dtype=bool)
        rot = None
        if series.rotation is not None:
            rot = Rotation.from_quat(np.repeat(series.rotation[-1].as_quat()[None], g, axis=0))
        return np.repeat(series.position[-1:], g, axis=0), rot, ok
    stamps = series.stamps
    j = np.searchsorted(stamps, grid, side="right")  # stamps[j-1] <= grid < stamps[j]
    lo = np.clip(j - 1, 0, stamps.size - 1)
    hi = np.clip(j, 0, stamps.size - 1)
    exact = stamps[lo] == grid
    inside = (j > 0) & (j < stamps.size) & ((stamps[hi] - stamps[lo]) <= bridge_ns)
    ok = exact | inside
    span = np.where(hi > lo, stamps[hi] - stamps[lo], 1).astype(float)
    w = np.where(exact, 0.0, (grid - stamps[lo]) / span)[:, None]
    pos = series.position[lo] * (1 - w) + series.position[hi] * w
    pos[~ok] = np.nan
    rot = None
    if series.rotation is not None:
        quats = np.empty((g, 4))
        for i in range(g):
            if not ok[i] or exact[i] or lo[i] == hi[i]:
                quats[i] = series.rotation[lo[i]].as_quat()
            else:
                slerp = Slerp([0.0, 1.0], series.rotation[[lo[i], hi[i]]])
                quats[i] = slerp([float(w[i, 0])]).as_quat()[0]
        rot = Rotation.from_quat(quats)
    return pos, rot, ok


def _read_messages(path: Path):
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    poses: dict[str, list] = defaultdict(list)
    pose_frames: dict[str, set[str]] = defaultdict(set)
    links: dict[str, list] = defaultdict(list)  # child frame -> samples
    parents: dict[str, str] = {}
    static: set[str] = set()
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            wanted = [c for c in reader.connections if c.msgtype in (POSE, TF)]
            for conn, _, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.msgtype == POSE:
                    name = _keypoint_name(conn.topic)
                    p, q = msg.pose.position, msg.pose.orientation
                    poses[name].append((_stamp_ns(msg.header), np.array([p.x, p.y, p.z]), None))
                    pose_frames[name].add(msg.header.frame_id)
                    continue
                for tf in msg.transforms:
                    child, parent = tf.child_frame_id, tf.header.frame_id
                    if parents.setdefault(child, parent) != parent:
                        raise HumanTraceError(
                            f"TF frame {excerpt(child)} has two parents "
                            f"({excerpt(parents[child])}, {excerpt(parent)})",
                            file=path,
                            field=f"{conn.topic}.child_frame_id",
                            fix="a TF tree gives every frame exactly one parent",
                        )
                    tr, q = tf.transform.translation, tf.transform.rotation
                    links[child].append(
                        (
                            _stamp_ns(tf.header),
                            np.array([tr.x, tr.y, tr.z]),
                            np.array([q.x, q.y, q.z, q.w]),
                        )
                    )
                    if conn.topic == "/tf_static":
                        static.add(child)
    except HumanTraceError:
        raise
    except (AnyReaderError, OSError, ValueError, KeyError, AssertionError) as error:
        raise HumanTraceError(
            f"rosbags cannot read the bag ({excerpt(error, quote=False)})",
            file=path,
            field="bag",
            fix="give the bag directory (with metadata.yaml) or its .mcap/.db3 file",
        ) from error
    return poses, pose_frames, links, parents, static


def _root_of(frame: str, parents: dict[str, str]) -> str:
    seen = {frame}
    while frame in parents:
        frame = parents[frame]
        if frame in seen:
            raise HumanTraceError(f"the TF tree has a cycle through {excerpt(frame)}", field="/tf")
        seen.add(frame)
    return frame


def _chain(frame: str, parents: dict[str, str]) -> list[str]:
    """Child frames from the root down to ``frame`` (inclusive)."""
    out = [frame]
    while out[-1] in parents and parents[out[-1]] in parents:
        out.append(parents[out[-1]])
    return out[::-1]


def read_ros2_bag(path: str | Path, *, frame: str | None = None) -> KeypointRecording:
    """Read a person from a ROS 2 bag (see the module docstring).

    Args:
        path: the bag directory (with ``metadata.yaml``) or its ``.mcap``/``.db3`` file.
        frame: TF only: the root frame to express positions in (needed when the bag holds
            several TF trees).

    Raises:
        HumanTraceError: unreadable bag, no PoseStamped/TFMessage, mixed pose frames, several
            TF roots without ``frame``. One line naming file, field and fix.
    """
    path = Path(path)
    if not path.exists():
        raise HumanTraceError("bag not found", file=path, field="bag", fix="check the path")
    if not path.is_dir():
        refuse_special(path, error=HumanTraceError, what="bag file", field="bag")
    files = [f for f in path.iterdir() if f.is_file()] if path.is_dir() else [path]
    size = sum(f.stat().st_size for f in files)
    if size > limit("human"):
        raise HumanTraceError(
            f"the bag has {size} bytes, more than the limit {limit('human')}",
            file=path,
            field="bag",
            fix="cut the bag to the task (`ros2 bag convert`) or raise SSMCHECK_LIMIT_HUMAN",
        )
    poses, pose_frames, links, parents, static = _read_messages(path)
    if poses and links:
        raise HumanTraceError(
            "the bag has both PoseStamped topics and TF frames",
            file=path,
            field="topics",
            fix="record the person one way, or filter the bag with `ros2 bag convert`",
        )
    series: dict[str, _Series] = {}
    root = ""
    if poses:
        frames = set().union(*pose_frames.values())
        if len(frames) != 1:
            raise HumanTraceError(
                f"PoseStamped topics use several frames {sorted(frames)}",
                file=path,
                field="header.frame_id",
                fix="record every body in one mocap frame",
            )
        root = frames.pop()
        series = {name: _series(s, static=False) for name, s in sorted(poses.items())}
    elif links:
        try:
            link = {c: _series(s, static=c in static) for c, s in links.items()}
            roots = {c: _root_of(c, parents) for c in link}
        except HumanTraceError as error:
            raise HumanTraceError(
                error.problem, file=path, field=error.field or "/tf", fix=error.fix
            ) from error
        found = sorted(set(roots.values()))
        if frame is None and len(found) > 1:
            raise HumanTraceError(
                f"the bag holds several TF trees with roots {found}",
                file=path,
                field="/tf",
                fix="choose the root frame of the person with --frame",
            )
        root = frame if frame is not None else found[0]
        if root not in found:
            raise HumanTraceError(
                f"no TF tree has the root {excerpt(root)}",
                file=path,
                field="frame",
                fix=f"choose one of {found}",
            )
        children = [c for c in sorted(link) if roots[c] == root]
        series = {c: link[c] for c in children}
        return _compose(path, series, parents, root)
    if not series:
        raise HumanTraceError(
            "no PoseStamped or TFMessage topic", file=path, field="topics", fix=_FIX
        )
    return _resample(path, series, root)


def _grid(path: Path, series: Iterable[tuple[str, _Series]]) -> tuple[np.ndarray, float]:
    moving = [(name, s) for name, s in series if not s.static]
    if not moving:
        raise HumanTraceError(
            "only static transforms: nothing moves", file=path, field="/tf_static", fix=_FIX
        )
    _, best = max(moving, key=lambda item: item[1].stamps.size)
    grid = best.stamps
    period = float(np.median(np.diff(grid))) if grid.size > 1 else 1.0
    return grid, MAX_BRIDGE_PERIODS * period


def _recording(path: Path, grid: np.ndarray, names: list[str], pos: np.ndarray, root: str):
    t = (grid - grid[0]).astype(float) * 1e-9
    return KeypointRecording(
        format="ros2-bag",
        t=t,
        keypoints=tuple(names),
        positions=pos,
        rate=median_rate(t),
        source=str(path),
        frame=root,
    )


def _resample(path: Path, series: dict[str, _Series], root: str) -> KeypointRecording:
    grid, bridge = _grid(path, series.items())
    names = list(series)
    pos = np.stack([_sample(series[n], grid, bridge)[0] for n in names], axis=1)
    return _recording(path, grid, names, pos, root)


def _compose(
    path: Path, links: dict[str, _Series], parents: dict[str, str], root: str
) -> KeypointRecording:
    """Positions of every child frame in ``root``, on the grid of the most frequent frame."""
    grid, bridge = _grid(path, links.items())
    local = {c: _sample(s, grid, bridge) for c, s in links.items()}
    names = sorted(links)
    pos = np.full((grid.size, len(names), 3), np.nan)
    for i, name in enumerate(names):
        p_world = np.zeros((grid.size, 3))
        r_world = Rotation.identity(grid.size)
        ok = np.ones(grid.size, dtype=bool)
        for child in _chain(name, parents):
            p, r, valid = local[child]
            p_world = p_world + r_world.apply(np.nan_to_num(p))
            r_world = r_world * r
            ok &= valid
        p_world[~ok] = np.nan
        pos[:, i] = p_world
    return _recording(path, grid, names, pos, root)
