"""Self-contained HTML report: tables and embedded plots in ONE file, no network access.

Everything is inline: the style sheet in ``<style>``, every figure as a base64 PNG data URI
(``<img data-plot=KIND src="data:image/png;base64,...">``, kinds in
:data:`ssmcheck.report.plots.PLOT_KINDS`); no font or link to any address, so the file
opens the same offline, from a CI artefact, or attached to an assessment. The only scripts are
the 3-D replay's (:mod:`ssmcheck.report.replay`: plotly.js embedded, data inline).

Readable at any length: a scenario shows its figures, checks, worst violation per check and
plots first; its full violation list comes last with :data:`SHOWN_VIOLATION_ROWS` rows open
and the rest (up to :data:`MAX_VIOLATION_ROWS`) folded in a ``<details>`` element (no script
needed), with the count, the complete list being in the JSON report. A run with nobody in
the cell says so instead of drawing empty distance and speed axes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from datetime import UTC, datetime
from html import escape

from ssmcheck import __version__
from ssmcheck.report.digest import (
    KEY_FIGURES,
    fmt,
    key_figures,
    nobody_in_cell,
    total_violations,
    worst_violations,
)
from ssmcheck.report.overall import overall_verdict, scenario_verdict
from ssmcheck.report.plots import PLOT_KINDS, render_plots
from ssmcheck.report.replay import render_replays
from ssmcheck.verify.result import Verdict, VerificationResult, Violation

__all__ = ["MAX_VIOLATION_ROWS", "SHOWN_VIOLATION_ROWS", "render_html"]

MAX_VIOLATION_ROWS = 500
"""Rows of the full violation table per scenario at most (all are in the JSON report)."""

SHOWN_VIOLATION_ROWS = 20
"""Rows of the violation table shown unfolded; the others are in a closed ``<details>``."""

_HUMAN_PLOTS = ("distance", "speeds", "closest_approach")  # empty when nobody is in the cell

_COLOUR = {
    Verdict.PASS: "#1a7f37",
    Verdict.FAIL: "#cf222e",
    Verdict.INCOMPLETE: "#9a6700",
    Verdict.ERROR: "#8250df",
}

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1100px;
       color: #1f2328; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.25em; border-bottom: 1px solid #d0d7de;
     padding-bottom: .2em; margin-top: 2em; } h3 { font-size: 1.05em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .85em; }
th, td { border: 1px solid #d0d7de; padding: .25em .5em; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f6f8fa; }
.verdict { font-weight: bold; color: #fff; padding: .1em .5em; border-radius: .3em; }
.bad { color: #cf222e; font-weight: bold; }
.note { color: #59636e; font-size: .85em; }
.msg { background: #fff8c5; padding: .3em .6em; border-left: 3px solid #9a6700; }
figure { margin: 1em 0; } figcaption { font-size: .85em; color: #59636e; }
img { max-width: 100%; }
details > summary { cursor: pointer; color: #0969da; font-size: .85em; }
"""


def _badge(v: Verdict) -> str:
    return f'<span class="verdict" style="background:{_COLOUR[v]}">{v.value}</span>'


def _table(header: Sequence[str], rows: Iterable[Sequence[str]], numeric: set[int]) -> str:
    """Return an HTML table; cells are raw HTML (escape them before), ``numeric`` right-aligned."""
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{c}</td>' if i in numeric else f"<td>{c}</td>"
            for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _overview(results: Sequence[VerificationResult]) -> str:
    rows = [
        [
            f'<a href="#scenario-{i}">{escape(r.scenario)}</a>',
            _badge(scenario_verdict(r).verdict),
            escape(r.controller),
            *(escape(x) for x in key_figures(r)),
        ]
        for i, r in enumerate(results)
    ]
    header = ["scenario", "verdict", "controller", *(k.label for k in KEY_FIGURES)]
    return _table(header, rows, numeric=set(range(3, len(header))))


def _checks(r: VerificationResult) -> str:
    rows = []
    for c in r.checks:
        if c.violations > 0:
            status = '<span class="bad">FAIL</span>'
        elif c.samples_checked <= 0:
            status = '<span class="bad">NO SAMPLES</span>'
        else:
            status = "ok"
        unit = f" {c.unit}" if c.unit else ""
        rows.append(
            [
                escape(c.name),
                status,
                str(c.samples_checked),
                str(c.violations),
                escape(fmt(c.worst_margin) + unit),
            ]
        )
    return _table(["check", "status", "samples", "violations", "worst margin"], rows, {2, 3, 4})


def _violation_row(v: Violation, unit: str) -> list[str]:
    u = f" {unit}" if unit else ""
    return [
        escape(fmt(v.t)),
        escape(v.check),
        escape(v.link or "—"),
        escape(v.human_segment or "—"),
        escape(fmt(v.value) + u),
        escape(fmt(v.bound) + u),
        f'<span class="bad">{escape(fmt(v.margin) + u)}</span>',
        escape(v.detail),
    ]


_VIOLATION_HEADER = ["t [s]", "check", "link", "human segment", "value", "bound", "margin"]


