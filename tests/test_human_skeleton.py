"""Tests of the skeleton description (ssmcheck.human.skeleton)."""

from __future__ import annotations

import numpy as np
import pytest

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.skeleton import (
    DEFAULT_SKELETON,
    SegmentSpec,
    Skeleton,
    load_skeleton,
    skeleton_from_mapping,
)


def test_default_skeleton_segments_and_radii() -> None:
    """Default: torso 0.20, head 0.12, upper arms 0.06, forearms 0.05, hands 0.06 m."""
    got = {s.name: (s.p0, s.p1, s.radius) for s in DEFAULT_SKELETON.segments}
    assert got == {
        "torso": ("collar", "hip", 0.20),
        "head": ("collar", "head", 0.12),
        "left_upper_arm": ("left_shoulder", "left_elbow", 0.06),
        "left_forearm": ("left_elbow", "left_hand", 0.05),
        "left_hand": ("left_hand", "left_hand", 0.06),
        "right_upper_arm": ("right_shoulder", "right_elbow", 0.06),
        "right_forearm": ("right_elbow", "right_hand", 0.05),
        "right_hand": ("right_hand", "right_hand", 0.06),
    }
    assert set(DEFAULT_SKELETON.keypoints) == {
        "collar", "hip", "head", "left_shoulder", "left_elbow", "left_hand",
        "right_shoulder", "right_elbow", "right_hand",
    }  # fmt: skip


def test_capsules_untracked_when_any_keypoint_lost() -> None:
    """A segment is NaN in a frame where either keypoint is NaN; a sphere has p0 == p1."""
    sk = Skeleton((SegmentSpec("arm", "a", "b", 0.1), SegmentSpec("ball", "a", "a", 0.2)))
    a = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [np.nan] * 3])
    b = np.array([[1.0, 0.0, 0.0], [np.nan] * 3, [2.0, 2.0, 2.0]])
    p0, p1 = sk.capsules({"a": a, "b": b})
    assert p0.shape == (3, 2, 3)
    np.testing.assert_array_equal(p1[0, 0], [1.0, 0.0, 0.0])
    assert np.isnan(p0[1, 0]).all() and np.isnan(p1[1, 0]).all()  # b lost
    np.testing.assert_array_equal(p0[1, 1], p1[1, 1])  # ball still tracked
    assert np.isnan(p0[2]).all()  # a lost: both segments


def test_missing_keypoint_lists_available() -> None:
    """A skeleton keypoint absent from the recording is named, with the valid names."""
    with pytest.raises(HumanTraceError) as info:
        DEFAULT_SKELETON.capsules({"collar": np.zeros((1, 3))})
    assert "not in the recording" in str(info.value) and "collar" in str(info.value)


def test_yaml_segments_replace_and_radius_override(tmp_path) -> None:
    """'segments' replaces the default; 'radius' changes radii; p1 defaults to p0."""
    f = tmp_path / "sk.yaml"
    f.write_text(
        "segments:\n"
        "  body: {p0: collar, p1: hip, radius: 0.3}\n"
        "  hand: {p0: right_hand, radius: 0.1}\n"
        "radius: {body: 0.35}\n"
    )
    sk = load_skeleton(f)
    assert sk.names == ("body", "hand")
    assert sk.segments[0].radius == 0.35
    assert sk.segments[1].p1 == "right_hand"


def test_radius_override_of_default() -> None:
    """Only the named radius changes."""
    sk = skeleton_from_mapping({"radius": {"torso": 0.25}})
    np.testing.assert_array_equal(sk.radii, [0.25, 0.12, 0.06, 0.05, 0.06, 0.06, 0.05, 0.06])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"radius": {"tail": 0.1}}, "radius given for unknown segment(s) ['tail']"),
        ({"radius": {"torso": -0.1}}, "must be finite and >= 0"),
        ({"segments": {"x": {"p0": "a", "radius": 0.1, "colour": "red"}}}, "Extra inputs"),
        ({"segments": {"x": {"radius": 0.1}}}, "Field required"),
        ({"segments": {"bad-name": {"p0": "a", "radius": 0.1}}}, "invalid segment name"),
        ({"bones": {}}, "Extra inputs"),
    ],
)
def test_yaml_errors(data: dict, message: str) -> None:
    """Invalid skeleton mappings raise a one-line HumanTraceError naming the file."""
    with pytest.raises(HumanTraceError) as info:
        skeleton_from_mapping(data, file="sk.yaml")
    text = str(info.value)
    assert message in text and text.startswith("sk.yaml") and "\n" not in text


def test_duplicate_segment_names_refused() -> None:
    """Two segments with one name are refused."""
    with pytest.raises(HumanTraceError, match="duplicated segment name"):
        Skeleton((SegmentSpec("a", "x", "y", 0.1), SegmentSpec("a", "x", "y", 0.1)))
