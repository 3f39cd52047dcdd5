"""Tests of ssmcheck.report.overall: reported verdicts, overall verdict, exit codes."""

from __future__ import annotations

import dataclasses

import pytest
from report_cases import (
    error_result,
    fail_result,
    incomplete_result,
    pass_result,
    summary,
    zero_sample_result,
)

from ssmcheck.report.overall import exit_code_for, overall_verdict, scenario_verdict
from ssmcheck.verify.result import Verdict


@pytest.mark.parametrize(
    ("makers", "verdict", "code"),
    [
        ([pass_result], Verdict.PASS, 0),
        ([pass_result, incomplete_result], Verdict.INCOMPLETE, 1),
        ([incomplete_result, fail_result, pass_result], Verdict.FAIL, 1),
        ([fail_result, error_result], Verdict.ERROR, 2),
        ([error_result, pass_result], Verdict.ERROR, 2),
    ],
)
def test_overall_is_worst_scenario_and_maps_to_exit_code(makers, verdict, code):
    """Overall = worst of ERROR > FAIL > INCOMPLETE > PASS; PASS 0, FAIL/INCOMPLETE 1, ERROR 2."""
    results = [make() for make in makers]
    assert overall_verdict(results) is verdict
    assert exit_code_for(results) == code


def test_no_results_is_error():
    """An invocation that verified no scenario never exits 0."""
    assert overall_verdict([]) is Verdict.ERROR
    assert exit_code_for([]) == 2


def test_consistent_verdicts_are_kept():
    """A verdict that agrees with its checks is reported unchanged, with no reason."""
    for make in (pass_result, fail_result, incomplete_result, error_result):
        r = make()
        assert scenario_verdict(r) == (r.verdict, "")


def test_pass_with_zero_sample_check_is_error():
    """A PASS whose check examined zero samples is reported ERROR, naming the check."""
    reported = scenario_verdict(zero_sample_result())
    assert reported.verdict is Verdict.ERROR
    assert "path_orientation examined zero samples" in reported.reason
    assert exit_code_for([pass_result(), zero_sample_result()]) == 2


def test_pass_with_zero_samples_in_summary_is_error():
    """A PASS over a run of zero samples is ERROR (docs/design.md#reports: never exit 0)."""
    r = dataclasses.replace(pass_result(), summary=summary(samples=0))
    assert scenario_verdict(r) == (Verdict.ERROR, "verifier said PASS but verified zero samples")


def test_pass_without_checks_or_summary_is_error():
    """A PASS that ran no check, or has no summary, is ERROR."""
    no_checks = dataclasses.replace(pass_result(), checks=())
    assert scenario_verdict(no_checks) == (Verdict.ERROR, "verifier said PASS but ran no check")
    no_summary = dataclasses.replace(pass_result(), summary=None)
    assert scenario_verdict(no_summary).verdict is Verdict.ERROR


def test_pass_or_incomplete_with_violations_is_fail():
    """A PASS or INCOMPLETE that lists violations is reported FAIL, naming the checks."""
    failing = fail_result()
    for verdict in (Verdict.PASS, Verdict.INCOMPLETE):
        r = dataclasses.replace(failing, verdict=verdict)
        reported = scenario_verdict(r)
        assert reported.verdict is Verdict.FAIL
        assert reported.reason == (
            f"verifier said {verdict.value} but recorded violations (ssm, joint_velocity_limits)"
        )
    loose = dataclasses.replace(pass_result(), violations=failing.violations)
    assert scenario_verdict(loose) == (
        Verdict.FAIL,
        "verifier said PASS but recorded violations (4 violation(s))",
    )
