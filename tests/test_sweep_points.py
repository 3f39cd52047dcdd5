"""Sweep points: overrides validated as in the project file, content keys, speed scaling."""

from __future__ import annotations

import pytest
from sweep_cases import REPO, make_grid, make_project

from ssmcheck.errors import ProjectError
from ssmcheck.path import load_trajectory
from ssmcheck.project import load_project
from ssmcheck.sweep.compute import compute_point
from ssmcheck.sweep.grid import load_grid
from ssmcheck.sweep.points import build_points
from ssmcheck.sweep.speed_scale import scaled_trajectory, write_derived


def points(tmp_path, grid_text, **kw):
    """The points of ``grid_text`` over the tiny project (written once per test)."""
    project_file = tmp_path / "ssmcheck.yaml"
    if not project_file.exists():
        make_project(tmp_path, **kw)
    project = load_project(project_file)
    return build_points(project, load_grid(make_grid(tmp_path, grid_text)), tmp_path / "inputs")


def test_every_parameter_set_runs_every_scenario_with_its_settings(tmp_path):
    """2 T_r values x 2 traces = 4 points; each point's project carries its T_r [s]."""
    tasks = points(tmp_path, "grid: {cell.ssm.T_r: [0.15, 0.3]}\n")
    assert [(t.project.cell.ssm.T_r, t.human) for t in tasks] == [
        (0.15, "nobody"),
        (0.15, "elbow_hinder"),
        (0.3, "nobody"),
        (0.3, "elbow_hinder"),
    ]
    assert tasks[2].name == "short+nobody@mpc [cell.ssm.T_r=0.3]"
    assert len({t.key for t in tasks}) == 4


def test_controller_key_replaces_the_scenario_controller(tmp_path):
    """controller: [mpc, scaling] runs each trace with both, named @mpc and @scaling."""
    tasks = points(tmp_path, "grid: {controller: [mpc, scaling]}\n", humans=("nobody",))
    assert [(t.scenario.controller, t.name) for t in tasks] == [
        ("mpc", "short+nobody@mpc"),
        ("scaling", "short+nobody@scaling"),
    ]


def test_equal_effective_settings_share_one_key(tmp_path):
    """T_r 0.15 written as 0.150 and as the project's own value is one point, not three."""
    tasks = points(
        tmp_path, "points: [{cell.ssm.T_r: 0.15}, {cell.ssm.T_r: 0.150}]\n", humans=("nobody",)
    )
    assert len(tasks) == 1


def test_key_changes_with_any_input_file_or_setting(tmp_path):
    """A changed human trace byte, a changed weight, or a changed URDF-limit is a new key."""
    grid = "grid: {mpc.W_u: [0.1, 0.2]}\n"
    first = [t.key for t in points(tmp_path, grid, humans=("nobody",))]
    assert first[0] != first[1]
    trace = tmp_path / "human_traces" / "nobody.csv"
    trace.write_text(trace.read_text() + "\n")
    second = [t.key for t in points(tmp_path, grid, humans=("nobody",))]
    assert not set(first) & set(second)
    limits = [
        t.key
        for t in points(
            tmp_path, "grid: {joint_limits.panda_joint1.velocity: [1.0, 2.0]}\n", humans=("nobody",)
        )
    ]
    assert len(set(limits) | set(second)) == 4


def test_a_value_the_project_refuses_names_the_sweep_key(tmp_path):
    """T_r = -1 is refused by the cell rules; the error names sweep.yaml and grid.cell.ssm.T_r."""
    with pytest.raises(ProjectError) as caught:
        points(tmp_path, "grid: {cell.ssm.T_r: [0.15, -1]}\n")
    message = str(caught.value)
    assert message.startswith(f"{tmp_path / 'sweep.yaml'}: grid.cell.ssm.T_r: "), message
    assert "greater than or equal to 0" in message and "cell.ssm.T_r=-1" in message


def test_speed_scale_of_constant_timing(tmp_path):
    """0.03 m at 0.05 m/s x 2 = 0.1 m/s: nominal 0.3 s (hand calc), path unchanged."""
    make_project(tmp_path)
    path, files = scaled_trajectory(tmp_path / "trajectories" / "short.yaml", 2.0, tmp_path / "in")
    write_derived(files)
    scaled = load_trajectory(path)
    assert scaled.timing.nominal_duration == pytest.approx(0.03 / 0.1, rel=1e-9)
    assert scaled.path.length == pytest.approx(0.03, abs=1e-12)


def test_speed_scale_of_csv_timing(tmp_path):
    """The bundled 4 s dispensing CSV at x 2 takes 2 s; its samples are the same points."""
    original = REPO / "trajectories" / "dispense_bead_panda.yaml"
    path, files = scaled_trajectory(original, 2.0, tmp_path)
    write_derived(files)
    base, scaled = load_trajectory(original), load_trajectory(path)
    assert base.timing.nominal_duration == pytest.approx(4.0, rel=1e-9)
    assert scaled.timing.nominal_duration == pytest.approx(2.0, rel=1e-9)
    assert scaled.path.length == pytest.approx(base.path.length, rel=1e-12)


def test_speed_scale_of_toppra_timing(tmp_path):
    """Speed limits x k and accelerations x k^2 make the time-optimal profile k times faster."""
    original = REPO / "trajectories" / "curved_pose_panda.yaml"
    path, files = scaled_trajectory(original, 1.5, tmp_path)
    write_derived(files)
    base, scaled = load_trajectory(original), load_trajectory(path)
    assert scaled.timing.nominal_duration == pytest.approx(
        base.timing.nominal_duration / 1.5, rel=2e-3
    )


def test_speed_scale_must_be_positive(tmp_path):
    """trajectory.speed_scale 0 is refused, naming the key."""
    with pytest.raises(ProjectError, match=r"grid.trajectory.speed_scale: speed scale must be"):
        points(tmp_path, "grid: {trajectory.speed_scale: [0]}\n")


def test_a_point_with_a_broken_input_is_an_error_result(tmp_path):
    """A human trace that does not parse gives an ERROR result naming the file, not a crash."""
    tasks = points(tmp_path, "grid: {mpc.horizon: [8]}\n", humans=("nobody",))
    (tmp_path / "human_traces" / "nobody.csv").write_text("t,head.p0.x\nnot-a-number,1\n")
    outcome = compute_point(tasks[0])
    assert outcome.result.verdict == "ERROR"
    assert "nobody.csv" in outcome.result.messages[0]
    assert outcome.run_bytes == b""
