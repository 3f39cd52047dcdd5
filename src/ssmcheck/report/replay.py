"""3-D replay of a verified run in the HTML report: robot and human capsules, the closest pair,
the end-effector path, a time slider and a play button.

Offline and self-contained: plotly's JavaScript (``plotly.min.js`` from the plotly wheel) is
embedded once per report, the scene data as JSON in the page; nothing is fetched. The scene
is rebuilt from the run file and its inputs (the robot with the run's recorded capsules,
posed by pinocchio at the logged ``q``; the human trace sampled at the same times with the
cell's gap policy, capsules grown over bridged gaps, absent where the human is unknown),
at most :data:`MAX_FRAMES` frames evenly spaced over the run plus the sample of the closest
approach. The closest pair per frame is the pair of capsule points of smallest surface
distance [m]. The path is the verifier's recomputed end-effector position and
``x_des(s)``. Capsule surfaces are meshed in the browser from segment endpoints and radii,
which keeps the page small (186 kB of data for 201 frames of the Panda and a one-arm
person; plotly.js adds 4.6 MB once per report).

A replay that cannot be built (run file or inputs missing or changed) is replaced by a note;
the rest of the report is unaffected.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from html import escape
from pathlib import Path

import numpy as np

from ssmcheck.errors import RunFileError, SsmcheckError
from ssmcheck.verify.result import VerificationResult

__all__ = ["MAX_FRAMES", "ReplayScene", "build_replay", "render_replays"]

MAX_FRAMES = 200
"""Frames of a replay at most (evenly spaced samples of the run)."""
_DECIMALS = 4  # [m] 0.1 mm in the page


@dataclass(frozen=True, eq=False)
class ReplayScene:
    """What the replay shows, per frame f.

    Attributes:
        t: (F,) sample times [s].
        robot_labels: R robot capsule labels.
        robot_p0: (F, R, 3) robot capsule axis starts in the cell frame [m].
        robot_p1: (F, R, 3) axis ends [m].
        robot_radius: (R,) radii [m].
        human_labels: H human segment names.
        human_p0: (F, H, 3) human capsule axis starts [m], NaN where untracked or unknown.
        human_p1: (F, H, 3) axis ends [m].
        human_radius: (F, H) radii [m] (grown over bridged gaps).
        closest: (F, 2, 3) closest points robot -> human [m], NaN without a human.
        distance: (F,) their surface distance [m], NaN without a human.
        pair: F labels ``"<robot capsule> - <human segment>"`` ("" without a human).
        ee_path: (K, 3) end-effector positions at every sample [m] (verifier), maybe empty.
        desired_path: (K, 3) ``x_des(s_k)`` [m], maybe empty.
        ee: (F, 3) end-effector position at each frame [m], maybe empty.
    """

    t: np.ndarray
    robot_labels: tuple[str, ...]
    robot_p0: np.ndarray
    robot_p1: np.ndarray
    robot_radius: np.ndarray
    human_labels: tuple[str, ...]
    human_p0: np.ndarray
    human_p1: np.ndarray
    human_radius: np.ndarray
    closest: np.ndarray
    distance: np.ndarray
    pair: tuple[str, ...]
    ee_path: np.ndarray
    desired_path: np.ndarray
    ee: np.ndarray


def _frame_indices(count: int, result: VerificationResult) -> np.ndarray:
    idx = np.unique(np.linspace(0, count - 1, min(count, MAX_FRAMES)).round().astype(int))
    series = result.series
    if series is not None and series.distance.size and np.isfinite(series.distance).any():
        k = int(np.nanargmin(np.nanmin(series.distance, axis=1)))
        if k < count:
            idx = np.unique(np.append(idx, k))
    return idx


def build_replay(result: VerificationResult) -> ReplayScene:
    """Rebuild the scene of a verified run from its run file and inputs.

    Raises:
        SsmcheckError: the run file or an input cannot be loaded.
    """
    from ssmcheck.cell import CellSettings
    from ssmcheck.human import load_human_trace
    from ssmcheck.robot.capsules import Capsule, capsule_endpoints_world, capsule_labels
    from ssmcheck.robot.catalog import NAMED_ROBOTS, named_robot_urdf
    from ssmcheck.robot.model import file_sha256, load_robot
    from ssmcheck.sim.approach import closest_pairs
    from ssmcheck.sim.run_file import read_run

    run = read_run(Path(result.run_path))
    meta = run.metadata
    for role, entry in (("human", meta.human), ("trajectory", meta.trajectory)):
        if file_sha256(entry.path) != entry.sha256:
            raise RunFileError(
                f"the {role} file changed since the run",
                file=entry.path,
                field=f"metadata.{role}.sha256",
                fix="re-run `ssmcheck simulate` to replay it",
            )
    urdf: str | Path = meta.urdf.path
    if not Path(urdf).is_file() and meta.robot.lower() in NAMED_ROBOTS:
        urdf = named_robot_urdf(meta.robot)[1]
    robot = load_robot(
        urdf, task_frame=meta.task_frame, base_pose=np.asarray(meta.base_pose), capsules=None
    )
    caps = [
        Capsule(c["link"], int(c["joint_id"]), np.array(c["p0"]), np.array(c["p1"]), c["radius"])
        for c in meta.capsules
    ]
    robot = robot.with_capsules(caps)
    table_t = run.table["t"].to_numpy(float)
    idx = _frame_indices(table_t.size, result)
    t = table_t[idx]
    r0, r1 = capsule_endpoints_world(robot, run.joint_matrix("q")[idx])
    r_radius = np.array([c.radius for c in caps], dtype=float)
    trace = load_human_trace(meta.human.path, **meta.human_options)
    policy = CellSettings.model_validate(meta.cell).gaps.policy()
    human = trace.sample(t, policy)
    h0, h1, h_radius = (np.array(a, dtype=float) for a in (human.p0, human.p1, human.radius))
    pairs = closest_pairs(r0, r1, r_radius, h0, h1, h_radius)
    labels = tuple(capsule_labels([c.link for c in caps]))
    pair = tuple(
        f"{labels[i]} - {trace.segments[j]}" if i >= 0 else ""
        for i, j in zip(pairs.robot, pairs.human, strict=True)
    )
    series = result.series
    empty = np.zeros((0, 3))
    ee_path = series.ee_position if series is not None else empty
    desired = series.desired_position if series is not None else empty
    ee = ee_path[idx] if len(ee_path) == table_t.size else empty
    return ReplayScene(
        t=t,
        robot_labels=labels,
        robot_p0=r0,
        robot_p1=r1,
        robot_radius=r_radius,
        human_labels=tuple(trace.segments),
        human_p0=h0,
        human_p1=h1,
        human_radius=h_radius,
        closest=np.stack([pairs.robot_point, pairs.human_point], axis=1),
        distance=pairs.distance,
        pair=pair,
        ee_path=np.asarray(ee_path, dtype=float),
        desired_path=np.asarray(desired, dtype=float),
        ee=np.asarray(ee, dtype=float),
    )


def _round(values: np.ndarray) -> list:
    """Nested lists rounded to 0.1 mm, NaN as null (JSON has no NaN)."""
    out = np.round(np.asarray(values, dtype=float), _DECIMALS).astype(object)
    out[~np.isfinite(np.asarray(values, dtype=float))] = None
    return out.tolist()


def scene_json(scene: ReplayScene) -> str:
    """The scene as the page's JSON (capsules as ``[x0, y0, z0, x1, y1, z1, r]``)."""
    robot = np.concatenate(
        [
            scene.robot_p0,
            scene.robot_p1,
            np.broadcast_to(scene.robot_radius[None, :, None], (*scene.robot_p0.shape[:2], 1)),
        ],
        axis=2,
    )
    human = np.concatenate([scene.human_p0, scene.human_p1, scene.human_radius[..., None]], axis=2)
    points = np.concatenate(
        [a.reshape(-1, 3) for a in (scene.robot_p0, scene.robot_p1, scene.human_p0, scene.human_p1)]
    )
    radius = max(float(np.nanmax(scene.robot_radius, initial=0.0)), 0.0)
    if scene.human_radius.size and np.isfinite(scene.human_radius).any():
        radius = max(radius, float(np.nanmax(scene.human_radius)))
    flat = points[np.isfinite(points).all(axis=1)]
    if scene.ee_path.size:
        flat = np.concatenate([flat, scene.ee_path, scene.desired_path])
    low, high = flat.min(axis=0) - radius, flat.max(axis=0) + radius
    data = {
        "t": _round(scene.t),
        "robot": _round(robot),
        "human": _round(human),
        "robot_labels": list(scene.robot_labels),
        "human_labels": list(scene.human_labels),
        "closest": _round(scene.closest),
        "distance": _round(scene.distance),
        "pair": list(scene.pair),
        "ee": _round(scene.ee),
        "ee_path": _round(scene.ee_path),
        "desired_path": _round(scene.desired_path),
        "range": [_round(low), _round(high)],
    }
    return json.dumps(data, separators=(",", ":")).replace("</", "<\\/")


