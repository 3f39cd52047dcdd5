"""Self-test of the verifier (issue 5): a clean hand-made run passes, and every injected
violation is caught with the right check name; unusable runs are errors, never a PASS."""

from __future__ import annotations

from pathlib import Path

import coal
import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal
from verify_fixtures import (
    DT,
    END,
    SPEED,
    START,
    HandRun,
    Human,
    build_run,
    panda,
    sha256,
)

from ssmcheck.errors import RunFileError
from ssmcheck.robot.capsules import capsule_endpoints_world
from ssmcheck.sim.run_file import InputFile
from ssmcheck.verify import CHECKS, Verdict, VerificationResult, verify_run

FRONT = Human(p0=(0.85, 0.0, 0.0), p1=(0.85, 0.0, 1.4), radius=0.1)  # in the EE's way
ELBOW = Human(p0=(-0.3, -0.30, 0.66), p1=(0.2, -0.30, 0.66), radius=0.05)  # beside link 4
BURST = (2.0, 2.3)  # [s] window of the null-space burst


def _burst(t: float, q: np.ndarray) -> np.ndarray:
    """Fast elbow self-motion towards the person at ELBOW (path kept by construction)."""
    return np.array([0, 0, -2.0, 0, 0, 0, 0]) if BURST[0] <= t < BURST[1] else np.zeros(7)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("verify")


@pytest.fixture(scope="module")
def clean(folder) -> HandRun:
    return build_run(folder, name="clean.parquet")


@pytest.fixture(scope="module")
def clean_result(clean) -> VerificationResult:
    return verify_run(clean.path)


def failed(result: VerificationResult) -> set[str]:
    """Names of the checks with violations."""
    return {c.name for c in result.checks if c.violations}


def outcome(result: VerificationResult, name: str):
    return next(c for c in result.checks if c.name == name)


def test_clean_run_passes(clean, clean_result):
    """The clean run is PASS: every applicable check examined every sample (the continuous
    check every one of the K - 1 periods: the last row holds no command), no violation, no
    message; path_orientation is absent for this position task, requirements for a run
    verified without a requirement (reaction_time examines the one cell: 1)."""
    r = clean_result
    assert r.verdict is Verdict.PASS, r.violations[:3]
    K = len(clean.table)
    absent = ("path_orientation", "requirements")
    assert [c.name for c in r.checks] == [c for c in CHECKS if c not in absent]
    assert all(c.violations == 0 for c in r.checks)
    expected = {"ssm_between_samples": K - 1, "reaction_time": 1}
    assert all(c.samples_checked == expected.get(c.name, K) for c in r.checks)
    assert r.basis.startswith("checked against its own declared parameters")
    assert r.violations == () and r.messages == ()
    assert r.summary.samples == K
    assert r.summary.execution_time == pytest.approx(0.30 / SPEED, abs=DT)
    assert r.summary.time_scaled == 0.0 and r.summary.time_stopped == 0.0


def test_clean_run_is_clean_by_an_independent_measure(clean, clean_result):
    """Independently of the path module: the EE (pinocchio task_pose) is within 0.01 mm of
    START + s (END - START)/|END - START| at every sample, and the summary agrees."""
    robot = panda()
    q = clean.table[[f"q.{j}" for j in robot.joint_names]].to_numpy()
    s = clean.table["s"].to_numpy()
    direction = (END - START) / np.linalg.norm(END - START)
    error = [
        np.linalg.norm(robot.task_pose(qk).translation - (START + sk * direction))
        for qk, sk in zip(q, s, strict=True)
    ]
    assert max(error) < 1e-5
    assert clean_result.summary.worst_path_error == pytest.approx(max(error), abs=1e-12)


def test_separations_agree_with_coal(clean, clean_result):
    """The recomputed per-capsule separation equals coal's capsule distance (robot capsules
    placed by robot.capsules.capsule_endpoints_world) at every 40th sample (1e-6 m)."""
    robot = panda()
    human = Human()
    q = clean.table[[f"q.{j}" for j in robot.joint_names]].to_numpy()
    P0, P1 = capsule_endpoints_world(robot, q)
    for k in range(0, len(q), 40):
        for i, c in enumerate(robot.capsules):
            d = _coal_distance(P0[k, i], P1[k, i], c.radius, human, human.radius)
            assert clean_result.series.distance[k, i] == pytest.approx(d, abs=1e-6)


