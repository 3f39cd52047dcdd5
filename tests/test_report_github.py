"""Tests of ssmcheck.report.github: workflow-command annotations and the job summary."""

from __future__ import annotations

from pathlib import Path

from report_cases import error_result, fail_result, incomplete_result, pass_result

from ssmcheck.report.github import (
    annotations,
    append_step_summary,
    escape_data,
    escape_property,
    on_github,
)


def test_escaping_follows_the_runner_rules():
    """Data escapes %, CR, LF; properties also ':' and ',' (GitHub's workflow-command rules,
    written out by hand here)."""
    assert escape_data("50% a\r\nb") == "50%25 a%0D%0Ab"
    assert escape_property("a:b,c%\n") == "a%3Ab%2Cc%25%0A"


def test_one_error_per_scenario_that_did_not_pass(tmp_path, monkeypatch):
    """PASS gives no annotation; FAIL names the scenario, its file (relative to the checkout)
    and the failing checks with their counts; ERROR and INCOMPLETE are annotated too."""
    monkeypatch.chdir(tmp_path)
    trajectory = tmp_path / "trajectories" / "reel.yaml"
    results = [pass_result(), fail_result(), incomplete_result(), error_result()]
    lines = annotations(results, {"reel_fast_human": trajectory}, tmp_path / "ssmcheck.yaml")
    assert len(lines) == 3
    assert lines[0] == (
        "::error file=trajectories/reel.yaml,title=ssmcheck FAIL%3A reel_fast_human"
        "::reel_fast_human: FAIL: ssm 3, joint_velocity_limits 1"
    )
    assert lines[1].startswith("::error file=ssmcheck.yaml,title=ssmcheck INCOMPLETE%3A ")
    assert lines[1].endswith("::reel_blocked: INCOMPLETE: task_complete")
    assert "title=ssmcheck ERROR%3A reel_broken::reel_broken: ERROR: " in lines[2]


def test_a_file_outside_the_checkout_keeps_its_path(tmp_path, monkeypatch):
    """A trajectory outside the working directory is named by its full path."""
    monkeypatch.chdir(tmp_path)
    outside = Path("/elsewhere/reel.yaml")
    (line,) = annotations([fail_result()], {"reel_fast_human": outside}, outside)
    assert line.startswith("::error file=/elsewhere/reel.yaml,")


def test_step_summary_is_appended_not_overwritten(tmp_path):
    """The Markdown goes to the end of $GITHUB_STEP_SUMMARY; off GitHub nothing is written."""
    summary = tmp_path / "summary.md"
    summary.write_text("earlier step\n")
    env = {"GITHUB_STEP_SUMMARY": str(summary), "GITHUB_ACTIONS": "true"}
    assert append_step_summary("## ssmcheck: PASS", env) == summary
    assert summary.read_text() == "earlier step\n## ssmcheck: PASS\n"
    assert append_step_summary("x", {}) is None
    assert on_github(env) and not on_github({}) and not on_github({"GITHUB_ACTIONS": "false"})
