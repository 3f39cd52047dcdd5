"""The hostile-input corpus of issue 11: bad inputs and faults for every input kind.

Each :class:`Case` builds its inputs in a fresh copy of a small, valid project (:func:`build`)
and returns the command line to run. The test (``test_hostile_corpus.py``) runs it in process
and asserts the exit code, one stderr line naming file, field and fix, no traceback, no file
written or changed, and that no 41-character window of :data:`SECRET` (planted in the offending
content) appears in any output. Cases that cannot be one-liners (a `check` whose scenario is
ERROR writes reports) set ``reports=True``: then the reports are scanned too.
"""

from __future__ import annotations

import os
import shutil
import socket
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

REPO = Path(__file__).resolve().parents[2]
SECRET = "ghp_Zq8XvL2mN4pR7tY1wK9bC3dF6hJ0sA5eU2iO8gT4yH7"  # 47 chars, never 41 in a row
EXCERPT_WINDOW = 41  # one more than the allowed excerpt (40 printable characters)

CHAIN_URDF = """<robot name="chain">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="{axis}"/>
    <limit lower="-2" upper="2" velocity="{velocity}" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/>
    <origin xyz="{tip}"/></joint>
  {extra}
</robot>
"""

PROJECT = """version: 1
robot: panda
scenarios:
  - trajectories: [trajectories/line.yaml]
    humans: [humans/nobody.csv]
    controller: nominal
"""


def leaked(text: str) -> bool:
    """True when ``text`` holds more than the allowed excerpt of :data:`SECRET`."""
    return any(
        SECRET[i : i + EXCERPT_WINDOW] in text for i in range(len(SECRET) - EXCERPT_WINDOW + 1)
    )


def urdf(axis: str = "0 0 1", velocity: str = "1", tip: str = "0.1 0 0", extra: str = "") -> str:
    """The two-joint test arm with one field replaced."""
    return CHAIN_URDF.format(axis=axis, velocity=velocity, tip=tip, extra=extra)


def build(root: Path) -> Path:
    """A valid project under ``root/proj``: trajectories, human traces, a URDF, a cell."""
    proj = root / "proj"
    (proj / "trajectories").mkdir(parents=True)
    (proj / "humans").mkdir()
    (proj / "robot").mkdir()
    shutil.copy(
        REPO / "trajectories" / "reel_insertion_panda.yaml", proj / "trajectories/line.yaml"
    )
    shutil.copy(REPO / "trajectories" / "dispense_bead_panda.yaml", proj / "trajectories/bead.yaml")
    shutil.copy(REPO / "trajectories" / "dispense_bead_panda.csv", proj / "trajectories")
    shutil.copy(REPO / "human_traces" / "nobody.csv", proj / "humans")
    raw = (REPO / "human_traces" / "raw" / "HumanRobotHandover_0.csv").read_bytes()
    (proj / "humans" / "vicon.csv").write_bytes(b"\n".join(raw.splitlines()[:40]) + b"\n")
    (proj / "robot" / "chain.urdf").write_text(urdf())
    (proj / "cell.yaml").write_text("ssm: {T_r: 0.15}\n")
    (proj / "ssmcheck.yaml").write_text(PROJECT)
    return proj


@dataclass(frozen=True)
class Case:
    """One hostile input: ``make(proj) -> argv``; the expected exit code and stderr parts."""

    id: str
    kind: str
    make: Callable[[Path], list[str]]
    code: int = 2
    needles: tuple[str, ...] = ()
    reports: bool = False
    skip_reason: str | None = field(default=None)


def _write(path: Path, text: str | bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def _edit(path: Path, old: str, new: str) -> Path:
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))
    return path


def simulate_argv(p: Path, *extra: str, out: str | None = None) -> list[str]:
    return [
        "simulate",
        "--robot",
        "panda",
        "--trajectory",
        str(p / "trajectories/line.yaml"),
        "--human",
        str(p / "humans/nobody.csv"),
        "--controller",
        "nominal",
        "-o",
        out or str(p / "out/run.parquet"),
        *extra,
    ]


# ------------------------------------------------------------------------------ trajectory
def _traj(p: Path, old: str, new: str) -> list[str]:
    return ["trajectory", "inspect", str(_edit(p / "trajectories/line.yaml", old, new))]


def _bead(p: Path, csv_text: str | bytes | None = None, ref: str | None = None) -> list[str]:
    if csv_text is not None:
        _write(p / "trajectories/dispense_bead_panda.csv", csv_text)
    if ref is not None:
        _edit(p / "trajectories/bead.yaml", "csv: dispense_bead_panda.csv", f"csv: {ref}")
    return ["trajectory", "inspect", str(p / "trajectories/bead.yaml")]


