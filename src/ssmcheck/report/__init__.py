"""Compliance reports of verified runs: terminal, JSON, Markdown, JUnit XML and HTML.

What each holds and the exit codes: docs/design.md#reports.

``write_reports(results, ["json:reports/ssm.json", "html:reports/ssm.html"])`` writes one file
per ``FORMAT:PATH`` spec (the CLI's repeatable ``--report`` option). Reports are written whatever
the verdict; the exit code (:func:`exit_code_for`) alone decides a CI job. Each file is written
to a temporary file next to its target and renamed over it, so a reader never sees half a
report, and a target that is one of the verified run's inputs is refused.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NamedTuple

from ssmcheck.errors import UsageError
from ssmcheck.io.atomic import OutputError, write_atomic
from ssmcheck.io.excerpt import excerpt
from ssmcheck.report.html import render_html
from ssmcheck.report.json_ import render_json
from ssmcheck.report.junit import render_junit
from ssmcheck.report.markdown import render_markdown
from ssmcheck.report.overall import exit_code_for, overall_verdict, scenario_verdict
from ssmcheck.report.terminal import print_summary
from ssmcheck.verify.result import VerificationResult

__all__ = [
    "FORMATS",
    "ReportSpec",
    "exit_code_for",
    "overall_verdict",
    "parse_report_spec",
    "print_summary",
    "render_html",
    "render_json",
    "render_junit",
    "render_markdown",
    "scenario_verdict",
    "write_reports",
]

Renderer = Callable[..., str]

FORMATS: dict[str, Renderer] = {
    "json": render_json,
    "markdown": render_markdown,
    "junit": render_junit,
    "html": render_html,
}
"""Report format name → renderer ``(results, *, title) -> str``."""

_ALIASES = {"md": "markdown"}
_VALID = "json, markdown (or md), junit, html"
_OPTION = "--report"
_FIX = (
    f"write --report FORMAT:PATH with FORMAT one of {_VALID}, e.g. --report html:reports/ssm.html"
)


class ReportSpec(NamedTuple):
    """One requested report: canonical format name and target path."""

    format: str
    path: Path


def parse_report_spec(spec: str) -> ReportSpec:
    """Parse ``FORMAT:PATH`` (format case-insensitive, ``md`` = ``markdown``).

    Raises:
        UsageError: The spec has no ``:``, an empty path, or an unknown format; the message
            names ``--report`` and the valid formats.
    """
    fmt, sep, path = spec.partition(":")
    name = _ALIASES.get(fmt.strip().lower(), fmt.strip().lower())
    if not sep or not path.strip():
        raise UsageError(f"{excerpt(spec)} is not FORMAT:PATH", field=_OPTION, fix=_FIX)
    if name not in FORMATS:
        raise UsageError(
            f"unknown report format {excerpt(fmt)} in {excerpt(spec)}", field=_OPTION, fix=_FIX
        )
    return ReportSpec(name, Path(path.strip()))


def _input_paths(results: Sequence[VerificationResult]) -> dict[Path, str]:
    """Resolved path of every input of every result → its role (never to be overwritten)."""
    out: dict[Path, str] = {}
    for r in results:
        roles = {"run": r.run_path, **r.inputs}
        for role, p in roles.items():
            if p:
                out[Path(p).expanduser().resolve()] = f"{role} of scenario '{r.scenario}'"
    return out


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) atomically (:func:`ssmcheck.io.atomic.write_atomic`)."""

    write_atomic(path, text, field=_OPTION, mkdir=True)


def write_reports(
    results: list[VerificationResult],
    specs: list[str],
    *,
    title: str = "ssmcheck compliance report",
) -> list[Path]:
    """Write one report file per ``FORMAT:PATH`` spec, whatever the verdicts.

    Every spec is validated before anything is written. Parent directories are created.

    Args:
        results: One verified run per scenario.
        specs: ``FORMAT:PATH`` strings, FORMAT one of json, markdown (md), junit, html.
        title: Title of the reports.

    Returns:
        The paths written, in the order of ``specs``.

    Raises:
        UsageError: A spec is malformed or names an unknown format, two specs name the same
            file, a target is a directory or an input of a verified run, or a target cannot be
            written.
    """
    parsed = [parse_report_spec(s) for s in specs]
    inputs = _input_paths(results)
    seen: dict[Path, str] = {}
    for spec, raw in zip(parsed, specs, strict=True):
        target = spec.path.expanduser().resolve()
        if target in seen:
            raise UsageError(
                f"'{raw}' and '{seen[target]}' write the same file",
                field=_OPTION,
                fix="give each report its own path",
            )
        seen[target] = raw
        if target in inputs:
            raise UsageError(
                f"'{raw}' would overwrite an input ({inputs[target]})",
                file=spec.path,
                field=_OPTION,
                fix="write reports to another path, e.g. under reports/",
            )
        if target.is_dir():
            raise UsageError(
                f"'{raw}' names a directory", file=spec.path, field=_OPTION, fix="add a file name"
            )

    rendered: dict[str, str] = {}
    written: list[Path] = []
    for spec in parsed:
        if spec.format not in rendered:
            rendered[spec.format] = FORMATS[spec.format](results, title=title)
        try:
            _write_atomic(spec.path, rendered[spec.format])
        except OutputError as e:
            raise UsageError(
                f"cannot write the {spec.format} report: {e.problem.removeprefix('cannot write ')}",
                file=spec.path,
                field=_OPTION,
                fix="choose a writable path",
            ) from e
        written.append(spec.path)
    return written
