"""Rich terminal summary of a verification: verdicts, checks, worst violations, key figures.

Human text, not a contract: scripts should read the JSON report. Colour follows rich, which
drops it when not on a terminal and honours ``NO_COLOR``.
"""

from __future__ import annotations

from collections.abc import Sequence

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ssmcheck.report.digest import KEY_FIGURES, fmt, key_figures, worst_violations
from ssmcheck.report.overall import overall_verdict, scenario_verdict
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = ["VERDICT_STYLE", "print_summary"]

VERDICT_STYLE: dict[Verdict, str] = {
    Verdict.PASS: "bold green",
    Verdict.FAIL: "bold red",
    Verdict.INCOMPLETE: "bold yellow",
    Verdict.ERROR: "bold magenta",
}


def _verdict_text(v: Verdict) -> Text:
    return Text(v.value, style=VERDICT_STYLE[v])


def _checks_table(r: VerificationResult) -> Table:
    table = Table(title="checks", title_justify="left", show_edge=False, pad_edge=False)
    table.add_column("check")
    table.add_column("status")
    table.add_column("samples", justify="right")
    table.add_column("violations", justify="right")
    table.add_column("worst margin", justify="right")
    for c in r.checks:
        if c.violations > 0:
            status = Text("FAIL", style=VERDICT_STYLE[Verdict.FAIL])
        elif c.samples_checked <= 0:
            status = Text("NO SAMPLES", style=VERDICT_STYLE[Verdict.ERROR])
        else:
            status = Text("ok", style="green")
        unit = f" {c.unit}" if c.unit else ""
        table.add_row(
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
    table = Table(
        title="worst violation per check", title_justify="left", show_edge=False, pad_edge=False
    )
    for name, justify in (
        ("t [s]", "right"),
        ("check", "left"),
        ("link", "left"),
        ("human segment", "left"),
        ("value", "right"),
        ("bound", "right"),
        ("margin", "right"),
        ("count", "right"),
    ):
        table.add_column(name, justify=justify)  # type: ignore[arg-type]
    for w in rows:
        v, u = w.violation, f" {w.unit}" if w.unit else ""
        table.add_row(
            fmt(v.t),
            v.check,
            v.link or "—",
            v.human_segment or "—",
            fmt(v.value) + u,
            fmt(v.bound) + u,
            Text(fmt(v.margin) + u, style="red"),
            str(w.check.violations),
        )
    return table


def _figures_table(results: Sequence[VerificationResult]) -> Table:
    table = Table(title="summary", title_justify="left")
    table.add_column("scenario")
    table.add_column("verdict")
    for k in KEY_FIGURES:
        table.add_column(k.label, justify="right")
    for r in results:
        table.add_row(r.scenario, _verdict_text(scenario_verdict(r).verdict), *key_figures(r))
    return table


def print_summary(results: Sequence[VerificationResult], console: Console) -> None:
    """Print the summary of an invocation: one section per scenario, then the overall verdict.

    Args:
        results: One verified run per scenario.
        console: Where to print (``Console(stderr=True)`` keeps stdout for ``--json``).
    """
    for r in results:
        reported = scenario_verdict(r)
        head = Text.assemble(
            (r.scenario, "bold"), "  ", _verdict_text(reported.verdict), f"  ({r.controller})"
        )
        console.rule(head, align="left")
        console.print(f"run: {r.run_path}", highlight=False)
        for message in (*r.messages, reported.reason):
            if message:
                console.print(Text(message, style="yellow"))
        if reported.verdict is Verdict.INCOMPLETE:
            console.print(Text("the task did not reach the end of the path", style="yellow"))
        if r.checks:
            console.print(_checks_table(r))
        violations = _violations_table(r)
        if violations is not None:
            console.print(violations)
            console.print(
                f"{len(r.violations)} violation(s) in total; every one is in the JSON report.",
                highlight=False,
            )
    if results:
        console.print(_figures_table(results))
    overall = overall_verdict(results)
    console.print(
        Text.assemble(
            "overall: ",
            _verdict_text(overall),
            f"  ({len(results)} scenario(s))" if results else "  (no scenario verified)",
        )
    )