def _violation_list(r: VerificationResult) -> str:
    """The violation table: the first rows open, the rest folded, the count and where the
    complete list is."""
    units = {c.name: c.unit for c in r.checks}
    listed = r.violations[:MAX_VIOLATION_ROWS]
    rows = [_violation_row(v, units.get(v.check, "")) for v in listed]
    total = total_violations(r)
    header = [*_VIOLATION_HEADER, "detail"]
    parts = [f"<h3>Violations ({total})</h3>", _table(header, rows[:SHOWN_VIOLATION_ROWS], _NUM)]
    if len(rows) > SHOWN_VIOLATION_ROWS:
        folded = len(rows) - SHOWN_VIOLATION_ROWS
        parts.append(
            f"<details><summary>{folded} more violation(s)</summary>"
            f"{_table(header, rows[SHOWN_VIOLATION_ROWS:], _NUM)}</details>"
        )
    if total > len(listed):
        if len(r.violations) == total:
            where = "all are in the JSON report"
        else:
            where = f"the verifier listed {len(r.violations)} (JSON report), counted the rest"
        parts.append(f'<p class="note">{len(listed)} of {total} shown; {where}.</p>')
    elif total > SHOWN_VIOLATION_ROWS:
        parts.append(f'<p class="note">{total} violations; all are in the JSON report.</p>')
    return "\n".join(parts)


_NUM = {0, 4, 5, 6}  # numeric columns of the violation table


def _scenario(i: int, r: VerificationResult, replay: str = "") -> str:
    reported = scenario_verdict(r)
    parts = [f'<h2 id="scenario-{i}">{escape(r.scenario)} {_badge(reported.verdict)}</h2>']
    parts.append(
        f'<p class="note">run {escape(r.run_path)} · controller {escape(r.controller)} · '
        f"verifier verdict {escape(r.verdict.value)}</p>"
    )
    if r.basis:
        listing = " · ".join(f"{k} {v}" for k, v in r.parameters)
        parts.append(f"<p><strong>{escape(r.basis)}</strong>: {escape(listing)}</p>")
    for message in (*r.messages, reported.reason):
        if message:
            parts.append(f'<p class="msg">{escape(message)}</p>')
    if reported.verdict is Verdict.INCOMPLETE:
        parts.append('<p class="msg">The task did not reach the end of the path.</p>')
    if r.summary is not None:
        figures = [
            [escape(k.label), escape(x)] for k, x in zip(KEY_FIGURES, key_figures(r), strict=True)
        ]
        parts += ["<h3>Summary figures</h3>", _table(["figure", "value"], figures, {1})]
    if r.checks:
        parts += ["<h3>Checks</h3>", _checks(r)]
    worst = worst_violations(r)
    if worst:
        rows = [[*_violation_row(w.violation, w.unit), str(w.check.violations)] for w in worst]
        parts += [
            "<h3>Worst violation per check</h3>",
            _table([*_VIOLATION_HEADER, "detail", "count"], rows, {0, 4, 5, 6, 8}),
        ]
    parts.append(replay)  # the 3-D replay (ssmcheck.report.replay), or a note
    if r.series is not None:
        parts.append("<h3>Plots</h3>")
        nobody = nobody_in_cell(r)
        if nobody:
            parts.append(
                '<p class="msg">Nobody was in the cell during this run: there is no separation, '
                "speed bound or closest approach to plot; the SSM check had nothing to bound.</p>"
            )
        skip = _HUMAN_PLOTS if nobody else ()
        for kind, png in render_plots(r.series, r.violations, r.tolerances, skip).items():
            caption = PLOT_KINDS[kind][0]
            parts.append(
                f'<figure><img data-plot="{kind}" alt="{escape(caption)}" '
                f'src="data:image/png;base64,{png}"><figcaption>{escape(caption)}'
                "</figcaption></figure>"
            )
    else:
        parts.append('<p class="note">No plots: the verifier produced no time series.</p>')
    if worst:
        parts.append(_violation_list(r))
    if r.tolerances:
        tol = [[escape(k), escape(fmt(v))] for k, v in sorted(r.tolerances.items())]
        parts += ["<h3>Tolerances</h3>", _table(["tolerance", "value (SI)"], tol, {1})]
    if r.inputs:
        items = "".join(
            f"<li>{escape(role)}: <code>{escape(path)}</code></li>"
            for role, path in sorted(r.inputs.items())
        )
        parts.append(f"<h3>Inputs</h3><ul>{items}</ul>")
    return "\n".join(parts)


def render_html(
    results: Sequence[VerificationResult],
    *,
    title: str = "ssmcheck compliance report",
    generated_at: datetime | None = None,
) -> str:
    """Return the HTML report as one self-contained document.

    Args:
        results: One verified run per scenario.
        title: Page title and heading.
        generated_at: Time stamp (default: now, UTC).
    """
    when = (generated_at or datetime.now(UTC)).astimezone(UTC).strftime("%Y-%m-%d %H:%M:%S UTC")
    overall = overall_verdict(results)
    body = [
        f"<h1>{escape(title)} {_badge(overall)}</h1>",
        f'<p class="note">ssmcheck {escape(__version__)} · generated {when} · '
        f"{len(results)} scenario(s)</p>",
    ]
    script = ""
    if results:
        body.append(_overview(results))
        script, replays = render_replays(results)
        body += [_scenario(i, r, replays[i]) for i, r in enumerate(results)]
    else:
        body.append('<p class="msg">No scenario was verified.</p>')
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{escape(title)}</title>\n<style>{_STYLE}</style>\n{script}</head>\n<body>\n"
        + "\n".join(body)
        + "\n</body>\n</html>\n"
    )