def _symlink(target: str | Path, link: Path) -> Path:
    link.parent.mkdir(parents=True, exist_ok=True)
    os.symlink(target, link)
    return link


TRAJECTORY = [
    Case(
        "traj-csv-proc-environ",
        "trajectory",
        lambda p: _bead(p, ref="/proc/self/environ"),
        needles=("bead.yaml", "path.csv", "special file"),
    ),
    Case(
        "traj-csv-dotdot-passwd",
        "trajectory",
        lambda p: _bead(p, ref="../../../../etc/passwd"),
        needles=("bead.yaml", "path.csv", "outside the project"),
    ),
    Case(
        "traj-csv-symlink-out",
        "trajectory",
        lambda p: (_symlink("/etc/hostname", p / "trajectories/out.csv"), _bead(p, ref="out.csv"))[
            1
        ],
        needles=("bead.yaml", "path.csv", "outside the project"),
    ),
    Case(
        "traj-csv-dev-zero",
        "trajectory",
        lambda p: _bead(p, ref="/dev/zero"),
        needles=("bead.yaml", "path.csv", "special file"),
    ),
    Case(
        "traj-csv-fifo",
        "trajectory",
        lambda p: (os.mkfifo(p / "trajectories/pipe.csv"), _bead(p, ref="pipe.csv"))[1],
        needles=("bead.yaml", "path.csv", "not a regular file"),
    ),
    Case(
        "traj-csv-secret-header",
        "trajectory",
        lambda p: _bead(p, f"{SECRET}\n0,0,0,0\n"),
        needles=("dispense_bead_panda.csv", "header", "columns are"),
    ),
    Case(
        "traj-csv-secret-cell",
        "trajectory",
        lambda p: _bead(p, f"t,x,y,z\n0,0,0,0\n1,{SECRET},0,0\n"),
        needles=("dispense_bead_panda.csv", "line 3", "not a number"),
    ),
    Case(
        "traj-csv-nul-bytes",
        "trajectory",
        lambda p: _bead(p, b"t,x,y,z\n" + b"\0" * 4096),
        needles=("dispense_bead_panda.csv", "NUL", "text CSV"),
    ),
    Case(
        "traj-csv-too-large",
        "trajectory",
        lambda p: (
            os.environ.__setitem__("SSMCHECK_LIMIT_TRAJECTORY_CSV", "1k"),
            _bead(p, "t,x,y,z\n" + "0,0,0,0\n" * 400),
        )[1],
        needles=("dispense_bead_panda.csv", "path.csv", "SSMCHECK_LIMIT_TRAJECTORY_CSV"),
    ),
    Case(
        "traj-csv-missing",
        "trajectory",
        lambda p: _bead(p, ref="absent.csv"),
        needles=("bead.yaml", "path.csv", "not found"),
    ),
    Case(
        "traj-yaml-secret-key",
        "trajectory",
        lambda p: _traj(p, "kind: position", f"{SECRET}: 1\nkind: position"),
        needles=("line.yaml", "unknown key", "valid keys"),
    ),
    Case(
        "traj-yaml-secret-value",
        "trajectory",
        lambda p: _traj(p, "sdot_hat: 0.05", f"sdot_hat: {SECRET}"),
        needles=("line.yaml", "timing.sdot_hat"),
    ),
    Case(
        "traj-yaml-python-tag",
        "trajectory",
        lambda p: _traj(p, "sdot_hat: 0.05", "sdot_hat: !!python/object/apply:os.system [id]"),
        needles=("line.yaml", "invalid YAML", "fix the YAML"),
    ),
    Case(
        "traj-yaml-alias-bomb",
        "trajectory",
        lambda p: [
            "trajectory",
            "inspect",
            str(
                _write(
                    p / "trajectories/bomb.yaml",
                    "a: &a [x, x, x, x, x, x, x, x, x]\n"
                    + "".join(
                        f"{c}: &{c} [*{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}]\n"
                        for b, c in zip("abcdefgh", "bcdefghi", strict=True)
                    ),
                )
            ),
        ],
        needles=("bomb.yaml",),
    ),
    Case(
        "traj-yaml-duplicate-key",
        "trajectory",
        lambda p: _traj(p, "kind: position", "kind: position\nkind: pose"),
        needles=("line.yaml", "duplicated key 'kind'", "keep one"),
    ),
    Case(
        "traj-yaml-nan",
        "trajectory",
        lambda p: _traj(p, "[0.70, 0.00, 0.40]", "[.nan, 0.00, 0.40]"),
        needles=("line.yaml", "path.waypoints[1].position"),
    ),
    Case(
        "traj-yaml-not-utf8",
        "trajectory",
        lambda p: [
            "trajectory",
            "inspect",
            str(_write(p / "trajectories/latin.yaml", b"name: caf\xe9\n")),
        ],
        needles=("latin.yaml", "UTF-8"),
    ),
    Case(
        "traj-yaml-folder",
        "trajectory",
        lambda p: ["trajectory", "inspect", str(p / "trajectories")],
        needles=("trajectories", "folder"),
    ),
    Case(
        "traj-yaml-too-large",
        "trajectory",
        lambda p: [
            "trajectory",
            "inspect",
            str(_write(p / "trajectories/big.yaml", "#" * (5 << 20))),
        ],
        needles=("big.yaml", "larger than the limit", "SSMCHECK_LIMIT_TRAJECTORY"),
    ),
    Case(
        "traj-yaml-deep-nesting",
        "trajectory",
        lambda p: [
            "trajectory",
            "inspect",
            str(_write(p / "trajectories/deep.yaml", "a: " + "[" * 1100)),
        ],
        needles=("deep.yaml",),
    ),
    Case(
        "traj-sdot-hat-tiny",
        "trajectory-run",
        lambda p: (
            _edit(p / "trajectories/line.yaml", "sdot_hat: 0.05", "sdot_hat: 1e-9"),
            simulate_argv(p),
        )[1],
        needles=("line.yaml", "timing", "exceeds the limit", "SSMCHECK_LIMIT_SIM_TIME"),
    ),
]


