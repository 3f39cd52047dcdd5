"""Importer for Vicon Nexus "Objects" CSV exports (segment poses per frame).

Layout (UTF-8, possibly with a byte-order mark)::

    Objects
    100                                           <- frame rate [Hz]
    ,,Global Angle collar:collar,,,,,,Global Angle head:head,,,,,,...
    Frame,Sub Frame,RX,RY,RZ,TX,TY,TZ,RX,RY,RZ,TX,TY,TZ,...
    ,,rad,rad,rad,mm,mm,mm,rad,rad,rad,mm,mm,mm,...
    1,0,0.239368,-0.057909,0.120143,-276.957092,-1465.565063,593.377808,...

Each object (keypoint) has rotations ``RX, RY, RZ`` (parsed and validated, then ignored) and
a translation ``TX, TY, TZ``; blank cells mean the tracker lost it. The keypoint name is the
part after the last ``:`` of the object name (``collar``). Times are ``(Frame - 1) / rate``;
translations are converted to metres here, at the boundary. Frame numbers must increase
strictly; frames absent from the file become frames in which every keypoint is untracked, so
that they show up as gaps.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.canonical_csv import NUMBER, parse_number, read_text_file
from ssmcheck.human.keypoints import keypoints_to_trace, parse_triple
from ssmcheck.human.skeleton import DEFAULT_SKELETON, Skeleton
from ssmcheck.human.trace import HumanTrace
from ssmcheck.human.transform import DEFAULT_TRANSFORM, RigidTransform
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import env_name, limit

COLUMNS = ("RX", "RY", "RZ", "TX", "TY", "TZ")
"""Columns per object, in the required order."""

LENGTH_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}  # -> [m]
ANGLE_UNITS = {"rad": 1.0, "deg": np.pi / 180.0}  # -> [rad]


@dataclass(frozen=True, eq=False)
class ViconExport:
    """The content of a Vicon "Objects" export.

    Attributes:
        rate: frame rate from line 2 [Hz].
        frame: (K,) frame numbers, consecutive (frames absent from the file included).
        t: (K,) times ``(frame - 1) / rate`` [s].
        keypoints: N keypoint names, in file order.
        positions: (K, N, 3) translations [m] in the mocap frame, NaN where untracked.
        rotations: (K, N, 3) rotations [rad] as exported (not used further).
        absent_frames: frame numbers that had no row in the file (untracked throughout).
        source: the file.
    """

    rate: float
    frame: np.ndarray
    t: np.ndarray
    keypoints: tuple[str, ...]
    positions: np.ndarray
    rotations: np.ndarray
    absent_frames: tuple[int, ...]
    source: str

    @property
    def untracked_rows(self) -> np.ndarray:
        """(K,) True for frames in which at least one keypoint is untracked."""
        return np.isnan(self.positions).any(axis=(1, 2))

    def keypoint_positions(self) -> dict[str, np.ndarray]:
        """Keypoint name -> (K, 3) positions [m] in the mocap frame."""
        return {name: self.positions[:, i] for i, name in enumerate(self.keypoints)}


def _only_first(row: list[str], line: int, what: str, file: str | Path) -> str:
    if not row or any(c.strip() for c in row[1:]):
        raise HumanTraceError(
            f"line {line}: expected {what} alone on the line, got {excerpt(','.join(row))}",
            file=file,
            field="header",
            fix="this is not an unmodified Vicon Nexus 'Objects' export",
        )
    return row[0].strip()


def keypoint_name(object_name: str) -> str:
    """``'Global Angle collar:collar'`` -> ``'collar'``."""
    name = object_name.strip()
    if name.startswith("Global Angle "):
        name = name[len("Global Angle ") :]
    return name.rsplit(":", 1)[-1].strip()


def parse_vicon_objects(text: str, *, file: str | Path) -> ViconExport:
    """Parse the text of a Vicon "Objects" export (BOM already removed).

    Raises:
        HumanTraceError: wrong header, units, truncated rows, text in number fields,
            non-increasing (e.g. duplicated) frame numbers. One line naming line and field.
    """
    rows = list(csv.reader(text.splitlines()))
    while rows and not any(c.strip() for c in rows[-1]):
        rows.pop()
    if len(rows) < 5:
        raise HumanTraceError(
            f"only {len(rows)} lines, a Vicon export has 5 header lines and then data",
            file=file,
            fix="export again from Vicon Nexus (Objects)",
        )
    kind = _only_first(rows[0], 1, "'Objects'", file)
    if kind != "Objects":
        raise HumanTraceError(
            f"line 1 is {excerpt(kind)}, expected 'Objects'",
            file=file,
            field="header",
            fix="export segment poses ('Objects'); marker 'Trajectories' are not supported",
        )
    rate_text = _only_first(rows[1], 2, "the frame rate", file)
    rate = parse_number(rate_text, file=file, line=2, field="frame rate")
    if rate <= 0:
        raise HumanTraceError(
            f"line 2: frame rate {rate_text} must be > 0 [Hz]", file=file, field="frame rate"
        )
    columns = rows[3]
    if columns[:2] != ["Frame", "Sub Frame"]:
        raise HumanTraceError(
            f"line 4 starts with {columns[:2]}, expected ['Frame', 'Sub Frame']",
            file=file,
            field="header",
            fix="the columns are Frame, Sub Frame, then RX,RY,RZ,TX,TY,TZ per object",
        )
    n_obj, rest = divmod(len(columns) - 2, 6)
    if n_obj == 0 or rest:
        raise HumanTraceError(
            f"line 4 has {len(columns)} columns, expected 2 + 6 per object",
            file=file,
            field="header",
            fix="the columns are Frame, Sub Frame, then RX,RY,RZ,TX,TY,TZ per object",
        )
    for c, name in enumerate(columns[2:]):
        if name != COLUMNS[c % 6]:
            raise HumanTraceError(
                f"line 4, column {c + 3} is {excerpt(name)}, expected {COLUMNS[c % 6]!r}",
                file=file,
                field="header",
                fix="columns must come as RX,RY,RZ,TX,TY,TZ per object, as Vicon writes them",
            )
    names_row = rows[2] + [""] * (len(columns) - len(rows[2]))
    keypoints = []
    for c, cell in enumerate(names_row):
        if c >= 2 and (c - 2) % 6 == 0 and c < len(columns):
            if not cell.strip():
                raise HumanTraceError(
                    f"line 3, column {c + 1}: missing object name",
                    file=file,
                    field="header",
                    fix="each object's name stands above its RX column",
                )
            keypoints.append(keypoint_name(cell))
        elif cell.strip():
            raise HumanTraceError(
                f"line 3, column {c + 1}: unexpected {excerpt(cell)}",
                file=file,
                field="header",
                fix="object names must stand above the RX column of their object",
            )
    dup = sorted({k for k in keypoints if keypoints.count(k) > 1})
    if dup:
        raise HumanTraceError(
            f"line 3: keypoint name(s) {dup} appear twice", file=file, field="header"
        )
    units = rows[4] + [""] * max(0, len(columns) - len(rows[4]))
    scale = np.empty(n_obj)
    for i, name in enumerate(keypoints):
        rot_u = units[2 + 6 * i : 5 + 6 * i]
        pos_u = units[5 + 6 * i : 8 + 6 * i]
        if len(set(rot_u)) != 1 or rot_u[0] not in ANGLE_UNITS:
            raise HumanTraceError(
                f"line 5: rotation units of {excerpt(name)} are {excerpt(rot_u)}",
                file=file,
                field=f"{name} RX..RZ",
                fix=f"expected one of {sorted(ANGLE_UNITS)} for all three",
            )
        if len(set(pos_u)) != 1 or pos_u[0] not in LENGTH_UNITS:
            raise HumanTraceError(
                f"line 5: translation units of {excerpt(name)} are {excerpt(pos_u)}",
                file=file,
                field=f"{name} TX..TZ",
                fix=f"expected one of {sorted(LENGTH_UNITS)} for all three",
            )
        scale[i] = LENGTH_UNITS[pos_u[0]]
    ang_scale = np.array([ANGLE_UNITS[units[2 + 6 * i]] for i in range(n_obj)])
    data = rows[5:]
    if not data:
        raise HumanTraceError("no data rows after the 5 header lines", file=file, field="rows")
    k = len(data)
    max_gap = limit("vicon_gap")
    frame = np.empty(k, dtype=np.int64)
    values = np.full((k, n_obj, 6), np.nan)
    n_cols = len(columns)
    cells_ok = re.compile(rf"(?:{NUMBER.pattern})?(?:,(?:{NUMBER.pattern})?)*")
    for r, row in enumerate(data):
        line = 6 + r
        if len(row) != n_cols:
            raise HumanTraceError(
                f"line {line}: {len(row)} fields, expected {n_cols}",
                file=file,
                field="rows",
                fix="the row is truncated or has extra cells; use an unmodified export",
            )
        if not re.fullmatch(r"\d{1,15}", row[0]):
            raise HumanTraceError(
                f"line {line}: frame number {excerpt(row[0])} is not a positive integer",
                file=file,
                field="Frame",
                fix="use the export as Vicon Nexus wrote it",
            )
        if row[1] != "0":
            raise HumanTraceError(
                f"line {line}: Sub Frame {excerpt(row[1])}, only 0 is supported",
                file=file,
                field="Sub Frame",
                fix="export at the capture rate, without sub-frames",
            )
        frame[r] = int(row[0])
        if r > 0 and frame[r] <= frame[r - 1]:
            what = "duplicated frame number" if frame[r] == frame[r - 1] else "frame goes back"
            raise HumanTraceError(
                f"line {line}: {what} {frame[r]} after {frame[r - 1]} "
                f"(time stamps must strictly increase)",
                file=file,
                field="Frame",
                fix="remove the repeated or out-of-order rows",
            )
        if r > 0 and frame[r] - frame[r - 1] - 1 > max_gap:
            raise HumanTraceError(
                f"line {line}: frame {frame[r]} after {frame[r - 1]} skips more than {max_gap} "
                "frames",
                file=file,
                field="Frame",
                fix=f"export the recording without the jump, or raise {env_name('vicon_gap')}",
            )
        if cells_ok.fullmatch(",".join(row[2:])):  # fast path: every cell blank or a number
            vals = np.array([c if c else "nan" for c in row[2:]], dtype=float)
            lost = np.isnan(vals.reshape(n_obj, 2, 3))
            if np.array_equal(lost.any(axis=2), lost.all(axis=2)):
                values[r] = vals.reshape(n_obj, 6)
                continue
        for i, name in enumerate(keypoints):  # slow path, to name the offending cell
            cells = row[2 + 6 * i : 8 + 6 * i]
            for part, offset in (("rotation", 0), ("translation", 3)):
                triple = parse_triple(
                    cells[offset : offset + 3],
                    file=file,
                    line=line,
                    what=f"{part} of {excerpt(name)}",
                    field=f"{name} {'/'.join(COLUMNS[offset : offset + 3])}",
                    names=[f"{name} {c}" for c in COLUMNS[offset : offset + 3]],
                )
                if triple is not None:
                    values[r, i, offset : offset + 3] = triple
    first = int(frame[0])
    if int(frame[-1]) - first + 1 > 2 * k + max_gap:  # memory stays proportional to the file
        raise HumanTraceError(
            f"frames {first}..{int(frame[-1])} span more than twice the {k} rows in the file",
            file=file,
            field="Frame",
            fix="export every frame (blank cells for lost objects) instead of skipping rows",
        )
    full = np.arange(first, int(frame[-1]) + 1)
    absent = tuple(int(f) for f in np.setdiff1d(full, frame))
    filled = np.full((full.size, n_obj, 6), np.nan)
    filled[frame - first] = values
    positions = filled[..., 3:] * scale[None, :, None]
    rotations = filled[..., :3] * ang_scale[None, :, None]
    return ViconExport(
        rate=float(rate),
        frame=full,
        t=(full - 1) / rate,
        keypoints=tuple(keypoints),
        positions=positions,
        rotations=rotations,
        absent_frames=absent,
        source=str(file),
    )


def read_vicon_objects(path: str | Path) -> ViconExport:
    """Read a Vicon Nexus "Objects" CSV export (see the module docstring).

    Raises:
        HumanTraceError: unreadable or malformed file (line and field named).
    """
    return parse_vicon_objects(read_text_file(path), file=path)


def vicon_to_trace(
    export: ViconExport,
    skeleton: Skeleton = DEFAULT_SKELETON,
    transform: RigidTransform = DEFAULT_TRANSFORM,
) -> HumanTrace:
    """Capsule trace in the cell frame from a Vicon export.

    Args:
        export: the parsed export.
        skeleton: keypoints -> capsules.
        transform: mocap frame -> cell frame.

    Returns:
        The trace; positions rounded to 1e-9 m
        (:data:`ssmcheck.human.keypoints.POSITION_DECIMALS`).

    Raises:
        HumanTraceError: the skeleton needs keypoints the export does not have.
    """
    return keypoints_to_trace(export, skeleton, transform)
