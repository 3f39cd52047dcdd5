"""Tests of ssmcheck.report.markdown: the short CI job summary."""

from __future__ import annotations

import dataclasses
import re

from report_cases import (
    ERROR_MESSAGE,
    error_result,
    fail_result,
    incomplete_result,
    pass_result,
    zero_sample_result,
)

from ssmcheck.report.markdown import render_markdown


def _table_rows(text: str, first_cell: str) -> list[list[str]]:
    """Cells of the Markdown table rows whose first cell is ``first_cell``."""
    rows = []
    for line in text.splitlines():
        if line.startswith("| "):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            if cells[0] == first_cell:
                rows.append(cells)
    return rows


def test_verdicts_and_key_figures_per_scenario():
    """Each scenario has one row with its verdict and figures; the heading has the overall."""
    text = render_markdown([pass_result(), fail_result(), incomplete_result()], title="CI")
    assert text.startswith("## CI: ❌ FAIL\n")
    assert "3 scenario(s): 1 PASS, 1 FAIL, 1 INCOMPLETE" in text
    (row,) = _table_rows(text, "reel_pass")
    assert row == ["reel_pass", "✅ PASS", "200", "0.4321", "0.0876", "0.21", "11.5", "10",
                   "1.15", "1.5", "3.25", "0.75"]  # fmt: skip
    (row,) = [r for r in _table_rows(text, "reel_fast_human") if len(r) == 12]
    assert row[1] == "❌ FAIL"
    assert row[3:5] == ["0.0917", "-0.12"]
    (row,) = _table_rows(text, "reel_blocked")
    assert row[1] == "⚠️ INCOMPLETE"
    assert row[3:5] == ["—", "∞"]  # NaN min separation, infinite margin
    assert "the task did not reach the path end" in text


def test_worst_violations_table():
    """The worst SSM violation (t 1.25 s, panda_link4, forearm_right, margin -0.12) is listed."""
    text = render_markdown([fail_result()])
    assert "### Worst violations" in text
    rows = [r for r in _table_rows(text, "reel_fast_human") if len(r) == 9]
    assert rows == [
        ["reel_fast_human", "ssm", "3", "1.25", "panda_link4", "forearm_right", "0.42 m/s",
         "0.3 m/s", "**-0.12 m/s**"],
        ["reel_fast_human", "joint_velocity_limits", "1", "1.71", "panda_joint4", "—",
         "2.7 rad/s", "2.61 rad/s", "**-0.09 rad/s**"],
    ]  # fmt: skip


def test_pass_only_report_is_short_and_has_no_violation_section():
    """A passing report is a heading, a count line and the table, with no violations section."""
    text = render_markdown([pass_result()])
    assert "Worst violations" not in text
    assert "Notes" not in text
    assert len(text.splitlines()) <= 8


def test_error_reasons_are_noted():
    """ERROR scenarios show their reason: the verifier's message or the zero-sample check."""
    text = render_markdown([error_result(), zero_sample_result()])
    assert text.startswith("## ssmcheck compliance report: ⛔ ERROR")
    assert f"- **reel_broken** (ERROR): {ERROR_MESSAGE}" in text
    assert "path_orientation examined zero samples" in text


def test_pipes_in_names_do_not_break_the_table():
    """A scenario name with a pipe is escaped so the row keeps its column count."""
    r = dataclasses.replace(pass_result(), scenario="a|b")
    line = next(x for x in render_markdown([r]).splitlines() if x.startswith("| a"))
    assert line.startswith("| a\\|b | ✅ PASS |")


def test_no_results():
    """An empty invocation says so and is ERROR."""
    text = render_markdown([])
    assert "ERROR" in text and "No scenario was verified." in text


def test_failing_line_names_the_scenarios_and_their_checks():
    """Under the verdict, one line names each scenario that did not PASS and what failed
    (issue 12); an all-PASS report has no such line."""
    from report_cases import fail_result, incomplete_result, pass_result

    text = render_markdown([pass_result(), fail_result(), incomplete_result()])
    assert (
        "Failing: **reel_fast_human** (ssm 3, joint_velocity_limits 1); "
        "**reel_blocked** (task_complete)"
    ) in text
    assert "Failing:" not in render_markdown([pass_result()])


def test_control_characters_and_markup_in_file_names_are_neutralised():
    """Issue 11: a scenario named after files holding an escape sequence, a newline, an image
    link and HTML renders literally: no raw control character, no live link or tag."""
    name = "x\x1b[31m\n![p](http://e.vil/t.png)<img src=x>"
    r = dataclasses.replace(error_result(), scenario=name, messages=(f"bad {name}",))
    text = render_markdown([r])
    assert "\x1b" not in text and "\\x1b" in text
    assert re.search(r"(?<!\\)[<>\[\]]", text) is None  # every bracket escaped
    assert "!\\[p\\](http://e.vil/t.png)\\<img src=x\\>" in text
    row = next(x for x in text.splitlines() if x.startswith("| x"))
    assert row.count(" | ") == len(_table_rows(text, "scenario")[0]) - 1
