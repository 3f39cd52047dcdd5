"""The canonical human-trace CSV: capsule endpoints and radii in the cell frame, in SI units.

Format (documented for users in ``human_traces/README.md``)::

    # optional comment lines, only before the header
    t,torso.p0.x,torso.p0.y,torso.p0.z,torso.p1.x,torso.p1.y,torso.p1.z,torso.radius,...
    0.0,1.2,0.1,0.6,1.2,0.1,0.27,0.2,...

- ``t`` [s], strictly increasing; then 7 columns per segment in exactly this order:
  ``<seg>.p0.x, <seg>.p0.y, <seg>.p0.z, <seg>.p1.x, <seg>.p1.y, <seg>.p1.z, <seg>.radius``
  (positions [m] in the cell frame, radius [m]).
- An untracked segment in a row: its six endpoint cells are blank (all six, never some).
- The radius is a property of the segment: given on every row, identical, >= 0.
- Numbers are plain decimal/scientific literals; ``nan``/``inf`` are refused (blank means
  untracked). A file with only the ``t`` column means nobody is in the cell.

The writer prints every float with ``repr`` (shortest text that reads back to the same
double), so writing and reading back is exact.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.skeleton import SEGMENT_NAME
from ssmcheck.human.trace import HumanTrace
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_text

NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
"""A plain decimal or scientific literal (no spaces, no ``nan``/``inf``, no ``_``)."""

FIELDS = ("p0.x", "p0.y", "p0.z", "p1.x", "p1.y", "p1.z", "radius")
"""Column suffixes per segment, in the required order."""

HEADER_COMMENT = (
    "ssmcheck human trace, canonical CSV v1: t [s]; <segment>.p0|p1.x|y|z [m] in the cell "
    "frame; <segment>.radius [m]; blank endpoint cells = segment untracked"
)

_NOT_FINITE = re.compile(r"[+-]?(nan|inf|infinity)", re.IGNORECASE)


def parse_number(text: str, *, file: str | Path, line: int, field: str) -> float:
    """A finite float from a CSV cell, or a one-line HumanTraceError naming line and field."""
    if NUMBER.fullmatch(text):
        return float(text)
    if _NOT_FINITE.fullmatch(text.strip()):
        raise HumanTraceError(
            f"line {line}: {excerpt(text)} is not allowed",
            file=file,
            field=field,
            fix="leave the cell blank for an untracked sample",
        )
    raise HumanTraceError(
        f"line {line}: {excerpt(text)} is not a number",
        file=file,
        field=field,
        fix="use a plain number such as 0.25 or -1.5e-3",
    )


def _segments_from_header(header: list[str], file: str | Path) -> tuple[str, ...]:
    if not header or header[0] != "t":
        got = header[0] if header else ""
        raise HumanTraceError(
            f"line of the header: first column is {excerpt(got)}, expected 't'",
            file=file,
            field="header",
            fix="the header starts with t, then 7 columns per segment (see human_traces/README.md)",
        )
    segments: list[str] = []
    cols = header[1:]
    for i in range(0, len(cols), 7):
        first = cols[i]
        match = re.fullmatch(r"(.+)\.p0\.x", first)
        name = match.group(1) if match else None
        if name is None or not SEGMENT_NAME.match(name):
            raise HumanTraceError(
                f"column {i + 2} is {excerpt(first)}, expected '<segment>.p0.x'",
                file=file,
                field="header",
                fix="per segment the columns are " + ", ".join(f"<segment>.{f}" for f in FIELDS),
            )
        if name in segments:
            raise HumanTraceError(
                f"segment {excerpt(name)} appears twice (column {i + 2})",
                file=file,
                field="header",
                fix="give each segment one block of 7 columns",
            )
        for j, suffix in enumerate(FIELDS):
            want = f"{name}.{suffix}"
            found = cols[i + j] if i + j < len(cols) else None
            if found != want:
                raise HumanTraceError(
                    f"column {i + j + 2} is {excerpt(found)}, expected {excerpt(want)}"
                    if found is not None
                    else f"header ends after column {i + j + 1}, expected {excerpt(want)} next",
                    file=file,
                    field="header",
                    fix="per segment the columns are "
                    + ", ".join(f"<segment>.{f}" for f in FIELDS)
                    + ", in this order",
                )
        segments.append(name)
    return tuple(segments)


def read_canonical_csv(path: str | Path) -> HumanTrace:
    """Read a canonical human-trace CSV (format in the module docstring).

    Raises:
        HumanTraceError: unreadable file, bad header, non-numeric or non-finite cells,
            truncated rows, partially blank segments, varying or negative radius,
            non-increasing or duplicated times. The message names the line and field.
    """
    text = read_text_file(path)
    return parse_canonical_csv(text, file=path)


def read_text_file(path: str | Path) -> str:
    """The text of a UTF-8 file (a byte-order mark is dropped), or a HumanTraceError.

    Bounded (``SSMCHECK_LIMIT_HUMAN``) and never a special file (:mod:`ssmcheck.io.limits`).
    """
    return read_text(path, "human", error=HumanTraceError)


def parse_canonical_csv(text: str, *, file: str | Path) -> HumanTrace:
    """Parse canonical CSV text; ``file`` names the source in errors and ``source``."""
    lines = text.splitlines(keepends=True)
    skipped = 0
    while skipped < len(lines) and (lines[skipped].startswith("#") or lines[skipped].strip() == ""):
        skipped += 1
    reader = csv.reader(lines[skipped:])
    header: list[str] | None = None
    rows: list[tuple[int, list[str]]] = []
    blank_at: int | None = None
    try:
        for row in reader:
            line = skipped + reader.line_num
            if header is None:
                header = row
                continue
            if not row:
                blank_at = blank_at or line
                continue
            if blank_at is not None:
                raise HumanTraceError(
                    f"line {blank_at}: empty line inside the data",
                    file=file,
                    field="rows",
                    fix="remove empty lines between rows",
                )
            rows.append((line, row))
    except csv.Error as error:
        raise HumanTraceError(
            f"line {skipped + reader.line_num}: malformed CSV ({error})",
            file=file,
            fix="fix the quoting",
        ) from error
    if header is None:
        raise HumanTraceError(
            "no header line", file=file, field="header", fix="the first line must be 't,...'"
        )
    segments = _segments_from_header(header, file)
    if not rows:
        raise HumanTraceError(
            "no data rows after the header", file=file, field="rows", fix="add at least one row"
        )
    n_cols = len(header)
    k, s = len(rows), len(segments)
    t = np.empty(k)
    ends = np.full((k, s, 6), np.nan)
    radius = np.full(s, np.nan)
    radius_line = [0] * s
    for r, (line, row) in enumerate(rows):
        if len(row) != n_cols:
            raise HumanTraceError(
                f"line {line}: {len(row)} fields, the header has {n_cols}",
                file=file,
                field="rows",
                fix="the row is truncated or has extra cells; every row needs one cell per column",
            )
        if row[0] == "":
            raise HumanTraceError(
                f"line {line}: blank time", file=file, field="t", fix="every row needs a time t [s]"
            )
        t[r] = parse_number(row[0], file=file, line=line, field="t")
        if r > 0 and t[r] <= t[r - 1]:
            what = "duplicated time stamp" if t[r] == t[r - 1] else "time goes backwards"
            raise HumanTraceError(
                f"line {line}: {what} t = {excerpt(row[0], quote=False)} "
                f"(previous row t = {excerpt(rows[r - 1][1][0], quote=False)})",
                file=file,
                field="t",
                fix="t must be strictly increasing; remove or fix the row",
            )
        for g, name in enumerate(segments):
            cells = row[1 + 7 * g : 8 + 7 * g]
            blank = [c == "" for c in cells[:6]]
            if any(blank) and not all(blank):
                missing = [f"{name}.{FIELDS[i]}" for i, b in enumerate(blank) if b]
                raise HumanTraceError(
                    f"line {line}: segment {excerpt(name)} is partially blank "
                    f"({', '.join(missing)})",
                    file=file,
                    field=name,
                    fix="leave all six endpoint cells blank (untracked) or fill all six",
                )
            if not any(blank):
                for i in range(6):
                    ends[r, g, i] = parse_number(
                        cells[i], file=file, line=line, field=f"{name}.{FIELDS[i]}"
                    )
            field = f"{name}.radius"
            if cells[6] == "":
                raise HumanTraceError(
                    f"line {line}: blank radius",
                    file=file,
                    field=field,
                    fix="give the segment's radius [m] on every row",
                )
            value = parse_number(cells[6], file=file, line=line, field=field)
            if value < 0:
                raise HumanTraceError(
                    f"line {line}: negative radius {excerpt(cells[6], quote=False)}",
                    file=file,
                    field=field,
                    fix="a radius is >= 0 [m]",
                )
            if r == 0:
                radius[g], radius_line[g] = value, line
            elif value != radius[g]:
                raise HumanTraceError(
                    f"line {line}: radius {excerpt(cells[6], quote=False)} differs from "
                    f"{float(radius[g])!r} on "
                    f"line {radius_line[g]}",
                    file=file,
                    field=field,
                    fix="a segment has one radius; use the largest value on every row, or "
                    "split the segment into differently named segments",
                )
    return HumanTrace(
        t=t,
        segments=segments,
        p0=ends[..., :3],
        p1=ends[..., 3:],
        radius=radius,
        source=str(file),
    )


def _cell(x: float) -> str:
    return "" if np.isnan(x) else repr(float(x))


def format_canonical_csv(trace: HumanTrace, comments: Sequence[str] = ()) -> str:
    """The canonical CSV text of a trace (exact: floats written with ``repr``)."""
    out = io.StringIO()
    for comment in (HEADER_COMMENT, *comments):
        for part in str(comment).splitlines() or [""]:
            out.write(f"# {part}\n")
    header = ["t"] + [f"{name}.{f}" for name in trace.segments for f in FIELDS]
    out.write(",".join(header) + "\n")
    radius = [repr(float(r)) for r in trace.radius]
    for k in range(trace.frame_count):
        cells = [repr(float(trace.t[k]))]
        for g in range(len(trace.segments)):
            cells += [_cell(v) for v in trace.p0[k, g]]
            cells += [_cell(v) for v in trace.p1[k, g]]
            cells.append(radius[g])
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def write_canonical_csv(
    trace: HumanTrace,
    path: str | Path,
    *,
    comments: Sequence[str] = (),
    overwrite: bool = False,
) -> None:
    """Write a trace as canonical CSV (atomically: a temporary file, then a rename).

    Args:
        trace: the trace.
        path: output file.
        comments: extra ``#`` lines written before the header (e.g. provenance).
        overwrite: replace an existing file; otherwise an existing file is an error.

    Raises:
        HumanTraceError: the file exists (without ``overwrite``) or cannot be written.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise HumanTraceError(
            "output file already exists", file=path, fix="choose another name or pass --force"
        )
    from ssmcheck.io.atomic import write_atomic

    write_atomic(path, format_canonical_csv(trace, comments))