# ------------------------------------------------------------------------------ human
def _human(p: Path, text: str | bytes, name: str = "bad.csv") -> list[str]:
    return ["human", "inspect", str(_write(p / "humans" / name, text))]


def _vicon(p: Path, line: int, new: str) -> list[str]:
    lines = (p / "humans/vicon.csv").read_text(encoding="utf-8-sig").splitlines()
    lines[line] = new
    return _human(p, "\n".join(lines) + "\n", "vicon_bad.csv")


def _vicon_frame(p: Path, frame: str) -> list[str]:
    lines = (p / "humans/vicon.csv").read_text(encoding="utf-8-sig").splitlines()
    cells = lines[10].split(",")
    cells[0] = frame
    lines[10] = ",".join(cells)
    return _human(p, "\n".join(lines) + "\n", "vicon_bad.csv")


HUMAN = [
    Case(
        "human-secret-first-line",
        "human",
        lambda p: _human(p, f"{SECRET}\n1,2,3\n"),
        needles=("bad.csv", "unrecognised human trace format", "canonical CSV"),
    ),
    Case(
        "human-secret-header",
        "human",
        lambda p: _human(p, f"t,{SECRET}.p0.x\n0,1\n"),
        needles=("bad.csv", "header"),
    ),
    Case(
        "human-secret-cell",
        "human",
        lambda p: _human(
            p, f"t,a.p0.x,a.p0.y,a.p0.z,a.p1.x,a.p1.y,a.p1.z,a.radius\n0,{SECRET},0,0,0,0,0,0.1\n"
        ),
        needles=("bad.csv", "line 2", "not a number"),
    ),
    Case(
        "human-dev-zero",
        "human",
        lambda p: ["human", "inspect", "/dev/zero"],
        needles=("/dev/zero", "special file"),
    ),
    Case(
        "human-proc-environ",
        "human",
        lambda p: ["human", "inspect", "/proc/self/environ"],
        needles=("/proc/self/environ", "special file"),
    ),
    Case(
        "human-fifo",
        "human",
        lambda p: (
            os.mkfifo(p / "humans/pipe.csv"),
            ["human", "inspect", str(p / "humans/pipe.csv")],
        )[1],
        needles=("pipe.csv", "not a regular file"),
    ),
    Case(
        "human-socket",
        "human",
        lambda p: (
            socket.socket(socket.AF_UNIX).bind(str(p / "humans/s.csv")),
            ["human", "inspect", str(p / "humans/s.csv")],
        )[1],
        needles=("s.csv", "not a regular file"),
    ),
    Case(
        "human-nul-bytes",
        "human",
        lambda p: _human(p, b"\0" * 100_000),
        needles=("bad.csv", "NUL bytes", "UTF-8 text"),
    ),
    Case(
        "human-too-large",
        "human",
        lambda p: (
            os.environ.__setitem__("SSMCHECK_LIMIT_HUMAN", "64k"),
            _human(p, "t\n" + "0.0\n" * 20_000),
        )[1],
        needles=("bad.csv", "larger than the limit", "SSMCHECK_LIMIT_HUMAN"),
    ),
    Case(
        "human-not-utf8",
        "human",
        lambda p: _human(p, b"t,\xff\xfe\n"),
        needles=("bad.csv", "UTF-8"),
    ),
    Case(
        "human-missing",
        "human",
        lambda p: ["human", "inspect", str(p / "humans/none.csv")],
        needles=("none.csv", "cannot read"),
    ),
    Case(
        "vicon-frame-1e9",
        "vicon",
        lambda p: _vicon_frame(p, "1000000000"),
        needles=("vicon_bad.csv", "Frame", "SSMCHECK_LIMIT_VICON_GAP"),
    ),
    Case(
        "vicon-frame-1e6",
        "vicon",
        lambda p: _vicon_frame(p, "1000000"),
        needles=("vicon_bad.csv", "Frame", "skips more than"),
    ),
    Case(
        "vicon-frame-overflow",
        "vicon",
        lambda p: _vicon_frame(p, "9" * 40),
        needles=("vicon_bad.csv", "Frame", "not a positive integer"),
    ),
    Case(
        "vicon-frame-secret",
        "vicon",
        lambda p: _vicon_frame(p, SECRET),
        needles=("vicon_bad.csv", "Frame", "not a positive integer"),
    ),
    Case(
        "vicon-rate-secret",
        "vicon",
        lambda p: _vicon(p, 1, SECRET),
        needles=("vicon_bad.csv", "frame rate"),
    ),
    Case(
        "vicon-units-secret",
        "vicon",
        lambda p: _vicon(p, 4, ",," + ",".join([SECRET] * 54)),
        needles=("vicon_bad.csv", "units"),
    ),
    Case(
        "vicon-columns-secret",
        "vicon",
        lambda p: _vicon(p, 3, f"Frame,Sub Frame,{SECRET}"),
        needles=("vicon_bad.csv", "line 4"),
    ),
    Case(
        "human-skeleton-proc",
        "human",
        lambda p: [
            "human",
            "inspect",
            str(p / "humans/vicon.csv"),
            "--skeleton",
            "/proc/self/environ",
        ],
        needles=("/proc/self/environ", "special file"),
    ),
    Case(
        "human-convert-onto-itself",
        "human",
        lambda p: [
            "human",
            "convert",
            str(p / "humans/nobody.csv"),
            str(p / "humans/nobody.csv"),
            "--force",
        ],
        needles=("nobody.csv",),
    ),
]


