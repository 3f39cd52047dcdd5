"""What every human-readable report shows: the worst violation per check, key figures, numbers.

Margins of different checks have different units ([m/s], [m], [rad], ...), so they are never
ranked against each other: the "worst violations" of a scenario are the worst violation of each
violated check, in the order of :data:`ssmcheck.verify.result.CHECKS`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ssmcheck.io.excerpt import sanitize
from ssmcheck.report.overall import scenario_verdict
from ssmcheck.verify.result import CHECKS, CheckOutcome, Verdict, VerificationResult, Violation

__all__ = [
    "KEY_FIGURES",
    "WorstViolation",
    "check_unit",
    "describe",
    "failure_summary",
    "fmt",
    "key_figures",
    "nobody_in_cell",
    "total_violations",
    "worst_violations",
]

_NO_VALUE = "—"


def fmt(x: float | None, digits: int = 4, scale: float = 1.0) -> str:
    """Format a number for people: ``digits`` significant digits, ``—`` for None/NaN.

    Args:
        x: Value (SI), or None.
        digits: Significant digits.
        scale: Factor applied before formatting (1e3 to show [m] as [mm]).
    """
    if x is None:
        return _NO_VALUE
    if isinstance(x, int) and not isinstance(x, bool) and scale == 1.0:
        return str(x)
    x = float(x)
    if math.isnan(x):
        return _NO_VALUE
    if math.isinf(x):
        return "∞" if x > 0 else "-∞"
    return f"{x * scale:.{digits}g}"


class WorstViolation(NamedTuple):
    """The worst violation of one violated check, with the check's totals."""

    check: CheckOutcome
    violation: Violation
    unit: str


def describe(v: Violation, unit: str = "") -> str:
    """Return one line naming a violation: check, time, link, human segment, value, bound, margin.

    Args:
        v: The violation.
        unit: Unit of its value, bound and margin (e.g. ``m/s``), or empty.
    """
    u = f" {unit}" if unit else ""
    where = ""
    if v.link:
        where += f" link {v.link}"
    if v.human_segment:
        where += f" vs human {v.human_segment}"
    text = (
        f"{v.check} at t = {fmt(v.t)} s{where}: value {fmt(v.value)}{u}, "
        f"bound {fmt(v.bound)}{u}, margin {fmt(v.margin)}{u}"
    )
    if v.detail:
        text += f" ({v.detail})"
    return text


def check_unit(result: VerificationResult, check: str) -> str:
    """Return the unit the verifier gave for ``check`` (empty when unknown)."""
    for outcome in result.checks:
        if outcome.name == check:
            return outcome.unit
    return ""


def total_violations(result: VerificationResult) -> int:
    """Violations counted by the checks (at least the number listed in ``result.violations``)."""
    return max(sum(c.violations for c in result.checks), len(result.violations))


def _check_rank(name: str) -> int:
    return CHECKS.index(name) if name in CHECKS else len(CHECKS)


def worst_violations(result: VerificationResult) -> list[WorstViolation]:
    """Return the worst violation of every violated check of one scenario.

    A check with a violation count but no ``worst`` falls back to the smallest-margin entry of
    ``result.violations`` for that check; a violation of a check absent from ``result.checks``
    still appears (with a synthetic outcome), so no violation is hidden from the summary.
    """
    by_check: dict[str, list[Violation]] = {}
    for v in result.violations:
        by_check.setdefault(v.check, []).append(v)
    out: list[WorstViolation] = []
    seen: set[str] = set()
    for outcome in result.checks:
        seen.add(outcome.name)
        listed = by_check.get(outcome.name, [])
        worst = outcome.worst
        if worst is None and listed:
            worst = min(listed, key=lambda v: _margin_key(v.margin))
        if worst is not None and (outcome.violations > 0 or listed):
            out.append(WorstViolation(outcome, worst, outcome.unit))
    for name, listed in by_check.items():
        if name in seen:
            continue
        worst = min(listed, key=lambda v: _margin_key(v.margin))
        outcome = CheckOutcome(name, 0, len(listed), worst.margin, worst)
        out.append(WorstViolation(outcome, worst, ""))
    out.sort(key=lambda w: _check_rank(w.check.name))
    return out


def _margin_key(margin: float) -> float:
    """Sort key putting NaN margins (a NaN in the log) first: they are the worst."""
    return -math.inf if math.isnan(margin) else margin


class KeyFigure(NamedTuple):
    """One headline figure: column label, summary attribute, display scale."""

    label: str
    attribute: str
    scale: float


KEY_FIGURES: tuple[KeyFigure, ...] = (
    KeyFigure("samples", "samples", 1.0),
    KeyFigure("min separation [m]", "min_separation", 1.0),
    KeyFigure("worst SSM margin [m/s]", "worst_ssm_margin", 1.0),
    KeyFigure("worst path error [mm]", "worst_path_error", 1e3),
    KeyFigure("execution time [s]", "execution_time", 1.0),
    KeyFigure("nominal [s]", "nominal_duration", 1.0),
    KeyFigure("slowdown [-]", "slowdown", 1.0),
    KeyFigure("time lost [s]", "time_lost", 1.0),
    KeyFigure("alpha < 0.99 [s]", "time_scaled", 1.0),
    KeyFigure("stopped [s]", "time_stopped", 1.0),
)
"""Summary figures shown by every human-readable report, in this order."""


def key_figures(result: VerificationResult) -> list[str]:
    """Return the formatted :data:`KEY_FIGURES` of one scenario (``—`` without a summary)."""
    if result.summary is None:
        return [_NO_VALUE] * len(KEY_FIGURES)
    return [fmt(getattr(result.summary, k.attribute), scale=k.scale) for k in KEY_FIGURES]


def nobody_in_cell(r: VerificationResult) -> bool:
    """True when the run had nobody in the cell: no distance at any sample, no human capsule,
    and no sample where the human was *unknown* (an untracked person is not nobody)."""
    if r.series is None:
        return False
    distance = np.asarray(r.series.distance, dtype=float)
    unknown = [c for c in r.checks if c.name == "human_unknown_stopped"]
    untracked = bool(unknown) and np.isfinite(unknown[0].worst_margin)
    return not np.isfinite(distance).any() and len(r.series.human_segments) == 0 and not untracked


def failure_summary(r: VerificationResult) -> str:
    """What made a scenario not PASS, in a few words: failing checks with their counts.

    Empty for a PASS. ``ssm 12, path_position 3`` for a FAIL; ``task_complete`` for an
    INCOMPLETE; the first message for an ERROR; ``no samples: CHECK`` for an empty check.
    """
    reported = scenario_verdict(r)
    if reported.verdict is Verdict.PASS:
        return ""
    parts = [f"{w.check.name} {max(w.check.violations, 1)}" for w in worst_violations(r)]
    parts += [f"no samples: {c.name}" for c in r.checks if c.samples_checked <= 0]
    if reported.verdict is Verdict.INCOMPLETE:
        parts.append("task_complete")
    if reported.verdict is Verdict.ERROR and not parts:
        parts.append(next((m for m in (*r.messages, reported.reason) if m), "not verified"))
    return sanitize(", ".join(parts))  # messages quote file names: no control characters
