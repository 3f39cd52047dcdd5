"""The work of one sweep point, as it runs on a Dask worker: simulate + verify.

:func:`compute_point` calls :func:`ssmcheck.check.run_scenario` (the same simulate + verify
as ``ssmcheck check``) into a temporary folder on the worker and returns the verification
result and the run file's bytes: the client writes every output, so workers need no access to
the results folder — only to the project's input files at the same paths (a shared file
system, or the same checkout at the same path on every machine).

An input error of the point is an ERROR result (deterministic: not retried); any other
exception propagates, so that Dask retries it (``retries``), and the client records ERROR with
its message when the last attempt fails too.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

from ssmcheck.sweep.points import PointTask
from ssmcheck.verify.result import VerificationResult

__all__ = ["PointOutcome", "compute_point"]


@dataclass(frozen=True)
class PointOutcome:
    """What a worker sends back for one point."""

    key: str
    result: VerificationResult  # without plot series
    run_bytes: bytes  # the run file (empty when simulate wrote none)
    seconds: float  # [s] wall time on the worker
    cpu_seconds: float  # [s] CPU time of the worker process over the point
    worker: str  # host:pid
    warnings: tuple[str, ...] = ()


def compute_point(task: PointTask) -> PointOutcome:
    """Simulate and verify one point (module docstring)."""
    import dataclasses

    from ssmcheck.check import run_scenario
    from ssmcheck.sweep.speed_scale import write_derived

    start, cpu = time.perf_counter(), time.process_time()
    write_derived(task.derived)
    with tempfile.TemporaryDirectory(prefix="ssmcheck-sweep-") as tmp:
        run_path = Path(tmp) / f"{task.key}.parquet"
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = run_scenario(task.project, task.scenario, run_path)
        run_bytes = run_path.read_bytes() if run_path.is_file() else b""
    return PointOutcome(
        key=task.key,
        result=dataclasses.replace(result, series=None),
        run_bytes=run_bytes,
        seconds=time.perf_counter() - start,
        cpu_seconds=time.process_time() - cpu,
        worker=f"{socket.gethostname()}:{os.getpid()}",
        warnings=tuple(dict.fromkeys(str(w.message) for w in caught)),
    )
