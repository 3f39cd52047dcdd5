"""The paper's experiments (Pupa & Secchi, Sec. IV-B) on the bundled Panda reel insertion.

Closed-loop simulations (marked slow; CI runs them). Each run is then checked by the
independent verifier (pinocchio kinematics, its own distances, eq. (6) from
``ssmcheck.iso15066`` on every robot x human capsule pair) — never by the logged values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ssmcheck.sim.simulate import SimulationRequest, simulate
from ssmcheck.verify.result import Verdict
from ssmcheck.verify.verifier import verify_run

ROOT = Path(__file__).resolve().parents[1]
TRAJECTORY = ROOT / "trajectories" / "reel_insertion_panda.yaml"
HUMANS = ROOT / "human_traces"
NOMINAL_DURATION = 6.0  # [s] 0.30 m at 0.05 m/s, from the trajectory file
DT = 0.01  # [s] default control period

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict:
    """Simulate each (human trace, controller) once for the whole module."""
    folder = tmp_path_factory.mktemp("experiments")
    cache: dict = {}

    def get(human: str, controller: str):
        key = (human, controller)
        if key not in cache:
            request = SimulationRequest(
                robot="panda",
                trajectory=TRAJECTORY,
                human=HUMANS / f"{human}.csv",
                controller=controller,
                scenario=f"{human}-{controller}",
            )
            out = folder / f"{human}-{controller}.parquet"
            cache[key] = (simulate(request, out).table, verify_run(out))
        return cache[key]

    return get


def _moving(table) -> np.ndarray:
    """Rows that carry a command (the last row is the final state)."""
    return table.iloc[:-1]


def test_no_human_alpha_one_and_nominal_time(runs):
    """Experiment 1: nobody in the cell -> alpha = 1 at every commanded sample (up to the QP's
    interior-point tolerance 1e-5) and the execution time equals the nominal 6 s."""
    table, result = runs("nobody", "mpc")
    alpha = _moving(table)["alpha"].to_numpy()
    assert alpha.min() >= 1.0 - 1e-5, f"min alpha {alpha.min()}"
    assert table["t"].iloc[-1] == pytest.approx(NOMINAL_DURATION, abs=DT / 2)
    assert result.verdict is Verdict.PASS, result.messages


@pytest.mark.xfail(
    strict=True,
    reason="issue 9: with eq. (6) certified over each held period for any motion at v_h_max = "
    "2 m/s (docs/robust-planner.md), the arm 5 cm from the elbow could reach it within the "
    "30-40 ms the controller cannot see, so the NMPC may not keep alpha = 1 (it stops as the "
    "baseline does; test_elbow_mpc_no_slower_than_baseline)",
)
def test_elbow_mpc_keeps_speed_baseline_stops(runs):
    """Experiments 2-3: a person's arm next to the elbow. The NMPC keeps alpha >= 0.95 (it
    moves the elbow through the null space) with path error <= 1 mm; the baseline scaling,
    which cannot use redundancy, stops (alpha = 0) while the arm is there."""
    mpc, mpc_result = runs("elbow_hinder", "mpc")
    base, base_result = runs("elbow_hinder", "scaling")
    mpc_alpha = _moving(mpc)
    # Before the end of the path (the very last step may take a fraction of a period).
    before_end = mpc_alpha[mpc_alpha["t"] < NOMINAL_DURATION - DT]
    assert before_end["alpha"].min() >= 0.95, before_end["alpha"].min()
    assert mpc["path_error"].max() <= 1e-3
    assert mpc_result.verdict is Verdict.PASS, [str(v) for v in mpc_result.violations[:3]]
    assert mpc_result.summary.worst_path_error <= 1e-3
    stopped = _moving(base)["alpha"] <= 1e-12
    assert stopped.sum() * DT >= 1.0, "the baseline should stop for at least 1 s"
    assert base["t"].iloc[-1] > mpc["t"].iloc[-1] + 1.0
    assert base_result.verdict is Verdict.PASS, [str(v) for v in base_result.violations[:3]]


def test_elbow_mpc_no_slower_than_baseline(runs):
    """Experiments 2-3 under the period guarantee: both controllers verify PASS and the NMPC
    finishes no later than the baseline scaling (the paper's comparison, issue 9)."""
    mpc, mpc_result = runs("elbow_hinder", "mpc")
    base, base_result = runs("elbow_hinder", "scaling")
    assert mpc_result.verdict is Verdict.PASS, [str(v) for v in mpc_result.violations[:3]]
    assert base_result.verdict is Verdict.PASS, [str(v) for v in base_result.violations[:3]]
    assert mpc["t"].iloc[-1] <= base["t"].iloc[-1]


def test_end_effector_both_stop_and_resume(runs):
    """Experiment 4 of the paper: a hand on the tool path. Both controllers stop (alpha = 0,
    u = 0) and resume after the person leaves; no sample violates eq. (6)."""
    for controller in ("mpc", "scaling"):
        table, result = runs("ee_hinder", controller)
        rows = _moving(table)
        u = rows[[c for c in rows.columns if c.startswith("u.")]].to_numpy()
        halted = (rows["alpha"].to_numpy() <= 1e-9) & (np.abs(u).max(axis=1) <= 1e-9)
        assert halted.sum() * DT >= 1.0, f"{controller}: never stood still for 1 s"
        last_halt = np.flatnonzero(halted).max()
        later = rows["alpha"].to_numpy()[last_halt + 1 :]
        assert later.size and later.max() >= 0.99, f"{controller}: did not resume"
        assert result.verdict is Verdict.PASS, [str(v) for v in result.violations[:3]]
        ssm = next(c for c in result.checks if c.name == "ssm")
        assert ssm.samples_checked == len(table) and ssm.violations == 0


def test_nominal_controller_ignoring_the_human_is_caught(runs):
    """A controller that ignores the person (alpha = 1 always) violates eq. (6) next to the
    elbow: the verifier must report FAIL on the ssm check."""
    _, result = runs("elbow_hinder", "nominal")
    assert result.verdict is Verdict.FAIL
    ssm = next(c for c in result.checks if c.name == "ssm")
    assert ssm.violations > 0 and ssm.worst_margin < 0
