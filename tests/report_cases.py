"""Hand-built verification results for the report tests (no verifier involved).

Every number here is chosen by hand so the tests can assert it appears in the reports; the
series are simple closed-form curves, not outputs of ssmcheck.
"""

from __future__ import annotations

import numpy as np

from ssmcheck.verify.result import (
    CHECKS,
    CheckOutcome,
    Series,
    Summary,
    Verdict,
    VerificationResult,
    Violation,
)

UNITS = {
    "requirements": "",
    "reaction_time": "s",
    "ssm": "m/s",
    "ssm_between_samples": "m/s",
    "human_unknown_stopped": "rad/s",
    "human_speed": "m/s",
    "path_position": "m",
    "path_orientation": "rad",
    "path_curve_distance": "m",
    "s_monotonic": "m",
    "joint_position_limits": "rad",
    "joint_velocity_limits": "rad/s",
    "log_consistency": "rad",
}
SAMPLES = 200
LABELS = ("panda_link3", "panda_link4", "panda_hand")
TOLERANCES = {"tol_p": 1e-3, "tol_o": 0.01, "tol_v": 1e-3}


def series() -> Series:
    """A 2 s run at 100 Hz: EE on a straight line, distances falling then rising."""
    t = np.linspace(0.0, 2.0, SAMPLES)
    distance = np.column_stack([0.9 - 0.4 * np.sin(np.pi * t / 2) + 0.1 * i for i in range(3)])
    v_max = 0.25 + 0.5 * distance
    v_rh = np.column_stack([0.3 * np.sin(np.pi * t / 2) + 0.05 * i for i in range(3)])
    alpha = np.clip(1.5 - 0.8 * np.sin(np.pi * t / 2), 0.0, 1.0)
    s = np.cumsum(alpha) * (t[1] - t[0]) * 0.2
    desired = np.column_stack([0.4 + s, np.zeros_like(s), 0.3 + 0.0 * s])
    ee = desired + np.column_stack([np.zeros_like(s), 2e-4 * np.sin(5 * t), np.zeros_like(s)])
    robot_segments = np.array(
        [
            [[0.0, 0.0, 0.33], [0.0, 0.0, 0.65]],
            [[0.0, 0.0, 0.65], [0.3, 0.0, 0.7]],
            [[0.3, 0.0, 0.7], [0.45, 0.0, 0.35]],
        ]
    )
    human_segments = np.array(
        [
            [[0.9, 0.3, 0.9], [0.9, 0.3, 1.6]],  # torso
            [[0.9, 0.3, 1.3], [0.6, 0.1, 1.1]],  # right forearm
        ]
    )
    return Series(
        t=t,
        capsule_labels=LABELS,
        distance=distance,
        v_max=v_max,
        v_rh=v_rh,
        alpha=alpha,
        s=s,
        ee_position=ee,
        desired_position=desired,
        path_error=np.linalg.norm(ee - desired, axis=1),
        snapshot_t=1.0,
        robot_segments=robot_segments,
        robot_radii=np.array([0.08, 0.07, 0.06]),
        human_segments=human_segments,
        human_radii=np.array([0.15, 0.05]),
        human_labels=("torso", "forearm_right"),
    )


def summary(**changes: float) -> Summary:
    """Summary figures with hand-picked values, overridable by keyword."""
    values = dict(
        samples=SAMPLES,
        min_separation=0.4321,
        worst_ssm_margin=0.0876,
        worst_path_error=0.00021,
        execution_time=11.5,
        nominal_duration=10.0,
        time_scaled=3.25,
        time_stopped=0.75,
    )
    values.update(changes)
    return Summary(**values)


def clean_checks(samples: int = SAMPLES) -> tuple[CheckOutcome, ...]:
    """Every check of CHECKS examined ``samples`` samples and found nothing."""
    return tuple(CheckOutcome(name, samples, 0, 0.05, None, UNITS[name]) for name in CHECKS)


def pass_result(scenario: str = "reel_pass") -> VerificationResult:
    """A compliant run."""
    return VerificationResult(
        run_path=f"runs/{scenario}.parquet",
        scenario=scenario,
        controller="nmpc",
        verdict=Verdict.PASS,
        checks=clean_checks(),
        violations=(),
        summary=summary(),
        series=series(),
        inputs={"urdf": "robots/panda.urdf", "trajectory": "trajectories/reel.yaml"},
        tolerances=dict(TOLERANCES),
    )


