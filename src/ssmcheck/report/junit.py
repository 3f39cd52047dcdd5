"""JUnit XML report: one test case per scenario × check, as GitLab and CI dashboards read it.

Layout::

    <testsuites name=TITLE tests= failures= errors=>
      <testsuite name=SCENARIO tests= failures= errors= skipped="0" time=EXECUTION_TIME>
        <properties> verdict, controller, run_path, inputs </properties>
        <testcase classname=SCENARIO name=CHECK file=TRAJECTORY time="0">   one per check
          <failure type=CHECK message=WORST VIOLATION>   the check found violations
          <error type="no-samples" ...>                  the check examined zero samples
          <error type="verification-error" ...>          the scenario's verdict is ERROR
        </testcase>
        <testcase classname=SCENARIO name="task_complete">  only for an INCOMPLETE verdict
          <failure type="incomplete" .../>
      </testsuite>
    </testsuites>

A check that examined zero samples is an error, never a pass. A scenario with verdict ERROR and
no checks gets one errored test case per check of :data:`ssmcheck.verify.result.CHECKS`, so a
broken input is visible per check in the dashboard. ``time`` is the run's execution time [s]
(simulated, not the verifier's wall time).

What the dashboards need: GitLab's merge-request widget and GitHub's JUnit actions (e.g.
``mikepenz/action-junit-report``, ``dorny/test-reporter``) show a test case's ``classname``
and ``name``, annotate ``file``, and display the *text* of a ``<failure>``/``<error>`` (the
``message`` attribute only as its title), so every failure and error carries both.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence

from ssmcheck.report.digest import describe, worst_violations
from ssmcheck.report.overall import scenario_verdict
from ssmcheck.verify.result import CHECKS, Verdict, VerificationResult

__all__ = ["render_junit"]

MAX_LISTED = 50
"""Violations listed in a failure's body at most (all of them are in the JSON report)."""


_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _clean(text: object) -> str:
    """Return ``text`` without the characters XML 1.0 cannot carry (control bytes)."""
    return _NOT_XML.sub("\ufffd", str(text))


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrs: object) -> ET.Element:
    """Append a child element with cleaned attributes and text."""
    element = ET.SubElement(parent, tag, {k: _clean(v) for k, v in attrs.items()})
    if text is not None:
        element.text = _clean(text)
    return element


def _error_reason(result: VerificationResult, reason: str) -> str:
    text = "; ".join(m for m in (*result.messages, reason) if m)
    return text or "verification could not be performed"


def _scenario_suite(parent: ET.Element, r: VerificationResult) -> tuple[int, int, int]:
    """Append one ``<testsuite>``; return (tests, failures, errors)."""
    reported = scenario_verdict(r)
    suite = _sub(parent, "testsuite", name=r.scenario)
    props = _sub(suite, "properties")
    for name, value in (
        ("verdict", reported.verdict.value),
        ("verifier_verdict", r.verdict.value),
        ("controller", r.controller),
        ("run_path", r.run_path),
        *((("basis", r.basis),) if r.basis else ()),
        *((f"parameter.{k}", v) for k, v in r.parameters),
        *((f"input.{role}", path) for role, path in sorted(r.inputs.items())),
    ):
        _sub(props, "property", name=name, value=value)

    worst = {w.check.name: w for w in worst_violations(r)}
    by_check: dict[str, list] = {}
    for v in r.violations:
        by_check.setdefault(v.check, []).append(v)
    is_error = reported.verdict is Verdict.ERROR
    error_text = _error_reason(r, reported.reason) if is_error else ""

    names = [c.name for c in r.checks] or (list(CHECKS) if is_error else [])
    outcomes = {c.name: c for c in r.checks}
    tests = failures = errors = 0
    where = {"file": r.inputs["trajectory"]} if r.inputs.get("trajectory") else {}
    for name in names:
        tests += 1
        case = _sub(suite, "testcase", classname=r.scenario, name=name, **where, time="0")
        outcome = outcomes.get(name)
        if name in worst:
            w = worst[name]
            failures += 1
            listed = by_check.get(name, [])
            body = [f"{w.check.violations} violation(s); worst: {describe(w.violation, w.unit)}"]
            body += [describe(v, w.unit) for v in listed[:MAX_LISTED]]
            if len(listed) > MAX_LISTED:
                body.append(f"... {len(listed) - MAX_LISTED} more in the JSON report")
            _sub(
                case,
                "failure",
                "\n".join(body),
                type=name,
                message=describe(w.violation, w.unit),
            )
        elif outcome is not None and outcome.violations > 0:
            failures += 1
            text = f"{name}: {outcome.violations} violation(s), none listed by the verifier"
            _sub(case, "failure", text, type=name, message=text)
        elif is_error:
            errors += 1
            _sub(case, "error", error_text, type="verification-error", message=error_text)
        elif outcome is None or outcome.samples_checked <= 0:
            errors += 1
            text = f"{name}: examined zero samples, so nothing was verified"
            _sub(case, "error", text, type="no-samples", message=text)
    if reported.verdict is Verdict.INCOMPLETE:
        tests += 1
        failures += 1
        case = _sub(suite, "testcase", classname=r.scenario, name="task_complete", **where)
        case.set("time", "0")
        text = "the task did not reach the end of the path (verdict INCOMPLETE)"
        _sub(case, "failure", text, type="incomplete", message=text)
    if r.messages:
        _sub(suite, "system-out", "\n".join(r.messages))
    suite.set("tests", str(tests))
    suite.set("failures", str(failures))
    suite.set("errors", str(errors))
    suite.set("skipped", "0")
    exec_time = float(r.summary.execution_time) if r.summary is not None else 0.0
    suite.set("time", f"{exec_time:.3f}" if math.isfinite(exec_time) else "0.000")
    return tests, failures, errors


def render_junit(
    results: Sequence[VerificationResult], *, title: str = "ssmcheck compliance report"
) -> str:
    """Return the JUnit XML report (UTF-8 text with an XML declaration).

    Args:
        results: One verified run per scenario.
        title: ``name`` of the root ``<testsuites>``.
    """
    root = ET.Element("testsuites", name=_clean(title))
    totals = [0, 0, 0]
    for r in results:
        for i, n in enumerate(_scenario_suite(root, r)):
            totals[i] += n
    root.set("tests", str(totals[0]))
    root.set("failures", str(totals[1]))
    root.set("errors", str(totals[2]))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"
