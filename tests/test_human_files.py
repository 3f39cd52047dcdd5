"""Tests of format detection, loading and conversion, and of the bundled traces
(ssmcheck.human.files)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.files import convert_human_trace, detect_format, load_human_trace
from ssmcheck.human.transform import RigidTransform

REPO = Path(__file__).resolve().parents[1]
BUNDLED = REPO / "human_traces"
RAW = REPO / "human_traces" / "raw"
PAIRS = {
    "handover_0.csv": "HumanRobotHandover_0.csv",
    "pickplace_close_0.csv": "PickPlaceCloseHuman_0.csv",
}
SMALL = (
    "t,a.p0.x,a.p0.y,a.p0.z,a.p1.x,a.p1.y,a.p1.z,a.radius\n"
    "0.0,1,0,0,1,0,1,0.1\n"
    "0.1,2,0,0,2,0,1,0.1\n"
)


def _raw(name: str) -> Path:
    path = RAW / name
    if not path.exists():
        pytest.fail(f"real Vicon data missing: {path}")
    return path


@pytest.mark.parametrize(
    ("text", "kind"),
    [
        ("Objects\n100\n", "vicon-objects"),
        ("\ufeffObjects\n", "vicon-objects"),
        ("# comment\nt,a.p0.x\n", "canonical-csv"),
        ("t\n0.0\n", "canonical-csv"),
    ],
)
def test_detect_format(text: str, kind: str) -> None:
    """The format is recognised from the first non-comment line."""
    assert detect_format(text.lstrip("\ufeff"), file="f") == kind


@pytest.mark.parametrize(
    ("text", "part"),
    [
        ("Trajectories\n100\n", "marker 'Trajectories' exports are not supported"),
        ("time,x,y\n", "unrecognised human trace format, first line 'time,x,y'"),
        ("", "unrecognised human trace format"),
    ],
)
def test_detect_format_errors(text: str, part: str) -> None:
    """Anything else is refused, naming what was expected."""
    with pytest.raises(HumanTraceError) as info:
        detect_format(text, file="f.csv")
    assert part in str(info.value) and str(info.value).startswith("f.csv")


def test_canonical_refuses_skeleton_and_applies_transform(tmp_path) -> None:
    """A skeleton makes no sense for canonical CSV; a transform moves its points."""
    path = tmp_path / "s.csv"
    path.write_text(SMALL)
    with pytest.raises(HumanTraceError, match="skeleton applies only to keypoint recordings"):
        load_human_trace(path, skeleton=REPO / "nothing.yaml")
    moved = load_human_trace(path, transform={"translation": [0, 0, 1]})
    assert_allclose(moved.p1[:, 0], [[1, 0, 2], [2, 0, 2]])
    assert_allclose(load_human_trace(path).p1[:, 0], [[1, 0, 1], [2, 0, 1]])


def test_vicon_with_skeleton_file_and_transform(tmp_path) -> None:
    """A skeleton YAML and an identity transform: one segment, raw mm / 1000 positions."""
    sk = tmp_path / "sk.yaml"
    sk.write_text("segments:\n  head: {p0: head, radius: 0.15}\n")
    trace = load_human_trace(
        _raw("HumanRobotHandover_0.csv"), skeleton=sk, transform=RigidTransform.identity()
    )
    assert trace.segments == ("head",) and trace.radius.tolist() == [0.15]
    # first data row, head TX, TY, TZ [mm] (columns 12-14 of the raw file)
    assert_allclose(trace.p0[0, 0], [-0.269552307, -1.649042236, 0.925153198], atol=1e-12)
    assert not trace.gaps()  # the head is never lost


def test_convert_writes_and_never_overwrites(tmp_path) -> None:
    """convert writes a loadable canonical CSV; refuses an existing output without overwrite
    and the input as output; the input is untouched."""
    src = _raw("HumanRobotHandover_0.csv")
    digest = hashlib.sha256(src.read_bytes()).hexdigest()
    out = tmp_path / "out.csv"
    trace = convert_human_trace(src, out)
    back = load_human_trace(out)
    assert np.array_equal(back.p0, trace.p0, equal_nan=True)
    assert back.segments == trace.segments
    out.write_text("precious")
    with pytest.raises(HumanTraceError, match="already exists"):
        convert_human_trace(src, out)
    assert out.read_text() == "precious"
    convert_human_trace(src, out, overwrite=True)
    assert load_human_trace(out).frame_count == 1454
    copy = tmp_path / "copy.csv"
    copy.write_text(SMALL)
    with pytest.raises(HumanTraceError, match="output is the input"):
        convert_human_trace(copy, copy, overwrite=True)
    assert copy.read_text() == SMALL
    assert hashlib.sha256(src.read_bytes()).hexdigest() == digest


def test_convert_bad_input_leaves_no_output(tmp_path) -> None:
    """A malformed input raises and creates no output file."""
    bad = tmp_path / "bad.csv"
    bad.write_text(SMALL.replace("\n0.1,", "\n0.0,", 1))
    with pytest.raises(HumanTraceError, match="line 3: duplicated time stamp"):
        convert_human_trace(bad, tmp_path / "o.csv")
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("bundled", sorted(PAIRS))
def test_bundled_trace_is_exactly_the_conversion(tmp_path, bundled: str) -> None:
    """human_traces/<file> is byte for byte what `convert` makes of the raw recording."""
    out = tmp_path / bundled
    convert_human_trace(_raw(PAIRS[bundled]), out)
    assert out.read_bytes() == (BUNDLED / bundled).read_bytes()


def test_bundled_licence_is_the_data_set_licence() -> None:
    """The MIT licence of the data set is shipped unchanged next to the converted files."""
    ours = (BUNDLED / "LICENSE-human-robot-animations").read_bytes()
    assert ours == _raw("LICENSE").read_bytes() and b"MIT License" in ours
    readme = (BUNDLED / "README.md").read_text()
    assert "JakobThumm/human-robot-animations" in readme and "MIT" in readme