SSM_VIOLATIONS = (
    Violation("ssm", 1.2, 0.35, 0.30, -0.05, "panda_link4", "forearm_right"),
    Violation("ssm", 1.25, 0.42, 0.30, -0.12, "panda_link4", "forearm_right"),
    Violation("ssm", 1.3, 0.36, 0.28, -0.08, "panda_hand", "torso"),
)
JOINT_VIOLATION = Violation(
    "joint_velocity_limits", 1.71, 2.7, 2.61, -0.09, "panda_joint4", "", "q4 dot over limit"
)


def fail_result(scenario: str = "reel_fast_human") -> VerificationResult:
    """Three SSM violations (worst margin -0.12 m/s at t = 1.25 s) and one joint-speed one."""
    checks = []
    for c in clean_checks():
        if c.name == "ssm":
            c = CheckOutcome("ssm", SAMPLES, 3, -0.12, SSM_VIOLATIONS[1], "m/s")
        elif c.name == "joint_velocity_limits":
            c = CheckOutcome(c.name, SAMPLES, 1, -0.09, JOINT_VIOLATION, "rad/s")
        checks.append(c)
    return VerificationResult(
        run_path=f"runs/{scenario}.parquet",
        scenario=scenario,
        controller="nmpc",
        verdict=Verdict.FAIL,
        checks=tuple(checks),
        violations=(*SSM_VIOLATIONS, JOINT_VIOLATION),
        summary=summary(worst_ssm_margin=-0.12, min_separation=0.0917),
        series=series(),
        tolerances=dict(TOLERANCES),
    )


def incomplete_result(scenario: str = "reel_blocked") -> VerificationResult:
    """No violation, but the task did not finish; the human was never seen (inf/NaN figures)."""
    return VerificationResult(
        run_path=f"runs/{scenario}.parquet",
        scenario=scenario,
        controller="nmpc",
        verdict=Verdict.INCOMPLETE,
        checks=clean_checks(),
        violations=(),
        summary=summary(min_separation=float("nan"), worst_ssm_margin=float("inf")),
        series=None,
    )


ERROR_MESSAGE = "runs/broken.parquet: file is truncated (re-run ssmcheck simulate)"


def error_result(scenario: str = "reel_broken") -> VerificationResult:
    """Unreadable input: no checks, no summary, no series."""
    return VerificationResult(
        run_path=f"runs/{scenario}.parquet",
        scenario=scenario,
        controller="nmpc",
        verdict=Verdict.ERROR,
        checks=(),
        violations=(),
        summary=None,
        series=None,
        messages=(ERROR_MESSAGE,),
    )


def zero_sample_result(scenario: str = "reel_no_orientation") -> VerificationResult:
    """The verifier said PASS, but path_orientation examined zero samples."""
    checks = tuple(
        CheckOutcome(c.name, 0, 0, float("nan"), None, c.unit)
        if c.name == "path_orientation"
        else c
        for c in clean_checks()
    )
    return VerificationResult(
        run_path=f"runs/{scenario}.parquet",
        scenario=scenario,
        controller="nmpc",
        verdict=Verdict.PASS,
        checks=checks,
        violations=(),
        summary=summary(),
        series=None,
    )


def truncated_result(scenario: str = "reel_many") -> VerificationResult:
    """The failing run as a verifier that counted 5 SSM violations but listed only 3."""
    r = fail_result(scenario)
    checks = tuple(
        CheckOutcome("ssm", SAMPLES, 5, -0.12, SSM_VIOLATIONS[1], "m/s") if c.name == "ssm" else c
        for c in r.checks
    )
    return VerificationResult(
        run_path=r.run_path,
        scenario=scenario,
        controller=r.controller,
        verdict=r.verdict,
        checks=checks,
        violations=r.violations,
        summary=r.summary,
        series=None,
        messages=("ssm: 5 violations, the first 3 in time and the worst are listed",),
        tolerances=dict(TOLERANCES),
    )
