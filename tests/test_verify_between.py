"""The continuous-time check ``ssm_between_samples`` (issue 8 §2).

Runs are built by hand (no simulator): a motion that satisfies eq. (6) at every sample and
breaks it inside a period must FAIL; the nominal run that ignores the person still FAILs;
a run with margin is certified without a false alarm; refining the sampling of a run (the
same zero-order-hold motion, sampled ten times finer, checked by the *sample* check) finds
violations only inside periods the continuous check failed.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from verify_fixtures import (
    DT,
    Q0,
    Human,
    build_run,
    metadata_for,
    panda,
    table_from,
    write_segments_csv,
    write_trajectory,
)

from ssmcheck.cell import CellSettings
from ssmcheck.sim.run_file import write_run
from ssmcheck.verify import Verdict, verify_run

WALK_IN = Human(p0=(0.55, -0.6, 0.0), p1=(0.55, -0.6, 1.4), velocity=(0.0, 0.05, 0.0))


def outcome(result, name):
    """The CheckOutcome called ``name``."""
    return next(c for c in result.checks if c.name == name)


def period_of(violation, dt: float = DT) -> int:
    """Index of the period a ssm_between_samples violation names ("period from t = X s")."""
    found = re.search(r"period from t = ([0-9.e+-]+) s", violation.detail)
    assert found, violation.detail
    return round(float(found.group(1)) / dt)


def _eq6(d: float, v_h: float) -> float:
    """Eq. (6) by hand with the default cell (a = 3 m/s^2, T_r = 0.15 s, C+Z_d+Z_r = 0.12 m)."""
    a, T, K = 3.0, 0.15, 0.12 - d
    return max(0.0, np.sqrt(v_h**2 + (a * T) ** 2 - 2 * a * K) - a * T - v_h)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """One folder for the module's inputs."""
    return tmp_path_factory.mktemp("between")


def _swing_run(folder, w: float, period: float = 0.05):
    """The Panda at Q0 turns joint 1 at -w [rad/s] for one period, then stops; a torso
    capsule (radius 0.1 m, vertical at x = 0.41 m) walks at +1 m/s in y towards the hand.

    Geometry by hand (Q0): the hand capsule's end nearest the person is at
    (0.409, -0.077, 0.48) m with radius 0.047 m, so with the torso axis at y0 = -0.624 m the
    separation is 0.624 - 0.077 - 0.147 = 0.40 m at t = 0, and the hand moves towards the
    person at v_rh = 0.409 w (rotation about the base z axis).
    """
    robot = panda()
    t_h = np.arange(0.0, 2.0 + 1e-9, 0.01)
    y = -0.624 + np.minimum(t_h, 0.25) * 1.0  # [m] walks 0.25 m, then stands
    p0 = np.column_stack([np.full_like(t_h, 0.41), y, np.zeros_like(t_h)])
    p1 = p0 + np.array([0.0, 0.0, 1.4])
    human = write_segments_csv(folder / f"swing_{w}.csv", t_h, {"torso": (p0, p1, 0.1)})
    trajectory = folder / "reel.yaml"
    if not trajectory.exists():
        write_trajectory(trajectory)
    K = 11
    t = np.arange(K) * period
    u = np.zeros((K, 7))
    u[0, 0] = -w
    q = np.tile(Q0, (K, 1))
    q[1:] = Q0 + period * u[0]
    samples = {"t": t, "s": np.zeros(K), "alpha": np.zeros(K), "q": q, "u": u}
    cell = CellSettings(control_period=period)
    meta = metadata_for(robot, trajectory, human, dt=period, cell=cell)
    meta = meta.model_copy(update={"status": "incomplete"})
    path = folder / f"swing_{w}.parquet"
    write_run(path, table_from(robot, samples), meta)
    return path


def test_passes_at_every_sample_fails_between_samples(folder):
    """The hand moving at v_rh = 0.2045 m/s (w = 0.5 rad/s) towards a person 0.40 m away who
    approaches at 1 m/s: at t = 0, v_max = 0.2478 m/s by hand, so every sample passes (and the
    robot is stopped at every later sample). Over the period, with the command held, the
    person walks 0.05 m closer and the hand turns 0.025 rad towards them: at t = 0.05 s,
    d = 0.487 - 0.147 = 0.340 m and v_max = 0.1379 m/s by hand while v_rh is still 0.2045 m/s
    (to 1 %), so the continuous check FAILs inside the period with a margin near
    0.1379 + 0.001 - 0.2045 = -0.066 m/s, on the hand against the torso."""
    assert _eq6(0.40, 1.0) == pytest.approx(0.2478, abs=1e-4)
    assert _eq6(0.3398, 1.0) == pytest.approx(0.1379, abs=1e-4)
    r = verify_run(_swing_run(folder, 0.5))
    assert r.verdict is Verdict.FAIL
    ssm, between = outcome(r, "ssm"), outcome(r, "ssm_between_samples")
    assert ssm.violations == 0 and ssm.samples_checked == 11
    hand = r.series.capsule_labels.index("panda_hand")
    assert r.series.v_max[0, hand] == pytest.approx(0.2478, abs=0.002)
    assert r.series.v_rh[0, hand] == pytest.approx(0.2045, abs=0.002)
    assert between.violations == 1 and between.samples_checked == 10  # stopped ones trivially
    worst = between.worst
    assert 0.0 < worst.t <= 0.05 + 1e-12
    assert worst.link == "panda_hand" and worst.human_segment == "torso"
    assert worst.margin == pytest.approx(0.1379 + 0.001 - 0.2045, abs=0.006)
    assert period_of(worst, 0.05) == 0 and "held command" in worst.detail