@cache
def plotly_js() -> str:
    """plotly.js as shipped in the plotly wheel (read once)."""
    from importlib.resources import files

    text = (files("plotly") / "package_data" / "plotly.min.js").read_text(encoding="utf-8")
    return text.replace("</script", "<\\/script")


@cache
def replay_js() -> str:
    """The page script of the replay (``replay.js`` next to this module)."""
    from importlib.resources import files

    return (files("ssmcheck.report") / "replay.js").read_text(encoding="utf-8")


def _section(index: int, scene: ReplayScene) -> str:
    last = scene.t.size - 1
    return (
        f'<h3>3-D replay</h3><div class="replay" id="replay-{index}" data-frame="0">'
        f'<div class="replay-plot" style="height:520px"></div>'
        f'<p><button type="button" class="replay-play">Play</button> '
        f'<input type="range" class="replay-slider" min="0" max="{last}" step="1" value="0" '
        f'style="width:60%" aria-label="time"> <span class="replay-caption"></span></p>'
        f'<script type="application/json" class="replay-data">{scene_json(scene)}</script>'
        '<p class="note">Robot capsules (blue) posed at the logged joint positions, human '
        "capsules (orange) from the trace, closest pair (red), end-effector path (black) and "
        "desired path (grey, dashed). Drag the slider or press Play.</p></div>"
    )


def render_replays(results: list[VerificationResult] | tuple) -> tuple[str, list[str]]:
    """The ``<script>`` for the page head (empty without any replay) and one HTML section per
    result (a note where the replay cannot be built)."""
    sections = []
    for i, result in enumerate(results):
        try:
            scene = build_replay(result)
        except SsmcheckError as error:
            sections.append(f'<p class="note">No 3-D replay: {escape(str(error))}</p>')
            continue
        sections.append(_section(i, scene))
    if not any('class="replay"' in s for s in sections):
        return "", sections
    return f"<script>{plotly_js()}</script>\n<script>{replay_js()}</script>", sections