# ------------------------------------------------------------------------------ URDF
def _urdf(p: Path, text: str) -> list[str]:
    return ["robot", "inspect", str(_write(p / "robot/bad.urdf", text)), "--frame", "tip"]


URDF = [
    Case(
        "urdf-nan-origin",
        "urdf",
        lambda p: _urdf(p, urdf(tip="0.1 0 nan")),
        needles=("bad.urdf", "joint[tip_joint].origin.xyz", "finite"),
    ),
    Case(
        "urdf-inf-velocity",
        "urdf",
        lambda p: _urdf(p, urdf(velocity="inf")),
        needles=("bad.urdf", "joint[j1].limit.velocity", "finite"),
    ),
    Case(
        "urdf-secret-number",
        "urdf",
        lambda p: _urdf(p, urdf(tip=SECRET)),
        needles=("bad.urdf", "origin.xyz", "finite"),
    ),
    Case(
        "urdf-zero-axis",
        "urdf",
        lambda p: _urdf(p, urdf(axis="0 0 0")),
        needles=("bad.urdf", "joint[j1].axis.xyz", "non-zero axis"),
    ),
    Case(
        "urdf-mesh-missing",
        "urdf",
        lambda p: _urdf(
            p,
            urdf(
                extra='<link name="m"><collision><geometry><mesh filename="no/x.stl"/>'
                "</geometry></collision></link>"
            ),
        ),
        needles=("bad.urdf", "link[m].collision.mesh", "not found"),
    ),
    Case(
        "urdf-mesh-outside",
        "urdf",
        lambda p: _urdf(
            p,
            urdf(
                extra='<link name="m"><collision><geometry><mesh filename="/etc/hostname"/>'
                "</geometry></collision></link>"
            ),
        ),
        needles=("bad.urdf", "link[m].collision.mesh", "outside the project"),
    ),
    Case(
        "urdf-mesh-dev-zero",
        "urdf",
        lambda p: _urdf(
            p,
            urdf(
                extra='<link name="m"><collision><geometry><mesh filename="/dev/zero"/>'
                "</geometry></collision></link>"
            ),
        ),
        needles=("bad.urdf", "link[m].collision.mesh", "special file"),
    ),
    Case(
        "urdf-mesh-too-large",
        "urdf",
        lambda p: (
            _write(p / "robot/huge.stl", b"\0" * (2 << 20)),
            os.environ.__setitem__("SSMCHECK_LIMIT_MESH", "1M"),
            _urdf(
                p,
                urdf(
                    extra='<link name="m"><collision><geometry><mesh filename="huge.stl"/>'
                    "</geometry></collision></link>"
                ),
            ),
        )[2],
        needles=("bad.urdf", "link[m].collision.mesh", "SSMCHECK_LIMIT_MESH"),
    ),
    Case(
        "urdf-billion-laughs",
        "urdf",
        lambda p: _urdf(
            p,
            '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
            + "".join(
                f'<!ENTITY {c} "{("&" + b + ";") * 10}">'
                for b, c in zip("abcdefgh", "bcdefghi", strict=True)
            )
            + ']><robot name="x">&i;</robot>',
        ),
        needles=("bad.urdf",),
    ),
    Case(
        "urdf-external-entity",
        "urdf",
        lambda p: _urdf(
            p,
            '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
            '<robot name="x">&x;</robot>',
        ),
        needles=("bad.urdf",),
    ),
    Case(
        "urdf-secret-root",
        "urdf",
        lambda p: _urdf(p, f"<{SECRET}/>"),
        needles=("bad.urdf", "robot"),
    ),
    Case(
        "urdf-not-xml",
        "urdf",
        lambda p: _urdf(p, f"{SECRET}\n"),
        needles=("bad.urdf", "not valid XML"),
    ),
    Case(
        "urdf-nul-bytes",
        "urdf",
        lambda p: _urdf(p, b"<robot>\0\0</robot>"),
        needles=("bad.urdf", "NUL"),
    ),
    Case(
        "urdf-proc",
        "urdf",
        lambda p: ["robot", "inspect", "/proc/self/environ", "--frame", "tip"],
        needles=("/proc/", "URDF is a special file"),
    ),
    Case(
        "urdf-secret-joint-type",
        "urdf",
        lambda p: _urdf(p, urdf().replace('type="revolute"', f'type="{SECRET}"', 1)),
        needles=("bad.urdf", "type"),
    ),
]


