"""Tests of ssmcheck.report.json_: the versioned JSON schema."""

from __future__ import annotations

import json
from datetime import UTC, datetime

import pytest
from report_cases import (
    ERROR_MESSAGE,
    SSM_VIOLATIONS,
    error_result,
    fail_result,
    incomplete_result,
    pass_result,
    truncated_result,
    zero_sample_result,
)

from ssmcheck import __version__
from ssmcheck.report.json_ import render_json, report_dict
from ssmcheck.verify.result import CHECKS


@pytest.fixture(scope="module")
def doc() -> dict:
    """The parsed JSON report of all five hand-built cases."""
    results = [
        pass_result(),
        fail_result(),
        incomplete_result(),
        error_result(),
        zero_sample_result(),
    ]
    return json.loads(render_json(results, title="nightly"))


def test_top_level_schema_keys(doc):
    """The document names its schema, version 1, the tool version and a UTC time stamp."""
    assert doc["schema"] == "ssmcheck-report"
    assert doc["schema_version"] == 1
    assert doc["tool_version"] == __version__
    assert doc["title"] == "nightly"
    stamp = datetime.strptime(doc["generated_at"], "%Y-%m-%dT%H:%M:%SZ")
    assert abs((stamp.replace(tzinfo=UTC) - datetime.now(UTC)).total_seconds()) < 60
    assert doc["overall_verdict"] == "ERROR"
    assert doc["exit_code"] == 2
    assert [s["scenario"] for s in doc["scenarios"]] == [
        "reel_pass",
        "reel_fast_human",
        "reel_blocked",
        "reel_broken",
        "reel_no_orientation",
    ]


def test_numbers_round_trip(doc):
    """Summary figures come back exactly; slowdown = 11.5 / 10 = 1.15."""
    s = doc["scenarios"][0]["summary"]
    assert s == {
        "samples": 200,
        "min_separation": 0.4321,
        "worst_ssm_margin": 0.0876,
        "worst_path_error": 0.00021,
        "execution_time": 11.5,
        "nominal_duration": 10.0,
        "slowdown": pytest.approx(1.15, rel=1e-12),
        "time_scaled": 3.25,
        "time_lost": 1.5,  # 11.5 - 10 s
        "time_stopped": 0.75,
    }


def test_every_violation_is_included(doc):
    """All four violations of the failing run appear in order with every field."""
    failing = doc["scenarios"][1]
    assert failing["verdict"] == "FAIL"
    assert len(failing["violations"]) == 4
    assert failing["violations"][1] == {
        "check": "ssm",
        "t": 1.25,
        "value": 0.42,
        "bound": 0.30,
        "margin": -0.12,
        "link": "panda_link4",
        "human_segment": "forearm_right",
        "detail": "",
    }
    ssm = next(c for c in failing["checks"] if c["name"] == "ssm")
    assert ssm["passed"] is False
    assert ssm["violations"] == 3
    assert ssm["worst_margin"] == -0.12
    assert ssm["worst"]["t"] == SSM_VIOLATIONS[1].t
    assert [c["name"] for c in failing["checks"]] == list(CHECKS)


def test_nan_and_inf_are_null(doc):
    """NaN and infinite figures are written as null, and the text is strict JSON."""
    s = doc["scenarios"][2]["summary"]
    assert s["min_separation"] is None
    assert s["worst_ssm_margin"] is None
    text = render_json([incomplete_result(), zero_sample_result()])
    assert "NaN" not in text and "Infinity" not in text
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard constant {c}"))


def test_error_scenario_has_null_summary_and_reason(doc):
    """An ERROR run has summary null, no checks, and its message."""
    broken = doc["scenarios"][3]
    assert broken["verdict"] == "ERROR"
    assert broken["summary"] is None
    assert broken["checks"] == []
    assert broken["messages"] == [ERROR_MESSAGE]


def test_zero_sample_check_is_not_passed(doc):
    """A check with zero samples has passed false; the scenario is reported ERROR with reason."""
    sc = doc["scenarios"][4]
    assert sc["verifier_verdict"] == "PASS"
    assert sc["verdict"] == "ERROR"
    assert "path_orientation" in sc["verdict_reason"]
    orientation = next(c for c in sc["checks"] if c["name"] == "path_orientation")
    assert orientation["passed"] is False
    assert orientation["samples_checked"] == 0
    assert orientation["worst_margin"] is None


def test_fixed_time_stamp():
    """generated_at is rendered in UTC from an aware datetime."""
    from datetime import timedelta, timezone

    when = datetime(2025, 1, 31, 13, 0, 0, tzinfo=timezone(timedelta(hours=1)))
    assert report_dict([pass_result()], generated_at=when)["generated_at"] == "2025-01-31T12:00:00Z"


def test_tolerances_and_violation_totals():
    """Tolerances are recorded; violations_total counts violations the verifier did not list."""
    doc = json.loads(render_json([fail_result(), truncated_result()]))
    full, cut = doc["scenarios"]
    assert full["tolerances"] == {"tol_p": 1e-3, "tol_o": 0.01, "tol_v": 1e-3}
    assert (full["violations_total"], len(full["violations"])) == (4, 4)
    assert (cut["violations_total"], len(cut["violations"])) == (6, 4)  # 5 ssm + 1 joint
