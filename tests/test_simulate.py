"""``ssmcheck simulate`` and the run file it writes (schema in ssmcheck.sim.run_file)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from ssmcheck.errors import RunFileError
from ssmcheck.sim.run_file import read_run, required_columns

ROOT = Path(__file__).resolve().parents[1]
TRAJECTORY = ROOT / "trajectories" / "reel_insertion_panda.yaml"
NOBODY = ROOT / "human_traces" / "nobody.csv"
PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]


def ssmcheck(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args], capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def nominal_run(tmp_path_factory):
    """One nominal-controller run (cheap: no optimisation) with the planned CSV."""
    folder = tmp_path_factory.mktemp("sim")
    run, csv = folder / "run.parquet", folder / "planned.csv"
    result = ssmcheck(
        "simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY), "--human", str(NOBODY),
        "--controller", "nominal", "-o", str(run), "--planned-csv", str(csv),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    return run, csv, result


def test_run_file_schema(nominal_run):
    """Required columns with URDF joint names, one row per 10 ms sample, the metadata key
    'ssmcheck' with inputs and their SHA-256, and a final zero-command row."""
    run_path, _, _ = nominal_run
    run = read_run(run_path)
    for column in required_columns(PANDA_JOINTS):
        assert column in run.table.columns
    t = run.table["t"].to_numpy()
    np.testing.assert_allclose(np.diff(t), 0.01, atol=1e-12)
    # 0.30 m at 0.05 m/s = 6 s = 600 periods, plus the final state row.
    assert len(t) == 601 and t[-1] == pytest.approx(6.0)
    assert run.table[[f"u.{j}" for j in PANDA_JOINTS]].iloc[-1].abs().max() == 0.0
    raw = json.loads(pq.read_schema(run_path).metadata[b"ssmcheck"])
    import hashlib

    for key in ("urdf", "trajectory", "human"):
        entry = raw[key]
        digest = hashlib.sha256(Path(entry["path"]).read_bytes()).hexdigest()
        assert entry["sha256"] == digest, key
    assert raw["controller"] == "nominal" and raw["status"] == "complete"
    assert raw["tolerances"]["tol_p"] == 1e-3 and raw["tolerances"]["tol_v"] == 1e-3


def test_planned_csv_matches_run(nominal_run):
    """The exported joint trajectory has t, q.<joint>, u.<joint> equal to the run's."""
    run_path, csv_path, _ = nominal_run
    planned = pd.read_csv(csv_path)
    table = read_run(run_path).table
    assert list(planned.columns) == (
        ["t"] + [f"q.{j}" for j in PANDA_JOINTS] + [f"u.{j}" for j in PANDA_JOINTS]
    )
    np.testing.assert_allclose(planned.to_numpy(), table[planned.columns].to_numpy(), atol=1e-11)


def test_existing_output_is_not_overwritten(nominal_run):
    """A second simulate to the same file exits 2 with one line and leaves the file intact."""
    run_path, _, _ = nominal_run
    before = run_path.read_bytes()
    result = ssmcheck(
        "simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY), "--human", str(NOBODY),
        "--controller", "nominal", "-o", str(run_path),
    )  # fmt: skip
    assert result.returncode == 2
    assert "output exists" in result.stderr and "--force" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert run_path.read_bytes() == before


def test_refuses_to_write_over_an_input(tmp_path):
    """-o naming the human trace itself is refused (exit 2) and the trace is unchanged."""
    human = tmp_path / "nobody.csv"
    human.write_bytes(NOBODY.read_bytes())
    result = ssmcheck(
        "simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY), "--human", str(human),
        "-o", str(human), "--force",
    )  # fmt: skip
    assert result.returncode == 2 and "refusing to overwrite an input file" in result.stderr
    assert human.read_bytes() == NOBODY.read_bytes()


def test_unknown_controller_exits_2():
    """--controller outside mpc|scaling|nominal: one line naming the option."""
    result = ssmcheck(
        "simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY), "--human", str(NOBODY),
        "-o", "x.parquet", "--controller", "fast",
    )  # fmt: skip
    assert result.returncode == 2 and "--controller" in result.stderr
    assert "Traceback" not in result.stderr


def test_read_run_rejects_a_plain_parquet(tmp_path):
    """A Parquet file without ssmcheck metadata is not a run."""
    path = tmp_path / "plain.parquet"
    pd.DataFrame({"t": [0.0]}).to_parquet(path)
    with pytest.raises(RunFileError, match="no 'ssmcheck' metadata"):
        read_run(path)


def test_joint_limit_file_errors_and_recording(tmp_path):
    """--joint-limits: a misspelt key exits 2 naming joint and key; valid overrides are
    recorded in the run metadata (so the verifier reloads the same limits)."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("panda_joint4: {uper: -1.85}\n")
    common = ["simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY)]
    common += ["--human", str(NOBODY), "--controller", "nominal"]
    result = ssmcheck(*common, "-o", str(tmp_path / "a.parquet"), "--joint-limits", str(bad))
    assert result.returncode == 2 and "panda_joint4.uper: unknown key" in result.stderr
    good = tmp_path / "good.yaml"
    good.write_text("panda_joint1: {velocity: 1.5}\n")
    out = tmp_path / "b.parquet"
    result = ssmcheck(*common, "-o", str(out), "--joint-limits", str(good))
    assert result.returncode == 0, result.stderr
    run = read_run(out)
    assert run.metadata.limit_overrides == {"panda_joint1": {"velocity": 1.5}}
    assert run.metadata.joint_limits["panda_joint1"][2] == 1.5