def test_speed_up_near_the_person_is_caught(folder):
    """Elbow self-motion towards a person beside link 4 (path and log stay consistent) is an
    ssm violation, only inside the burst window; the same run without the burst passes."""
    calm = verify_run(build_run(folder, human=ELBOW, name="elbow_calm.parquet").path)
    assert calm.verdict is Verdict.PASS
    assert calm.summary.min_separation < 0.2  # the person is close, the bound is active
    r = verify_run(build_run(folder, human=ELBOW, nullspace=_burst, name="burst.parquet").path)
    assert r.verdict is Verdict.FAIL
    assert failed(r) == {"ssm", "ssm_between_samples"}  # violated at samples, so in periods
    times = [v.t for v in r.violations]
    assert BURST[0] - 1e-9 <= min(times) and max(times) < BURST[1] + DT
    assert {v.link for v in r.violations} <= {"panda_link3", "panda_link4", "panda_link5"}
    assert {v.human_segment for v in r.violations} == {"torso"}
    worst = outcome(r, "ssm").worst
    assert worst.margin < -0.01 and worst.value > worst.bound
    assert "v_max" in worst.detail and "d = " in worst.detail


def test_person_in_the_way_is_caught(folder):
    """A person standing where the EE goes: the approaching hand violates ssm near the end
    (v_max = 0 at contact distance while the EE still moves at 0.05 m/s)."""
    r = verify_run(build_run(folder, human=FRONT, name="front.parquet").path)
    assert failed(r) == {"ssm", "ssm_between_samples"}
    assert r.summary.min_separation < 0.05
    late = [v for v in r.violations if v.link in ("panda_leftfinger", "panda_rightfinger")]
    assert late and min(v.t for v in late) > 3.0
    # at contact distance v_max = 0: the bound is tol_v alone
    assert any(v.bound == pytest.approx(1e-3, abs=1e-15) for v in late)


def test_joint_past_its_limit_is_caught(folder, clean):
    """With joint 4's upper limit lowered to -1.8 rad (override, as the run records it),
    joint_position_limits fails on panda_joint4 from the first sample where q4 > -1.8 rad."""
    q4 = clean.table["q.panda_joint4"].to_numpy()
    first = int(np.flatnonzero(q4 > -1.8 + 1e-9)[0])
    limits = dict(clean.metadata.joint_limits)
    limits["panda_joint4"] = [limits["panda_joint4"][0], -1.8, limits["panda_joint4"][2]]
    run = HandRun(
        folder / "limit.parquet", clean.table, clean.metadata, clean.trajectory, clean.human
    )
    run.write(limit_overrides={"panda_joint4": {"upper": -1.8}}, joint_limits=limits)
    r = verify_run(run.path)
    assert failed(r) == {"joint_position_limits"}
    assert {v.link for v in r.violations} == {"panda_joint4"}
    assert r.violations[0].t == pytest.approx(clean.table["t"][first])
    assert r.messages == ()


def test_joint_too_fast_is_caught(folder, clean):
    """With joint 2's speed limit lowered to 0.1 rad/s, joint_velocity_limits fails there."""
    peak = float(np.abs(clean.table["u.panda_joint2"]).max())
    assert peak > 0.1
    run = HandRun(
        folder / "speed.parquet", clean.table, clean.metadata, clean.trajectory, clean.human
    )
    run.write(limit_overrides={"panda_joint2": {"velocity": 0.1}})
    r = verify_run(run.path)
    assert failed(r) == {"joint_velocity_limits"}
    worst = outcome(r, "joint_velocity_limits").worst
    assert worst.link == "panda_joint2" and worst.value == pytest.approx(peak)
    assert any("panda_joint2" in m for m in r.messages)  # recorded limits differ: reported


def test_path_offset_of_2_mm_is_caught(folder):
    """Tracking a target 2 mm above the path (z) from 1 s to 4 s: path_position and
    path_curve_distance fail; nothing else does."""
    lift = np.array([0.0, 0.0, 0.002])
    r = verify_run(
        build_run(
            folder, offset=lambda t: lift if 1.0 <= t <= 4.0 else 0 * lift, name="offset.parquet"
        ).path
    )
    assert failed(r) == {"path_position", "path_curve_distance"}
    worst = outcome(r, "path_position").worst
    assert 1.0 < worst.t <= 4.0 + DT and 1.9e-3 < worst.value < 2.0e-3


