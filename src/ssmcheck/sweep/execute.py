"""Running sweep points on Dask: a local process cluster by default, or an existing cluster.

- No scheduler given (neither ``--scheduler`` nor ``DASK_SCHEDULER_ADDRESS``): a
  ``distributed.LocalCluster`` of ``workers`` single-threaded worker processes on this machine
  (loopback only, no dashboard), started and closed here.
- ``tcp://HOST:PORT``: the points are submitted to that scheduler; its workers must import the
  same ssmcheck and read the project's input files at the same paths (:mod:`.compute`).

Failures: an exception raised by a point is retried ``retries`` times by Dask (``retries=``);
a worker that dies while computing a point (segfault, out of memory, killed) makes the
scheduler re-run the point on another worker, up to its ``allowed-failures`` (set to
``retries`` for the local cluster; a remote scheduler keeps its own setting), after which Dask
raises ``KilledWorker``. The local cluster sends a worker one point at a time
(``worker-saturation: 1.0``), so a death is counted against the point that caused it only; on a
remote scheduler with a larger saturation, points queued on a dying worker are counted too.
Either way the point is then recorded as ERROR with the message; no point is dropped.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Sequence

from ssmcheck.errors import UsageError
from ssmcheck.sweep.compute import PointOutcome, compute_point
from ssmcheck.sweep.points import PointTask
from ssmcheck.sweep.record import error_record_result

__all__ = ["open_client", "run_points", "scheduler_address"]

ENV_SCHEDULER = "DASK_SCHEDULER_ADDRESS"


def scheduler_address(scheduler: str | None) -> str | None:
    """The scheduler to use: ``scheduler``, else ``$DASK_SCHEDULER_ADDRESS``, else None."""
    return scheduler or os.environ.get(ENV_SCHEDULER) or None


@contextlib.contextmanager
def open_client(
    scheduler: str | None = None, workers: int | None = None, retries: int = 2
) -> Iterator:
    """A ``distributed.Client`` on ``scheduler`` or on a new local cluster (module docstring).

    Raises:
        UsageError: the scheduler cannot be reached, or ``workers``/``retries`` are invalid.
    """
    import dask
    from distributed import Client, LocalCluster

    if workers is not None and workers < 1:
        raise UsageError(f"--workers must be >= 1, got {workers}", field="--workers")
    if retries < 0:
        raise UsageError(f"--retries must be >= 0, got {retries}", field="--retries")
    address = scheduler_address(scheduler)
    if address:
        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as error:
            raise UsageError(
                f"cannot reach the Dask scheduler at {address} ({type(error).__name__}: {error})",
                field="--scheduler",
                fix=f"start one (`dask scheduler`; `dask worker {address}`) or unset "
                f"{ENV_SCHEDULER}",
            ) from error
        with client:
            yield client
        return
    n = workers or max(1, os.cpu_count() or 1)
    # worker-saturation 1.0: a worker holds only the point it runs, so a worker that dies
    # counts a failure against that point alone, not against points queued behind it.
    config = {
        "distributed.scheduler.allowed-failures": retries,
        "distributed.scheduler.worker-saturation": 1.0,
    }
    with dask.config.set(config):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=40,  # logging.ERROR: worker restarts are reported per point instead
        )
    with cluster, Client(cluster) as client:
        yield client


def run_points(
    client,
    tasks: Sequence[PointTask],
    on_outcome: Callable[[PointTask, PointOutcome], None],
    *,
    retries: int = 2,
    runner: Callable[[PointTask], PointOutcome] = compute_point,
) -> None:
    """Submit every task and call ``on_outcome(task, outcome)`` as each one finishes.

    ``runner`` is the function run per point (the default simulates and verifies; tests wrap
    it to inject crashes).
    """
    from distributed import as_completed

    futures = {
        client.submit(runner, task, key=f"ssmcheck-point-{task.key}", retries=retries): task
        for task in tasks
    }
    for future in as_completed(futures):
        task = futures.pop(future)
        try:
            outcome = future.result()
        except Exception as error:  # noqa: BLE001 - recorded as the point's ERROR, not dropped
            outcome = _error_outcome(task, error, retries + 1)
        finally:
            future.release()
        on_outcome(task, outcome)


def _error_outcome(task: PointTask, error: BaseException, attempts: int) -> PointOutcome:
    from distributed import KilledWorker

    if isinstance(error, KilledWorker):
        message = (
            f"a worker died computing this point on every attempt ({error}); "
            "the point crashes the process (memory? native crash?)"
        )
    else:
        message = f"{type(error).__name__}: {error} (failed {attempts} attempt(s))"
    result = error_record_result(task.name, task.scenario.controller, message)
    return PointOutcome(
        key=task.key, result=result, run_bytes=b"", seconds=0.0, cpu_seconds=0.0, worker=""
    )
