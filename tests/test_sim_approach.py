"""Tests of the closest approach of a recording to the nominal robot motion
(ssmcheck.sim.approach, `ssmcheck human inspect --robot --trajectory`).

The reference is the independent verifier: on a nominal run of the same task with the same
person, its recomputed minimum distance over every capsule pair and sample must equal the
closest approach.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ssmcheck.sim.approach import closest_pairs

ROOT = Path(__file__).resolve().parents[1]
TRAJECTORY = ROOT / "trajectories" / "reel_insertion_panda.yaml"


def ssmcheck(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args], capture_output=True, text=True, timeout=900
    )


def test_closest_pairs_by_hand() -> None:
    """One robot capsule on the x axis (0..1 m, r 0.1) and a human sphere at (0.5, 1, 0),
    r 0.2: distance 1 - 0.1 - 0.2 = 0.7 m between (0.5, 0, 0) and (0.5, 1, 0); an untracked
    (NaN) human gives no pair."""
    r0 = np.array([[[0.0, 0, 0]], [[0.0, 0, 0]]])
    r1 = np.array([[[1.0, 0, 0]], [[1.0, 0, 0]]])
    h = np.array([[[0.5, 1.0, 0.0]], [[np.nan] * 3]])
    pairs = closest_pairs(r0, r1, np.array([0.1]), h, h, np.array([[0.2], [np.nan]]))
    assert pairs.distance[0] == pytest.approx(0.7) and np.isnan(pairs.distance[1])
    np.testing.assert_allclose(pairs.robot_point[0], [0.5, 0, 0])
    np.testing.assert_allclose(pairs.human_point[0], [0.5, 1, 0])
    assert pairs.robot.tolist() == [0, -1] and pairs.human.tolist() == [0, -1]


def test_robot_without_trajectory_is_a_usage_error() -> None:
    """--robot alone: exit 2, one line naming --trajectory."""
    proc = ssmcheck(
        "human", "inspect", str(ROOT / "human_traces" / "nobody.csv"), "--robot", "panda"
    )
    assert proc.returncode == 2 and "--trajectory" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_closest_approach_equals_the_verifiers_minimum(tmp_path: Path) -> None:
    """elbow_hinder.csv against the nominal reel insertion: the approach printed by
    `human inspect --robot --trajectory` is the verifier's minimum distance of a nominal run
    (to 1e-6 m), at the same time."""
    from ssmcheck.verify import verify_run

    human = ROOT / "human_traces" / "elbow_hinder.csv"
    proc = ssmcheck(
        "human", "inspect", str(human), "--json", "--robot", "panda",
        "--trajectory", str(TRAJECTORY),
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    approach = json.loads(proc.stdout)["closest_approach"]
    run = tmp_path / "nominal.parquet"
    sim = ssmcheck(
        "simulate", "--robot", "panda", "--trajectory", str(TRAJECTORY), "--human", str(human),
        "--controller", "nominal", "-o", str(run),
    )  # fmt: skip
    assert sim.returncode == 0, sim.stderr
    series = verify_run(run).series
    per_sample = np.nanmin(series.distance, axis=1)
    k = int(np.nanargmin(per_sample))
    assert approach["distance_m"] == pytest.approx(per_sample[k], abs=1e-6)
    assert approach["t_s"] == pytest.approx(series.t[k], abs=1e-9)
    assert approach["samples"] == series.t.size
    text = ssmcheck(
        "human", "inspect", str(human), "--robot", "panda", "--trajectory", str(TRAJECTORY)
    )
    assert f"closest approach: {approach['distance_m']:.3f} m" in text.stdout