def test_curve_distance_is_independent_of_logged_s(folder):
    """Running 2 mm ahead along the path (the logged s lags): path_position fails but the
    EE is on the curve, so path_curve_distance passes."""
    ahead = (END - START) / np.linalg.norm(END - START) * 0.002
    r = verify_run(
        build_run(
            folder, offset=lambda t: ahead if 1.0 <= t <= 4.0 else 0 * ahead, name="ahead.parquet"
        ).path
    )
    assert failed(r) == {"path_position"}
    assert outcome(r, "path_curve_distance").worst_margin > 0.9e-3


def test_backwards_s_is_caught(folder, clean):
    """s set back by 0.2 mm below its predecessor at t = 3 s: s_monotonic fails there (and the
    s update of the log is inconsistent)."""
    table = clean.table.copy()
    k = int(round(3.0 / DT))
    table.loc[k, "s"] = table["s"][k - 1] - 2e-4
    run = HandRun(folder / "back.parquet", table, clean.metadata, clean.trajectory, clean.human)
    r = verify_run(run.write())
    assert "s_monotonic" in failed(r)
    s_viol = [v for v in r.violations if v.check == "s_monotonic"]
    assert [v.t for v in s_viol] == [pytest.approx(3.0)]
    assert s_viol[0].value == pytest.approx(2e-4)
    assert failed(r) <= {"s_monotonic", "log_consistency", "path_position"}


def test_dropped_row_is_caught(folder, clean):
    """Deleting the row at t = 2.5 s breaks the log: log_consistency reports the double time
    step and the q update at t = 2.51 s."""
    k = int(round(2.5 / DT))
    table = clean.table.drop(index=k).reset_index(drop=True)
    run = HandRun(folder / "dropped.parquet", table, clean.metadata, clean.trajectory, clean.human)
    r = verify_run(run.write())
    assert failed(r) == {"log_consistency"}
    assert [v.t for v in r.violations] == [pytest.approx(2.51)] * len(r.violations)
    assert any("time step" in v.detail for v in r.violations)
    assert any(v.link.startswith("panda_joint") for v in r.violations)


def test_nan_is_caught(folder, clean):
    """A NaN command at t = 1 s is a log_consistency violation naming the column; the run
    FAILs (a NaN is never verified as compliant)."""
    table = clean.table.copy()
    table.loc[100, "u.panda_joint4"] = np.nan
    run = HandRun(folder / "nan.parquet", table, clean.metadata, clean.trajectory, clean.human)
    r = verify_run(run.write())
    assert r.verdict is Verdict.FAIL
    assert "log_consistency" in failed(r)
    assert any("u.panda_joint4" in v.detail and v.t == pytest.approx(1.0) for v in r.violations)
    # the physical checks skip that row instead of calling it compliant
    assert outcome(r, "ssm").samples_checked == len(table) - 1


# Long gap: blank rows for t in [2.0, 2.5] s, so the person is last seen at 1.99 s and again
# at 2.51 s (0.52 s > max_bridge 0.1 s). Grace = sensor_latency 0.02 s + dt 0.01 s, so the
# reach-region window is 1.99 + 0.1 + 0.03 = 2.12 s (samples 2.00 .. 2.12, 13 of them) and
# the human is unknown at the 38 samples 2.13 .. 2.50 s, and from just after 2.12 s: the command
# held from 2.12 s must already be a stop (a causal controller learns at 2.11 s + one period).
GAP = (2.0, 2.5)  # [s]
WINDOW_END, UNKNOWN_END = 2.12, 2.50  # [s]
FAR = Human(p0=(0.55, -1.4, 0.0), p1=(0.55, -1.4, 1.4), gap=GAP)  # reach region never binds


