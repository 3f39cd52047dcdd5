"""Rich terminal summary of a verification: verdicts, checks, worst violations, key figures.

Human text, not a contract: scripts should read the JSON report. Colour follows rich, which
drops it when not on a terminal and honours ``NO_COLOR``. Every string is printed as plain
:class:`rich.text.Text`, never as markup, so ``[m]`` in a label or a bracket in a file name
shows as written; control characters of user-derived text (file names, messages) are
escaped (:func:`ssmcheck.io.excerpt.sanitize`), so no escape sequence reaches the terminal.
Off a terminal (a CI log, a pipe) :func:`make_console` never wraps a line and section rules
become plain headings.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ssmcheck.console import make_console  # re-exported: reports print through it
from ssmcheck.io.excerpt import sanitize
from ssmcheck.report.digest import (
    failure_summary,
    fmt,
    nobody_in_cell,
    total_violations,
    worst_violations,
)
from ssmcheck.report.overall import SEVERITY, overall_verdict, scenario_verdict
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = [
    "VERDICT_STYLE",
    "make_console",
    "print_quiet",
    "print_summary",
    "scenario_line",
]


VERDICT_STYLE: dict[Verdict, str] = {
    Verdict.PASS: "bold green",
    Verdict.FAIL: "bold red",
    Verdict.INCOMPLETE: "bold yellow",
    Verdict.ERROR: "bold magenta",
}


def _verdict_text(v: Verdict) -> Text:
    return Text(v.value, style=VERDICT_STYLE[v])


def _heading(console: Console, text: Text) -> None:
    """A section rule on a terminal, a plain line elsewhere (a 1000-column rule helps nobody)."""
    if console.is_terminal:
        console.rule(text, align="left")
    else:
        console.print(Text.assemble("== ", text))


def _seconds(timings: Mapping[str, float] | None, scenario: str) -> str:
    value = (timings or {}).get(scenario)
    return "" if value is None else f" ({value:.1f} s)"


def scenario_line(r: VerificationResult, timings: Mapping[str, float] | None = None) -> Text:
    """``FAIL  name: ssm 12, path_position 3 (8.1 s)``: one scenario on one line."""
    verdict = scenario_verdict(r).verdict
    text = Text.assemble(_verdict_text(verdict), "  ", (sanitize(r.scenario), "bold"))
    why = failure_summary(r)
    if why:
        text.append(f": {why}")
    text.append(_seconds(timings, r.scenario))
    return text


def _overall_line(results: Sequence[VerificationResult]) -> Text:
    """``overall: FAIL  (4 scenario(s): 3 PASS, 1 FAIL) · failing: name [ssm 12]``."""
    overall = overall_verdict(results)
    if not results:
        return Text.assemble("overall: ", _verdict_text(overall), "  (no scenario verified)")
    counts: dict[Verdict, int] = {}
    for r in results:
        verdict = scenario_verdict(r).verdict
        counts[verdict] = counts.get(verdict, 0) + 1
    ranked = sorted(counts.items(), key=lambda kv: SEVERITY[kv[0]])
    tally = ", ".join(f"{n} {v.value}" for v, n in ranked)
    text = Text.assemble("overall: ", _verdict_text(overall), f"  ({len(results)} scenario(s)")
    text.append(f": {tally})" if len(counts) > 1 else ")")
    failing = [
        f"{sanitize(r.scenario)} [{failure_summary(r)}]" for r in results if failure_summary(r)
    ]
    if failing:
        text.append(" · failing: " + "; ".join(failing))
    return text


def print_quiet(
    results: Sequence[VerificationResult],
    console: Console,
    timings: Mapping[str, float] | None = None,
) -> None:
    """One line per scenario, then the overall verdict (``check --quiet``)."""
    for r in results:
        console.print(scenario_line(r, timings))
    console.print(_overall_line(results))


def _table(title: str | None, columns: Sequence[tuple[str, bool]], **kwargs: object) -> Table:
    """A table whose headers are plain text; ``columns`` = (header, right-aligned)."""
    table = Table(title=title, title_justify="left", **kwargs)  # type: ignore[arg-type]
    for header, right in columns:
        # Fold rather than truncate: scenario names and numbers must stay readable in full.
        table.add_column(Text(header), justify="right" if right else "left", overflow="fold")
    return table


def _row(table: Table, *cells: str | Text) -> None:
    table.add_row(*(c if isinstance(c, Text) else Text(c) for c in cells))


def _checks_table(r: VerificationResult) -> Table:
    table = _table(
        "checks",
        [
            ("check", False),
            ("status", False),
            ("samples", True),
            ("violations", True),
            ("worst margin", True),
        ],
        show_edge=False,
        pad_edge=False,
    )
    for c in r.checks:
        if c.violations > 0:
            status = Text("FAIL", style=VERDICT_STYLE[Verdict.FAIL])
        elif c.samples_checked <= 0:
            status = Text("NO SAMPLES", style=VERDICT_STYLE[Verdict.ERROR])
        else:
            status = Text("ok", style="green")
        unit = f" {c.unit}" if c.unit else ""
        _row(
            table,
            c.name,
            status,
            str(c.samples_checked),
            str(c.violations),
            fmt(c.worst_margin) + unit,
        )
    return table


def _violations_table(r: VerificationResult) -> Table | None:
    rows = worst_violations(r)
    if not rows:
        return None
    table = _table(
        "worst violation per check",
        [
            ("t [s]", True),
            ("check", False),
            ("link", False),
            ("human segment", False),
            ("value", True),
            ("bound", True),
            ("margin", True),
            ("count", True),
        ],
        show_edge=False,
        pad_edge=False,
    )
    for w in rows:
        v, u = w.violation, f" {w.unit}" if w.unit else ""
        _row(
            table,
            fmt(v.t),
            v.check,
            v.link or "—",
            v.human_segment or "—",
            fmt(v.value) + u,
            fmt(v.bound) + u,
            Text(fmt(v.margin) + u, style="bold red"),
            str(w.check.violations),
        )
    return table


def _figures_lines(r: VerificationResult) -> list[str]:
    """The key figures of one scenario, on two lines."""
    s = r.summary
    if s is None:
        return ["no summary figures: nothing was verified"]
    return [
        f"samples {s.samples} · min separation {fmt(s.min_separation)} m · "
        f"worst SSM margin {fmt(s.worst_ssm_margin)} m/s · "
        f"worst path error {fmt(s.worst_path_error, scale=1e3)} mm",
        f"execution {fmt(s.execution_time)} s vs nominal {fmt(s.nominal_duration)} s "
        f"(x{fmt(s.slowdown, 3)}, {fmt(s.time_lost)} s lost) · alpha < 0.99 for "
        f"{fmt(s.time_scaled)} s · stopped {fmt(s.time_stopped)} s",
    ]


def _overview_lines(
    results: Sequence[VerificationResult], timings: Mapping[str, float] | None
) -> list[Text]:
    """One line per scenario (lines wrap at words, so long scenario names stay readable)."""
    lines = []
    for r in results:
        s = r.summary
        text = Text.assemble(
            _verdict_text(scenario_verdict(r).verdict), "  ", (sanitize(r.scenario), "bold")
        )
        text.append(f"  {total_violations(r)} violation(s)")
        why = failure_summary(r)
        if why:
            text.append(f" [{why}]")
        if nobody_in_cell(r):
            text.append(" · nobody in the cell")
        if s is not None:
            text.append(
                f" · min sep. {fmt(s.min_separation)} m"
                f" · SSM margin {fmt(s.worst_ssm_margin)} m/s"
                f" · path err. {fmt(s.worst_path_error, scale=1e3)} mm"
                f" · time {fmt(s.execution_time)} s / nominal {fmt(s.nominal_duration)} s"
            )
        seconds = (timings or {}).get(r.scenario)
        if seconds is not None:
            text.append(f" · ran in {seconds:.1f} s")
        lines.append(text)
    return lines


def print_summary(
    results: Sequence[VerificationResult],
    console: Console,
    *,
    detail: str = "all",
    timings: Mapping[str, float] | None = None,
) -> None:
    """Print the summary of an invocation: one section per scenario, then the overall verdict.

    Args:
        results: One verified run per scenario.
        console: Where to print (``Console(stderr=True)`` keeps stdout for ``--json``).
        detail: ``all`` (a section per scenario), ``failing`` (sections of the scenarios that
            did not PASS only) or ``none``.
        timings: Wall time per scenario [s] (simulation + verification), shown when given.
    """
    for r in results:
        reported = scenario_verdict(r)
        if detail == "none" or (detail == "failing" and reported.verdict is Verdict.PASS):
            continue
        head = Text.assemble(
            (sanitize(r.scenario), "bold"),
            "  ",
            _verdict_text(reported.verdict),
            f"  ({r.controller})",
        )
        _heading(console, head)
        console.print(Text(f"run: {sanitize(r.run_path)}"))
        if r.basis:
            console.print(Text(sanitize(r.basis), style="bold"))
            console.print(Text(" · ".join(f"{k} {v}" for k, v in r.parameters)))
        for message in (*r.messages, reported.reason):
            if message:
                console.print(Text(sanitize(message), style="yellow"))
        if reported.verdict is Verdict.INCOMPLETE:
            console.print(Text("the task did not reach the end of the path", style="yellow"))
        for line in _figures_lines(r):
            console.print(Text(line))
        if r.checks:
            console.print(_checks_table(r))
        violations = _violations_table(r)
        if violations is not None:
            console.print(violations)
            total, listed = total_violations(r), len(r.violations)
            where = "all listed" if listed == total else f"{listed} listed"
            console.print(Text(f"{total} violation(s) in total ({where} in the JSON report)."))
    if results:
        _heading(console, Text("summary"))
        for line in _overview_lines(results, timings):
            console.print(line)
    console.print(_overall_line(results))
