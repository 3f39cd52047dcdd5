"""``ssmcheck sweep`` and ``ssmcheck gate --sweep`` as a user runs them (subprocess)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from sweep_cases import make_grid, make_project


def ssmcheck(*args, cwd=None):
    """Run ``python -m ssmcheck`` without a terminal; return the completed process."""
    env = {**os.environ, "NO_COLOR": "1"}
    env.pop("DASK_SCHEDULER_ADDRESS", None)
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        timeout=600,
    )


def test_bad_sweep_key_exits_2_with_one_line(tmp_path):
    """A misspelt key: exit 2, one stderr line naming the sweep file and the key; no output."""
    project = make_project(tmp_path, humans=("nobody",))
    grid = make_grid(tmp_path, "grid: {cell.ssm.Tr: [0.15]}\n")
    done = ssmcheck("sweep", str(project), "--grid", str(grid), "--out", str(tmp_path / "o"))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"error: {grid}: grid.cell.ssm.Tr: not a sweepable key (keys are ")
    assert "cell.ssm.T_r" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_sweep_then_gate_on_the_sweep(tmp_path):
    """sweep computes 2 points (progress lines, exit 0); gate --sweep --update-baseline and
    gate --sweep reuse them (nothing recomputed) and pass against the new baseline."""
    project = make_project(tmp_path, humans=("nobody",))
    grid = make_grid(tmp_path, "grid: {cell.ssm.T_r: [0.15, 0.3]}\n")
    out = tmp_path / "reports"
    done = ssmcheck(
        "sweep", str(project), "--grid", str(grid), "--out", str(out / "sweep"),
        "--workers", "1", "--progress-every", "1",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "sweep: 1/2 (50 %)" in done.stderr and "sweep: 2/2 (100 %)" in done.stderr
    assert "2 point(s), 2 computed, 0 already complete: 2 PASS" in done.stdout
    update = ssmcheck(
        "gate", str(project), "--sweep", str(grid), "--out", str(out), "--update-baseline"
    )
    assert update.returncode == 0, update.stderr
    assert "0 point(s) to compute, 2 already complete" in update.stderr
    baseline = json.loads((tmp_path / "reports" / "baseline.sweep.json").read_text())
    assert set(baseline["scenarios"]) == {
        "short+nobody@mpc [cell.ssm.T_r=0.15]",
        "short+nobody@mpc [cell.ssm.T_r=0.3]",
    }
    assert {e["execution_time"] for e in baseline["scenarios"].values()} == {0.6}
    gate = ssmcheck("gate", str(project), "--sweep", str(grid), "--out", str(out))
    assert gate.returncode == 0, gate.stdout + gate.stderr
    assert gate.stdout.count("| ok |") == 2
    assert (out / "report.json").is_file() and (out / "sweep" / "sweep.html").is_file()


@pytest.mark.slow
def test_unreachable_scheduler_from_the_environment_exits_2(tmp_path):
    """DASK_SCHEDULER_ADDRESS is used when --scheduler is not given; a scheduler nobody
    listens on is one line naming --scheduler, the address and the fix, exit 2."""
    project = make_project(tmp_path, humans=("nobody",))
    grid = make_grid(tmp_path, "grid: {cell.ssm.T_r: [0.15]}\n")
    env = {**os.environ, "NO_COLOR": "1", "DASK_SCHEDULER_ADDRESS": "tcp://127.0.0.1:9"}
    done = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "sweep", str(project), "--grid", str(grid),
         "--out", str(tmp_path / "o")],
        capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL, timeout=300,
    )  # fmt: skip
    assert done.returncode == 2, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, done.stderr
    assert errors[0].startswith(
        "error: --scheduler: cannot reach the Dask scheduler at tcp://127.0.0.1:9 ("
    )
    assert "unset DASK_SCHEDULER_ADDRESS" in errors[0] and "Traceback" not in done.stderr
    assert not list((tmp_path / "o").glob("points/*.json"))  # nothing recorded as computed
