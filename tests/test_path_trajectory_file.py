"""Tests of trajectory files: bundled ones and every error path (path.trajectory_file)."""

from __future__ import annotations

import hashlib
import textwrap
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from ssmcheck.errors import TrajectoryError
from ssmcheck.path.trajectory_file import load_trajectory
from ssmcheck.robot.model import load_robot

TRAJECTORIES = Path(__file__).parents[1] / "trajectories"

VALID = textwrap.dedent(
    """\
    task_frame: panda_hand_tcp
    kind: position
    q0: ik
    path:
      waypoints:
        - position: [0.40, 0.00, 0.40]
        - position: [0.70, 0.00, 0.40]
    timing:
      kind: constant
      sdot_hat: 0.05
    """
)

CSV_YAML = textwrap.dedent(
    """\
    task_frame: panda_hand_tcp
    kind: position
    q0: ik
    path:
      csv: path.csv
    """
)

GOOD_CSV = "t,x,y,z\n0.0,0.40,0.0,0.40\n0.5,0.45,0.01,0.40\n1.0,0.50,0.0,0.40\n"


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda", capsules=None)


def _fk(robot, q):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, np.asarray(q))
    return data.oMf[robot.task_frame_id]


def _write(tmp_path: Path, text: str, name: str = "task.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


# --------------------------------------------------------------------------- bundled files
def test_reel_insertion_is_the_papers_straight_insertion(panda):
    """Bundled reel insertion: position task on panda_hand_tcp, straight 0.30 m from
    (0.40, 0, 0.40) to (0.70, 0, 0.40), constant 0.05 m/s -> 6 s, and FK(q0) (pinocchio) on the
    first waypoint to 1e-8 m; start_configuration returns that q0."""
    trajectory = load_trajectory(TRAJECTORIES / "reel_insertion_panda.yaml")
    assert (trajectory.kind, trajectory.m, trajectory.task_frame) == (
        "position",
        3,
        "panda_hand_tcp",
    )
    assert trajectory.path.length == pytest.approx(0.30, abs=1e-12)
    assert_allclose(trajectory.path.position([0.0, 0.15]), [[0.4, 0, 0.4], [0.55, 0, 0.4]])
    assert trajectory.timing.kind == "constant"
    assert trajectory.timing.nominal_duration == pytest.approx(6.0, abs=1e-12)
    assert not trajectory.q0_from_ik
    assert np.linalg.norm(_fk(panda, trajectory.q0).translation - [0.40, 0.0, 0.40]) < 1e-8
    assert_allclose(trajectory.start_configuration(panda), trajectory.q0)
    data = (TRAJECTORIES / "reel_insertion_panda.yaml").read_bytes()
    assert trajectory.sha256 == hashlib.sha256(data).hexdigest()


def test_curved_pose_path_solves_q0_by_ik(panda):
    """Bundled curved pose path: m = 6, ~0.349 m (40° of a 0.5 m circle), 30° tool rotation
    about its axis, toppra timing at least length / max_speed; q0 by IK reaches the first pose
    to 1e-9 (pinocchio FK)."""
    trajectory = load_trajectory(TRAJECTORIES / "curved_pose_panda.yaml")
    assert trajectory.kind == "pose" and trajectory.q0 is None and trajectory.q0_from_ik
    assert trajectory.path.length == pytest.approx(0.5 * np.radians(40.0), rel=1e-4)
    start, end = trajectory.path.orientation([0.0, trajectory.path.length])
    assert np.degrees(np.linalg.norm(pin.log3(start.T @ end))) == pytest.approx(30.0, abs=1e-6)
    assert trajectory.timing.kind == "toppra"
    assert trajectory.timing.nominal_duration >= trajectory.path.length / 0.15
    q0 = trajectory.start_configuration(panda)
    pose = _fk(panda, q0)
    position, rotation = trajectory.start_pose()
    assert np.linalg.norm(pose.translation - position) < 1e-9
    assert np.linalg.norm(pin.log3(rotation.T @ pose.rotation)) < 1e-9


def test_timed_csv_example_keeps_its_times(panda):
    """Bundled timed CSV: 41 samples over 4 s; the nominal timing reaches every sample at its
    recorded time and the CSV's SHA-256 is recorded."""
    trajectory = load_trajectory(TRAJECTORIES / "dispense_bead_panda.yaml")
    assert trajectory.timing.kind == "csv"
    assert len(trajectory.path.waypoints) == 41
    assert trajectory.timing.nominal_duration == pytest.approx(4.0, abs=1e-12)
    assert_allclose(
        trajectory.timing.time_at(trajectory.path.waypoint_s), trajectory.csv_times, atol=1e-12
    )
    data = (TRAJECTORIES / "dispense_bead_panda.csv").read_bytes()
    assert trajectory.csv_sha256 == hashlib.sha256(data).hexdigest()
    q0 = trajectory.start_configuration(panda)
    assert np.linalg.norm(_fk(panda, q0).translation - [0.35, 0.0, 0.30]) < 1e-9


def test_csv_path_may_take_a_nominal_timing(tmp_path):
    """A CSV path with timing kind constant ignores the recorded times for the profile."""
    _write(tmp_path, GOOD_CSV, "path.csv")
    text = CSV_YAML + "timing:\n  kind: constant\n  sdot_hat: 0.1\n"
    trajectory = load_trajectory(_write(tmp_path, text))
    assert trajectory.timing.nominal_duration == pytest.approx(trajectory.path.length / 0.1)


# --------------------------------------------------------------------------- YAML errors
YAML_ERRORS = {
    "yaml syntax": (
        VALID.replace("kind: position", "kind: [position"),
        "invalid YAML",
        "line ",
    ),
    "unknown top-level key": (VALID + "speed: 3\n", "unknown key 'speed'", "speed"),
    "unknown waypoint key": (
        VALID.replace("[0.70, 0.00, 0.40]", "[0.70, 0.00, 0.40]\n      pos: 1"),
        "unknown key 'pos'",
        "path.waypoints[1].pos",
    ),
    "unknown timing key": (
        VALID + "  max_speed: 1\n",
        "unknown key 'max_speed' (valid keys here: kind, sdot_hat)",
        "timing.max_speed",
    ),
    "duplicated key": (
        VALID + "kind: pose\n",
        "duplicated key 'kind' (first at line 2)",
        "line 11, column 1",
    ),
    "missing task_frame": (
        VALID.replace("task_frame: panda_hand_tcp\n", ""),
        "required field is missing",
        "task_frame",
    ),
    "missing timing": (
        VALID.split("timing:")[0],
        "required for a waypoint path",
        "timing",
    ),
    "missing sdot_hat": (
        VALID.replace("  sdot_hat: 0.05\n", ""),
        "required field is missing",
        "timing.sdot_hat",
    ),
    "NaN position": (
        VALID.replace("[0.70, 0.00, 0.40]", "[0.70, .nan, 0.40]"),
        "finite number",
        "path.waypoints[1].position[1]",
    ),
    "number as text": (
        VALID.replace("[0.70, 0.00, 0.40]", "[0.70, '0.0', 0.40]"),
        "valid number",
        "path.waypoints[1].position[1]",
    ),
    "zero-length path": (
        VALID.replace("[0.70, 0.00, 0.40]", "[0.40, 0.00, 0.40]"),
        "zero length",
        "path.waypoints",
    ),
    "one waypoint": (
        VALID.replace("    - position: [0.70, 0.00, 0.40]\n", ""),
        "need at least 2 waypoints",
        "path.waypoints",
    ),
    "unnormalised quaternion": (
        VALID.replace("kind: position", "kind: pose")
        .replace("[0.40, 0.00, 0.40]", "[0.40, 0.00, 0.40]\n      orientation: [1, 0, 0, 0]")
        .replace("[0.70, 0.00, 0.40]", "[0.70, 0.00, 0.40]\n      orientation: [0.99, 0, 0, 0]"),
        "has norm 0.99, not 1 (tolerance 1e-06)",
        "path.waypoints[1].orientation",
    ),
    "mixed orientations": (
        VALID.replace("[0.70, 0.00, 0.40]", "[0.70, 0.00, 0.40]\n      orientation: [1, 0, 0, 0]"),
        "some waypoints have an orientation",
        "path.waypoints[1].orientation",
    ),
    "pose without orientation": (
        VALID.replace("kind: position", "kind: pose"),
        "needs an orientation on every waypoint",
        "path.waypoints",
    ),
    "bad q0 word": (VALID.replace("q0: ik", "q0: solve"), "the only word allowed is 'ik'", "q0"),
    "q0 with text": (
        VALID.replace("q0: ik", "q0: [0, a, 0]"),
        "entry 1 ('a') is not a number",
        "q0",
    ),
    "q0 NaN": (VALID.replace("q0: ik", "q0: [0, .nan, 0]"), "entry 1 is nan", "q0"),
    "bad kind": (VALID.replace("kind: position", "kind: joint"), "'position' or 'pose'", "kind"),
    "bad timing kind": (
        VALID.replace("kind: constant", "kind: fast"),
        "does not match any of the expected tags",
        "timing",
    ),
    "csv timing without csv": (
        VALID.replace("kind: constant\n  sdot_hat: 0.05", "kind: csv"),
        "timing kind 'csv' needs a timed CSV path",
        "timing.kind",
    ),
    "ik_seed with q0": (
        VALID.replace("q0: ik", "q0: [0, 0, 0, -1, 0, 1, 0]\nik_seed: [0, 0, 0, -1, 0, 1, 0]"),
        "ik_seed is only used with q0: ik",
        "ik_seed",
    ),
    "negative speed": (VALID.replace("0.05", "-0.05"), "greater than 0", "timing.sdot_hat"),
    "both waypoints and csv": (
        VALID.replace("path:\n", "path:\n  csv: x.csv\n"),
        "exactly one of 'waypoints' or 'csv'",
        "path",
    ),
    "top level list": ("- 1\n- 2\n", "expected a mapping", None),
    "empty file": ("", "the file is empty", None),
}


@pytest.mark.parametrize("case", sorted(YAML_ERRORS))
def test_yaml_errors_name_file_and_field(tmp_path, case):
    """Each malformed YAML raises one TrajectoryError line naming the file and the field."""
    text, message, field = YAML_ERRORS[case]
    path = _write(tmp_path, text)
    with pytest.raises(TrajectoryError) as raised:
        load_trajectory(path)
    error = raised.value
    rendered = str(error)
    assert "\n" not in rendered
    assert rendered.startswith(f"{path}: ")
    assert message in rendered, rendered
    if field is not None:
        assert error.field is not None and error.field.startswith(field), rendered


def test_missing_file_is_refused(tmp_path):
    """A path that does not exist gives 'cannot read trajectory file (No such file ...)'."""
    with pytest.raises(TrajectoryError, match="cannot read trajectory file .No such file"):
        load_trajectory(tmp_path / "absent.yaml")


# --------------------------------------------------------------------------- CSV errors
CSV_ERRORS = {
    "non-monotonic times": (
        "t,x,y,z\n0.0,0.4,0,0.4\n0.5,0.45,0,0.4\n0.4,0.5,0,0.4\n",
        "t = 0.4 s is not after the previous row's t = 0.5 s",
        "line 4, column t",
    ),
    "duplicated timestamp": (
        "t,x,y,z\n0.0,0.4,0,0.4\n0.5,0.45,0,0.4\n0.5,0.5,0,0.4\n",
        "is not after the previous row's",
        "line 4, column t",
    ),
    "NaN cell": (
        "t,x,y,z\n0.0,0.4,0,0.4\n0.5,nan,0,0.4\n",
        "not a finite number",
        "line 3, column x",
    ),
    "text cell": (
        "t,x,y,z\n0.0,0.4,0,0.4\n0.5,abc,0,0.4\n",
        "'abc' is not a number",
        "line 3, column x",
    ),
    "empty cell": ("t,x,y,z\n0.0,0.4,0,0.4\n0.5,,0,0.4\n", "empty cell", "line 3, column x"),
    "short row": ("t,x,y,z\n0.0,0.4,0,0.4\n0.5,0.45,0\n", "3 values, the header has 4", "line 3"),
    "unknown column": (
        "t,x,y,z,speed\n0,0.4,0,0.4,1\n1,0.5,0,0.4,1\n",
        "unknown column 'speed'",
        "line 1",
    ),
    "missing column": ("t,x,y\n0,0.4,0\n1,0.5,0\n", "missing column(s) z", "line 1"),
    "duplicated column": (
        "t,x,x,z\n0,0.4,0,0.4\n1,0.5,0,0.4\n",
        "'x' appears more than once",
        "line 1",
    ),
    "incomplete quaternion": (
        "t,x,y,z,qx,qy,qz\n0,0.4,0,0.4,0,0,0\n1,0.5,0,0.4,0,0,0\n",
        "incomplete quaternion: column(s) qw missing",
        "line 1",
    ),
    "unnormalised quaternion": (
        "t,x,y,z,qx,qy,qz,qw\n0,0.4,0,0.4,1,0,0,0\n1,0.5,0,0.4,1,0,0,0.01\n",
        "not 1 (tolerance 1e-06)",
        "line 3, columns qx qy qz qw",
    ),
    "repeated position": (
        "t,x,y,z\n0,0.4,0,0.4\n1,0.4,0,0.4\n2,0.5,0,0.4\n",
        "position repeats the previous row's",
        "line 3",
    ),
    "one row": ("t,x,y,z\n0,0.4,0,0.4\n", "1 data row(s)", None),
    "header only": ("t,x,y,z\n", "0 data row(s)", None),
    "empty": ("# nothing\n", "the CSV is empty", None),
}


@pytest.mark.parametrize("case", sorted(CSV_ERRORS))
def test_csv_errors_name_file_line_and_column(tmp_path, case):
    """Each malformed timed CSV raises one TrajectoryError line naming the CSV and the line
    (and column) at fault."""
    content, message, field = CSV_ERRORS[case]
    _write(tmp_path, content, "path.csv")
    with pytest.raises(TrajectoryError) as raised:
        load_trajectory(_write(tmp_path, CSV_YAML))
    rendered = str(raised.value)
    assert "\n" not in rendered
    assert rendered.startswith(f"{tmp_path / 'path.csv'}: ")
    assert message in rendered, rendered
    if field is not None:
        assert raised.value.field.startswith(field), rendered


def test_csv_comments_blank_lines_and_column_order(tmp_path):
    """Comment and blank lines are skipped and columns are taken by name in any order."""
    _write(tmp_path, "# exported\n\nz,t,y,x\n0.4,0,0,0.4\n\n0.4,1,0,0.5\n", "path.csv")
    trajectory = load_trajectory(_write(tmp_path, CSV_YAML))
    assert_allclose(trajectory.path.waypoints, [[0.4, 0, 0.4], [0.5, 0, 0.4]])
    assert trajectory.timing.nominal_duration == pytest.approx(1.0)


def test_missing_csv_is_refused(tmp_path):
    """A YAML that references a CSV that does not exist names the CSV and path.csv."""
    with pytest.raises(TrajectoryError) as raised:
        load_trajectory(_write(tmp_path, CSV_YAML))
    assert "not found" in str(raised.value) and raised.value.field == "path.csv"


# --------------------------------------------------------------------------- q0 against a robot
REEL_Q0 = "[0.0, -0.4269514441, 0.0, -2.301399793, 0.0, 1.765771976, 0.785]"


def test_q0_off_the_first_waypoint_is_refused(tmp_path, panda):
    """q0 with joint 1 turned by 0.1 rad moves the TCP ~4.6 cm off the first waypoint: the
    error names the file, field q0 and the measured error (tolerance 1 mm)."""
    text = VALID.replace("q0: ik", f"q0: {REEL_Q0.replace('[0.0,', '[0.1,', 1)}")
    trajectory = load_trajectory(_write(tmp_path, text))
    with pytest.raises(TrajectoryError) as raised:
        trajectory.start_configuration(panda)
    rendered = str(raised.value)
    assert rendered.startswith(f"{tmp_path / 'task.yaml'}: q0: q0 does not put 'panda_hand_tcp'")
    # The TCP is 0.40 m from the joint-1 axis: a 0.1 rad turn moves it 2 * 0.4 * sin(0.05) m.
    assert f"position error {2 * 0.4 * np.sin(0.05):.4g} m (tolerance 0.001)" in rendered


def test_q0_joint_count_mismatch_is_refused(tmp_path, panda):
    """Six values for the 7-joint Panda: error naming q0, both counts and the joint names."""
    trajectory = load_trajectory(
        _write(tmp_path, VALID.replace("q0: ik", "q0: [0, 0, 0, -1, 0, 1]"))
    )
    with pytest.raises(TrajectoryError) as raised:
        trajectory.start_configuration(panda)
    assert "q0: q0 has 6 values but robot 'panda' has 7 joints" in str(raised.value)
    assert "panda_joint7" in str(raised.value)


def test_q0_outside_the_joint_limits_is_refused(tmp_path, panda):
    """panda_joint4 = 0.5 rad is above its upper limit (-0.0698 rad): error names q0[3]."""
    text = VALID.replace("q0: ik", "q0: [0, 0, 0, 0.5, 0, 1, 0]")
    trajectory = load_trajectory(_write(tmp_path, text))
    with pytest.raises(TrajectoryError) as raised:
        trajectory.start_configuration(panda)
    assert raised.value.field == "q0[3]"
    assert "joint 'panda_joint4'" in str(raised.value)


def test_task_frame_mismatch_is_refused(tmp_path, panda):
    """A trajectory for frame panda_link8 on a robot loaded with panda_hand_tcp is refused."""
    text = VALID.replace("task_frame: panda_hand_tcp", "task_frame: panda_link8")
    trajectory = load_trajectory(_write(tmp_path, text))
    with pytest.raises(TrajectoryError) as raised:
        trajectory.start_configuration(panda)
    assert raised.value.field == "task_frame"
    assert "task_frame='panda_link8'" in str(raised.value)


def test_unreachable_first_pose_is_refused(tmp_path, panda):
    """q0: ik with the first waypoint 2 m away from the base: error names file and q0."""
    text = VALID.replace("[0.40, 0.00, 0.40]", "[2.00, 0.00, 0.40]")
    trajectory = load_trajectory(_write(tmp_path, text))
    with pytest.raises(TrajectoryError) as raised:
        trajectory.start_configuration(panda)
    assert str(raised.value).startswith(f"{tmp_path / 'task.yaml'}: q0: IK cannot reach")


def test_exponent_without_a_dot_is_accepted(tmp_path):
    """Issue 11: ``sdot_hat: 5e-2`` is 0.05 m/s (YAML 1.2); it was refused as a string.
    Nominal duration = 0.30 m / 0.05 m/s = 6 s, as with ``0.05``."""
    path = _write(tmp_path, VALID.replace("sdot_hat: 0.05", "sdot_hat: 5e-2"))
    assert "sdot_hat: 5e-2" in path.read_text()
    trajectory = load_trajectory(path)
    assert trajectory.timing.nominal_duration == pytest.approx(6.0, abs=1e-9)


def test_csv_outside_the_folder_is_refused(tmp_path):
    """Issue 11: ``csv: ../secret.csv`` (or /proc/self/environ) is refused naming the YAML and
    path.csv; the file outside is never read."""
    (tmp_path / "secret.csv").write_text("t,x,y,z\n0,0,0,0\n1,1,0,0\n")
    (tmp_path / "task").mkdir()
    for reference, message in (
        ("../secret.csv", "outside the project"),
        ("/proc/self/environ", "special file"),
    ):
        text = CSV_YAML.replace("csv: path.csv", f"csv: {reference}") + "timing:\n  kind: csv\n"
        path = _write(tmp_path / "task", text)
        with pytest.raises(TrajectoryError) as info:
            load_trajectory(path)
        assert str(info.value).startswith(f"{path}: path.csv: CSV '{reference}'"), info.value
        assert message in str(info.value)
