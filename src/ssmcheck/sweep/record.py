"""A point's record: its verification result as JSON, and the figures of its table row.

The result is stored without its plot series (the run file has everything to recompute them
with ``ssmcheck verify``), so that a re-run can rebuild the reports and the gate's matrix from
the records alone. Verdicts in the record are the *reported* ones
(:func:`ssmcheck.report.scenario_verdict`), as everywhere in ssmcheck's outputs.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from ssmcheck.report import scenario_verdict
from ssmcheck.verify.result import (
    CHECKS,
    CheckOutcome,
    Summary,
    Verdict,
    VerificationResult,
    Violation,
)

__all__ = ["error_record_result", "figures", "result_from_dict", "result_to_dict"]


def result_to_dict(result: VerificationResult) -> dict[str, Any]:
    """JSON-able form of ``result`` (plot series dropped)."""
    data = dataclasses.asdict(dataclasses.replace(result, series=None))
    data["verdict"] = Verdict(result.verdict).value
    return data


def result_from_dict(data: dict[str, Any]) -> VerificationResult:
    """Inverse of :func:`result_to_dict`."""
    summary = data.get("summary")
    return VerificationResult(
        run_path=data["run_path"],
        scenario=data["scenario"],
        controller=data["controller"],
        verdict=Verdict(data["verdict"]),
        checks=tuple(
            CheckOutcome(**{**c, "worst": _violation(c.get("worst"))}) for c in data["checks"]
        ),
        violations=tuple(Violation(**v) for v in data["violations"]),
        summary=Summary(**summary) if summary is not None else None,
        series=None,
        messages=tuple(data.get("messages", ())),
        inputs=dict(data.get("inputs", {})),
        tolerances=dict(data.get("tolerances", {})),
    )


def _violation(data: dict | None) -> Violation | None:
    return None if data is None else Violation(**data)


def error_record_result(scenario: str, controller: str, message: str) -> VerificationResult:
    """An ERROR result for a point that produced no result (crash, killed worker)."""
    return VerificationResult(
        run_path="",
        scenario=scenario,
        controller=controller,
        verdict=Verdict.ERROR,
        checks=(),
        violations=(),
        summary=None,
        messages=(message,),
    )


def figures(result: VerificationResult) -> dict[str, Any]:
    """Table figures of one result: reported verdict, headline numbers, worst violation."""
    reported = scenario_verdict(result)
    s = result.summary
    nan = math.nan
    failed = [c for name in CHECKS for c in result.checks if c.name == name and c.violations]
    worst = failed[0] if failed else None
    return {
        "verdict": reported.verdict.value,
        "reason": reported.reason,
        "message": "; ".join(result.messages),
        "samples": s.samples if s else 0,
        "violations": len(result.violations),
        "execution_time": s.execution_time if s else nan,  # [s]
        "nominal_duration": s.nominal_duration if s else nan,  # [s]
        "slowdown": s.slowdown if s else nan,  # [-]
        "min_separation": s.min_separation if s else nan,  # [m]
        "worst_ssm_margin": s.worst_ssm_margin if s else nan,  # [m/s]
        "worst_path_error": s.worst_path_error if s else nan,  # [m]
        "time_stopped": s.time_stopped if s else nan,  # [s]
        "failed_check": worst.name if worst else "",
        "failed_check_margin": worst.worst_margin if worst else nan,
        "failed_check_t": worst.worst.t if worst and worst.worst else nan,  # [s]
        "failed_link": worst.worst.link if worst and worst.worst else "",
        "failed_segment": worst.worst.human_segment if worst and worst.worst else "",
    }
