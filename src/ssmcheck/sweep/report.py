"""The sweep report: ``sweep.md`` (CI job summary) and ``sweep.html`` (self-contained).

Per trajectory and controller (:mod:`.frontier`): the parameter sets with their compliance,
worst-case execution time and worst trace (the compliance frontier first, fastest marked),
then the cycle time against each swept parameter (a table; in HTML also an embedded PNG), and
at the end every ERROR point with its message. The HTML uses the styles of
:mod:`ssmcheck.report.html` and loads nothing from any address.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from html import escape
from pathlib import Path

import pandas as pd

from ssmcheck import __version__
from ssmcheck.io import write_atomic
from ssmcheck.project import Project
from ssmcheck.sweep.frontier import GroupSummary, summarise
from ssmcheck.sweep.grid import SweepGrid, format_value

__all__ = ["render_sweep_html", "render_sweep_markdown", "write_sweep_reports"]


def write_sweep_reports(
    table: pd.DataFrame, grid: SweepGrid, project: Project, out: Path, notes: Sequence[str] = ()
) -> list[Path]:
    """Write ``sweep.md`` and ``sweep.html`` under ``out``; return their paths."""
    groups = summarise(table, grid.keys)
    title = f"ssmcheck sweep: {grid.path.name} over {project.path.name}"
    md, html = Path(out) / "sweep.md", Path(out) / "sweep.html"
    write_atomic(md, render_sweep_markdown(table, groups, title, notes), mkdir=True)
    write_atomic(html, render_sweep_html(table, groups, title, notes), mkdir=True)
    return [md, html]


def _num(x: float, digits: int = 4) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def _counts(table: pd.DataFrame) -> str:
    if table.empty:
        return "no point"
    counts = table["verdict"].value_counts()
    return ", ".join(
        f"{counts[v]} {v}" for v in ("PASS", "FAIL", "INCOMPLETE", "ERROR") if v in counts
    )


def _set_rows(group: GroupSummary) -> list[list[str]]:
    rows = []
    for s in group.sets:
        mark = "yes" if s.compliant else "no"
        if s.fastest:
            mark += " (fastest)"
        rows.append(
            [
                s.label,
                mark,
                f"{s.passed}/{s.expected}",
                _num(s.worst_time),
                _num(s.worst_slowdown, 3),
                s.worst_trace,
                f"{s.worst_verdict} ({s.worst_check})" if s.worst_check else s.worst_verdict,
                _num(s.worst_margin),
            ]
        )
    return rows


_SET_HEADER = [
    "parameter set",
    "compliant",
    "traces PASS",
    "worst execution [s]",
    "worst slowdown [-]",
    "worst trace",
    "its verdict",
    "its SSM margin [m/s]",
]
_EFFECT_HEADER = ["value", "sets", "compliant", "min [s]", "median [s]", "max [s]"]


def _effect_rows(group: GroupSummary, key: str) -> list[list[str]]:
    return [
        [
            format_value(_plain(e.value)),
            str(e.sets),
            str(e.compliant),
            _num(e.time_min),
            _num(e.time_median),
            _num(e.time_max),
        ]
        for e in group.effects[key]
    ]


def _plain(value):
    return value.item() if hasattr(value, "item") else value


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    def cell(text: str) -> str:
        return text.replace("|", "\\|")

    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return lines


def render_sweep_markdown(
    table: pd.DataFrame, groups: Sequence[GroupSummary], title: str, notes: Sequence[str] = ()
) -> str:
    """The Markdown sweep report."""
    lines = [
        f"# {title}",
        "",
        f"{len(table)} point(s): {_counts(table)}. ssmcheck {__version__}.",
        "",
    ]
    for group in groups:
        lines += [
            f"## {group.trajectory} @ {group.controller}",
            "",
            f"Traces: {', '.join(group.traces)}. Compliant parameter sets (every trace PASS): "
            f"{len(group.frontier)} of {len(group.sets)}.",
            "",
            *_md_table(_SET_HEADER, _set_rows(group)),
            "",
        ]
        for key in group.effects:
            lines += [
                f"### Worst-case execution time vs `{key}`",
                "",
                *_md_table(_EFFECT_HEADER, _effect_rows(group, key)),
                "",
            ]
    lines += _errors_markdown(table)
    if notes:
        lines += ["## Notes", "", *[f"- {n}" for n in notes], ""]
    return "\n".join(lines)


def _errors(table: pd.DataFrame) -> pd.DataFrame:
    return table[table["verdict"] == "ERROR"] if not table.empty else table


def _errors_markdown(table: pd.DataFrame) -> list[str]:
    errors = _errors(table)
    if errors.empty:
        return []
    rows = [[str(r["name"]), str(r["message"] or r["reason"])] for _, r in errors.iterrows()]
    return ["## ERROR points", "", *_md_table(["point", "message"], rows), ""]


def render_sweep_html(
    table: pd.DataFrame, groups: Sequence[GroupSummary], title: str, notes: Sequence[str] = ()
) -> str:
    """The self-contained HTML sweep report (tables and embedded PNG plots)."""
    from ssmcheck.report.html import _STYLE, _table

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{escape(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{escape(title)}</h1>",
        f"<p>{len(table)} point(s): {escape(_counts(table))}. ssmcheck {escape(__version__)}.</p>",
    ]
    for group in groups:
        parts += [
            f"<h2>{escape(group.trajectory)} @ {escape(group.controller)}</h2>",
            f"<p>Traces: {escape(', '.join(group.traces))}. Compliant parameter sets (every "
            f"trace PASS): {len(group.frontier)} of {len(group.sets)}.</p>",
            _table(_SET_HEADER, [[escape(c) for c in r] for r in _set_rows(group)], {2, 3, 4, 7}),
        ]
        for key in group.effects:
            parts += [
                f"<h3>Worst-case execution time vs <code>{escape(key)}</code></h3>",
                _table(
                    _EFFECT_HEADER,
                    [[escape(c) for c in r] for r in _effect_rows(group, key)],
                    {1, 2, 3, 4, 5},
                ),
            ]
            png = _effect_plot(group, key)
            if png:
                parts.append(
                    f'<figure><img data-plot="cycle_time" alt="execution time vs {escape(key)}" '
                    f'src="data:image/png;base64,{png}"><figcaption>Worst-case execution time '
                    f"per parameter set (green: compliant, red: not) against {escape(key)}"
                    "</figcaption></figure>"
                )
    errors = _errors(table)
    if not errors.empty:
        rows = [
            [escape(str(r["name"])), escape(str(r["message"] or r["reason"]))]
            for _, r in errors.iterrows()
        ]
        parts += ["<h2>ERROR points</h2>", _table(["point", "message"], rows, set())]
    if notes:
        parts += ["<h2>Notes</h2><ul>", *[f"<li>{escape(n)}</li>" for n in notes], "</ul>"]
    parts.append("</body></html>")
    return "\n".join(parts)


def _effect_plot(group: GroupSummary, key: str) -> str:
    """PNG (base64) of worst-case execution time per set against ``key``; '' if no number."""
    from ssmcheck.report.plots import _figure, _png

    sets = [s for s in group.sets if key in s.values and math.isfinite(s.worst_time)]
    if not sets:
        return ""
    values = [_plain(s.values[key]) for s in sets]
    numeric = all(isinstance(v, int | float) for v in values)
    if numeric:
        x = [float(v) for v in values]
    else:
        names = sorted({format_value(v) for v in values})
        x = [names.index(format_value(v)) for v in values]
    fig = _figure(6.0, 2.6, left=0.11, right=0.98, bottom=0.2, top=0.95)
    ax = fig.add_subplot()
    colours = ["tab:green" if s.compliant else "tab:red" for s in sets]
    ax.scatter(x, [s.worst_time for s in sets], c=colours, s=18, zorder=3)
    effects = [e for e in group.effects[key] if math.isfinite(e.time_median)]
    if numeric and effects:
        ax.plot(
            [float(_plain(e.value)) for e in effects],
            [e.time_median for e in effects],
            "k-",
            lw=0.8,
        )
    if not numeric:
        ax.set_xticks(range(len(names)), names)
    ax.set_xlabel(key)
    ax.set_ylabel("worst execution [s]")
    ax.grid(alpha=0.3)
    return _png(fig)