# ------------------------------------------------------------------------------ cell
def _cell(p: Path, text: str | bytes | None = None, path: str | None = None) -> list[str]:
    return simulate_argv(p, "--cell", path or str(_write(p / "bad_cell.yaml", text)))


CELL = [
    Case(
        "cell-dev-zero",
        "cell",
        lambda p: _cell(p, path="/dev/zero"),
        needles=("/dev/zero", "special file"),
    ),
    Case(
        "cell-proc-environ",
        "cell",
        lambda p: _cell(p, path="/proc/self/environ"),
        needles=("/proc/self/environ", "special file"),
    ),
    Case(
        "cell-secret-key",
        "cell",
        lambda p: _cell(p, f"ssm: {{{SECRET}: 1}}\n"),
        needles=("bad_cell.yaml", "unknown key"),
    ),
    Case(
        "cell-secret-value",
        "cell",
        lambda p: _cell(p, f"ssm: {{T_r: {SECRET}}}\n"),
        needles=("bad_cell.yaml", "ssm.T_r"),
    ),
    Case(
        "cell-duplicate-key",
        "cell",
        lambda p: _cell(p, "ssm: {}\nssm: {}\n"),
        needles=("bad_cell.yaml", "duplicated key", "keep one"),
    ),
    Case(
        "cell-python-tag",
        "cell",
        lambda p: _cell(p, "ssm: !!python/name:os.system\n"),
        needles=("bad_cell.yaml", "invalid YAML"),
    ),
    Case(
        "cell-negative-period",
        "cell",
        lambda p: _cell(p, "control_period: -0.01\n"),
        needles=("bad_cell.yaml", "control_period"),
    ),
    Case(
        "cell-tiny-period",
        "cell",
        lambda p: _cell(p, "control_period: 1e-9\n"),
        needles=("control_period", "SSMCHECK_LIMIT_SIM_STEPS"),
    ),
    Case(
        "cell-too-large",
        "cell",
        lambda p: _cell(p, "#" * (5 << 20)),
        needles=("bad_cell.yaml", "larger than the limit", "SSMCHECK_LIMIT_YAML"),
    ),
]


# ------------------------------------------------------------------------------ project
def _project(p: Path, old: str, new: str, out: str = "out") -> list[str]:
    _edit(p / "ssmcheck.yaml", old, new)
    return ["check", str(p / "ssmcheck.yaml"), "--out", str(p / out)]