def test_same_motion_slower_is_certified(folder):
    """The same swing at w = 0.25 rad/s (v_rh = 0.102 m/s): at t = 0.05 s v_max is still
    >= 0.1379 m/s by hand (the person is no closer, the hand less so), above v_rh with
    0.035 m/s to spare: every instant is certified, no false alarm."""
    r = verify_run(_swing_run(folder, 0.25))
    between = outcome(r, "ssm_between_samples")
    assert outcome(r, "ssm").violations == 0
    assert between.violations == 0 and between.samples_checked == 10
    assert between.worst_margin >= 0.1379 + 0.001 - 0.103


def test_nominal_run_into_a_walking_person_fails(folder):
    """The nominal resolved-rate run, ignoring a person walking into the arm at 0.05 m/s,
    fails at samples and between them; every period with a failing sample at its start also
    fails the continuous check (the check covers the closed period)."""
    r = verify_run(build_run(folder, human=WALK_IN, name="walk_in.parquet").path)
    assert r.verdict is Verdict.FAIL
    ssm_times = {round(v.t / DT) for v in r.violations if v.check == "ssm"}
    between_times = {period_of(v) for v in r.violations if v.check == "ssm_between_samples"}
    assert ssm_times and between_times
    assert {k for k in ssm_times if k < max(ssm_times)} <= between_times


def test_clean_runs_with_margin_are_certified(folder):
    """A person standing 0.6-0.9 m beside the path, and one walking away from it: no period
    fails, none needs more than a few halvings."""
    far = verify_run(build_run(folder, human=Human(), name="far.parquet").path)
    away = Human(p0=(0.55, -0.6, 0.0), p1=(0.55, -0.6, 1.4), velocity=(0.0, -0.05, 0.0))
    leaving = verify_run(build_run(folder, human=away, name="away.parquet").path)
    for r in (far, leaving):
        assert r.verdict is Verdict.PASS, r.violations[:2]
        assert outcome(r, "ssm_between_samples").samples_checked == len(r.series.t) - 1


def test_finer_sampling_finds_nothing_the_bound_certified(folder):
    """Soundness against an independent evaluation: the walking-in run resampled ten times
    finer (the same held commands, q = q_k + tau u_k) and checked by the *sample* check finds
    violations only inside periods that the continuous check of the original run failed, and
    it does find some in periods whose two samples both pass (the between-samples gap)."""
    run = build_run(folder, human=WALK_IN, name="walk_fine_src.parquet")
    coarse = verify_run(run.path)
    failed = {period_of(v) for v in coarse.violations if v.check == "ssm_between_samples"}
    failed_samples = {round(v.t / DT) for v in coarse.violations if v.check == "ssm"}
    table = run.table
    joints = [c[2:] for c in table.columns if c.startswith("q.")]
    q = table[[f"q.{j}" for j in joints]].to_numpy()
    u = table[[f"u.{j}" for j in joints]].to_numpy()
    t, s, alpha = (table[c].to_numpy() for c in ("t", "s", "alpha"))
    m = 10
    frac = np.arange(m) / m
    rows = {
        "t": (t[:-1, None] + frac * DT).ravel(),
        "s": (s[:-1, None] + frac * (s[1:] - s[:-1])[:, None]).ravel(),
        "alpha": np.repeat(alpha[:-1], m),
        "q": (q[:-1, None, :] + (frac * DT)[None, :, None] * u[:-1, None, :]).reshape(-1, 7),
        "u": np.repeat(u[:-1], m, axis=0),
    }
    fine_meta = run.metadata.model_copy(update={"dt": DT / m, "status": "incomplete"})
    fine_path = folder / "walk_fine.parquet"
    write_run(fine_path, table_from(panda(), rows), fine_meta)
    fine = verify_run(fine_path)
    inside = [v for v in fine.violations if v.check == "ssm" and round(v.t / DT * m) % m]
    assert inside
    periods = {int(np.floor(v.t / DT + 1e-9)) for v in inside}
    assert periods <= failed
    assert periods - failed_samples  # some only between samples


def test_uncertified_periods_fail(folder, monkeypatch):
    """With no subdivision allowed (depth cap 0), a period near the person whose bound cannot
    be brought under tol_v at one level is reported as a failure ("not certified"), never as
    a pass."""
    import ssmcheck.verify.between as between

    monkeypatch.setattr(between, "MAX_DEPTH", 0)
    elbow = Human(p0=(0.0, -0.35, 0.0), p1=(0.0, -0.35, 1.4), radius=0.12)
    r = verify_run(build_run(folder, human=elbow, name="uncertified.parquet").path)
    found = outcome(r, "ssm_between_samples")
    assert found.violations > 0
    assert r.verdict is Verdict.FAIL
    assert any("not certified" in v.detail for v in r.violations)
    assert any("could not be certified" in m for m in r.messages)
