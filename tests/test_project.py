"""The project file ``ssmcheck.yaml``: validation errors and the scenario matrix."""

from __future__ import annotations

from pathlib import Path

import pytest

from ssmcheck.errors import ProjectError
from ssmcheck.project import bundled_project_path, load_project

REPO = Path(__file__).parents[1]


@pytest.fixture
def folder(tmp_path) -> Path:
    """A project folder with two trajectories and three human traces (contents unused)."""
    (tmp_path / "traj").mkdir()
    (tmp_path / "humans").mkdir()
    for name in ("b_line.yaml", "a_line.yaml"):
        (tmp_path / "traj" / name).write_text("version: 1\n")
    for name in ("walk.csv", "idle.csv", "reach.csv"):
        (tmp_path / "humans" / name).write_text("t\n0.0\n")
    return tmp_path


def write(folder: Path, text: str) -> Path:
    path = folder / "ssmcheck.yaml"
    path.write_text(text)
    return path


BASE = "robot: panda\nscenarios:\n  - trajectories: ['traj/*.yaml']\n    humans: ['humans/*.csv']\n"


def test_matrix_is_sorted_product_relative_to_project(folder, monkeypatch, tmp_path_factory):
    """2 trajectories x 3 humans = 6 scenarios, sorted, resolved against the project folder."""
    monkeypatch.chdir(tmp_path_factory.mktemp("elsewhere"))
    project = load_project(write(folder, BASE))
    names = [s.name for s in project.scenarios]
    assert names == [
        "a_line+idle@mpc",
        "a_line+reach@mpc",
        "a_line+walk@mpc",
        "b_line+idle@mpc",
        "b_line+reach@mpc",
        "b_line+walk@mpc",
    ]
    first = project.scenarios[0]
    assert first.trajectory == (folder / "traj" / "a_line.yaml").resolve()
    assert first.human == (folder / "humans" / "idle.csv").resolve()
    assert project.robot == "panda" and project.max_regression == 0.05
    assert project.mpc.horizon == 8 and project.cell.ssm.T_r == 0.15


def test_controllers_and_names(folder):
    """Groups without a controller use every project controller; a group name prefixes."""
    text = (
        "robot: panda\ncontrollers: [mpc, scaling]\nscenarios:\n"
        "  - trajectories: [traj/a_line.yaml]\n    humans: [humans/walk.csv]\n"
        "  - name: base\n    trajectories: [traj/a_line.yaml]\n    humans: [humans/walk.csv]\n"
        "    controller: nominal\n"
    )
    names = [s.name for s in load_project(write(folder, text)).scenarios]
    assert names == ["a_line+walk@mpc", "a_line+walk@scaling", "base.a_line+walk@nominal"]


def test_settings_are_applied(folder):
    """cell, mpc and gate sections reach the validated project."""
    text = BASE + "cell: {ssm: {T_r: 0.2}, control_period: 0.02}\nmpc: {horizon: 5}\n"
    text += "gate: {max_regression: 0.1}\n"
    project = load_project(write(folder, text))
    assert project.cell.ssm.T_r == 0.2 and project.cell.control_period == 0.02
    assert project.mpc.horizon == 5 and project.max_regression == 0.1


def test_unknown_top_level_key(folder):
    """An unknown key is named with the list of valid keys."""
    path = write(folder, BASE + "robott: ur5\n")
    with pytest.raises(ProjectError) as info:
        load_project(path)
    message = str(info.value)
    assert message.startswith(f"{path}: robott: unknown key (top-level keys are version, robot")
    assert "\n" not in message


def test_unknown_mpc_key(folder):
    """A misspelt MPC setting is named as mpc.<key> with the valid keys."""
    with pytest.raises(ProjectError, match=r"mpc\.horizn: unknown key \(mpc keys are horizon"):
        load_project(write(folder, BASE + "mpc: {horizn: 4}\n"))


def test_bad_mpc_value(folder):
    """horizon 0 is refused by MpcSettings and reported with the file."""
    path = write(folder, BASE + "mpc: {horizon: 0}\n")
    with pytest.raises(ProjectError, match=r"ssmcheck\.yaml: mpc\.horizon: horizon must be >= 1"):
        load_project(path)


def test_bad_cell_field(folder):
    """A negative reaction time is reported as cell.ssm.T_r."""
    path = write(folder, BASE + "cell: {ssm: {T_r: -1}}\n")
    with pytest.raises(ProjectError) as info:
        load_project(path)
    assert str(info.value).startswith(f"{path}: cell.ssm.T_r: Input should be greater than")


def test_unknown_cell_field(folder):
    """An unknown cell key is named with its full path."""
    with pytest.raises(ProjectError, match=r"cell\.ssm\.Tr: unknown key"):
        load_project(write(folder, BASE + "cell: {ssm: {Tr: 0.1}}\n"))


def test_empty_expansion_names_the_glob(folder):
    """A glob that matches nothing is an error naming the glob and its position."""
    text = "robot: panda\nscenarios:\n  - trajectories: ['traj/*.yaml']\n"
    text += "    humans: ['humans/*.csv', 'humans/nobody_*.csv']\n"
    path = write(folder, text)
    with pytest.raises(ProjectError) as info:
        load_project(path)
    assert str(info.value) == (
        f"{path}: scenarios.0.humans.1: glob 'humans/nobody_*.csv' matches no file "
        f"(paths and globs are relative to {folder.resolve()})"
    )


