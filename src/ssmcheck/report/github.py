"""GitHub Actions output: ``::error`` annotations and the job summary (``$GITHUB_STEP_SUMMARY``).

Workflow commands are lines ``::error file=F,title=T::MESSAGE`` on the job log; GitHub shows
each as an annotation on file ``F`` of the pull request. Their data and property values are
escaped as the runner expects (``%`` → ``%25``, CR/LF → ``%0D``/``%0A``; in properties also
``:`` → ``%3A`` and ``,`` → ``%2C``). Nothing here runs off GitHub: :func:`on_github` reads
``GITHUB_ACTIONS``, :func:`append_step_summary` needs ``GITHUB_STEP_SUMMARY``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from ssmcheck.report.digest import failure_summary
from ssmcheck.report.overall import scenario_verdict
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = ["annotations", "append_step_summary", "escape_data", "escape_property", "on_github"]


def on_github(environ: Mapping[str, str] | None = None) -> bool:
    """True inside a GitHub Actions job (``GITHUB_ACTIONS=true``)."""
    return (os.environ if environ is None else environ).get("GITHUB_ACTIONS") == "true"


def escape_data(text: str) -> str:
    """Escape the message part of a workflow command."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """Escape a property value (``file=``, ``title=``) of a workflow command."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def _relative(path: Path) -> str:
    """``path`` relative to the working directory (the checkout on GitHub), else as given."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def annotations(
    results: Sequence[VerificationResult],
    files: Mapping[str, Path],
    default_file: Path,
) -> list[str]:
    """One ``::error`` line per scenario that did not PASS.

    Args:
        results: The verified runs.
        files: Scenario name → the file to annotate (its trajectory).
        default_file: The file for a scenario not in ``files`` (the project file).
    """
    lines = []
    for r in results:
        verdict = scenario_verdict(r).verdict
        if verdict is Verdict.PASS:
            continue
        file = _relative(files.get(r.scenario, default_file))
        title = f"ssmcheck {verdict.value}: {r.scenario}"
        message = f"{r.scenario}: {verdict.value}: {failure_summary(r)}"
        lines.append(
            f"::error file={escape_property(file)},title={escape_property(title)}"
            f"::{escape_data(message)}"
        )
    return lines


def append_step_summary(markdown: str, environ: Mapping[str, str] | None = None) -> Path | None:
    """Append ``markdown`` to the job summary file; return it (None off GitHub)."""
    target = (os.environ if environ is None else environ).get("GITHUB_STEP_SUMMARY")
    if not target:
        return None
    path = Path(target)
    with path.open("a", encoding="utf-8") as summary:  # appended: other steps write there too
        summary.write(markdown if markdown.endswith("\n") else markdown + "\n")
    return path
