"""Importer for OptiTrack Motive CSV exports (rigid bodies, skeleton bones, markers).

Layout of an export with its header enabled (OptiTrack, "Data Export: CSV",
https://docs.optitrack.com/motive/data-export/data-export-csv; format version 1.2x)::

    Format Version,1.23,...,Export Frame Rate,120.000000,...,Length Units,Meters,...
    <blank line>
    ,Type,Rigid Body,Rigid Body,...,Bone,...,Marker,...
    ,Name,RightHand,RightHand,...,Skeleton 001:Head,...,Skeleton 001:LSHO,...
    ,ID,1,1,...
    ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,...
    Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,...
    0,0.000000,0.01,...

Line 1 is ``key,value`` pairs (``Length Units`` is required: positions are converted to metres
here). Every object of type ``Rigid Body``, ``Bone`` (skeleton segment) or ``Marker`` with a
``Position`` X, Y, Z triple becomes a keypoint named after the part of its name after the last
``:`` (``Skeleton 001:Head`` -> ``Head``). *Marker constraints* (``Rigid Body Marker``,
``Bone Marker``) are ignored on purpose: during an occlusion Motive writes where it expects the
marker, not where it was seen. Blank cells mean the object was not tracked (occlusion). Times
come from the ``Time (Seconds)`` column and must increase strictly.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.canonical_csv import parse_number, read_text_file
from ssmcheck.human.keypoints import KeypointRecording, length_scale, median_rate, parse_triple
from ssmcheck.io.excerpt import excerpt

FIRST_CELL = "Format Version"
"""First cell of a Motive CSV export with its header."""
TRACKED_TYPES = ("Rigid Body", "Bone", "Marker")
"""Object types whose positions are measurements (marker constraints are not)."""
_FIX = "export again from Motive with 'Header information' enabled, without editing the file"


def _header_pairs(row: list[str]) -> dict[str, str]:
    cells = [c.strip() for c in row]
    while cells and not cells[-1]:
        cells.pop()
    if len(cells) % 2:
        cells.append("")
    return {cells[i]: cells[i + 1] for i in range(0, len(cells), 2)}


def _row(rows: list[list[str]], index: int, label: str, file: str) -> list[str]:
    row = rows[index] if index < len(rows) else []
    got = row[1].strip() if len(row) > 1 else ""
    if got != label:
        raise HumanTraceError(
            f"line {index + 1}: second cell is {excerpt(got)}, expected {label!r}",
            file=file,
            field="header",
            fix=_FIX,
        )
    return row


def parse_motive_csv(text: str, *, file: str | Path) -> KeypointRecording:
    """Parse the text of a Motive CSV export (see the module docstring).

    Raises:
        HumanTraceError: missing header or units, no tracked object, truncated rows, text in
            number fields, non-increasing times. One line naming line, field and fix.
    """
    file = str(file)
    rows = list(csv.reader(text.splitlines()))
    while rows and not any(c.strip() for c in rows[-1]):
        rows.pop()
    if not rows or not rows[0] or rows[0][0].strip() != FIRST_CELL:
        raise HumanTraceError(
            "line 1 does not start with 'Format Version'", file=file, field="header", fix=_FIX
        )
    meta = _header_pairs(rows[0])
    if "Length Units" not in meta:
        raise HumanTraceError(
            "line 1 has no 'Length Units'",
            file=file,
            field="Length Units",
            fix="export with Motive 2.0 or later, which writes the unit into the header",
        )
    scale = length_scale(meta["Length Units"], file=file, field="Length Units")
    space = meta.get("Coordinate Space", "Global")
    if space != "Global":
        raise HumanTraceError(
            f"coordinate space {excerpt(space)}: bone positions relative to their parent bone",
            file=file,
            field="Coordinate Space",
            fix="export with 'Coordinate Space: Global'",
        )
    types = _row(rows, 2, "Type", file)
    names = _row(rows, 3, "Name", file)
    groups = rows[5] if len(rows) > 5 else []
    axes = rows[6] if len(rows) > 6 else []
    if axes[:2] != ["Frame", "Time (Seconds)"]:
        raise HumanTraceError(
            f"line 7 starts with {axes[:2]}, expected ['Frame', 'Time (Seconds)']",
            file=file,
            field="header",
            fix=_FIX,
        )
    width = len(axes)
    cell = lambda row, c: row[c].strip() if c < len(row) else ""  # noqa: E731
    columns: dict[str, list[int]] = {}
    order: list[str] = []
    for c in range(2, width):
        if cell(types, c) in TRACKED_TYPES and cell(groups, c) == "Position":
            name = cell(names, c).rsplit(":", 1)[-1].strip()
            if name not in columns:
                columns[name] = []
                order.append(name)
            columns[name].append(c)
    for name in order:
        cols = columns[name]
        if len(cols) != 3 or [cell(axes, c) for c in cols] != ["X", "Y", "Z"]:
            raise HumanTraceError(
                f"object {excerpt(name)} has {len(cols)} position columns "
                "expected X, Y, Z once (two objects with this name?)",
                file=file,
                field=f"{name} Position",
                fix="give every rigid body, skeleton and marker a unique name in Motive",
            )
    if not order:
        raise HumanTraceError(
            "no rigid body, bone or marker positions in the file",
            file=file,
            field="Type",
            fix="enable 'Rigid Bodies', 'Skeleton Bones' or 'Markers' in the CSV export",
        )
    data = rows[7:]
    if not data:
        raise HumanTraceError("no data rows after the 7 header lines", file=file, field="rows")
    index = np.array([columns[n] for n in order])  # (N, 3)
    t = np.empty(len(data))
    xyz = np.full((len(data), len(order), 3), np.nan)
    for r, row in enumerate(data):
        line = 8 + r
        if len(row) < width:
            raise HumanTraceError(
                f"line {line}: {len(row)} fields, expected {width}",
                file=file,
                field="rows",
                fix="the row is truncated; use an unmodified export",
            )
        t[r] = parse_number(row[1].strip(), file=file, line=line, field="Time (Seconds)")
        for i, name in enumerate(order):
            triple = parse_triple(
                [row[c].strip() for c in index[i]],
                file=file,
                line=line,
                what=f"position of {excerpt(name)}",
                field=f"{name} Position",
                names=[f"{name} Position {axis}" for axis in "XYZ"],
            )
            if triple is not None:
                xyz[r, i] = triple
        if r > 0 and t[r] <= t[r - 1]:
            raise HumanTraceError(
                f"line {line}: time {t[r]:g} s does not increase (previous {t[r - 1]:g} s)",
                file=file,
                field="Time (Seconds)",
                fix="remove the repeated or out-of-order rows",
            )
    try:
        rate = float(meta.get("Export Frame Rate", ""))
    except ValueError:
        rate = 0.0
    if not (np.isfinite(rate) and rate > 0):
        rate = median_rate(t)
    return KeypointRecording(
        format="motive-csv",
        t=t,
        keypoints=tuple(order),
        positions=xyz * scale,
        rate=rate,
        source=file,
    )


def read_motive_csv(path: str | Path) -> KeypointRecording:
    """Read a Motive CSV export (see the module docstring).

    Raises:
        HumanTraceError: unreadable or malformed file (line and field named).
    """
    return parse_motive_csv(read_text_file(path), file=path)
