"""Tests of the canonical human-trace CSV reader and writer (ssmcheck.human.canonical_csv)."""

from __future__ import annotations

import numpy as np
import pytest

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.canonical_csv import (
    format_canonical_csv,
    read_canonical_csv,
    write_canonical_csv,
)
from ssmcheck.human.trace import HumanTrace

HEADER = "t,a.p0.x,a.p0.y,a.p0.z,a.p1.x,a.p1.y,a.p1.z,a.radius"
GOOD = f"""{HEADER}
0.0,1.0,2.0,3.0,1.5,2.0,3.0,0.1
0.01,1.1,2.0,3.0,1.6,2.0,3.0,0.1
0.02,,,,,,,0.1
0.03,1.3,2.0,3.0,1.8,2.0,3.0,0.1
"""


def _write(tmp_path, text: str, name: str = "trace.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_a_small_file(tmp_path) -> None:
    """Values, blank (untracked) rows, radius and source of a hand-written file."""
    tr = read_canonical_csv(_write(tmp_path, GOOD))
    assert tr.segments == ("a",) and tr.frame_count == 4
    np.testing.assert_array_equal(tr.t, [0.0, 0.01, 0.02, 0.03])
    np.testing.assert_array_equal(tr.p1[3, 0], [1.8, 2.0, 3.0])
    assert np.isnan(tr.p0[2]).all() and tr.tracked[:, 0].tolist() == [True, True, False, True]
    assert tr.radius.tolist() == [0.1] and tr.source.endswith("trace.csv")


def test_round_trip_is_exact(tmp_path) -> None:
    """write -> read returns bit-identical arrays for awkward doubles and gaps."""
    rng = np.random.default_rng(7)
    k, s = 50, 3
    t = np.cumsum(rng.uniform(1e-3, 2e-2, k)) * np.pi
    p0 = rng.normal(size=(k, s, 3)) * 10.0 ** rng.integers(-12, 12, size=(k, s, 3))
    p0[0, 0] = [-0.0, 1e-300, 1.7976931348623157e308]
    p1 = rng.normal(size=(k, s, 3)) / 3.0
    p0[[4, 5], 1] = np.nan
    p1[[4, 5], 1] = np.nan
    tr = HumanTrace(t, ("x", "y_2", "Z"), p0, p1, np.array([0.1, 1 / 3, 0.0]))
    path = tmp_path / "rt.csv"
    write_canonical_csv(tr, path, comments=["made by a test", "two\nlines"])
    back = read_canonical_csv(path)
    assert back.segments == tr.segments
    for name in ("t", "p0", "p1", "radius"):
        a, b = getattr(tr, name), getattr(back, name)
        assert np.array_equal(a, b, equal_nan=True), name
        assert np.array_equal(np.signbit(a), np.signbit(b)), name
    assert path.read_text().startswith("# ssmcheck human trace")


def test_writer_format(tmp_path) -> None:
    """Header, repr floats and six blank cells for an untracked segment, radius kept."""
    p = np.array([[[0.1, 0.2, 0.3]], [[np.nan] * 3]])
    tr = HumanTrace(np.array([0.0, 0.5]), ("a",), p, p, np.array([0.25]))
    lines = format_canonical_csv(tr).splitlines()
    assert lines[1] == HEADER
    assert lines[2] == "0.0,0.1,0.2,0.3,0.1,0.2,0.3,0.25"
    assert lines[3] == "0.5,,,,,,,0.25"


def test_nobody_in_the_cell(tmp_path) -> None:
    """A file with only the t column is a trace with no segments."""
    tr = read_canonical_csv(_write(tmp_path, "# nobody\nt\n0.0\n10.0\n"))
    assert tr.segments == () and tr.p0.shape == (2, 0, 3)
    assert read_canonical_csv(tmp_path / "trace.csv").duration == 10.0


def test_trailing_empty_lines_and_bom_accepted(tmp_path) -> None:
    """A UTF-8 byte-order mark and empty lines at the end are fine."""
    path = tmp_path / "bom.csv"
    path.write_bytes(b"\xef\xbb\xbf" + (GOOD + "\n\n").encode())
    assert read_canonical_csv(path).frame_count == 4


def test_writer_refuses_to_overwrite(tmp_path) -> None:
    """An existing output is kept unless overwrite=True."""
    tr = read_canonical_csv(_write(tmp_path, GOOD))
    out = _write(tmp_path, "keep me", "out.csv")
    with pytest.raises(HumanTraceError, match="already exists"):
        write_canonical_csv(tr, out)
    assert out.read_text() == "keep me"
    write_canonical_csv(tr, out, overwrite=True)
    assert read_canonical_csv(out).frame_count == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv", "trace.csv"]  # no temp


def _replace_line(n: int, new: str) -> str:
    lines = GOOD.splitlines()
    lines[n - 1] = new
    return "\n".join(lines) + "\n"


CORRUPT = {
    "first column": (
        GOOD.replace("t,a.p0.x", "time,a.p0.x", 1),
        ["first column is 'time', expected 't'"],
    ),
    "shuffled columns": (
        GOOD.replace("a.p0.x,a.p0.y", "a.p0.y,a.p0.x", 1),
        ["column 2 is 'a.p0.y', expected '<segment>.p0.x'"],
    ),
    "shuffled inside a block": (
        GOOD.replace("a.p1.y,a.p1.z", "a.p1.z,a.p1.y", 1),
        ["column 6 is 'a.p1.z', expected 'a.p1.y'"],
    ),
    "unknown column": (
        GOOD.replace("a.radius", "a.colour", 1),
        ["column 8 is 'a.colour', expected 'a.radius'"],
    ),
    "missing columns": (
        _replace_line(1, HEADER + ",b.p0.x,b.p0.y"),
        ["header ends after column 10, expected 'b.p0.z'"],
    ),
    "text in a number": (
        _replace_line(3, "0.01,1.1,abc,3.0,1.6,2.0,3.0,0.1"),
        ["line 3: 'abc' is not a number", "a.p0.y"],
    ),
    "nan text": (
        _replace_line(3, "0.01,1.1,nan,3.0,1.6,2.0,3.0,0.1"),
        ["line 3: 'nan' is not allowed", "leave the cell blank"],
    ),
    "underscore number": (
        _replace_line(3, "0.01,1_1,2.0,3.0,1.6,2.0,3.0,0.1"),
        ["line 3: '1_1' is not a number"],
    ),
    "truncated row": (
        _replace_line(4, "0.02,,,"),
        ["line 4: 4 fields, the header has 8", "truncated"],
    ),
    "duplicated timestamp": (
        _replace_line(3, "0.0,1.1,2.0,3.0,1.6,2.0,3.0,0.1"),
        ["line 3: duplicated time stamp t = 0.0", "strictly increasing"],
    ),
    "time backwards": (
        _replace_line(4, "0.005,,,,,,,0.1"),
        ["line 4: time goes backwards"],
    ),
    "blank time": (_replace_line(3, ",1.1,2.0,3.0,1.6,2.0,3.0,0.1"), ["line 3: blank time"]),
    "negative radius": (
        GOOD.replace(",0.1\n", ",-0.1\n"),
        ["line 2: negative radius -0.1", "a.radius"],
    ),
    "varying radius": (
        _replace_line(4, "0.02,,,,,,,0.2"),
        ["line 4: radius 0.2 differs from 0.1 on line 2", "one radius"],
    ),
    "blank radius": (_replace_line(4, "0.02,,,,,,,"), ["line 4: blank radius"]),
    "partially blank": (
        _replace_line(3, "0.01,1.1,,3.0,1.6,2.0,3.0,0.1"),
        ["line 3: segment 'a' is partially blank (a.p0.y)"],
    ),
    "empty line inside": (
        GOOD.replace("0.02,", "\n0.02,", 1),
        ["line 4: empty line inside the data"],
    ),
    "no rows": (HEADER + "\n", ["no data rows"]),
    "duplicate segment": (
        _replace_line(1, HEADER + "," + HEADER[2:]),
        ["segment 'a' appears twice"],
    ),
}


@pytest.mark.parametrize("case", sorted(CORRUPT))
def test_corrupted_file_gives_one_line_error(tmp_path, case: str) -> None:
    """Each corruption gives a one-line HumanTraceError naming the file, line/field and fix."""
    text, parts = CORRUPT[case]
    path = _write(tmp_path, text)
    with pytest.raises(HumanTraceError) as info:
        read_canonical_csv(path)
    message = str(info.value)
    assert "\n" not in message and message.startswith(str(path))
    for part in parts:
        assert part in message, message
    assert info.value.fix


def test_unreadable_files(tmp_path) -> None:
    """Missing file and non-UTF-8 bytes are HumanTraceErrors, not OSError/UnicodeError."""
    with pytest.raises(HumanTraceError, match="cannot read file"):
        read_canonical_csv(tmp_path / "missing.csv")
    bad = tmp_path / "latin1.csv"
    bad.write_bytes(b"t\n0.0\n\xff\n")
    with pytest.raises(HumanTraceError, match="not UTF-8"):
        read_canonical_csv(bad)
