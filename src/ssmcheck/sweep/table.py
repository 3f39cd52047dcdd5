"""The sweep table ``sweep.parquet``: one row per point, in the sweep's order.

Columns: ``key`` (SHA-256 of the inputs), ``name``, ``trajectory``, ``human``, ``controller``,
``robot``, ``speed_scale`` [-], ``parameters`` (the label), one column per swept key (named by
the dotted key, e.g. ``cell.ssm.T_r``; numbers as float, other values as text, empty where a
listed point does not set it), the figures of :func:`ssmcheck.sweep.record.figures`
(``verdict``, ``execution_time`` [s], ``slowdown`` [-], ``min_separation`` [m],
``worst_ssm_margin`` [m/s], ...), ``seconds`` and ``cpu_seconds`` [s] of the computation,
``worker``, and ``run_file`` (relative to the table's folder; empty for an ERROR without run).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ssmcheck.io import write_atomic
from ssmcheck.sweep.grid import format_value

__all__ = ["FIXED_COLUMNS", "build_table", "write_table"]

FIXED_COLUMNS = ("key", "name", "trajectory", "human", "controller", "robot", "speed_scale")


def build_table(records: Sequence[dict], keys: Sequence[str]) -> pd.DataFrame:
    """The table of ``records`` (point records, :mod:`.store`) with ``keys`` as columns."""
    rows = []
    for record in records:
        row = {c: record[c] for c in FIXED_COLUMNS}
        row["parameters"] = record["label"]
        values = dict((k, v) for k, v in record["parameters"])
        for key in keys:
            row[key] = values.get(key)
        row.update(record["figures"])
        for c in ("seconds", "cpu_seconds", "worker", "run_file"):
            row[c] = record[c]
        rows.append(row)
    table = pd.DataFrame(rows)
    for key in keys:
        if key in table:
            table[key] = _column(table[key])
    return table


def _column(values: pd.Series) -> pd.Series:
    """Numbers as float (missing = NaN); anything else as text (missing = empty)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return values.astype(float)
    return values.map(lambda v: "" if v is None else format_value(v)).astype(str)


def write_table(table: pd.DataFrame, path: Path) -> None:
    """Write ``table`` as Parquet, atomically."""
    write_atomic(Path(path), lambda f: table.to_parquet(f, index=False), mkdir=True)
