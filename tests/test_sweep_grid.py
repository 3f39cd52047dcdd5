"""sweep.yaml: keys, cartesian product, listed points, and one-line errors."""

from __future__ import annotations

import pytest

from ssmcheck.errors import ProjectError
from ssmcheck.sweep.grid import load_grid


def write(tmp_path, text):
    path = tmp_path / "sweep.yaml"
    path.write_text(text)
    return path


def test_grid_is_the_cartesian_product_in_file_order(tmp_path):
    """2 x 3 values give 6 sets, the last key varying fastest (itertools.product order)."""
    grid = load_grid(
        write(tmp_path, "grid: {cell.ssm.T_r: [0.15, 0.3], mpc.horizon: [4, 8, 20]}\n")
    )
    assert grid.keys == ("cell.ssm.T_r", "mpc.horizon")
    assert [s.values for s in grid.parameter_sets] == [
        (("cell.ssm.T_r", t), ("mpc.horizon", h)) for t in (0.15, 0.3) for h in (4, 8, 20)
    ]
    assert grid.parameter_sets[0].label == "cell.ssm.T_r=0.15, mpc.horizon=4"


def test_listed_points_are_crossed_with_the_grid(tmp_path):
    """Two listed points x a 2-value grid = 4 sets; a listed point sets only its own keys."""
    grid = load_grid(
        write(
            tmp_path,
            "points:\n  - {cell.ssm.a_max: 3.0, cell.ssm.C: 0.05}\n  - {cell.ssm.a_max: 2.0}\n"
            "grid: {controller: [mpc, scaling]}\n",
        )
    )
    assert grid.keys == ("cell.ssm.a_max", "cell.ssm.C", "controller")
    labels = [s.label for s in grid.parameter_sets]
    assert labels == [
        "cell.ssm.a_max=3.0, cell.ssm.C=0.05, controller=mpc",
        "cell.ssm.a_max=3.0, cell.ssm.C=0.05, controller=scaling",
        "cell.ssm.a_max=2.0, controller=mpc",
        "cell.ssm.a_max=2.0, controller=scaling",
    ]
    assert grid.parameter_sets[2].without("controller").label == "cell.ssm.a_max=2.0"


@pytest.mark.parametrize(
    "key",
    [
        "cell.ssm.T_r",
        "cell.ssm.a_max",
        "cell.sensor_latency",
        "cell.gaps.v_h_max",
        "cell.robot_base.xyz",
        "mpc.horizon",
        "mpc.W_u",
        "tolerances.tol_p",
        "joint_limits.panda_joint4.upper",
        "robot",
        "controller",
        "trajectory.speed_scale",
    ],
)
def test_sweepable_keys_are_accepted(tmp_path, key):
    """Every documented kind of key is accepted."""
    assert load_grid(write(tmp_path, f"grid: {{{key}: [1]}}\n")).keys == (key,)


@pytest.mark.parametrize(
    ("text", "field", "words"),
    [
        ("grid: {cell.ssm.T_rr: [0.1]}\n", "grid.cell.ssm.T_rr", "not a sweepable key"),
        ("grid: {mpc.horizn: [8]}\n", "grid.mpc.horizn", "not a sweepable key"),
        ("grid: {cell.ssm.T_r.x: [8]}\n", "grid.cell.ssm.T_r.x", "not a sweepable key"),
        ("grid: {cell.ssm.T_r: []}\n", "grid.cell.ssm.T_r", "empty list of values"),
        ("grid: {cell.ssm.T_r: 0.15}\n", "grid.cell.ssm.T_r", "valid list"),
        ("grid: {}\n", "grid", "nothing to sweep"),
        ("gird: {cell.ssm.T_r: [1]}\n", "gird", "unknown key"),
        (
            "grid: {mpc.horizon: [8]}\npoints: [{mpc.horizon: 4}]\n",
            "points.0.mpc.horizon",
            "key also swept in grid:",
        ),
    ],
)
def test_bad_sweep_files_are_one_line_errors(tmp_path, text, field, words):
    """Each mistake names the sweep file and the field, on one line."""
    path = write(tmp_path, text)
    with pytest.raises(ProjectError) as caught:
        load_grid(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: {field}: "), message
    assert words in message and "\n" not in message
