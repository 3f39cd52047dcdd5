"""``ssmcheck gate`` end to end on real closed-loop runs (issue 5, "Done when").

Slow: each case simulates the bundled reel insertion once with the NMPC.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _project(tmp_path: Path, human: str, cell: str = "") -> Path:
    project = tmp_path / "ssmcheck.yaml"
    project.write_text(
        "version: 1\n"
        "robot: panda\n"
        f"allow_paths: [{ROOT}]\n"
        f"{cell}"
        "scenarios:\n"
        f"  - trajectories: [{ROOT / 'trajectories' / 'reel_insertion_panda.yaml'}]\n"
        f"    humans: [{ROOT / 'human_traces' / human}]\n"
        "    controller: mpc\n",
        encoding="utf-8",
    )
    return project


def _baseline(tmp_path: Path, scenario: str, execution_time: float) -> Path:
    baseline = tmp_path / "baseline.json"
    baseline.write_text(
        json.dumps(
            {
                "schema": "ssmcheck-baseline/1",
                "tool_version": "0.1.0",
                "project": "ssmcheck.yaml",
                "scenarios": {
                    scenario: {
                        "execution_time": execution_time,
                        "nominal_duration": 6.0,
                        "verdict": "PASS",
                        "controller": "mpc",
                    }
                },
            }
        ),
        encoding="utf-8",
    )
    return baseline


def _gate(project: Path, baseline: Path, out: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "ssmcheck",
            "gate",
            str(project),
            "--baseline",
            str(baseline),
            "--out",
            str(out),
            "--jobs",
            "1",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_gate_fails_on_a_real_ssm_violation(tmp_path):
    """An arm darting at the elbow (~3.7 m/s) with 50 ms latency and T_r = 0 (too short to
    cover latency + one period): the NMPC's prediction lags, the verifier finds eq. (6)
    violated, and the gate exits 1 even though the cycle time is within the baseline."""
    cell = "cell:\n  ssm: {T_r: 0.0}\n  sensor_latency: 0.05\n"
    project = _project(tmp_path, "dart_elbow.csv", cell)
    baseline = _baseline(tmp_path, "reel_insertion_panda+dart_elbow@mpc", 6.01)
    result = _gate(project, baseline, tmp_path / "out")
    assert result.returncode == 1, result.stdout + result.stderr
    report = json.loads((tmp_path / "out" / "report.json").read_text(encoding="utf-8"))
    (scenario,) = report["scenarios"]
    assert scenario["verdict"] == "FAIL"
    ssm = next(c for c in scenario["checks"] if c["name"] == "ssm")
    assert ssm["violations"] > 0


def test_gate_fails_on_a_cycle_time_regression(tmp_path):
    """A trajectory change: the reel insertion made 3 cm longer (to x = 0.73 m, towards where
    the hand blocks the tool). The run stays compliant (PASS) but takes more than 5 % longer
    than the committed baseline: the gate exits 1. The unchanged trajectory against the same
    committed baseline exits 0 (same cell as the bundled project)."""
    committed = json.loads((ROOT / "reports" / "baseline.json").read_text(encoding="utf-8"))
    name = "reel_insertion_panda+ee_hinder@mpc"
    baseline = _baseline(tmp_path, name, committed["scenarios"][name]["execution_time"])
    original = (ROOT / "trajectories" / "reel_insertion_panda.yaml").read_text(encoding="utf-8")
    longer = original.replace("[0.70, 0.00, 0.40]", "[0.73, 0.00, 0.40]")
    assert longer != original
    changed = tmp_path / "changed"
    (changed / "trajectories").mkdir(parents=True)
    (changed / "trajectories" / "reel_insertion_panda.yaml").write_text(longer, encoding="utf-8")
    project = changed / "ssmcheck.yaml"
    project.write_text(
        f"version: 1\nrobot: panda\nallow_paths: [{ROOT / 'human_traces'}]\n"
        "cell: {gaps: {a_h_max: 20.0}}\nscenarios:\n"
        "  - trajectories: [trajectories/reel_insertion_panda.yaml]\n"
        f"    humans: [{ROOT / 'human_traces' / 'ee_hinder.csv'}]\n"
        "    controller: mpc\n",
        encoding="utf-8",
    )
    slow = _gate(project, baseline, tmp_path / "out")
    assert slow.returncode == 1, slow.stdout + slow.stderr
    base = committed["scenarios"][name]["execution_time"]
    found = re.search(rf"is \+([0-9.]+) % against the baseline {base:.3f} s", slow.stdout)
    assert found and float(found.group(1)) > 5.0, slow.stdout
    report = json.loads((tmp_path / "out" / "report.json").read_text(encoding="utf-8"))
    assert report["scenarios"][0]["verdict"] == "PASS"
    cell = "cell: {gaps: {a_h_max: 20.0}}\n"  # the bundled project's
    same = _gate(_project(tmp_path, "ee_hinder.csv", cell), baseline, tmp_path / "out2")
    assert same.returncode == 0, same.stdout + same.stderr