def test_long_tracking_gap_needs_a_stopped_robot(folder):
    """The person at FAR is untracked for 0.52 s while the robot keeps moving:
    human_unknown_stopped fails at exactly the 39 samples 2.12 .. 2.50 s (the period held from
    2.12 s reaches past the grace window), nothing else fails; the messages give 0.13 s of
    reach region and 0.38 s unknown."""
    r = verify_run(build_run(folder, human=FAR, name="gap_moving.parquet").path)
    assert failed(r) == {"human_unknown_stopped"}
    times = np.array([v.t for v in r.violations])
    assert_allclose(times, np.round(np.arange(212, 251) * DT, 12), atol=1e-9)
    assert "human unknown from t = 2.12 s, inside the period" in r.violations[0].detail
    assert any("for 0.13 s" in m and "v_h_max = 2 m/s" in m for m in r.messages)
    assert any("human unknown" in m and "0.38 s" in m for m in r.messages)


def test_long_gap_moving_through_the_grace_window_then_stopping(folder):
    """A causal controller's timing (:meth:`HumanTrace.measure`): it sees at 2.12 s that the
    person has been unseen for more than max_bridge + latency, and stops there; moving until
    2.11 s, stopped (u = 0, alpha = 0) at 2.12 .. 2.50 s: PASS, 0.39 s stopped. Stopping one
    period later (moving at 2.12 s, so over the period in which the human becomes unknown):
    FAIL with one human_unknown_stopped violation, at 2.12 s."""
    ok = verify_run(build_run(folder, human=FAR, stop=(2.115, 2.505), name="gap_ok.parquet").path)
    assert ok.verdict is Verdict.PASS, ok.violations[:3]
    assert ok.summary.time_stopped == pytest.approx(0.39, abs=1e-9)
    late = verify_run(
        build_run(folder, human=FAR, stop=(2.125, 2.505), name="gap_late.parquet").path
    )
    assert failed(late) == {"human_unknown_stopped"}
    assert [v.t for v in late.violations] == [pytest.approx(2.12, abs=1e-9)]


def test_grace_follows_the_runs_sensor_latency(folder):
    """The grace is sensor_latency + dt of the run: the run that moves until 2.12 s fails with
    a 0.02 s latency but passes when the run's cell says 0.03 s (window up to 2.13 s)."""
    from ssmcheck.cell import CellSettings

    run = build_run(folder, human=FAR, stop=(2.125, 2.505), name="gap_latency.parquet")
    assert failed(verify_run(run.path)) == {"human_unknown_stopped"}
    cell = CellSettings(control_period=DT, sensor_latency=0.03).model_dump(mode="json")
    r = verify_run(run.write(cell=cell))
    assert r.verdict is Verdict.PASS, r.violations[:3]


def test_grace_window_checks_the_reach_region_at_v_h_max(folder):
    """The standing person 0.9 m beside the path (the clean run passes with it), lost at
    2.00 .. 2.50 s, the robot stopping causally (from 2.12 s). Inside the grace window eq. (6)
    is checked against the torso held at its 1.99 s position with radius
    0.2 + 2.0 (t - 1.99) m and v_h = v_h_max = 2 m/s: it fails ssm only, only in the window.
    At each violation the separation equals coal's distance to that grown capsule (1e-6 m)
    and the bound is eq. (6) by hand with v_h = 2 m/s; with the person's measured speed
    (0 m/s) the same robot speed would be allowed."""
    run = build_run(folder, human=Human(gap=GAP), stop=(2.115, 2.505), name="gap_near.parquet")
    r = verify_run(run.path)
    assert failed(r) == {"ssm", "ssm_between_samples"}
    ssm = [v for v in r.violations if v.check == "ssm"]
    assert all(2.0 - 1e-9 <= v.t <= WINDOW_END + 1e-9 for v in r.violations)
    assert {v.human_segment for v in ssm} == {"torso"}
    assert all("v_h = 2 m/s" in v.detail for v in ssm)
    robot, human = panda(), Human()
    q = run.table[[f"q.{j}" for j in robot.joint_names]].to_numpy()
    P0, P1 = capsule_endpoints_world(robot, q)
    labels = list(r.series.capsule_labels)
    a_T, C = 3.0 * 0.15, 0.05 + 0.05 + 0.02  # a_max T_r [m/s]; C + Z_d + Z_r [m]
    for v in ssm:
        k, i = int(round(v.t / DT)), labels.index(v.link)
        grown = human.radius + 2.0 * (v.t - 1.99)
        d = _coal_distance(P0[k, i], P1[k, i], robot.capsules[i].radius, human, grown)
        assert r.series.distance[k, i] == pytest.approx(d, abs=1e-6)

        def eq6(v_h: float, d: float = d) -> float:
            return max(0.0, np.sqrt(v_h**2 + a_T**2 - 2 * 3.0 * (C - d)) - a_T - v_h)

        assert v.bound == pytest.approx(eq6(2.0) + 1e-3, abs=1e-9)
        assert v.value <= eq6(0.0) + 1e-3  # compliant if v_h were the measured 0 m/s


