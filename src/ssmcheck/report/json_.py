"""JSON report: a stable, versioned, machine-readable record of every verified scenario.

Schema ``ssmcheck-report``, version 1 (adding keys keeps the version; renaming, removing or
changing the meaning of a key increments it). All quantities are SI: [m], [s], [m/s], [rad].
Numbers that are NaN or infinite are written as ``null``; the file is strict JSON
(RFC 8259)::

    {
      "schema": "ssmcheck-report",
      "schema_version": 1,
      "tool_version": "0.1.0",              # ssmcheck.__version__
      "generated_at": "2025-01-31T12:00:00Z",  # UTC, ISO 8601
      "title": "ssmcheck compliance report",
      "overall_verdict": "PASS" | "FAIL" | "INCOMPLETE" | "ERROR",
      "exit_code": 0 | 1 | 2,               # ssmcheck.report.overall.exit_code_for
      "scenarios": [
        {
          "scenario": str, "run_path": str, "controller": str,
          "verdict": str,                   # reported verdict (report.overall.scenario_verdict)
          "verifier_verdict": str,          # verdict as the verifier returned it
          "verdict_reason": str,            # why they differ; "" when equal
          "messages": [str, ...],           # warnings, the ERROR reason
          "inputs": {role: path, ...},
          "tolerances": {name: number, ...},  # tol_p [m], tol_o [rad], tol_v [m/s]
          "summary": null | {
            "samples": int, "min_separation": m, "worst_ssm_margin": m/s,
            "worst_path_error": m, "execution_time": s, "nominal_duration": s,
            "slowdown": -, "time_scaled": s (alpha < 0.99), "time_lost": s, "time_stopped": s
          },
          "checks": [
            {"name": str, "passed": bool, "samples_checked": int, "violations": int,
             "worst_margin": number | null, "unit": str, "worst": null | violation}
          ],
          "violations_total": int,          # sum of the checks' violation counts
          "violations": [violation, ...]    # every violation the verifier listed, time order
        }
      ]
    }

where ``violation`` is ``{"check", "t", "value", "bound", "margin", "link", "human_segment",
"detail"}`` with ``margin = bound - value`` (negative means violated) in the check's ``unit``.
``passed`` is true only when the check examined at least one sample and found no violation.
The verifier lists every violation up to a large cap per check (always including the worst);
``violations_total`` > ``len(violations)`` says that some were counted but not listed.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from datetime import UTC, datetime
from typing import Any

from ssmcheck import __version__
from ssmcheck.report.digest import total_violations
from ssmcheck.report.overall import exit_code_for, overall_verdict, scenario_verdict
from ssmcheck.verify.result import CheckOutcome, Summary, VerificationResult, Violation

__all__ = ["SCHEMA", "SCHEMA_VERSION", "render_json", "report_dict"]

SCHEMA = "ssmcheck-report"
SCHEMA_VERSION = 1


def _number(x: float) -> float | None:
    """Return ``x`` as a float, or None when it is NaN or infinite."""
    x = float(x)
    return x if math.isfinite(x) else None


def _violation(v: Violation) -> dict[str, Any]:
    return {
        "check": v.check,
        "t": _number(v.t),
        "value": _number(v.value),
        "bound": _number(v.bound),
        "margin": _number(v.margin),
        "link": v.link,
        "human_segment": v.human_segment,
        "detail": v.detail,
    }


def _check(c: CheckOutcome) -> dict[str, Any]:
    return {
        "name": c.name,
        "passed": bool(c.passed),
        "samples_checked": int(c.samples_checked),
        "violations": int(c.violations),
        "worst_margin": _number(c.worst_margin),
        "unit": c.unit,
        "worst": None if c.worst is None else _violation(c.worst),
    }


def _summary(s: Summary | None) -> dict[str, Any] | None:
    if s is None:
        return None
    return {
        "samples": int(s.samples),
        "min_separation": _number(s.min_separation),
        "worst_ssm_margin": _number(s.worst_ssm_margin),
        "worst_path_error": _number(s.worst_path_error),
        "execution_time": _number(s.execution_time),
        "nominal_duration": _number(s.nominal_duration),
        "slowdown": _number(s.slowdown),
        "time_scaled": _number(s.time_scaled),  # alpha < 0.99
        "time_lost": _number(s.time_lost),
        "time_stopped": _number(s.time_stopped),
    }


def _scenario(r: VerificationResult) -> dict[str, Any]:
    reported = scenario_verdict(r)
    return {
        "scenario": r.scenario,
        "run_path": r.run_path,
        "controller": r.controller,
        "verdict": reported.verdict.value,
        "verifier_verdict": r.verdict.value,
        "verdict_reason": reported.reason,
        "basis": r.basis,
        "parameters": dict(r.parameters),
        "messages": list(r.messages),
        "inputs": dict(r.inputs),
        "tolerances": {k: _number(v) for k, v in r.tolerances.items()},
        "summary": _summary(r.summary),
        "checks": [_check(c) for c in r.checks],
        "violations_total": total_violations(r),
        "violations": [_violation(v) for v in r.violations],
    }


def report_dict(
    results: Sequence[VerificationResult],
    *,
    title: str = "ssmcheck compliance report",
    generated_at: datetime | None = None,
) -> dict[str, Any]:
    """Return the report as plain JSON-able Python values (schema in the module docstring).

    Args:
        results: One verified run per scenario.
        title: Report title.
        generated_at: Time stamp (default: now, UTC).
    """
    when = (generated_at or datetime.now(UTC)).astimezone(UTC)
    return {
        "schema": SCHEMA,
        "schema_version": SCHEMA_VERSION,
        "tool_version": __version__,
        "generated_at": when.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "title": title,
        "overall_verdict": overall_verdict(results).value,
        "exit_code": exit_code_for(results),
        "scenarios": [_scenario(r) for r in results],
    }


def render_json(
    results: Sequence[VerificationResult], *, title: str = "ssmcheck compliance report"
) -> str:
    """Return the JSON report as text (strict JSON, two-space indent, trailing newline)."""
    return json.dumps(report_dict(results, title=title), indent=2, allow_nan=False) + "\n"
