"""Verdict of a scenario as reported, overall verdict of an invocation, and its exit code.

Every report renders :func:`scenario_verdict`, never ``VerificationResult.verdict`` directly, so
the terminal, JSON, Markdown, JUnit and HTML outputs agree with the exit code. The reported
verdict is the verifier's verdict made conservative where the verifier's output contradicts
itself:

- ``PASS`` or ``INCOMPLETE`` with a violation recorded (in ``violations`` or in a check) is
  reported ``FAIL``;
- ``PASS`` or ``INCOMPLETE`` where nothing, or some check, examined zero samples (no checks, no
  summary, ``summary.samples == 0``, or a check with ``samples_checked == 0``) is reported
  ``ERROR``: a run that verified nothing is never compliant (docs/design.md#reports).

The overall verdict of a ``check``/``gate`` invocation is the worst scenario verdict, ordered
``ERROR > FAIL > INCOMPLETE > PASS``; an empty list of results is ``ERROR``.

Exit codes (docs/design.md#reports, :mod:`ssmcheck.errors`): ``PASS`` → 0, ``FAIL`` and
``INCOMPLETE`` → 1, ``ERROR`` → 2. Exit code 3 (internal or solver error) is not a verdict: the
CLI returns it for an exception that escaped, never from here.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from ssmcheck.errors import EXIT_INPUT, EXIT_OK, EXIT_VIOLATION
from ssmcheck.verify.result import Verdict, VerificationResult

__all__ = [
    "SEVERITY",
    "ReportedVerdict",
    "exit_code_for",
    "overall_verdict",
    "scenario_verdict",
]

SEVERITY: dict[Verdict, int] = {
    Verdict.PASS: 0,
    Verdict.INCOMPLETE: 1,
    Verdict.FAIL: 2,
    Verdict.ERROR: 3,
}
"""Rank of each verdict; the overall verdict is the one of highest rank."""

_EXIT_CODES: dict[Verdict, int] = {
    Verdict.PASS: EXIT_OK,
    Verdict.INCOMPLETE: EXIT_VIOLATION,
    Verdict.FAIL: EXIT_VIOLATION,
    Verdict.ERROR: EXIT_INPUT,
}


class ReportedVerdict(NamedTuple):
    """Verdict a report shows for one scenario, and why it differs from the verifier's."""

    verdict: Verdict
    reason: str  # empty when equal to the verifier's verdict


def scenario_verdict(result: VerificationResult) -> ReportedVerdict:
    """Return the verdict reported for one scenario (see the module docstring for the rules).

    Args:
        result: One verified run.

    Returns:
        The reported verdict and, when it was made stricter, the reason in one sentence.
    """
    verdict = Verdict(result.verdict)
    if verdict in (Verdict.FAIL, Verdict.ERROR):
        return ReportedVerdict(verdict, "")
    violated = [c.name for c in result.checks if c.violations > 0]
    if result.violations or violated:
        what = ", ".join(violated) if violated else f"{len(result.violations)} violation(s)"
        return ReportedVerdict(
            Verdict.FAIL, f"verifier said {verdict.value} but recorded violations ({what})"
        )
    if not result.checks:
        return ReportedVerdict(Verdict.ERROR, f"verifier said {verdict.value} but ran no check")
    if result.summary is None or result.summary.samples <= 0:
        return ReportedVerdict(
            Verdict.ERROR, f"verifier said {verdict.value} but verified zero samples"
        )
    empty = [c.name for c in result.checks if c.samples_checked <= 0]
    if empty:
        return ReportedVerdict(
            Verdict.ERROR,
            f"verifier said {verdict.value} but check(s) {', '.join(empty)} examined zero samples",
        )
    return ReportedVerdict(verdict, "")


def overall_verdict(results: Sequence[VerificationResult]) -> Verdict:
    """Return the worst reported scenario verdict (``ERROR`` for no results at all).

    Args:
        results: The verified runs of one invocation.
    """
    if not results:
        return Verdict.ERROR
    return max((scenario_verdict(r).verdict for r in results), key=SEVERITY.__getitem__)


def exit_code_for(results: Sequence[VerificationResult]) -> int:
    """Return the process exit code for an invocation: PASS → 0, FAIL/INCOMPLETE → 1, ERROR → 2.

    Args:
        results: The verified runs of one invocation (an empty list gives 2).
    """
    return _EXIT_CODES[overall_verdict(results)]