def test_evaluate_pairs_reduces_like_evaluate_ssm(folder, clean):
    """evaluate_pairs (reach pairs with their own eq. (6) constants) against evaluate_ssm on
    every pair at once, three moving human capsules near the robot, reach regions scattered
    over two of them: with the same constants everywhere the two agree array for array;
    with v_h = 2 m/s for reach pairs, the violations are exactly those of the all-measured
    evaluation at non-reach pairs plus those of the all-2 m/s evaluation at reach pairs."""
    import dataclasses

    from ssmcheck.human.trace import HumanCapsules
    from ssmcheck.iso15066.ssm import SsmParameters
    from ssmcheck.verify.kinematics import run_kinematics
    from ssmcheck.verify.ssm_check import RobotCapsules, evaluate_ssm
    from ssmcheck.verify.verifier import evaluate_pairs, reach_parameters

    robot = panda()
    rows = clean.table.iloc[::5].reset_index(drop=True)
    q = rows[[f"q.{j}" for j in robot.joint_names]].to_numpy()
    u = rows[[f"u.{j}" for j in robot.joint_names]].to_numpy() * 20.0  # fast: violations
    joint_ids = tuple(sorted({c.joint_id for c in robot.capsules}))
    caps = RobotCapsules(
        labels=tuple(f"c{i}" for i in range(len(robot.capsules))),
        joint_index=np.array([joint_ids.index(c.joint_id) for c in robot.capsules]),
        p0=np.array([c.p0 for c in robot.capsules], dtype=float),
        p1=np.array([c.p1 for c in robot.capsules], dtype=float),
        radius=np.array([c.radius for c in robot.capsules], dtype=float),
    )
    kin = run_kinematics(robot.model, robot.task_frame_id, q, u, joint_ids)
    K, S = len(rows), 3
    rng = np.random.default_rng(11)
    p0 = rng.uniform([0.3, -0.5, 0.1], [0.8, 0.5, 0.8], (K, S, 3))
    p1 = p0 + rng.normal(0.0, 0.15, (K, S, 3))
    v0, v1 = rng.normal(0.0, 0.8, (K, S, 3)), rng.normal(0.0, 0.8, (K, S, 3))
    radius = rng.uniform(0.03, 0.1, (K, S))
    reach = np.zeros((K, S), dtype=bool)
    reach[:, 1:] = rng.random((K, 2)) < 0.4
    checked = rng.random(K) < 0.9
    human = HumanCapsules(np.arange(K) * 0.05, p0, p1, radius, v0, v1, np.ones(K, bool), reach)
    params = SsmParameters()
    whole = evaluate_ssm(kin, caps, p0, p1, radius, v0, v1, checked, params)
    same = evaluate_pairs(kin, caps, human, checked, params, params)
    for f in dataclasses.fields(whole):
        assert_array_equal(getattr(same, f.name), getattr(whole, f.name), err_msg=f.name)
    assert whole.violations.shape[0] > 50
    strict = reach_parameters(params, 2.0)
    assert (strict.v_h_mode, strict.v_h_constant) == ("constant", 2.0)
    mixed = evaluate_pairs(kin, caps, human, checked, params, strict)
    fast = evaluate_ssm(kin, caps, p0, p1, radius, v0, v1, checked, strict)

    def found(ev, keep) -> dict:
        return {
            tuple(x): tuple(val)
            for x, val in zip(ev.violations, ev.violation_values, strict=True)
            if keep(x)
        }

    expected = found(whole, lambda x: not reach[x[0], x[2]]) | found(
        fast, lambda x: reach[x[0], x[2]]
    )
    assert found(mixed, lambda x: True) == expected
    assert all(val[3] == 2.0 for x, val in found(mixed, lambda x: reach[x[0], x[2]]).items())
    assert any(reach[x[0], x[2]] for x in mixed.violations)


