"""Tests of the ``ssmcheck robot`` commands (inspect, list)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ssmcheck.cli import app
from ssmcheck.robot.catalog import named_robot_urdf

runner = CliRunner()


@pytest.fixture(autouse=True)
def cache_env(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Keep the capsule cache out of the user's home."""
    root = tmp_path_factory.getbasetemp() / "cli-cache"
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(root))
    return root


def run_module(*args: str) -> subprocess.CompletedProcess[str]:
    """Run ``python -m ssmcheck`` as a user would."""
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args],
        capture_output=True,
        text=True,
        env=os.environ.copy(),
        timeout=120,
    )


def test_inspect_panda_shows_seven_joints_and_the_capsules() -> None:
    """The table lists panda_joint1..7 with limits, the task frame and the 10 capsules."""
    result = runner.invoke(app, ["robot", "inspect", "panda"])
    assert result.exit_code == 0, result.output
    out = result.output
    for i in range(1, 8):
        assert f"panda_joint{i}" in out
    assert "-3.0718" in out and "-0.0698" in out  # joint 4 limits from the URDF
    assert "task frame: panda_hand_tcp" in out
    assert "Capsules (10)" in out
    for link in ("panda_link1", "panda_link7", "panda_hand", "panda_leftfinger"):
        assert link in out
    assert "panda_link0 " not in out  # the base gets no capsule
    assert "unbounded" not in out


def test_inspect_json_is_machine_readable() -> None:
    """--json gives the joints with the URDF limits and the capsules in link frames."""
    result = runner.invoke(app, ["robot", "inspect", "panda", "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    _, urdf = named_robot_urdf("panda")
    limits = {
        j.get("name"): j.find("limit")
        for j in ET.parse(urdf).getroot().findall("joint")
        if j.find("limit") is not None
    }
    assert [j["name"] for j in summary["joints"]] == [f"panda_joint{i}" for i in range(1, 8)]
    for joint in summary["joints"]:
        assert joint["lower"] == float(limits[joint["name"]].get("lower"))
        assert joint["upper"] == float(limits[joint["name"]].get("upper"))
        assert joint["velocity"] == float(limits[joint["name"]].get("velocity"))
    assert summary["task_frame"] == "panda_hand_tcp"
    assert summary["locked_joints"] == ["panda_finger_joint1", "panda_finger_joint2"]
    assert len(summary["capsules"]) == 10
    assert all(len(c["p0"]) == 3 and c["radius"] > 0 for c in summary["capsules"])


def test_inspect_frame_option_and_continuous_joints() -> None:
    """--frame selects the task frame; Kinova's continuous joints have null limits in JSON."""
    result = runner.invoke(app, ["robot", "inspect", "panda", "--frame", "panda_link8", "--json"])
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["task_frame"] == "panda_link8"
    result = runner.invoke(app, ["robot", "inspect", "kinova", "--json"])
    kinds = [(j["type"], j["lower"]) for j in json.loads(result.output)["joints"]]
    assert kinds.count(("continuous", None)) == 3
    text = runner.invoke(app, ["robot", "inspect", "kinova"]).output
    assert text.count("unbounded") == 6


def test_inspect_with_a_capsule_file(tmp_path: Path) -> None:
    """--capsules replaces the named link's capsule and shows it."""
    spec = tmp_path / "caps.yaml"
    spec.write_text("- {link: panda_link4, p0: [0, 0, -0.05], p1: [0, 0, 0.05], radius: 0.123}\n")
    result = runner.invoke(app, ["robot", "inspect", "panda", "--capsules", str(spec), "--json"])
    assert result.exit_code == 0, result.output
    link4 = [c for c in json.loads(result.output)["capsules"] if c["link"] == "panda_link4"]
    assert link4 == [
        {
            "link": "panda_link4",
            "joint": "panda_joint4",
            "p0": [0, 0, -0.05],
            "p1": [0, 0, 0.05],
            "radius": 0.123,
        }
    ]


def test_list_shows_the_named_robots() -> None:
    """`robot list` names panda, ur5, ur10 and kinova, all available offline."""
    result = runner.invoke(app, ["robot", "list"])
    assert result.exit_code == 0, result.output
    for name in ("panda", "ur5", "ur10", "kinova"):
        assert name in result.output
    rows = json.loads(runner.invoke(app, ["robot", "list", "--json"]).output)
    assert {r["name"] for r in rows} >= {"panda", "ur5", "ur10", "kinova"}
    assert all(r["available"] for r in rows)


def test_python_m_inspect_panda_exits_zero() -> None:
    """`python -m ssmcheck robot inspect panda` prints the joints and exits 0."""
    result = run_module("robot", "inspect", "panda")
    assert result.returncode == 0, result.stderr
    assert "panda_joint7" in result.stdout and "Capsules (10)" in result.stdout
    assert result.stderr == ""


@pytest.mark.parametrize(
    ("case", "expected"),
    [
        ("missing", "URDF file not found"),
        ("typo", "not valid XML (mismatched tag: line"),
        ("frame", "task frame 'nowhere' does not exist (choose one of: panda_link0,"),
    ],
)
def test_errors_exit_2_with_one_line(tmp_path: Path, case: str, expected: str) -> None:
    """Wrong path, XML typo, unknown frame: exit 2, one 'error:' line on stderr, no traceback."""
    if case == "missing":
        args = ["robot", "inspect", str(tmp_path / "missing.urdf")]
    elif case == "typo":
        broken = tmp_path / "broken.urdf"
        broken.write_text('<robot name="x"><link name="a"></robot>\n')
        args = ["robot", "inspect", str(broken)]
    else:
        args = ["robot", "inspect", "panda", "--frame", "nowhere"]
    result = run_module(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ") and expected in lines[0]
    assert "Traceback" not in result.stderr
    assert result.stdout == ""
