"""Tests of the C3D importer (ssmcheck.human.c3d) on files written here with ezc3d itself.

Expected positions are the values written, converted by hand (mm -> m); the frame times are
k / rate. Bad files must give one line naming the file and the field, exit 2, no traceback.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from cli_run import assert_one_line_exit_2, identity_placement, ssmcheck
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.c3d import read_c3d
from ssmcheck.human.files import load_human_trace, read_human_file
from ssmcheck.human.skeleton import SegmentSpec, Skeleton

ARM = Skeleton(
    (
        SegmentSpec("forearm", "RELB", "RWRA", 0.05),
        SegmentSpec("hand", "RWRA", "RWRA", 0.06),
    )
)
IDENTITY = {"rotation": {"rpy_deg": [0, 0, 0]}, "translation": [0.0, 0.0, 0.0]}


def write_c3d(path: Path, labels, xyz_mm: np.ndarray, rate: float = 100.0, unit="mm") -> Path:
    """A C3D file with ``labels`` and (3, N, K) positions [unit], written by ezc3d."""
    import ezc3d

    c3d = ezc3d.c3d()
    c3d["parameters"]["POINT"]["RATE"]["value"] = [rate]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = tuple(labels)
    c3d["parameters"]["POINT"]["UNITS"]["value"] = [unit]
    points = np.ones((4, *xyz_mm.shape[1:]))
    points[:3] = xyz_mm
    c3d["data"]["points"] = points
    c3d.write(str(path))
    return path


@pytest.fixture
def arm_file(tmp_path: Path) -> Path:
    """Two markers over 5 frames at 100 Hz; RWRA lost (NaN) in frame 2."""
    k = np.arange(5.0)
    xyz = np.zeros((3, 2, 5))
    xyz[0, 0] = 1000.0 + 10.0 * k  # RELB x [mm]
    xyz[2, 0] = 1200.0
    xyz[0, 1] = 1300.0 + 10.0 * k  # RWRA x [mm]
    xyz[1, 1] = -50.0
    xyz[2, 1] = 1100.0
    xyz[:, 1, 2] = np.nan
    return write_c3d(tmp_path / "arm.c3d", ["Subject:RELB", "Subject:RWRA"], xyz)


def test_positions_units_times_and_lost_points(arm_file: Path) -> None:
    """mm -> m, t = k / 100 Hz, labels without the subject prefix, NaN where lost."""
    rec = read_c3d(arm_file)
    assert rec.keypoints == ("RELB", "RWRA") and rec.rate == 100.0
    assert_allclose(rec.t, [0.0, 0.01, 0.02, 0.03, 0.04])
    assert_allclose(rec.positions[3, 0], [1.03, 0.0, 1.2])
    assert_allclose(rec.positions[4, 1], [1.34, -0.05, 1.1])
    assert np.isnan(rec.positions[2, 1]).all() and not np.isnan(rec.positions[2, 0]).any()
    assert rec.untracked_rows.tolist() == [False, False, True, False, False]


def test_trace_through_skeleton_and_placement(arm_file: Path) -> None:
    """Capsules from the markers, moved by the placement (+1 m in y, by hand)."""
    move = {"rotation": {"rpy_deg": [0, 0, 0]}, "translation": [0.0, 1.0, 0.0]}
    trace = load_human_trace(arm_file, skeleton=ARM, transform=move)
    assert trace.segments == ("forearm", "hand")
    assert_allclose(trace.p0[0, 0], [1.0, 1.0, 1.2])
    assert_allclose(trace.p1[0, 0], [1.3, 0.95, 1.1])
    assert np.isnan(trace.p0[2]).all()  # both segments use the lost RWRA


def test_metre_files_are_not_scaled(tmp_path: Path) -> None:
    """A file in metres is read as is."""
    xyz = np.full((3, 1, 2), 0.5)
    rec = read_c3d(write_c3d(tmp_path / "m.c3d", ["head"], xyz, unit="m"))
    assert_allclose(rec.positions, 0.5)


def test_placement_is_required(arm_file: Path) -> None:
    """A C3D recording has no default placement in the cell: the error says how to give it."""
    with pytest.raises(HumanTraceError, match="no default placement") as info:
        read_human_file(arm_file, skeleton=ARM)
    assert info.value.field == "transform" and "--transform" in str(info.value)


def test_unknown_unit_and_missing_keypoint(tmp_path: Path, arm_file: Path) -> None:
    """An unknown POINT:UNITS and a skeleton keypoint not in the file are named."""
    bad = write_c3d(tmp_path / "in.c3d", ["a"], np.zeros((3, 1, 2)), unit="in")
    with pytest.raises(HumanTraceError, match="unknown length unit 'in'") as info:
        read_c3d(bad)
    assert info.value.field == "POINT:UNITS"
    with pytest.raises(HumanTraceError, match=r"keypoint\(s\) \['LELB'\]") as info:
        load_human_trace(
            arm_file,
            skeleton=Skeleton((SegmentSpec("x", "LELB", "LELB", 0.1),)),
            transform=IDENTITY,
        )
    assert "arm.c3d" in str(info.value) and "RELB" in str(info.value)


@pytest.mark.parametrize("keep", [100, 700, 1600])
def test_cut_off_files_exit_2_and_do_not_hang(tmp_path: Path, arm_file: Path, keep: int) -> None:
    """A C3D file cut anywhere is refused in one line, exit 2 (ezc3d alone hangs on some)."""
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(arm_file.read_bytes()[:keep])
    proc = ssmcheck("human", "inspect", str(cut), "--transform", str(identity_placement(tmp_path)))
    assert_one_line_exit_2(proc, "cut.c3d")