PROJECT_CASES = [
    Case(
        "project-duplicate-robot",
        "project",
        lambda p: _project(p, "robot: panda", "robot: panda\nrobot: ur10"),
        needles=("ssmcheck.yaml", "duplicated key 'robot'", "keep one"),
    ),
    Case(
        "project-glob-root",
        "project",
        lambda p: _project(p, "humans/nobody.csv", "/**/*.csv"),
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "outside the project"),
    ),
    Case(
        "project-glob-dotdot",
        "project",
        lambda p: _project(p, "humans/nobody.csv", "../../**/*.csv"),
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "outside the project"),
    ),
    Case(
        "project-glob-dotdot-after-wildcard",
        "project",
        lambda p: _project(p, "humans/nobody.csv", "humans/*/../../../*.csv"),
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "'..' after a wildcard"),
    ),
    Case(
        "project-human-passwd",
        "project",
        lambda p: _project(p, "humans/nobody.csv", "/etc/passwd"),
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "outside the project"),
    ),
    Case(
        "project-human-proc",
        "project",
        lambda p: _project(p, "humans/nobody.csv", "/proc/self/environ"),
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "special file"),
    ),
    Case(
        "project-robot-outside",
        "project",
        lambda p: _project(p, "robot: panda", "robot: /etc/hostname"),
        needles=("ssmcheck.yaml", "robot", "outside the project"),
    ),
    Case(
        "project-robot-secret",
        "project",
        lambda p: _project(p, "robot: panda", f"robot: {SECRET}"),
        needles=("ssmcheck.yaml", "robot", "neither a robot name"),
    ),
    Case(
        "project-symlink-out",
        "project",
        lambda p: (
            _symlink("/etc", p / "humans/etc"),
            _project(p, "humans/nobody.csv", "humans/etc/passwd"),
        )[1],
        needles=("ssmcheck.yaml", "scenarios.0.humans.0", "outside the project"),
    ),
    Case(
        "project-transform-list",
        "project",
        lambda p: _project(
            p, "controller: nominal", "controller: nominal\n    human_options: {transform: [1, 2]}"
        ),
        needles=(
            "ssmcheck.yaml",
            "scenarios.0.human_options.transform",
            "expected a YAML file path",
        ),
    ),
    Case(
        "project-skeleton-mapping",
        "project",
        lambda p: _project(
            p, "controller: nominal", "controller: nominal\n    human_options: {skeleton: {a: 1}}"
        ),
        needles=(
            "ssmcheck.yaml",
            "scenarios.0.human_options.skeleton",
            "expected a YAML file path",
        ),
    ),
    Case(
        "project-transform-outside",
        "project",
        lambda p: _project(
            p,
            "controller: nominal",
            "controller: nominal\n    human_options: {transform: /etc/hostname}",
        ),
        needles=("ssmcheck.yaml", "scenarios.0.human_options.transform", "outside the project"),
    ),
    Case(
        "project-allow-paths-missing",
        "project",
        lambda p: _project(p, "version: 1", "version: 1\nallow_paths: [../nowhere]"),
        needles=("ssmcheck.yaml", "allow_paths.0", "not a folder"),
    ),
    Case(
        "project-secret-key",
        "project",
        lambda p: _project(p, "version: 1", f"version: 1\n{SECRET}: 1"),
        needles=("ssmcheck.yaml", "unknown key", "top-level keys"),
    ),
    Case(
        "project-alias-bomb",
        "project",
        lambda p: [
            "check",
            str(
                _write(
                    p / "ssmcheck.yaml",
                    "a: &a [x, x, x, x, x, x, x, x, x]\n"
                    + "".join(
                        f"{c}: &{c} [*{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}, *{b}]\n"
                        for b, c in zip("abcdefgh", "bcdefghi", strict=True)
                    ),
                )
            ),
            "--out",
            str(p / "out"),
        ],
        needles=("ssmcheck.yaml",),
    ),
    Case(
        "project-out-read-only",
        "project",
        lambda p: (
            (p / "ro").mkdir(),
            os.chmod(p / "ro", 0o555),
            ["check", str(p / "ssmcheck.yaml"), "--out", str(p / "ro" / "reports")],
        )[2],
        needles=("reports", "--out", "cannot write"),
    ),
    Case(
        "project-out-is-a-file",
        "project",
        lambda p: ["check", str(p / "ssmcheck.yaml"), "--out", str(p / "cell.yaml")],
        needles=("cell.yaml", "--out", "cannot write"),
    ),
    Case(
        "project-scenario-error-secret-csv",
        "project",
        lambda p: (
            _write(p / "trajectories/dispense_bead_panda.csv", f"{SECRET}\n"),
            _project(p, "trajectories/line.yaml", "trajectories/bead.yaml"),
        )[1],
        needles=("dispense_bead_panda.csv",),
        reports=True,
    ),
    Case(
        "project-scenario-error-proc-csv",
        "project",
        lambda p: (
            _edit(
                p / "trajectories/bead.yaml",
                "csv: dispense_bead_panda.csv",
                "csv: /proc/self/environ",
            ),
            _project(p, "trajectories/line.yaml", "trajectories/bead.yaml"),
        )[1],
        needles=("bead.yaml", "special file"),
        reports=True,
    ),
]


