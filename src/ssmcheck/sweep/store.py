"""The results folder of a sweep, addressed by point key.

Layout of ``--out DIR``::

    DIR/points/<key>.json   one record per finished point (schema ssmcheck-sweep-record/1):
                            name, parameters, verdict, figures, the verification result
    DIR/runs/<key>.parquet  its run file (simulate), verifiable with `ssmcheck verify`
    DIR/inputs/             derived input files (speed-scaled trajectories)
    DIR/sweep.parquet       one row per point of the sweep (ssmcheck.sweep.table)
    DIR/sweep.md, sweep.html  the sweep report

A point is complete when its record exists, is readable, and (unless it is an ERROR) its run
file exists: a sweep that was interrupted, or re-run, computes only the other points. Every
file is written by :func:`ssmcheck.io.write_atomic` (temporary file, fsync, rename), so an
interruption never leaves half a record.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ssmcheck.errors import InputError
from ssmcheck.io import read_text, write_atomic

__all__ = ["RECORD_SCHEMA", "SweepStore"]

RECORD_SCHEMA = "ssmcheck-sweep-record/1"


@dataclass(frozen=True)
class SweepStore:
    """Paths of one sweep's results folder."""

    root: Path

    @property
    def inputs(self) -> Path:
        """Folder of derived input files."""
        return self.root / "inputs"

    def record_path(self, key: str) -> Path:
        """The record file of point ``key``."""
        return self.root / "points" / f"{key}.json"

    def run_path(self, key: str) -> Path:
        """The run file of point ``key``."""
        return self.root / "runs" / f"{key}.parquet"

    @property
    def table_path(self) -> Path:
        """The Parquet table of every point."""
        return self.root / "sweep.parquet"

    def load(self, key: str) -> dict | None:
        """The record of a complete point, or None (missing, unreadable, run file gone)."""
        try:
            record = json.loads(read_text(self.record_path(key), "json"))
        except (InputError, ValueError):
            return None
        if not isinstance(record, dict) or record.get("schema") != RECORD_SCHEMA:
            return None
        if record.get("key") != key:
            return None
        if record.get("verdict") != "ERROR" and not self.run_path(key).is_file():
            return None
        return record

    def save(self, record: dict, run_bytes: bytes) -> None:
        """Write the run file (if any), then the record: the record marks completion."""
        key = record["key"]
        if run_bytes:
            write_atomic(self.run_path(key), run_bytes, mkdir=True)
        text = json.dumps({"schema": RECORD_SCHEMA, **record}, indent=1, allow_nan=True)
        write_atomic(self.record_path(key), text + "\n", mkdir=True)
