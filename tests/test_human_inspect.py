"""Tests of the trace summary behind `ssmcheck human inspect` (ssmcheck.human.inspect)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ssmcheck.human.inspect import inspect_human_file, summarize_trace, union_length
from ssmcheck.human.trace import HumanTrace

RAW = Path(__file__).resolve().parents[1] / "human_traces" / "raw"


def test_union_length_by_hand() -> None:
    """[0,1] + [0.5,2] + [3,4] + [3.5,3.6] covers 2 + 1 = 3 s."""
    assert union_length([(0, 1), (0.5, 2), (3, 4), (3.5, 3.6)]) == pytest.approx(3.0)
    assert union_length([]) == 0.0


def test_summary_of_real_pickplace() -> None:
    """2155 frames at 100 Hz over 21.54 s; 7 gaps: 6 bridged (0.16 s), 1 unknown (0.20 s),
    one of the bridged ones the 11.2 cm single-frame glitch of the right shoulder at 2.99 s
    (issue 8: glitches are gaps, see tests/test_human_plausibility.py);
    the endpoint extent equals the raw keypoint extent [mm] through (0.65 - y, x, z) / 1000."""
    path = RAW / "PickPlaceCloseHuman_0.csv"
    if not path.exists():
        pytest.fail(f"real Vicon data missing: {path}")
    summary = inspect_human_file(path)
    assert (summary.format, summary.frames, summary.rate) == ("vicon-objects", 2155, 100.0)
    assert summary.duration == pytest.approx(21.54, abs=1e-12)
    assert (summary.bridged_count, summary.unknown_count) == (6, 1)
    assert summary.bridged_time == pytest.approx(0.16, abs=1e-9)
    assert summary.unknown_time == pytest.approx(0.20, abs=1e-9)
    assert summary.blank_rows == 28 and summary.untracked_frames == 29
    with open(path, encoding="utf-8-sig", newline="") as fh:
        rows = [r for r in list(csv.reader(fh))[5:] if r]
    xyz = np.array(
        [[float(r[5 + 6 * i + j]) if r[5 + 6 * i + j] else np.nan for j in range(3)]
         for r in rows for i in range(9)]
    )  # fmt: skip
    cell = np.stack([650.0 - xyz[:, 1], xyz[:, 0], xyz[:, 2]], axis=1) / 1000.0
    assert_allclose(summary.extent_min, np.nanmin(cell, axis=0), atol=1e-9)
    assert_allclose(summary.extent_max, np.nanmax(cell, axis=0), atol=1e-9)
    grown = np.subtract(summary.extent_min, summary.envelope_min)  # radii 0.05 .. 0.20 m
    assert np.all((grown >= 0.05 - 1e-12) & (grown <= 0.20 + 1e-12)), grown
    json.dumps(summary.to_dict())  # JSON-serialisable


def test_summary_of_empty_cell(tmp_path) -> None:
    """Nobody in the cell: no segments, no gaps, no extent, no speed."""
    path = tmp_path / "nobody.csv"
    path.write_text("t\n0.0\n5.0\n")
    summary = inspect_human_file(path)
    assert summary.segments == () and summary.gaps == () and summary.extent_min is None
    assert summary.peak_speed is None and summary.duration == 5.0
    d = summary.to_dict()
    assert d["gaps"]["count"] == 0 and d["extent_m"] is None


def test_peak_speed_by_hand() -> None:
    """A point moving at 3 m/s in x, then stopping: peak speed 3 m/s on that segment."""
    t = np.arange(20) * 0.01
    p = np.zeros((20, 1, 3))
    p[:10, 0, 0] = 3.0 * t[:10]
    p[10:, 0, 0] = p[9, 0, 0]
    s = summarize_trace(HumanTrace(t, ("h",), p, p, [0.1]), file="x", format="canonical-csv")
    assert s.peak_speed == pytest.approx(3.0, rel=1e-9) and s.peak_speed_segment == "h"