def test_bad_glob_type_and_empty_list(folder):
    """A glob that is not a string, or an empty list, is refused by field."""
    text = "robot: panda\nscenarios:\n  - trajectories: [[1]]\n    humans: ['humans/*.csv']\n"
    with pytest.raises(ProjectError, match=r"scenarios\.0\.trajectories\.0: Input should be"):
        load_project(write(folder, text))
    text = "robot: panda\nscenarios:\n  - trajectories: []\n    humans: ['humans/*.csv']\n"
    with pytest.raises(ProjectError, match=r"scenarios\.0\.trajectories: List should have"):
        load_project(write(folder, text))


def test_duplicate_scenario(folder):
    """The same trajectory x human x controller twice is refused with a fix."""
    text = BASE + "  - trajectories: [traj/a_line.yaml]\n    humans: [humans/walk.csv]\n"
    with pytest.raises(ProjectError, match=r"scenarios\.1: scenario 'a_line\+walk@mpc' appears"):
        load_project(write(folder, text))


def test_unknown_robot(folder):
    """A robot that is neither a catalog name nor a file lists the names."""
    with pytest.raises(ProjectError, match=r"robot: 'pandas' is neither .*use one of .*panda"):
        load_project(write(folder, BASE.replace("panda", "pandas")))


def test_urdf_relative_to_project(folder):
    """A URDF path is resolved against the project folder."""
    (folder / "arm.urdf").write_text("<robot name='x'/>")
    project = load_project(write(folder, BASE.replace("panda", "arm.urdf")))
    assert project.robot == str((folder / "arm.urdf").resolve())


def test_unknown_controller_and_bad_yaml(folder):
    """An unknown controller is a field error; broken YAML names the line.

    The unclosed ``[`` is detected at the end of the file, line 3.
    """
    with pytest.raises(ProjectError, match=r"controllers\.0: Input should be 'mpc'"):
        load_project(write(folder, BASE + "controllers: [pid]\n"))
    broken = r"ssmcheck\.yaml: line 3: invalid YAML \(fix the syntax\)"
    with pytest.raises(ProjectError, match=broken):
        load_project(write(folder, "robot: panda\nscenarios: [\n"))


def test_missing_file(tmp_path):
    """A missing project file is a one-line error."""
    with pytest.raises(ProjectError, match=r"nope\.yaml: cannot read file"):
        load_project(tmp_path / "nope.yaml")


def test_bundled_default_project():
    """The bundled default: Panda reel insertion x the three scripted human traces and the
    real handover recording, NMPC (the pick-and-place recording breaks v_h_max: not in the
    default project, see README)."""
    project = load_project(bundled_project_path())
    assert bundled_project_path() == (REPO / "ssmcheck.yaml").resolve()
    assert [s.name for s in project.scenarios] == [
        "reel_insertion_panda+nobody@mpc",
        "reel_insertion_panda+elbow_hinder@mpc",
        "reel_insertion_panda+ee_hinder@mpc",
        "reel_insertion_panda+handover_0@mpc",
    ]
    assert project.robot == "panda"


def test_tolerances_section(folder):
    """tolerances: tol_p [m] and tol_o [rad] reach the project; defaults are 1 mm and 0.01 rad;
    a misspelt key and a non-positive tolerance are refused naming the field."""
    assert load_project(write(folder, BASE)).tolerances == {"tol_p": 1e-3, "tol_o": 0.01}
    project = load_project(write(folder, BASE + "tolerances: {tol_p: 0.0005}\n"))
    assert project.tolerances == {"tol_p": 0.0005, "tol_o": 0.01}
    with pytest.raises(ProjectError, match=r"tolerances\.tol_q: unknown key"):
        load_project(write(folder, BASE + "tolerances: {tol_q: 0.1}\n"))
    with pytest.raises(ProjectError, match=r"tolerances\.tol_p: Input should be greater than 0"):
        load_project(write(folder, BASE + "tolerances: {tol_p: 0}\n"))


def test_joint_limit_overrides(folder):
    """joint_limits: per-joint lower/upper/velocity overrides reach the project as
    JointLimit values; an unknown key or a non-positive speed is refused."""
    text = BASE + "joint_limits: {panda_joint4: {upper: -1.85}, panda_joint1: {velocity: 1.0}}\n"
    limits = load_project(write(folder, text)).joint_limits
    assert limits["panda_joint4"].upper == -1.85 and limits["panda_joint4"].lower is None
    assert limits["panda_joint1"].velocity == 1.0
    with pytest.raises(ProjectError, match=r"joint_limits\.panda_joint4\.uper: unknown key"):
        load_project(write(folder, BASE + "joint_limits: {panda_joint4: {uper: 1}}\n"))
    with pytest.raises(ProjectError, match=r"joint_limits\.panda_joint1\.velocity"):
        load_project(write(folder, BASE + "joint_limits: {panda_joint1: {velocity: 0}}\n"))


def test_human_options_take_a_bag_frame_name(folder):
    """human_options.frame (ROS 2 bags: the TF root) is a frame name, not a file (issue 13)."""
    text = BASE + "    human_options: {frame: map}\n"
    project = load_project(write(folder, text))
    assert all(s.human_options == {"frame": "map"} for s in project.scenarios)
