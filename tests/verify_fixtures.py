"""Runs built by hand for the verifier's tests (no simulator involved).

A *clean run* is the Panda following the bundled reel-insertion trajectory (straight line
(0.40, 0, 0.40) -> (0.70, 0, 0.40) m at 0.05 m/s) by resolved-rate control computed here with
pinocchio: ``u_k = J^+ (t alpha_k sdot_hat + K_p e_k) + (I - J^+ J) z_k`` with the exact Euler
updates ``q_{k+1} = q_k + dt u_k`` and ``s_{k+1} = s_k + dt alpha_k sdot_hat``, the last step
shortened so that ``s`` lands on ``s_max``, and a final row with a zero command. The human is
a canonical CSV written here (one capsule, standing or walking, optionally with a gap).
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pinocchio as pin

from ssmcheck.cell import CellSettings
from ssmcheck.robot.model import load_robot
from ssmcheck.sim.run_file import InputFile, RunMetadata, write_run

REPO = Path(__file__).resolve().parents[1]
REEL_YAML = REPO / "trajectories" / "reel_insertion_panda.yaml"
START = np.array([0.40, 0.0, 0.40])  # [m] first waypoint of the reel insertion
END = np.array([0.70, 0.0, 0.40])  # [m] last waypoint
SPEED = 0.05  # [m/s] its constant nominal speed
Q0 = np.array([0.0, -0.4269514441, 0.0, -2.301399793, 0.0, 1.765771976, 0.785])  # [rad]
DT = 0.01  # [s]
K_P = 5.0  # [1/s] path-error gain of the hand-made controller


def sha256(path: Path) -> str:
    """SHA-256 of a file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def panda():
    """The Panda with fitted capsules (cached)."""
    return load_robot("panda")


@dataclass(frozen=True)
class Human:
    """One capsule ``p0 -> p1`` of radius ``radius`` moving at ``velocity`` [m/s]."""

    p0: tuple[float, float, float] = (0.55, -0.9, 0.0)  # [m]
    p1: tuple[float, float, float] = (0.55, -0.9, 1.4)  # [m]
    radius: float = 0.2  # [m]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m/s]
    rate: float = 100.0  # [Hz]
    duration: float = 8.0  # [s]
    gap: tuple[float, float] | None = None  # blank rows for t in [start, end] [s]


def write_segments_csv(
    path: Path, t: np.ndarray, segments: dict[str, tuple[np.ndarray, np.ndarray, float]]
) -> Path:
    """Write a canonical human CSV (format: ``human_traces/README.md``).

    Args:
        path: target file.
        t: (T,) frame times [s].
        segments: name -> ``(p0 (T, 3), p1 (T, 3), radius)`` [m]; NaN rows are untracked.
    """
    fields = ("p0.x", "p0.y", "p0.z", "p1.x", "p1.y", "p1.z", "radius")
    header = ["t"] + [f"{name}.{f}" for name in segments for f in fields]
    lines = [",".join(header)]
    for i, ti in enumerate(t):
        cells = [repr(float(ti))]
        for p0, p1, radius in segments.values():
            ends = np.concatenate([p0[i], p1[i]])
            cells += [""] * 6 if np.isnan(ends).any() else [repr(float(x)) for x in ends]
            cells.append(repr(float(radius)))
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_human_csv(path: Path, human: Human = Human()) -> Path:
    """Write the one-capsule human ``human`` as a canonical CSV."""
    n = int(round(human.duration * human.rate)) + 1
    t = np.arange(n) / human.rate
    shift = t[:, None] * np.array(human.velocity)[None, :]
    p0 = np.array(human.p0)[None, :] + shift
    p1 = np.array(human.p1)[None, :] + shift
    if human.gap is not None:
        lost = (t >= human.gap[0]) & (t <= human.gap[1])
        p0[lost] = np.nan
        p1[lost] = np.nan
    return write_segments_csv(path, t, {"torso": (p0, p1, human.radius)})