# ------------------------------------------------------------------------------ run file
def _run(p: Path, data: bytes | None = None, table: pa.Table | None = None) -> list[str]:
    path = p / "run.parquet"
    if table is not None:
        pq.write_table(table, path)
    else:
        _write(path, data or b"")
    return ["verify", str(path)]


RUN = [
    Case("run-empty", "run", lambda p: _run(p, b""), needles=("run.parquet", "Parquet")),
    Case(
        "run-secret-bytes",
        "run",
        lambda p: _run(p, SECRET.encode() * 10),
        needles=("run.parquet", "Parquet"),
    ),
    Case(
        "run-truncated",
        "run",
        lambda p: _run(p, (pa.BufferOutputStream(), None)[1] or _parquet_bytes()[:-100]),
        needles=("run.parquet", "Parquet"),
    ),
    Case(
        "run-no-metadata",
        "run",
        lambda p: _run(p, table=pa.table({"t": [0.0]})),
        needles=("run.parquet", "metadata", "ssmcheck simulate"),
    ),
    Case(
        "run-secret-version",
        "run",
        lambda p: _run(
            p,
            table=pa.table({"t": [0.0]}).replace_schema_metadata(
                {"ssmcheck": f'{{"schema_version": "{SECRET}"}}'}
            ),
        ),
        needles=("run.parquet", "metadata.schema_version"),
    ),
    Case(
        "run-metadata-not-json",
        "run",
        lambda p: _run(
            p, table=pa.table({"t": [0.0]}).replace_schema_metadata({"ssmcheck": SECRET})
        ),
        needles=("run.parquet", "metadata", "JSON"),
    ),
    Case(
        "run-dev-zero", "run", lambda p: ["verify", "/dev/zero"], needles=("/dev/zero", "special")
    ),
    Case(
        "run-too-large",
        "run",
        lambda p: (os.environ.__setitem__("SSMCHECK_LIMIT_RUN", "1k"), _run(p, b"x" * 4096))[1],
        needles=("run.parquet", "SSMCHECK_LIMIT_RUN"),
    ),
]


def _parquet_bytes() -> bytes:
    sink = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pandas(pd.DataFrame({"t": range(1000)})), sink)
    return sink.getvalue().to_pybytes()


# ------------------------------------------------------------------------------ CLI options
CLI = [
    Case(
        "cli-missing-argument",
        "cli",
        lambda p: ["simulate", "--robot"],
        needles=("--robot", "requires an argument", "--help"),
    ),
    Case("cli-unknown-command", "cli", lambda p: ["frobnicate"], needles=("frobnicate", "--help")),
    Case(
        "cli-unknown-option",
        "cli",
        lambda p: ["human", "inspect", "--bogus", "x"],
        needles=("--bogus", "--help"),
    ),
    Case(
        "cli-secret-option-value",
        "cli",
        lambda p: ["check", "--jobs", SECRET],
        needles=("--jobs", "--help"),
    ),
    Case(
        "cli-unknown-controller",
        "cli",
        lambda p: simulate_argv(p, "--controller", SECRET),
        needles=("--controller", "use one of"),
    ),
    Case(
        "cli-output-read-only",
        "cli",
        lambda p: (
            (p / "ro").mkdir(),
            os.chmod(p / "ro", 0o555),
            simulate_argv(p, out=str(p / "ro/run.parquet")),
        )[2],
        needles=("ro", "--output", "cannot write"),
    ),
    Case(
        "cli-output-is-input",
        "cli",
        lambda p: simulate_argv(p, "--force", out=str(p / "humans/nobody.csv")),
        needles=("nobody.csv", "--output", "refusing to overwrite"),
    ),
    Case(
        "cli-output-exists",
        "cli",
        lambda p: (_write(p / "out/run.parquet", b"old"), simulate_argv(p))[1],
        needles=("run.parquet", "--output", "--force"),
    ),
    Case(
        "cli-report-bad-format",
        "cli",
        lambda p: ["verify", str(p / "x.parquet"), "--report", f"{SECRET}:r.txt"],
        needles=("--report",),
    ),
    Case(
        "cli-limit-env-garbage",
        "cli",
        lambda p: (
            os.environ.__setitem__("SSMCHECK_LIMIT_HUMAN", "lots"),
            ["human", "inspect", str(p / "humans/nobody.csv")],
        )[1],
        needles=("SSMCHECK_LIMIT_HUMAN", "positive integer"),
    ),
]