def _coal_capsule(a: np.ndarray, b: np.ndarray, r: float):
    """coal geometry and placement of the capsule a -> b of radius r (a sphere if a = b)."""
    if np.linalg.norm(b - a) < 1e-9:
        return coal.Sphere(r), coal.Transform3s(np.eye(3), a)
    z = (b - a) / np.linalg.norm(b - a)
    x = np.cross(z, np.eye(3)[int(np.argmin(np.abs(z)))])
    x /= np.linalg.norm(x)
    R = np.column_stack([x, np.cross(z, x), z])
    return coal.Capsule(r, float(np.linalg.norm(b - a))), coal.Transform3s(R, (a + b) / 2)


def _coal_distance(a, b, r: float, human: Human, radius: float) -> float:
    """coal's separation (>= 0) of a robot capsule and the person's capsule with ``radius``."""
    g1, t1 = _coal_capsule(np.asarray(a), np.asarray(b), r)
    g2, t2 = _coal_capsule(np.array(human.p0), np.array(human.p1), radius)
    d = coal.distance(g1, t1, g2, t2, coal.DistanceRequest(), coal.DistanceResult())
    return max(d, 0.0)


def test_short_gap_is_bridged(folder):
    """A 50 ms gap (bridged: capsule grown by 2 m/s x gap) keeps the person known; PASS."""
    r = verify_run(build_run(folder, human=Human(gap=(2.0, 2.04)), name="short_gap.parquet").path)
    assert r.verdict is Verdict.PASS


def test_unfinished_run_is_incomplete(folder, clean):
    """The first 3 s of the clean run, marked incomplete: no violation, verdict INCOMPLETE."""
    table = clean.table.iloc[:300].reset_index(drop=True)
    run = HandRun(folder / "short.parquet", table, clean.metadata, clean.trajectory, clean.human)
    r = verify_run(run.write(status="incomplete"))
    assert r.verdict is Verdict.INCOMPLETE and not failed(r)
    assert any("not finished" in m for m in r.messages)
    run.write(status="complete")  # claims complete, but s never reached s_max
    assert verify_run(run.path).verdict is Verdict.INCOMPLETE


def test_changed_input_is_an_error_unless_allowed(folder):
    """Editing the human CSV after the run (the person 5 cm farther): RunFileError naming
    the file; with allow_changed_inputs the run verifies (PASS) and the change is reported."""
    run = build_run(folder, name="changed.parquet")
    text = run.human.read_text()
    run.human.write_text(text.replace(",-0.9,", ",-0.95,"))  # the person moved 5 cm away
    with pytest.raises(RunFileError, match="input changed since the run") as info:
        verify_run(run.path)
    assert str(run.human) in str(info.value) and "--allow-changed-inputs" in str(info.value)
    r = verify_run(run.path, allow_changed_inputs=True)
    assert r.verdict is Verdict.PASS
    assert any("input changed" in m and str(run.human) in m for m in r.messages)


def test_moved_input_is_an_error(folder, clean):
    """A trajectory that is no longer where the run says is a one-line RunFileError."""
    meta = clean.metadata
    gone = InputFile(path=str(folder / "nowhere.yaml"), sha256=meta.trajectory.sha256)
    run = HandRun(folder / "moved.parquet", clean.table, meta, clean.trajectory, clean.human)
    with pytest.raises(RunFileError, match="not found") as info:
        verify_run(run.write(trajectory=gone))
    assert "nowhere.yaml" in str(info.value) and "\n" not in str(info.value)


def test_zero_samples_is_an_error(folder, clean):
    """A run with zero rows is an error, never a PASS."""
    run = HandRun(
        folder / "empty.parquet",
        clean.table.iloc[:0],
        clean.metadata,
        clean.trajectory,
        clean.human,
    )
    with pytest.raises(RunFileError, match="zero samples"):
        verify_run(run.write())


