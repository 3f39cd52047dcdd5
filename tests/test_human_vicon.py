"""Tests of the Vicon Nexus "Objects" importer on the real recordings (ssmcheck.human.vicon).

Expected numbers are derived here independently with the csv module from the raw files in
human_traces/raw/ (copied unchanged from ../shared/data, read-only), and checked against
that data set's README.
"""

from __future__ import annotations

import csv
import functools
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.skeleton import DEFAULT_SKELETON
from ssmcheck.human.vicon import ViconExport, read_vicon_objects, vicon_to_trace

RAW = Path(__file__).resolve().parents[1] / "human_traces" / "raw"
HANDOVER = RAW / "HumanRobotHandover_0.csv"
PICKPLACE = RAW / "PickPlaceCloseHuman_0.csv"
REAL = {"handover": HANDOVER, "pickplace": PICKPLACE}
# From the data set's README: rows and rows with blank (occluded) cells.
README_COUNTS = {"handover": (1454, 4), "pickplace": (2155, 28)}


@functools.cache
def real_export(path: Path) -> ViconExport:
    """The export of an unmodified real file, read once per test session."""
    return read_vicon_objects(path)


@functools.cache
def raw_rows(path: Path) -> tuple[list[list[str]], list[list[str]]]:
    """(5 header rows, non-empty data rows) read with the csv module."""
    if not path.exists():
        pytest.fail(f"real Vicon data missing: {path}")
    with open(path, encoding="utf-8-sig", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[:5], [r for r in rows[5:] if r]


def blank_frames_by_keypoint(path: Path) -> dict[str, set[int]]:
    """Keypoint -> 0-based frame indices where its TX cell is blank (independent count)."""
    header, data = raw_rows(path)
    names = [c.split(":")[-1] for c in header[2] if c]
    out: dict[str, set[int]] = {n: set() for n in names}
    for k, row in enumerate(data):
        for i, name in enumerate(names):
            if row[2 + 6 * i + 3] == "":
                out[name].add(k)
    return out


@pytest.mark.parametrize("name", sorted(REAL))
def test_frame_count_rate_and_times(name: str) -> None:
    """Frame count (= README rows), 100 Hz from line 2, t = (Frame - 1) / rate."""
    header, data = raw_rows(REAL[name])
    export = real_export(REAL[name])
    assert len(data) == README_COUNTS[name][0] == export.frame.size
    assert header[1][0] == "100" and export.rate == 100.0
    frames = np.array([int(r[0]) for r in data])
    np.testing.assert_array_equal(export.frame, frames)
    assert_allclose(export.t, (frames - 1) / 100.0, rtol=0, atol=0)
    assert export.absent_frames == ()
    assert export.keypoints == (
        "collar", "head", "left_elbow", "left_hand", "left_shoulder",
        "right_elbow", "right_hand", "right_shoulder", "hip",
    )  # fmt: skip


@pytest.mark.parametrize("name", sorted(REAL))
def test_blank_rows_match_independent_count(name: str) -> None:
    """Rows with blank cells counted with csv equal the README count and the importer's."""
    _, data = raw_rows(REAL[name])
    blank = [k for k, row in enumerate(data) if any(c == "" for c in row[2:])]
    assert len(blank) == README_COUNTS[name][1]
    export = real_export(REAL[name])
    assert np.flatnonzero(export.untracked_rows).tolist() == blank


@pytest.mark.parametrize("name", sorted(REAL))
def test_gap_positions_match_blank_cells(name: str) -> None:
    """Each segment's gaps are the runs of frames where any of its keypoints is blank."""
    lost = blank_frames_by_keypoint(REAL[name])
    expected = set()
    for seg in DEFAULT_SKELETON.segments:
        frames = sorted(lost[seg.p0] | lost[seg.p1])
        runs: list[list[int]] = []
        for f in frames:
            if runs and f == runs[-1][-1] + 1:
                runs[-1].append(f)
            else:
                runs.append([f])
        expected |= {(seg.name, r[0], r[-1]) for r in runs}
    trace = vicon_to_trace(real_export(REAL[name]))
    got = {(s, g.first_frame, g.last_frame) for g in trace.gaps() for s in g.segments}
    assert got == expected


def test_real_gap_list_handover() -> None:
    """Handover: left elbow lost in Frames 1-3 (start of recording, 0.03 s) and right hand
    in Frame 1047 (seen at 10.45 and 10.47 s, 0.02 s); both bridged."""
    gaps = vicon_to_trace(real_export(HANDOVER)).gaps()
    assert [(g.first_frame + 1, g.last_frame + 1, g.segments, g.bridged) for g in gaps] == [
        (1, 3, ("left_upper_arm", "left_forearm"), True),
        (1047, 1047, ("right_forearm", "right_hand"), True),
    ]
    assert_allclose([g.duration for g in gaps], [0.03, 0.02], atol=1e-9)


def test_real_gap_list_pickplace() -> None:
    """Pick-and-place: hip lost in Frames 684-702 (seen at 6.82 and 7.02 s: 0.20 s, human
    unknown) and five short gaps of 0.02-0.03 s, bridged."""
    gaps = vicon_to_trace(real_export(PICKPLACE)).gaps()
    got = [(g.first_frame + 1, g.last_frame + 1, g.segments[0], g.bridged) for g in gaps]
    assert got == [
        (684, 702, "torso", False),
        (818, 819, "left_forearm", True),
        (884, 885, "left_forearm", True),
        (942, 942, "right_forearm", True),
        (944, 945, "right_forearm", True),
        (950, 951, "torso", True),
    ]
    assert_allclose([g.duration for g in gaps], [0.20, 0.03, 0.03, 0.02, 0.03, 0.03], atol=1e-9)
    assert_allclose([gaps[0].start, gaps[0].end], [6.82, 7.02], atol=1e-12)


@pytest.mark.parametrize(
    ("name", "row", "key"), [("handover", 700, "right_hand"), ("pickplace", 1500, "hip")]
)
def test_positions_in_metres_through_transform(name: str, row: int, key: str) -> None:
    """One raw TX,TY,TZ [mm] / 1000 is the mocap position; the default transform maps it to
    (0.65 - TY, TX, TZ) [m] (by hand)."""
    header, data = raw_rows(REAL[name])
    i = [c.split(":")[-1] for c in header[2] if c].index(key)
    tx, ty, tz = (float(c) for c in data[row][5 + 6 * i : 8 + 6 * i])
    export = real_export(REAL[name])
    assert_allclose(export.positions[row, i], [tx / 1000, ty / 1000, tz / 1000], rtol=1e-15)
    trace = vicon_to_trace(export)
    seg = {"right_hand": "right_hand", "hip": "torso"}[key]
    s = trace.segments.index(seg)
    point = trace.p0[row, s] if key == "right_hand" else trace.p1[row, s]
    assert_allclose(point, [0.65 - ty / 1000, tx / 1000, tz / 1000], atol=1e-9)
    rx = float(data[row][2 + 6 * i])
    assert export.rotations[row, i, 0] == rx  # rad, parsed though unused


def _copy(tmp_path: Path, src: Path, edit) -> Path:
    lines = src.read_bytes().decode("utf-8-sig").split("\n")
    edit(lines)
    out = tmp_path / src.name
    out.write_bytes(b"\xef\xbb\xbf" + "\n".join(lines).encode())
    return out


def _truncate(lines: list[str]) -> None:
    lines[100] = ",".join(lines[100].split(",")[:30])


def _text_in_number(lines: list[str]) -> None:
    cells = lines[100].split(",")
    cells[7] = "12x.5"
    lines[100] = ",".join(cells)


def _shuffle_header(lines: list[str]) -> None:
    cells = lines[3].split(",")
    cells[2], cells[5] = cells[5], cells[2]  # RX <-> TX of the first object
    lines[3] = ",".join(cells)


def _duplicate_frame(lines: list[str]) -> None:
    lines.insert(101, lines[100])


CORRUPTIONS = {
    "truncated row": (_truncate, ["line 101: 30 fields, expected 56", "truncated"]),
    "text in number": (_text_in_number, ["line 101: '12x.5' is not a number", "collar TZ"]),
    "shuffled header": (_shuffle_header, ["line 4, column 3 is 'TX', expected 'RX'"]),
    "duplicated timestamp": (
        _duplicate_frame,
        ["line 102: duplicated frame number 96 after 96", "time stamps must strictly increase"],
    ),
}


@pytest.mark.parametrize("case", sorted(CORRUPTIONS))
def test_corrupted_copies_give_one_line_errors(tmp_path, case: str) -> None:
    """Corrupted copies of a real file give a one-line error naming file, line and field."""
    edit, parts = CORRUPTIONS[case]
    path = _copy(tmp_path, PICKPLACE, edit)
    with pytest.raises(HumanTraceError) as info:
        read_vicon_objects(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    for part in parts:
        assert part in message, message


def test_missing_frame_rows_become_untracked_frames(tmp_path) -> None:
    """Rows absent from the file (Frames 101-103) are untracked frames, reported as a gap."""
    path = _copy(tmp_path, HANDOVER, lambda lines: lines.__delitem__(slice(105, 108)))
    export = read_vicon_objects(path)
    assert export.absent_frames == (101, 102, 103) and export.frame.size == 1454
    gaps = vicon_to_trace(export).gaps()
    whole = [g for g in gaps if g.first_frame == 100]
    assert len(whole) == 1 and whole[0].segments == DEFAULT_SKELETON.names
    assert_allclose(whole[0].duration, 0.04, atol=1e-9)  # seen at Frames 100 and 104


@pytest.mark.parametrize(
    ("line", "new", "part"),
    [
        (0, "Trajectories", "expected 'Objects'"),
        (1, "-5", "frame rate -5 must be > 0"),
        (4, ",,rad,rad,rad,in,in,in" + ",rad,rad,rad,mm,mm,mm" * 8, "translation units"),
        (5, "1,3" + ",0" * 54, "Sub Frame '3'"),
    ],
)
def test_header_and_subframe_errors(tmp_path, line: int, new: str, part: str) -> None:
    """Wrong kind line, rate, units or a non-zero sub frame are refused."""

    def edit(lines: list[str]) -> None:
        lines[line] = new

    with pytest.raises(HumanTraceError, match=part.replace("(", r"\(")):
        read_vicon_objects(_copy(tmp_path, HANDOVER, edit))


def test_metre_units_are_not_scaled(tmp_path) -> None:
    """An export in m instead of mm gives positions 1000 times larger than the mm file."""

    def to_m(lines: list[str]) -> None:
        lines[4] = lines[4].replace("mm", "m")

    export = read_vicon_objects(_copy(tmp_path, HANDOVER, to_m))
    ref = real_export(HANDOVER)
    assert_allclose(export.positions, ref.positions * 1000, rtol=1e-12)


def test_no_bom_reads_the_same(tmp_path) -> None:
    """The byte-order mark is optional."""
    plain = tmp_path / "plain.csv"
    plain.write_bytes(HANDOVER.read_bytes()[3:])
    a, b = read_vicon_objects(plain), real_export(HANDOVER)
    assert np.array_equal(a.positions, b.positions, equal_nan=True)


def test_queries_on_real_gaps() -> None:
    """Pick-and-place, default policy: unknown strictly inside the hip gap (6.82-7.02 s);
    at 9.41 s the right hand (lost, seen at 9.40 and 9.42 s) is the mean of the two raw
    samples, radius 0.06 + 2.0 * 0.02 = 0.10 m; measure() holds the torso until 0.10 s
    after 6.82 s (radius 0.20 + 2.0 * 0.10 = 0.40 m) and is unknown after."""
    trace = vicon_to_trace(real_export(PICKPLACE))
    assert trace.sample([6.82, 6.83, 7.01, 7.02]).known.tolist() == [True, False, False, True]
    caps = trace.sample([9.41])
    s = trace.segments.index("right_hand")
    assert_allclose(caps.radius[0, s], 0.10, atol=1e-9)
    assert_allclose(caps.radius[0, trace.segments.index("head")], 0.12, atol=0)
    header, data = raw_rows(PICKPLACE)
    i = [c.split(":")[-1] for c in header[2] if c].index("right_hand")
    raw = np.array([[float(c) for c in data[k][5 + 6 * i : 8 + 6 * i]] for k in (940, 942)])
    mid = raw.mean(axis=0) / 1000.0
    assert_allclose(caps.p0[0, s], [0.65 - mid[1], mid[0], mid[2]], atol=2e-9)
    held = trace.measure(6.94, 0.02)
    assert held.known[0] and held.t[0] == pytest.approx(6.92)
    assert_allclose(held.radius[0, trace.segments.index("torso")], 0.40, atol=1e-9)
    assert not trace.measure(6.95, 0.02).known[0]
