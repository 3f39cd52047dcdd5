"""Markdown report, short enough for a CI job summary (GitHub ``$GITHUB_STEP_SUMMARY``).

A line naming the failing scenarios and their failing checks, one table of scenario × verdict
× key figures, then one row per violated check with its worst violation, then the reasons of
ERROR verdicts and the runs with nobody in the cell. Details live in the JSON and HTML reports.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from ssmcheck.io.excerpt import sanitize
from ssmcheck.report.digest import (
    KEY_FIGURES,
    failure_summary,
    fmt,
    key_figures,
    nobody_in_cell,
    worst_violations,
)
from ssmcheck.report.overall import overall_verdict, scenario_verdict
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = ["escape_markdown", "render_markdown"]

_ICON = {
    Verdict.PASS: "✅",
    Verdict.FAIL: "❌",
    Verdict.INCOMPLETE: "⚠️",
    Verdict.ERROR: "⛔",
}

MAX_VIOLATION_ROWS = 20
"""Worst-violation rows shown at most (one per scenario × violated check)."""


_MARKUP = re.compile(r"([\\`\[\]<>&|~])")


def escape_markdown(text: object) -> str:
    """User-derived text (file names, messages) as literal Markdown on one line: control
    characters escaped (:func:`ssmcheck.io.excerpt.sanitize`), and the characters that make
    links, images, HTML, code or table cells backslash-escaped."""
    return _MARKUP.sub(r"\\\1", sanitize(text))


def _cell(text: str) -> str:
    """Escape a table cell: pipes, markup and line breaks would break the row."""
    bold = text.startswith("**") and text.endswith("**") and len(text) > 4
    inner = escape_markdown(text[2:-2] if bold else text)
    return (f"**{inner}**" if bold else inner) or " "


def _inline(text: str) -> str:
    """Flatten text for one Markdown line."""
    return escape_markdown(text).replace("*", "\\*")


def _row(cells: Sequence[str]) -> str:
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


def render_markdown(
    results: Sequence[VerificationResult], *, title: str = "ssmcheck compliance report"
) -> str:
    """Return the Markdown report.

    Args:
        results: One verified run per scenario.
        title: Heading of the report.
    """
    overall = overall_verdict(results)
    lines = [f"## {title}: {_ICON[overall]} {overall.value}", ""]
    counts = {v: 0 for v in Verdict}
    for r in results:
        counts[scenario_verdict(r).verdict] += 1
    lines.append(
        f"{len(results)} scenario(s): "
        + ", ".join(f"{n} {v.value}" for v, n in counts.items() if n)
        if results
        else "No scenario was verified."
    )
    failing = [f"**{_inline(r.scenario)}** ({_inline(failure_summary(r))})" for r in results]
    failing = [f for r, f in zip(results, failing, strict=True) if failure_summary(r)]
    if failing:
        lines += ["", "Failing: " + "; ".join(failing)]
    lines.append("")
    for basis, parameters in dict.fromkeys((r.basis, r.parameters) for r in results if r.basis):
        listing = " · ".join(f"{k} {v}" for k, v in parameters)
        lines += [f"**{_inline(basis)}**: {_inline(listing)}", ""]
    if results:
        lines.append(_row(["scenario", "verdict", *(k.label for k in KEY_FIGURES)]))
        lines.append(_row(["---"] * (2 + len(KEY_FIGURES))))
        for r in results:
            verdict = scenario_verdict(r).verdict
            lines.append(_row([r.scenario, f"{_ICON[verdict]} {verdict.value}", *key_figures(r)]))
        lines.append("")

    rows = [(r, w) for r in results for w in worst_violations(r)]
    if rows:
        lines += ["### Worst violations", ""]
        header = ["scenario", "check", "count", "t [s]", "link", "human segment"]
        lines.append(_row([*header, "value", "bound", "margin"]))
        lines.append(_row(["---"] * (len(header) + 3)))
        for r, w in rows[:MAX_VIOLATION_ROWS]:
            v, u = w.violation, f" {w.unit}" if w.unit else ""
            lines.append(
                _row(
                    [
                        r.scenario,
                        w.check.name,
                        str(w.check.violations),
                        fmt(v.t),
                        v.link or "—",
                        v.human_segment or "—",
                        fmt(v.value) + u,
                        fmt(v.bound) + u,
                        f"**{fmt(v.margin)}{u}**",
                    ]
                )
            )
        if len(rows) > MAX_VIOLATION_ROWS:
            lines.append("")
            lines.append(f"… {len(rows) - MAX_VIOLATION_ROWS} more rows in the JSON report.")
        lines.append("")

    notes = []
    for r in results:
        reported = scenario_verdict(r)
        if reported.verdict is Verdict.ERROR or reported.reason:
            reasons = "; ".join(m for m in (*r.messages, reported.reason) if m)
            reasons = reasons or "verification could not be performed"
            notes.append(
                f"- **{_inline(r.scenario)}** ({reported.verdict.value}): {_inline(reasons)}"
            )
        elif reported.verdict is Verdict.INCOMPLETE:
            notes.append(
                f"- **{_inline(r.scenario)}** (INCOMPLETE): the task did not reach the path end"
            )
    notes += [
        f"- **{_inline(r.scenario)}**: nobody in the cell" for r in results if nobody_in_cell(r)
    ]
    if notes:
        lines += ["### Notes", "", *notes, ""]
    return "\n".join(lines)
