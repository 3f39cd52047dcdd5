"""Tests of ``ssmcheck trajectory inspect`` (ssmcheck.commands.trajectory)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ssmcheck.cli import app

TRAJECTORIES = Path(__file__).parents[1] / "trajectories"
runner = CliRunner()


def test_inspect_prints_length_duration_kind_frame_and_waypoints():
    """The table shows the reel insertion's 0.3 m, 6 s, position task, frame, both waypoints
    and the given q0; without --robot no IK residual is printed."""
    result = runner.invoke(
        app,
        ["trajectory", "inspect", str(TRAJECTORIES / "reel_insertion_panda.yaml")],
        env={"COLUMNS": "160"},
    )
    assert result.exit_code == 0, result.output
    for expected in (
        "0.300000 m",
        "6.0000 s",
        "position (m = 3)",
        "panda_hand_tcp",
        "[0.4000, 0.0000, 0.4000]",
        "[0.7000, 0.0000, 0.4000]",
        "-0.426951",
        "constant",
    ):
        assert expected in result.output, expected
    assert "position error" not in result.output


def test_inspect_json_lists_every_waypoint():
    """--json gives the machine-readable summary: length, duration, all 41 CSV waypoints with
    their times, and q0 still to be solved (no robot given)."""
    result = runner.invoke(
        app, ["trajectory", "inspect", str(TRAJECTORIES / "dispense_bead_panda.yaml"), "--json"]
    )
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    assert summary["task_kind"] == "pose" and summary["m"] == 6
    assert summary["timing"]["kind"] == "csv"
    assert summary["timing"]["nominal_duration"] == pytest.approx(4.0)
    assert len(summary["waypoints"]) == 41
    assert summary["waypoints"][-1]["t"] == pytest.approx(4.0)
    assert summary["csv"]["sha256"]
    assert summary["q0"] == {"source": "ik", "value": None}


def test_inspect_with_robot_solves_q0():
    """--robot panda on the curved pose path solves q0 by IK and reports residuals < 1e-9."""
    result = runner.invoke(
        app,
        [
            "trajectory",
            "inspect",
            str(TRAJECTORIES / "curved_pose_panda.yaml"),
            "--robot",
            "panda",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    q0 = json.loads(result.output)["q0"]
    assert q0["robot"] == "panda" and len(q0["value"]) == 7
    assert q0["position_error"] < 1e-9 and q0["orientation_error"] < 1e-9


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args], capture_output=True, text=True, timeout=120
    )


def test_bad_file_exits_2_with_one_line(tmp_path):
    """A trajectory with an unknown key: exit code 2, one 'error:' line on stderr naming file
    and field, no traceback."""
    bad = tmp_path / "bad.yaml"
    bad.write_text((TRAJECTORIES / "reel_insertion_panda.yaml").read_text() + "speed_limit: 1\n")
    result = _run("trajectory", "inspect", str(bad))
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"error: {bad}: speed_limit: unknown key 'speed_limit'")
    assert "Traceback" not in result.stderr
    assert result.stdout == ""


def test_q0_mismatch_with_robot_exits_2(tmp_path):
    """A q0 that misses the first waypoint, checked with --robot panda: exit code 2 and the
    measured position error on stderr."""
    text = (TRAJECTORIES / "reel_insertion_panda.yaml").read_text()
    shifted = tmp_path / "shifted.yaml"
    shifted.write_text(text.replace("[0.40, 0.00, 0.40]", "[0.40, 0.00, 0.45]"))
    result = _run("trajectory", "inspect", str(shifted), "--robot", "panda")
    assert result.returncode == 2, result.stderr
    assert f"error: {shifted}: q0: q0 does not put 'panda_hand_tcp'" in result.stderr
    assert "position error 0.05 m" in result.stderr
