"""Tests of the OptiTrack Motive CSV importer (ssmcheck.human.motive).

The files are written by hand here after the layout OptiTrack documents ("Data Export: CSV",
https://docs.optitrack.com/motive/data-export/data-export-csv) and that real exports have
(e.g. the Motive 1.23 example shipped with the R package pathviewr,
``inst/extdata/pathviewr_motive_example_data.csv``): a ``Format Version`` line of key/value
pairs, a blank line, the ``Type``, ``Name``, ``ID`` rows, the group row
(``Rotation``/``Position``/``Mean Marker Error``), the axis row starting ``Frame,Time
(Seconds)``, then one row per frame. Expected values are the cells written, converted by hand.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.files import MOTIVE, read_human_file
from ssmcheck.human.motive import parse_motive_csv
from ssmcheck.human.skeleton import SegmentSpec, Skeleton

IDENTITY = {"rotation": {"rpy_deg": [0, 0, 0]}, "translation": [0.0, 0.0, 0.0]}


def motive_text(units: str = "Millimeters", rows: list[str] | None = None) -> str:
    """A Motive 1.23 export: rigid body 'RightHand' (quaternion + position + error), bone
    'Skeleton 001:Head', its marker constraint 'Skeleton 001:Head_1' (ignored) and marker
    'Skeleton 001:RELB'."""
    header = (
        "Format Version,1.23,Take Name,take,Take Notes,,Capture Frame Rate,120.000000,"
        "Export Frame Rate,120.000000,Capture Start Time,2024-01-01 10.00.00.000 AM,"
        "Total Frames in Take,3,Total Exported Frames,3,Rotation Type,Quaternion,"
        f"Length Units,{units},Coordinate Space,Global"
    )
    rb = "Rigid Body"
    types = ["", "Type"] + [rb] * 8 + ["Bone"] * 7 + ["Bone Marker"] * 3 + ["Marker"] * 3
    names = (
        ["", "Name"]
        + ["RightHand"] * 8
        + ["Skeleton 001:Head"] * 7
        + ["Skeleton 001:Head_1"] * 3
        + ["Skeleton 001:RELB"] * 3
    )
    ids = ["", "ID"] + ["1"] * 8 + ["2"] * 7 + ["3"] * 3 + ["4"] * 3
    groups = (
        ["", ""]
        + ["Rotation"] * 4
        + ["Position"] * 3
        + ["Mean Marker Error"]
        + ["Rotation"] * 4
        + ["Position"] * 3
        + ["Position"] * 3
        + ["Position"] * 3
    )
    axes = ["Frame", "Time (Seconds)"] + list("XYZW") + list("XYZ") + [""]
    axes += list("XYZW") + list("XYZ") + list("XYZ") + list("XYZ")
    if rows is None:
        rows = [
            "0,0.000000,0,0,0,1,100.0,1500.0,-200.0,0.0001,0,0,0,1,300,1700,0,9,9,9,400,1200,10",
            "1,0.008333,0,0,0,1,110.0,1500.0,-200.0,0.0001,0,0,0,1,300,1700,0,9,9,9,,,",
            "2,0.016667,0,0,0,1,120.0,1500.0,-200.0,0.0001,0,0,0,1,300,1700,0,9,9,9,420,1200,10",
        ]
    lines = [header, ""] + [",".join(r) for r in (types, names, ids, groups, axes)] + rows
    return "\r\n".join(lines) + "\r\n"


def test_positions_units_names_and_occlusion() -> None:
    """Rigid body, bone and marker become keypoints (mm -> m); the marker constraint does not;
    blank cells (occlusion) are NaN; times from the Time column."""
    rec = parse_motive_csv(motive_text(), file="take.csv")
    assert rec.keypoints == ("RightHand", "Head", "RELB")
    assert rec.rate == 120.0 and rec.format == MOTIVE
    assert_allclose(rec.t, [0.0, 0.008333, 0.016667])
    assert_allclose(rec.positions[2, 0], [0.12, 1.5, -0.2])
    assert_allclose(rec.positions[0, 1], [0.3, 1.7, 0.0])
    assert_allclose(rec.positions[0, 2], [0.4, 1.2, 0.01])
    assert np.isnan(rec.positions[1, 2]).all()


def test_metres_and_trace(tmp_path: Path) -> None:
    """A file in metres is not scaled; a Y-up Motive recording placed z-up by rpy (90, 0, 0):
    (x, y, z) -> (x, -z, y) by hand."""
    rows = [
        "0,0.0,0,0,0,1,0.1,1.5,-0.2,0.0001,0,0,0,1,0.3,1.7,0,9,9,9,0.4,1.2,0.01",
        "1,0.008333,0,0,0,1,0.11,1.5,-0.2,0.0001,0,0,0,1,0.3,1.7,0,9,9,9,,,",
    ]
    path = tmp_path / "take.csv"
    path.write_text(motive_text("Meters", rows), newline="")
    arm = Skeleton((SegmentSpec("forearm", "RELB", "RightHand", 0.05),))
    place = {"rotation": {"rpy_deg": [90, 0, 0]}, "translation": [0, 0, 0]}
    kind, trace, rec = read_human_file(path, skeleton=arm, transform=place)
    assert kind == MOTIVE and rec is not None
    assert_allclose(trace.p0[0, 0], [0.4, -0.01, 1.2])
    assert_allclose(trace.p1[0, 0], [0.1, 0.2, 1.5])
    assert np.isnan(trace.p0[1]).all()


@pytest.mark.parametrize(
    ("text", "field", "problem"),
    [
        (motive_text().replace("Length Units,Millimeters,", ""), "Length Units", "no 'Length"),
        (motive_text("Inches"), "Length Units", "unknown length unit"),
        (motive_text().replace("Global", "Local"), "Coordinate Space", "relative to their"),
        (motive_text().replace(",Name,", ",Nom,"), "header", "expected 'Name'"),
        (
            motive_text(rows=["0,0.0,0,0,0,1,1,2,3,0,0,0,0,1,3,1,0,9,9,9,4,1"]),
            "rows",
            "fields, expected",
        ),
        (
            motive_text(rows=["0,0.0,0,0,0,1,1,2,,0,0,0,0,1,3,1,0,9,9,9,4,1,1"]),
            "RightHand Position",
            "partially blank",
        ),
        (
            motive_text(rows=["0,0.0,0,0,0,1,1,x,3,0,0,0,0,1,3,1,0,9,9,9,4,1,1"]),
            "RightHand Position Y",
            "not a number",
        ),
        (
            motive_text(
                rows=[
                    "0,0.5,0,0,0,1,1,2,3,0,0,0,0,1,3,1,0,9,9,9,4,1,1",
                    "1,0.5,0,0,0,1,1,2,3,0,0,0,0,1,3,1,0,9,9,9,4,1,1",
                ]
            ),
            "Time (Seconds)",
            "does not increase",
        ),
    ],
)
def test_bad_files_name_field(text: str, field: str, problem: str) -> None:
    """Each malformed export is refused in one line naming the file and the field."""
    with pytest.raises(HumanTraceError, match=problem) as info:
        parse_motive_csv(text, file="take.csv")
    assert info.value.field == field and info.value.file == "take.csv"
    assert "\n" not in str(info.value)


def test_cli_exit_2_and_placement_required(tmp_path: Path) -> None:
    """`human inspect` on a Motive export: without a placement, exit 2 naming 'transform';
    with a placement but a broken unit, exit 2 naming 'Length Units'; one line each."""
    import subprocess
    import sys

    take = tmp_path / "take.csv"
    take.write_text(motive_text(), newline="")
    placement = tmp_path / "placement.yaml"
    placement.write_text("unit: m\nrotation: {rpy_deg: [90, 0, 0]}\ntranslation: [1, 0, 0]\n")

    def inspect(*extra: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "ssmcheck", "human", "inspect", str(take), *extra],
            capture_output=True,
            text=True,
            timeout=120,
        )

    proc = inspect()
    assert proc.returncode == 2 and "transform: a motive-csv recording" in proc.stderr
    take.write_text(motive_text("Furlongs"), newline="")
    proc = inspect("--transform", str(placement))
    assert proc.returncode == 2 and "Length Units: unknown length unit" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "take.csv" in proc.stderr
