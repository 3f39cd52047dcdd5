"""A point's record: the verification result survives the JSON round trip."""

from __future__ import annotations

import json

from report_cases import fail_result

from ssmcheck.report import scenario_verdict
from ssmcheck.sweep.record import figures, result_from_dict, result_to_dict


def test_round_trip_keeps_everything_but_the_series():
    """result -> JSON text -> result is equal, series dropped; the reported verdict is kept."""
    original = fail_result()
    text = json.dumps(result_to_dict(original))
    back = result_from_dict(json.loads(text))
    assert back.series is None
    assert back == original.__class__(**{**original.__dict__, "series": None})
    assert scenario_verdict(back) == scenario_verdict(original)


def test_figures_name_the_first_failed_check():
    """The failing case's figures: FAIL, its SSM check and the worst violation's link."""
    result = fail_result()
    f = figures(result)
    assert f["verdict"] == "FAIL"
    assert f["failed_check"] == "ssm"
    assert f["failed_link"] == next(c for c in result.checks if c.name == "ssm").worst.link