@dataclass(frozen=True)
class HandRun:
    """A run built by hand: where it lies, its table and metadata, and its inputs."""

    path: Path
    table: pd.DataFrame
    metadata: RunMetadata
    trajectory: Path
    human: Path

    def write(self, table: pd.DataFrame | None = None, **changes) -> Path:
        """Write (a variant of) the run to ``self.path``; ``changes`` update the metadata."""
        meta = self.metadata.model_copy(update=changes) if changes else self.metadata
        write_run(self.path, self.table if table is None else table, meta)
        return self.path


def resolved_rate(
    robot,
    *,
    nullspace: Callable[[float, np.ndarray], np.ndarray] | None = None,
    offset: Callable[[float], np.ndarray] | None = None,
    stop: tuple[float, float] | None = None,
    pose: bool = False,
    turn: Callable[[float], np.ndarray] | None = None,
    speed: float = SPEED,
    dt: float = DT,
) -> dict[str, np.ndarray]:
    """Follow the reel-insertion line with resolved-rate control (see module docstring).

    Args:
        robot: the Panda.
        nullspace: ``z(t, q)`` [rad/s] projected into the null space of the task Jacobian.
        offset: ``delta(t)`` [m] added to the tracked target (to inject a path error).
        stop: ``(t0, t1)`` [s]: command exactly ``u = 0, alpha = 0`` for ``t0 <= t <= t1``.
        pose: also hold the start orientation (pose task, 6-D resolved rate).
        turn: ``phi(t)`` [rad] rotation vector applied to the held orientation (pose only).
        speed: nominal path speed [m/s].
        dt: control period [s].

    Returns:
        ``t, s, alpha`` (K,), ``q, u`` (K, 7), one row per sample, final row zero command.
    """
    model, data = robot.model, robot.model.createData()
    frame = robot.task_frame_id
    length = float(np.linalg.norm(END - START))
    tangent = (END - START) / length
    pin.framesForwardKinematics(model, data, Q0)
    R0 = data.oMf[frame].rotation.copy()
    q, s, t = Q0.copy(), 0.0, 0.0
    rows: dict[str, list] = {"t": [], "s": [], "alpha": [], "q": [], "u": []}
    while True:
        pin.framesForwardKinematics(model, data, q)
        x = data.oMf[frame].translation
        target = START + s * tangent + (offset(t) if offset is not None else 0.0)
        alpha = min(1.0, (length - s) / (dt * speed))
        done = alpha <= 0.0
        if done or (stop is not None and stop[0] <= t <= stop[1]):
            alpha, u = 0.0, np.zeros(7)
        else:
            J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
            v = tangent * alpha * speed + K_P * (target - x)
            if pose:
                R_target = pin.exp3(turn(t) if turn is not None else np.zeros(3)) @ R0
                v = np.concatenate([v, K_P * pin.log3(R_target @ data.oMf[frame].rotation.T)])
            else:
                J = J[:3]
            J_pinv = np.linalg.pinv(J)
            u = J_pinv @ v
            if nullspace is not None:
                u = u + (np.eye(7) - J_pinv @ J) @ nullspace(t, q)
        for key, value in (("t", t), ("s", s), ("alpha", alpha), ("q", q.copy()), ("u", u)):
            rows[key].append(value)
        if done:
            break
        q = q + dt * u
        s = min(length, s + dt * alpha * speed)
        t = len(rows["t"]) * dt
    return {k: np.array(v) for k, v in rows.items()}


def table_from(robot, samples: dict[str, np.ndarray]) -> pd.DataFrame:
    """Run table with the required columns (and no logged SSM values)."""
    columns: dict[str, np.ndarray | list] = {
        "t": samples["t"],
        "s": samples["s"],
        "alpha": samples["alpha"],
    }
    for i, joint in enumerate(robot.joint_names):
        columns[f"q.{joint}"] = samples["q"][:, i]
    for i, joint in enumerate(robot.joint_names):
        columns[f"u.{joint}"] = samples["u"][:, i]
    columns["solver_status"] = ["ok"] * len(samples["t"])
    columns["solve_time"] = np.zeros(len(samples["t"]))
    return pd.DataFrame(columns)


