"""Tests of ssmcheck.report.terminal: the rich summary (present and absent text)."""

from __future__ import annotations

import dataclasses

from report_cases import (
    ERROR_MESSAGE,
    error_result,
    fail_result,
    incomplete_result,
    pass_result,
    truncated_result,
    zero_sample_result,
)
from rich.console import Console

from ssmcheck.report.terminal import print_summary


def _text(results, **console_kwargs) -> str:
    console = Console(record=True, width=120, **console_kwargs)
    print_summary(results, console)
    return console.export_text(styles=bool(console_kwargs))


def test_passing_run_shows_checks_and_figures_but_no_violations():
    """A PASS run shows its checks, figures and overall PASS; no violation table or FAIL."""
    text = _text([pass_result()])
    assert "reel_pass  PASS  (nmpc)" in text
    assert "ssm" in text and "log_consistency" in text
    assert "min separation 0.4321 m" in text
    assert "worst path error 0.21 mm" in text
    assert "execution 11.5 s vs nominal 10 s (x1.15, 1.5 s lost)" in text
    assert "alpha < 0.99 for 3.25 s" in text and "stopped 0.75 s" in text
    assert "overall: PASS  (1 scenario(s))" in text
    assert "worst violation" not in text
    assert "FAIL" not in text and "NO SAMPLES" not in text


def test_failing_run_shows_the_worst_violation_row():
    """The worst SSM violation appears with time, link, human segment, value, bound, margin."""
    text = _text([pass_result(), fail_result()])
    assert "worst violation per check" in text
    row = next(line for line in text.splitlines() if "forearm_right" in line)
    for part in ("1.25", "ssm", "panda_link4", "0.42 m/s", "0.3 m/s", "-0.12 m/s", "3"):
        assert part in row
    assert "4 violation(s) in total (all listed in the JSON report)." in text
    # the FAIL summary line names the failing scenario and its failing checks (issue 12)
    assert (
        "overall: FAIL  (2 scenario(s): 1 PASS, 1 FAIL) · failing: "
        "reel_fast_human [ssm 3, joint_velocity_limits 1]"
    ) in text
    # the second, non-worst SSM violation (t = 1.2 s) is not in the summary
    assert "-0.05" not in text


def test_units_in_headers_are_not_eaten_as_markup():
    """Bracketed units in table headers (the violations table's ``t [s]``) are printed
    literally, not swallowed as rich markup."""
    text = _text([pass_result(), fail_result()])
    assert "t [s]" in text


def test_error_incomplete_and_zero_samples():
    """ERROR shows its reason and no check table; zero samples shows NO SAMPLES; INCOMPLETE."""
    text = _text([incomplete_result(), error_result(), zero_sample_result()])
    assert ERROR_MESSAGE in text
    assert "no summary figures: nothing was verified" in text
    assert "the task did not reach the end of the path" in text
    assert "NO SAMPLES" in text
    assert "path_orientation examined zero samples" in text
    overall = " ".join(text.split("overall: ")[1].split())  # the line may wrap at 120 columns
    assert overall.startswith("ERROR (3 scenario(s): 1 INCOMPLETE, 2 ERROR) · failing: ")
    assert "reel_blocked [task_complete]" in overall
    assert f"reel_broken [{ERROR_MESSAGE}" in overall
    assert "reel_no_orientation [no samples: path_orientation]" in overall
    error_section = text.split("reel_broken")[1].split("reel_no_orientation")[0]
    assert "checks" not in error_section


def test_verdicts_are_coloured():
    """On a colour terminal PASS is green and FAIL red (bold)."""
    styled = _text([pass_result(), fail_result()], force_terminal=True, color_system="standard")
    assert "\x1b[1;32mPASS\x1b[0m" in styled
    assert "\x1b[1;31mFAIL\x1b[0m" in styled


def test_brackets_in_names_are_literal():
    """A scenario called 'run [bold]x' prints as written (no rich markup)."""
    r = dataclasses.replace(pass_result(), scenario="run [bold]x", run_path="runs/[a].parquet")
    text = _text([r])
    assert "run [bold]x" in text and "runs/[a].parquet" in text


def test_no_results():
    """An empty invocation reports overall ERROR."""
    assert "overall: ERROR  (no scenario verified)" in _text([])


def test_counted_but_unlisted_violations_are_reported():
    """When the verifier counted more violations than it listed, the summary says so."""
    text = _text([truncated_result()])
    assert "6 violation(s) in total (4 listed in the JSON report)." in text
    row = next(line for line in text.splitlines() if line.startswith("FAIL  reel_many"))
    assert "6 violation(s)" in row


def test_quiet_is_one_line_per_scenario_and_the_verdict():
    """--quiet: exactly one line per scenario (verdict, name, failing checks, wall time) and
    the overall line."""
    from ssmcheck.report.terminal import print_quiet

    console = Console(record=True, width=120)
    print_quiet([pass_result(), fail_result()], console, {"reel_pass": 7.94, "reel_fast_human": 1})
    lines = console.export_text().splitlines()
    assert lines == [
        "PASS  reel_pass (7.9 s)",
        "FAIL  reel_fast_human: ssm 3, joint_velocity_limits 1 (1.0 s)",
        "overall: FAIL  (2 scenario(s): 1 PASS, 1 FAIL) · failing: "
        "reel_fast_human [ssm 3, joint_velocity_limits 1]",
    ]


def test_failing_detail_shows_only_the_scenarios_that_did_not_pass():
    """detail="failing" (the default of check) prints the FAIL section, not the PASS one;
    timings appear in the summary lines."""
    console = Console(record=True, width=120)
    results = [pass_result(), fail_result()]
    print_summary(results, console, detail="failing", timings={"reel_pass": 3.25})
    text = console.export_text()
    assert "== reel_fast_human  FAIL" in text and "== reel_pass" not in text
    assert "worst violation per check" in text
    assert "ran in 3.2 s" in text or "ran in 3.3 s" in text


def test_off_a_terminal_long_lines_do_not_wrap(tmp_path):
    """make_console() off a terminal never wraps: a 300-character scenario name stays on the
    line of its verdict."""
    from ssmcheck.report.terminal import make_console, scenario_line

    name = "x" * 300
    with open(tmp_path / "log.txt", "w") as log:
        console = make_console()
        console.file = log  # not a terminal, like a CI log
        assert not console.is_terminal
        console.print(scenario_line(pass_result(name)))
    assert (tmp_path / "log.txt").read_text() == f"PASS  {name}\n"


def test_escape_sequences_in_file_names_do_not_reach_the_terminal():
    """Issue 11: ESC and a newline in a scenario name and a message are shown escaped."""
    import io

    r = dataclasses.replace(
        error_result(), scenario="a\x1b]0;owned\x07b", messages=("m\x1b[2Jn\nz",)
    )
    buffer = io.StringIO()
    print_summary([r], Console(file=buffer, width=200, color_system=None))
    text = buffer.getvalue()
    assert "\x1b" not in text and "\x07" not in text
    assert "a\\x1b]0;owned\\x07b" in text and "m\\x1b[2Jn\\x0az" in text