def test_truncated_parquet_is_an_error(folder, clean):
    """Half a Parquet file is a RunFileError (not a pyarrow exception)."""
    data = clean.path.read_bytes()
    broken = folder / "truncated.parquet"
    broken.write_bytes(data[: len(data) // 2])
    with pytest.raises(RunFileError, match="not a readable Parquet file"):
        verify_run(broken)


def test_run_of_another_robot_is_an_error(folder, clean):
    """A run whose metadata names the UR5 URDF (with its true hash) but Panda joints and
    capsules: RunFileError 'another robot'."""
    from ssmcheck.robot.catalog import named_robot_urdf

    _, ur5 = named_robot_urdf("ur5")
    run = HandRun(
        folder / "ur5.parquet", clean.table, clean.metadata, clean.trajectory, clean.human
    )
    run.write(robot="ur5", task_frame="tool0", urdf=InputFile(path=str(ur5), sha256=sha256(ur5)))
    with pytest.raises(RunFileError, match="another robot"):
        verify_run(run.path)


def test_logged_capsules_must_match_the_refit(folder, clean):
    """A logged capsule 1 mm fatter than the refitted one is an error naming the capsule."""
    capsules = [dict(c) for c in clean.metadata.capsules]
    capsules[3]["radius"] += 1e-3
    run = HandRun(
        folder / "fat.parquet", clean.table, clean.metadata, clean.trajectory, clean.human
    )
    with pytest.raises(RunFileError, match="capsule 3"):
        verify_run(run.write(capsules=capsules))


def test_loose_tolerance_is_used_and_reported(folder):
    """A run with tol_p = 3 mm: the 2 mm offset passes the path checks, and the result says
    the tolerance is looser than the default."""
    lift = np.array([0.0, 0.0, 0.002])
    run = build_run(
        folder, offset=lambda t: lift if 1.0 <= t <= 4.0 else 0 * lift, name="loose.parquet"
    )
    r = verify_run(run.write(tolerances={"tol_p": 3e-3, "tol_o": 0.01, "tol_v": 1e-3}))
    assert r.verdict is Verdict.PASS
    assert r.tolerances["tol_p"] == 3e-3
    assert any("tol_p" in m and "looser" in m for m in r.messages)


def test_pose_task_orientation_error_is_caught(folder):
    """Pose task (start orientation held): the clean run passes with path_orientation checked
    at every sample; turning the tool 0.02 rad about z from 1 s to 4 s fails path_orientation
    only, with the worst angle near 0.02 rad."""
    clean = build_run(folder, pose=True, name="pose.parquet")
    r = verify_run(clean.path)
    assert r.verdict is Verdict.PASS, r.violations[:3]
    assert outcome(r, "path_orientation").samples_checked == len(clean.table)
    turn = np.array([0.0, 0.0, 0.02])
    bad = build_run(
        folder,
        pose=True,
        turn=lambda t: turn if 1.0 <= t <= 4.0 else 0 * turn,
        name="pose_turned.parquet",
    )
    r = verify_run(bad.path)
    assert failed(r) == {"path_orientation"}
    assert outcome(r, "path_orientation").worst.value == pytest.approx(0.02, abs=1e-4)


def test_many_violations_are_counted_all_and_listed_capped(folder, monkeypatch):
    """With the listing capped at 3, the ssm outcome still counts every violation, lists the
    first 3 in time plus the worst, and says so in a message."""
    from ssmcheck.verify import verifier

    path = build_run(folder, human=FRONT, name="front_capped.parquet").path
    full = verify_run(path)
    monkeypatch.setattr(verifier, "MAX_LISTED", 3)
    capped = verify_run(path)
    count = outcome(full, "ssm").violations
    assert outcome(capped, "ssm").violations == count > 4
    listed = [v for v in capped.violations if v.check == "ssm"]
    assert len(listed) == 4 and outcome(capped, "ssm").worst in listed
    assert outcome(capped, "ssm").worst == outcome(full, "ssm").worst
    assert any("first 3" in m for m in capped.messages)


def test_nobody_in_the_cell(folder, clean):
    """A human file with no segments (nobody there): every sample checked, PASS, no
    separation to report."""
    empty = folder / "nobody.csv"
    empty.write_text("t\n0.0\n10.0\n", encoding="utf-8")
    run = HandRun(folder / "nobody.parquet", clean.table, clean.metadata, clean.trajectory, empty)
    r = verify_run(run.write(human=InputFile(path=str(empty), sha256=sha256(empty))))
    assert r.verdict is Verdict.PASS
    assert outcome(r, "ssm").samples_checked == len(clean.table)
    assert np.isnan(r.summary.min_separation)
