"""The controllers on the bundled real Vicon recordings and on other placements of them,
closed loop, then verified (slow; issue 9).

Panda, bundled reel insertion (0.30 m at 0.05 m/s), cell of the bundled project (sensor latency
0.02 s, dt 0.01 s, T_r 0.15 s, v_h_max 2.0 m/s, max_bridge 0.1 s, a_h_max 20 m/s^2) unless
stated. Every executed period is certified by the period bound (docs/robust-planner.md), so
the runs pass by construction wherever the person stays within the assumptions; what a test
measures is whether the task completes and that the verifier agrees.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from ssmcheck.cell import CellSettings, GapSettings
from ssmcheck.sim.simulate import SimulationRequest, simulate
from ssmcheck.verify import VerificationResult, verify_run

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
TORSO_GAP = (6.82, 7.02)  # [s] last and next observation of the torso in pickplace_close_0
PROJECT_CELL = CellSettings(gaps=GapSettings(a_h_max=20.0))  # as in ssmcheck.yaml


def _run(
    tmp_path: Path,
    human: str,
    controller: str = "mpc",
    cell: CellSettings = PROJECT_CELL,
    options: dict | None = None,
    trajectory: str = "reel_insertion_panda.yaml",
) -> VerificationResult:
    """Simulate ``controller`` with the bundled recording ``human`` and verify the run."""
    request = SimulationRequest(
        robot="panda",
        trajectory=REPO / "trajectories" / trajectory,
        human=REPO / "human_traces" / human,
        controller=controller,
        cell=cell,
        human_options=options or {},
    )
    out = tmp_path / f"{Path(human).stem}-{controller}.parquet"
    simulate(request, out)
    return verify_run(out)


def _failed(result: VerificationResult) -> set[str]:
    return {c.name for c in result.checks if c.violations}


def test_handover_complies_without_crediting_velocity(tmp_path):
    """Handover recording with the strictest cell (no a_h_max: v_h = v_h_max = 2 m/s for
    every pair): the robot breaks no check, every check examined every sample; the only
    finding is human_speed (the recorded hand reaches 2.03 m/s > v_h_max for 4 samples)."""
    r = _run(tmp_path, "handover_0.csv", cell=CellSettings())
    assert _failed(r) == {"human_speed"}, r.violations[:5]
    K = r.summary.samples
    expected = {"ssm_between_samples": K - 1, "reaction_time": 1, "requirements": 1}
    assert all(c.samples_checked == expected.get(c.name, K) for c in r.checks)


@pytest.mark.parametrize("controller", ["mpc", "scaling"])
def test_pickplace_complies_through_the_long_gap(tmp_path, controller):
    """Pick-and-place (hands in the workspace, a 0.20 s torso gap from 6.82 s): the robot
    complies at every instant for both controllers (ssm, ssm_between_samples and
    human_unknown_stopped hold, the gap crossed causally); the only finding is human_speed:
    the recorded person is faster than the assumed v_h_max = 2 m/s (the assumption broke, not
    the robot; issue 8)."""
    r = _run(tmp_path, "pickplace_close_0.csv", controller)
    assert _failed(r) == {"human_speed"}, (r.violations[:5], r.messages)
    assert r.summary.execution_time > TORSO_GAP[1]
    assert any("for 0.13 s" in m for m in r.messages)


@pytest.mark.parametrize(
    ("human", "translation", "findings"),
    [
        ("pickplace_close_0.csv", [0.0, 0.06, 0.0], {"human_speed"}),  # 6 cm to the hand
        ("handover_0.csv", [-0.15, 0.0, 0.0], {"human_speed"}),  # 15 cm closer to the base
    ],
)
def test_other_placements_of_the_recordings_comply(tmp_path, human, translation, findings):
    """The same recordings moved closer to the tool and the arm (a placement that is not
    bundled; docs/robust-planner.md, "Mapping a recording"): the NMPC's run breaks no check of
    the robot; only the person's speed where the recording exceeds v_h_max."""
    options = {"transform": {"translation": translation}}
    r = _run(tmp_path, human, options=options)
    assert _failed(r) == findings, (r.violations[:5], r.messages)
