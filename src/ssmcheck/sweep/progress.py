"""Sweep progress on stderr: a rich bar with ETA on a terminal, else a line every N points."""

from __future__ import annotations

import time
from collections import Counter

from rich.console import Console

__all__ = ["SweepProgress"]


class SweepProgress:
    """Context manager; call :meth:`advance` with each finished point's verdict.

    Args:
        total: points to compute in this invocation (the skipped ones excluded).
        console: where to draw (stderr); a bar when it is a terminal.
        every: without a terminal, one line per ``every`` points (and at the end).
        skipped: points already complete (shown in the first line).
    """

    def __init__(
        self, total: int, console: Console | None = None, every: int = 10, skipped: int = 0
    ):
        self.total = total
        self.console = console or Console(stderr=True)
        self.every = max(1, int(every))
        self.skipped = skipped
        self.done = 0
        self.verdicts: Counter[str] = Counter()
        self._bar = None
        self._task = None
        self._start = time.monotonic()

    def __enter__(self) -> SweepProgress:
        self._start = time.monotonic()
        self.console.print(
            f"sweep: {self.total} point(s) to compute, {self.skipped} already complete",
            highlight=False,
        )
        if self.console.is_terminal and self.total:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("sweep"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("{task.fields[verdicts]}"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=self.console,
            )
            self._bar.__enter__()
            self._task = self._bar.add_task("sweep", total=self.total, verdicts="")
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)

    def advance(self, verdict: str) -> None:
        """Count one finished point."""
        self.done += 1
        self.verdicts[verdict] += 1
        if self._bar is not None:
            self._bar.update(self._task, advance=1, verdicts=self._counts())
        elif self.done % self.every == 0 or self.done == self.total:
            self.console.print(self.line(), highlight=False)

    def line(self) -> str:
        """``sweep: 10/40 (25 %) 0.81 points/s ETA 37 s PASS 9 FAIL 1``."""
        elapsed = max(time.monotonic() - self._start, 1e-9)
        rate = self.done / elapsed  # [points/s]
        left = self.total - self.done
        eta = f"{left / rate:.0f} s" if rate > 0 else "?"
        share = 100.0 * self.done / self.total if self.total else 100.0
        return (
            f"sweep: {self.done}/{self.total} ({share:.0f} %) {rate:.3g} points/s "
            f"ETA {eta}  {self._counts()}"
        )

    def _counts(self) -> str:
        return " ".join(f"{v} {n}" for v, n in sorted(self.verdicts.items()))