def metadata_for(
    robot, trajectory: Path, human: Path, *, dt: float = DT, cell: CellSettings | None = None
) -> RunMetadata:
    """Run metadata naming the inputs, with their SHA-256."""
    labels = _labels([c.link for c in robot.capsules])
    return RunMetadata(
        tool_version="test",
        controller="hand",
        status="complete",
        dt=dt,
        robot="panda",
        task_frame=robot.task_frame,
        joint_names=list(robot.joint_names),
        base_pose=np.eye(4).tolist(),
        joint_limits={
            j: [float(robot.q_min[i]), float(robot.q_max[i]), float(robot.qdot_max[i])]
            for i, j in enumerate(robot.joint_names)
        },
        capsules=[
            {
                "label": label,
                "link": c.link,
                "joint_id": int(c.joint_id),
                "p0": np.asarray(c.p0).tolist(),
                "p1": np.asarray(c.p1).tolist(),
                "radius": float(c.radius),
            }
            for label, c in zip(labels, robot.capsules, strict=True)
        ],
        urdf=InputFile(path=str(robot.urdf_path), sha256=sha256(robot.urdf_path)),
        trajectory=InputFile(path=str(trajectory), sha256=sha256(trajectory)),
        human=InputFile(path=str(human), sha256=sha256(human)),
        cell=(cell or CellSettings(control_period=dt)).model_dump(mode="json"),
        tolerances={"tol_p": 1e-3, "tol_o": 0.01, "tol_v": 1e-3},
        nominal_duration=float(np.linalg.norm(END - START)) / SPEED,
        scenario="hand",
    )


def _labels(links: list[str]) -> list[str]:
    return [
        link if links.count(link) == 1 else f"{link}#{links[:i].count(link)}"
        for i, link in enumerate(links)
    ]


def write_trajectory(path: Path, speed: float = SPEED, pose: bool = False) -> Path:
    """The bundled reel insertion, copied; at another nominal speed [m/s] if asked; as a pose
    task holding the start orientation FK(Q0) if ``pose``."""
    text = REEL_YAML.read_text(encoding="utf-8")
    if speed != SPEED:
        text = text.replace(f"sdot_hat: {SPEED}", f"sdot_hat: {speed!r}")
        assert f"sdot_hat: {speed!r}" in text
    if pose:
        from scipy.spatial.transform import Rotation

        quat = Rotation.from_matrix(panda().task_pose(Q0).rotation).as_quat().tolist()
        text = text.replace("kind: position", "kind: pose")
        for point in ("[0.40, 0.00, 0.40]", "[0.70, 0.00, 0.40]"):
            assert point in text
            text = text.replace(point, f"{point}\n      orientation: {quat!r}")
    path.write_text(text, encoding="utf-8")
    return path


def build_run(
    tmp_path: Path,
    *,
    human: Human = Human(),
    name: str = "run.parquet",
    speed: float = SPEED,
    **motion,
) -> HandRun:
    """Write a hand-made run and its inputs (trajectory and human written into ``tmp_path``).

    ``motion`` goes to :func:`resolved_rate` (``nullspace``, ``offset``, ``stop``, ``pose``,
    ``turn``).
    """
    robot = panda()
    pose = bool(motion.get("pose", False))
    trajectory = tmp_path / f"reel_insertion_{speed!r}{'_pose' if pose else ''}.yaml"
    if not trajectory.exists():
        write_trajectory(trajectory, speed, pose)
    human_csv = write_human_csv(tmp_path / f"human_{name}.csv", human)
    table = table_from(robot, resolved_rate(robot, speed=speed, **motion))
    metadata = metadata_for(robot, trajectory, human_csv)
    metadata = metadata.model_copy(
        update={"nominal_duration": float(np.linalg.norm(END - START)) / speed}
    )
    run = HandRun(tmp_path / name, table, metadata, trajectory, human_csv)
    run.write()
    return run
