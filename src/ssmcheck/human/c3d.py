"""Importer for C3D motion-capture files (any mocap system), read with ``ezc3d``.

A C3D file holds 3-D points (markers or virtual points such as joint centres) per frame:
``POINT:LABELS`` names them, ``POINT:UNITS`` gives the length unit, ``POINT:RATE`` the frame
rate [Hz]; a point whose residual is negative is invalid (not seen by enough cameras) and
becomes NaN here, i.e. untracked, as do points ezc3d already reads as NaN. Times are
``(frame - first_frame) / rate`` [s] from the first frame of the file. Labels are used as
keypoint names (leading ``Subject:`` prefixes dropped, like the Vicon importer). See
https://www.c3d.org/HTML/default.htm for the format.

ezc3d loops forever on some truncated files, so the block layout the header announces is
checked against the file size before ezc3d reads it (:func:`check_c3d_layout`).
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.keypoints import KeypointRecording, length_scale
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_bytes

MAGIC = 0x50
"""Second byte of every C3D file."""
BLOCK = 512  # [bytes] C3D block size
_PROCESSORS = {84: "<", 85: "<", 86: ">"}  # Intel, DEC (little-endian words), MIPS


def is_c3d(head: bytes) -> bool:
    """True when the first bytes of a file look like a C3D header."""
    return len(head) >= 2 and head[1] == MAGIC and head[0] >= 2


def _fail(problem: str, path: Path, field: str = "header") -> HumanTraceError:
    return HumanTraceError(
        problem, file=path, field=field, fix="export the C3D file again; it is damaged or cut off"
    )


def check_c3d_layout(path: Path, data: bytes) -> None:
    """Check that the file is as long as its header says (ezc3d hangs on cut-off files).

    Raises:
        HumanTraceError: not a C3D file, or shorter than its parameter or data section.
    """
    if len(data) < BLOCK or not is_c3d(data):
        raise HumanTraceError(
            "not a C3D file (no C3D header)",
            file=path,
            field="header",
            fix="give a .c3d file as exported by the mocap software",
        )
    param_block = data[0]
    start = (param_block - 1) * BLOCK
    if len(data) < start + 4:
        raise _fail(f"file ends before its parameter section ({len(data)} bytes)", path)
    n_blocks, processor = data[start + 2], data[start + 3]
    order = _PROCESSORS.get(processor)
    if order is None:
        raise _fail(f"unknown processor type {processor} in the parameter section", path)
    if len(data) < start + n_blocks * BLOCK:
        raise _fail(
            f"file ends inside its parameter section ({len(data)} of "
            f"{start + n_blocks * BLOCK} bytes)",
            path,
        )
    words = struct.unpack(order + "10H", data[2:22])
    n_points, n_analog, first, last = words[0], words[1], words[2], words[3]
    data_block = words[7]
    if processor == 85:  # DEC float: sign bit is the top bit of the first (high) word
        negative = bool(data[13] & 0x80)
    else:
        negative = struct.unpack(order + "f", data[12:16])[0] < 0
    size = 4 if negative else 2  # [bytes] per value: float when the scale is negative
    frames = max(0, last - first + 1)
    need = (data_block - 1) * BLOCK + frames * (4 * n_points + n_analog) * size
    if data_block < 1 or len(data) < need:
        raise _fail(
            f"file ends inside its data section ({len(data)} of {need} bytes)", path, "data"
        )


def _label(text: str) -> str:
    return text.strip().rsplit(":", 1)[-1].strip()


def read_c3d(path: str | Path) -> KeypointRecording:
    """Read the 3-D points of a C3D file (see the module docstring).

    Raises:
        HumanTraceError: unreadable, damaged or cut-off file; missing or unknown units, rate
            or labels; duplicated labels. One line naming file, field and fix.
    """
    import ezc3d

    path = Path(path)
    raw = read_bytes(path, "human", error=HumanTraceError, what="C3D file")
    check_c3d_layout(path, raw)
    try:
        c3d = ezc3d.c3d(str(path), extract_forceplat_data=False)
    except (OSError, ValueError, RuntimeError, IndexError) as error:
        raise _fail(f"ezc3d cannot read it ({excerpt(error, quote=False)})", path) from error
    point = c3d["parameters"].get("POINT", {})
    labels = [_label(x) for x in point.get("LABELS", {}).get("value", [])]
    points = np.asarray(c3d["data"]["points"], dtype=float)  # (4, N, K)
    n = points.shape[1]
    if n == 0:
        raise HumanTraceError(
            "no 3-D points in the file",
            file=path,
            field="POINT:USED",
            fix="export the markers or joint centres as 3-D points",
        )
    labels = labels[:n]
    if len(labels) < n or any(not name for name in labels):
        raise HumanTraceError(
            f"{n} points but {len(labels)} labels (or an empty label)",
            file=path,
            field="POINT:LABELS",
            fix="label every point in the mocap software before exporting",
        )
    units = point.get("UNITS", {}).get("value", [])
    if not units:
        raise HumanTraceError(
            "no length unit",
            file=path,
            field="POINT:UNITS",
            fix="export with POINT:UNITS set (mm or m)",
        )
    scale = length_scale(str(units[0]), file=str(path), field="POINT:UNITS")
    rate = float(c3d["header"]["points"]["frame_rate"])
    if not (np.isfinite(rate) and rate > 0):
        raise HumanTraceError(
            f"frame rate {rate!r} must be > 0 [Hz]", file=path, field="POINT:RATE"
        )
    xyz = points[:3].transpose(2, 1, 0) * scale  # (K, N, 3) [m]
    residuals = np.asarray(c3d["data"]["meta_points"]["residuals"], dtype=float)
    if residuals.shape == (1, n, xyz.shape[0]):
        xyz[residuals[0].T < 0] = np.nan
    k = np.arange(xyz.shape[0])
    return KeypointRecording(
        format="c3d",
        t=k / rate,
        keypoints=tuple(labels),
        positions=xyz,
        rate=rate,
        source=str(path),
    )