# ------------------------------------------------------------------------------ baseline, capsules
def _gate(p: Path, baseline: str | bytes | None = None, path: str | None = None) -> list[str]:
    where = path or str(_write(p / "baseline.json", baseline or b""))
    return ["gate", str(p / "ssmcheck.yaml"), "--baseline", where, "--out", str(p / "out")]


def _capsules(p: Path, text: str | None = None, path: str | None = None) -> list[str]:
    where = path or str(_write(p / "capsules.yaml", text or ""))
    return ["robot", "inspect", "panda", "--capsules", where]


OTHER = [
    Case(
        "baseline-dev-zero",
        "project",
        lambda p: _gate(p, path="/dev/zero"),
        needles=("/dev/zero", "special file"),
    ),
    Case(
        "baseline-secret-json",
        "project",
        lambda p: _gate(p, f'{{"{SECRET}": [}}'),
        needles=("baseline.json", "invalid JSON", "--update-baseline"),
    ),
    Case(
        "baseline-not-utf8",
        "project",
        lambda p: _gate(p, b"\xff\xfe{}"),
        needles=("baseline.json", "invalid JSON"),
    ),
    Case(
        "baseline-too-large",
        "project",
        lambda p: (os.environ.__setitem__("SSMCHECK_LIMIT_JSON", "1k"), _gate(p, " " * 4096))[1],
        needles=("baseline.json", "SSMCHECK_LIMIT_JSON"),
    ),
    Case(
        "capsules-proc",
        "urdf",
        lambda p: _capsules(p, path="/proc/self/environ"),
        needles=("/proc/", "special file"),
    ),
    Case(
        "capsules-secret-link",
        "urdf",
        lambda p: _capsules(
            p, f"- {{link: {SECRET}, p0: [0, 0, 0], p1: [0, 0, 0.1], radius: 0.1}}\n"
        ),
        needles=("capsules.yaml", "unknown link"),
    ),
    Case(
        "capsules-python-tag",
        "urdf",
        lambda p: _capsules(p, "- !!python/object:os.system {}\n"),
        needles=("capsules.yaml", "not valid YAML"),
    ),
]


def _sweep(p: Path, text: str | None = None, path: str | None = None) -> list[str]:
    grid = path or str(_write(p / "sweep.yaml", text or ""))
    return ["sweep", str(p / "ssmcheck.yaml"), "--grid", grid, "--out", str(p / "out")]


URDF_PARSER = [
    Case(
        "urdf-two-values-for-xyz",
        "urdf",
        lambda p: _urdf(p, urdf(tip="1 2")),
        needles=("bad.urdf", "joint[tip_joint].origin.xyz", "3 finite number"),
    ),
    Case(  # refused by urdfdom itself: its C++ lines are captured, the first one is quoted
        "urdf-revolute-without-limit",
        "urdf",
        lambda p: _urdf(
            p, urdf().replace('<limit lower="-2" upper="2" velocity="1" effort="1"/>', "")
        ),
        needles=("bad.urdf", "does not specify limits", "fix the URDF"),
    ),
]

SWEEP = [
    Case(
        "sweep-grid-dev-zero",
        "project",
        lambda p: _sweep(p, path="/dev/zero"),
        needles=("/dev/zero", "special file"),
    ),
    Case(
        "sweep-grid-duplicate-key",
        "project",
        lambda p: _sweep(p, "grid: {cell.ssm.T_r: [0.2]}\ngrid: {}\n"),
        needles=("sweep.yaml", "duplicated key 'grid'", "keep one"),
    ),
    Case(
        "sweep-grid-secret-key",
        "project",
        lambda p: _sweep(p, f"{SECRET}: 1\n"),
        needles=("sweep.yaml", "unknown key"),
    ),
]

CASES: list[Case] = [
    *TRAJECTORY,
    *HUMAN,
    *URDF,
    *CELL,
    *PROJECT_CASES,
    *RUN,
    *CLI,
    *OTHER,
    *SWEEP,
    *URDF_PARSER,
]
