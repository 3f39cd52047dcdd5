"""Value types of a verification: violations, per-check outcomes, verdict, summary figures.

Reports (``ssmcheck.report``) render these; nothing here computes anything.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

SLOWED_ALPHA = 0.99  # [-] below this path-speed scaling a slowdown is visible (1 % slower)


class Verdict(StrEnum):
    """Outcome of verifying one run (docs/design.md#verification)."""

    PASS = "PASS"  # every sample checked, no violation, task complete
    FAIL = "FAIL"  # at least one violation
    INCOMPLETE = "INCOMPLETE"  # no violation, but the task did not reach s_max
    ERROR = "ERROR"  # unreadable or inconsistent input; nothing could be verified


# Check names (stable: they are JUnit test-case names and JSON keys).
CHECKS: tuple[str, ...] = (
    "requirements",  # the run's metadata equals the declared requirement (project / cell file)
    "reaction_time",  # T_r covers sensor latency + one control period (docs/design.md#ssm)
    "ssm",  # eq. (6) for every robot capsule x human capsule pair
    "ssm_between_samples",  # eq. (6) at every instant of every period (zero-order hold)
    "human_unknown_stopped",  # human unknown at any instant of a period => robot stopped
    "human_speed",  # the person no faster than the cell's assumed v_h_max (ISO 13855)
    "path_position",  # |x_des(s) - FK(q)| <= tol_p
    "path_orientation",  # angle(R_des(s)^T R(q)) <= tol_o (pose tasks)
    "path_curve_distance",  # distance of the EE to the path curve <= tol_p, independent of s
    "s_monotonic",  # s non-decreasing and within [0, s_max]
    "joint_position_limits",
    "joint_velocity_limits",
    "log_consistency",  # q_{k+1} = q_k + dt u_k, s update, constant dt, monotonic t, no NaN
)


@dataclass(frozen=True)
class Violation:
    """One failed check at one sample; ``margin = bound - value`` (< 0 means violated)."""

    check: str
    t: float  # [s]
    value: float
    bound: float
    margin: float
    link: str = ""  # robot link / capsule label, where it applies
    human_segment: str = ""  # human capsule, where it applies
    detail: str = ""


@dataclass(frozen=True)
class CheckOutcome:
    """Result of one check over the whole run."""

    name: str
    samples_checked: int
    violations: int
    worst_margin: float  # smallest margin over all samples (same unit as the check) or nan
    worst: Violation | None = None  # the violation with the smallest margin
    unit: str = ""

    @property
    def passed(self) -> bool:
        """True when the check examined samples and found no violation."""
        return self.samples_checked > 0 and self.violations == 0


@dataclass(frozen=True)
class Summary:
    """Headline figures of a run."""

    samples: int
    min_separation: float  # [m] over all pairs and samples where the human is known
    worst_ssm_margin: float  # [m/s] min over pairs of v_max + tol_v - v_rh
    worst_path_error: float  # [m]
    execution_time: float  # [s] time at which s reached s_max (or the run end)
    nominal_duration: float  # [s]
    time_scaled: float  # [s] time slowed visibly: alpha < SLOWED_ALPHA (0.99), before completion
    time_stopped: float  # [s] total time with all |u| ~ 0 before completion

    @property
    def time_lost(self) -> float:
        """Execution time minus nominal duration [s]: what a person waiting for the task sees."""
        return self.execution_time - self.nominal_duration

    @property
    def slowdown(self) -> float:
        """Execution time over nominal duration [-]."""
        return self.execution_time / self.nominal_duration if self.nominal_duration else np.nan


@dataclass(frozen=True)
class Series:
    """Per-sample curves for plots: closest pair per robot capsule (recomputed, not logged)."""

    t: np.ndarray  # (K,) [s]
    capsule_labels: tuple[str, ...]  # R robot capsule labels
    distance: np.ndarray  # (K, R) [m] min over human capsules
    v_max: np.ndarray  # (K, R) [m/s] of the pair with the smallest margin
    v_rh: np.ndarray  # (K, R) [m/s] same pair
    alpha: np.ndarray  # (K,)
    s: np.ndarray  # (K,) [m]
    ee_position: np.ndarray  # (K, 3) [m]
    desired_position: np.ndarray  # (K, 3) [m] x_des(s_k)
    path_error: np.ndarray  # (K,) [m]
    # Cell at the closest approach (for the picture): capsule segments and radii [m].
    snapshot_t: float = float("nan")  # [s]
    robot_segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))  # (R,2,3)
    robot_radii: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (R,)
    human_segments: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))  # (H,2,3)
    human_radii: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (H,)
    human_labels: tuple[str, ...] = ()


@dataclass(frozen=True)
class VerificationResult:
    """Everything a report needs about one verified run."""

    run_path: str
    scenario: str
    controller: str
    verdict: Verdict
    checks: tuple[CheckOutcome, ...]
    violations: tuple[Violation, ...]  # all of them, time-ordered
    summary: Summary | None
    series: Series | None = None
    messages: tuple[str, ...] = field(default=())  # warnings, the ERROR reason
    inputs: dict[str, str] = field(default_factory=dict)  # role -> path
    # tolerances the checks used: tol_p [m], tol_o [rad], tol_v [m/s]
    tolerances: dict[str, float] = field(default_factory=dict)
    # what the run was checked against, in words (report headers), and its parameters
    basis: str = ""
    parameters: tuple[tuple[str, str], ...] = ()
