"""The independent verifier: pinocchio kinematics, its own distances, every sample.

What it checks: docs/design.md#verification.

Independence is a design property: this package imports nothing from ``ssmcheck.control``,
``ssmcheck.sim`` (except the run-file reader ``ssmcheck.sim.run_file``), ``ssmcheck.geometry``
or ``ssmcheck.robot.casadi_kinematics`` (tested in ``tests/test_verify_independence.py``).
"""

from ssmcheck.verify.result import (
    CHECKS,
    CheckOutcome,
    Series,
    Summary,
    Verdict,
    VerificationResult,
    Violation,
)

_LAZY = {"error_result", "verify_loaded", "verify_run"}


def __getattr__(name: str):
    """Import the verifier on first use, so that ``ssmcheck.verify.result`` stays light."""
    if name in _LAZY:
        from ssmcheck.verify import verifier

        return getattr(verifier, name)
    raise AttributeError(f"module 'ssmcheck.verify' has no attribute {name!r}")


__all__ = [
    "CHECKS",
    "CheckOutcome",
    "Series",
    "Summary",
    "Verdict",
    "VerificationResult",
    "Violation",
    "error_result",
    "verify_loaded",
    "verify_run",
]
