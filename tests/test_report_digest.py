"""Tests of ssmcheck.report.digest: number formatting and the worst violation per check."""

from __future__ import annotations

import dataclasses

from report_cases import JOINT_VIOLATION, SSM_VIOLATIONS, fail_result, pass_result

from ssmcheck.report.digest import describe, fmt, key_figures, worst_violations
from ssmcheck.verify.result import CheckOutcome, Violation


def test_fmt_handles_missing_and_infinite_values():
    """None and NaN show as a dash, infinities as ∞, ints as written, floats to 4 digits."""
    assert fmt(None) == "—"
    assert fmt(float("nan")) == "—"
    assert fmt(float("inf")) == "∞"
    assert fmt(float("-inf")) == "-∞"
    assert fmt(12000) == "12000"
    assert fmt(0.123456) == "0.1235"
    assert fmt(0.00021, scale=1e3) == "0.21"


def test_worst_violation_per_check_in_check_order():
    """One row per violated check, ssm before joint limits, carrying the check's worst."""
    rows = worst_violations(fail_result())
    assert [w.check.name for w in rows] == ["ssm", "joint_velocity_limits"]
    assert rows[0].violation == SSM_VIOLATIONS[1]
    assert rows[0].unit == "m/s"
    assert rows[1].violation == JOINT_VIOLATION
    assert worst_violations(pass_result()) == []


def test_worst_falls_back_to_smallest_listed_margin():
    """Without CheckOutcome.worst, the listed violation of smallest margin (-0.12) is used."""
    r = fail_result()
    checks = tuple(dataclasses.replace(c, worst=None) if c.name == "ssm" else c for c in r.checks)
    rows = worst_violations(dataclasses.replace(r, checks=checks))
    assert rows[0].violation.margin == -0.12


def test_violation_of_unknown_check_is_not_hidden():
    """A violation whose check is missing from ``checks`` still gets a row."""
    stray = Violation("new_check", 0.5, 2.0, 1.0, -1.0)
    r = dataclasses.replace(pass_result(), violations=(stray,))
    rows = worst_violations(r)
    assert [(w.check.name, w.violation) for w in rows] == [("new_check", stray)]
    assert isinstance(rows[0].check, CheckOutcome)


def test_nan_margin_counts_as_worst():
    """A NaN margin (NaN in the log) is ranked worse than any number."""
    nan_v = Violation("log_consistency", 0.3, float("nan"), 1e-9, float("nan"), detail="NaN q")
    num_v = Violation("log_consistency", 0.2, 1.0, 1e-9, -1.0)
    r = dataclasses.replace(pass_result(), violations=(num_v, nan_v))
    assert worst_violations(r)[0].violation is nan_v


def test_describe_names_time_check_link_segment_and_numbers():
    """The one-line description carries every field of the violation with the unit."""
    text = describe(SSM_VIOLATIONS[1], "m/s")
    assert text == (
        "ssm at t = 1.25 s link panda_link4 vs human forearm_right: "
        "value 0.42 m/s, bound 0.3 m/s, margin -0.12 m/s"
    )


def test_key_figures_scale_path_error_to_mm():
    """The worst path error 0.00021 m is shown as 0.21 mm; slowdown 11.5/10 = 1.15."""
    figures = key_figures(pass_result())
    expected = ["200", "0.4321", "0.0876", "0.21", "11.5", "10", "1.15", "1.5", "3.25", "0.75"]
    assert figures == expected  # time lost 11.5 - 10 = 1.5 s
