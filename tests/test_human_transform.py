"""Tests of the mocap -> cell rigid transform (ssmcheck.human.transform)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.transform import (
    DEFAULT_TRANSFORM,
    RigidTransform,
    load_transform,
    transform_from_mapping,
)


def test_rpy_matches_scipy_fixed_axes() -> None:
    """R = Rz(yaw) Ry(pitch) Rx(roll) equals scipy's extrinsic 'xyz' Euler rotation."""
    rng = np.random.default_rng(0)
    for rpy in rng.uniform(-np.pi, np.pi, size=(50, 3)):
        mine = RigidTransform.from_rpy(rpy).rotation
        ref = Rotation.from_euler("xyz", rpy).as_matrix()
        assert_allclose(mine, ref, atol=1e-14, err_msg=f"rpy {rpy}")


def test_rpy_degrees_matches_radians() -> None:
    """Angles in degrees give the same rotation as the same angles in radians."""
    deg = np.array([10.0, -35.0, 123.0])
    assert_allclose(
        RigidTransform.from_rpy(deg, degrees=True).rotation,
        RigidTransform.from_rpy(np.radians(deg)).rotation,
        atol=1e-15,
    )


def test_quaternion_matches_scipy() -> None:
    """A unit quaternion (w, x, y, z) gives the rotation scipy builds from (x, y, z, w)."""
    rng = np.random.default_rng(1)
    for q in rng.normal(size=(50, 4)):
        q /= np.linalg.norm(q)
        mine = RigidTransform.from_quaternion(q).rotation
        ref = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
        assert_allclose(mine, ref, atol=1e-14)


def test_quarter_turn_in_degrees_is_exact() -> None:
    """A yaw of 90 deg gives exactly [[0,-1,0],[1,0,0],[0,0,1]] (no 6e-17 residue)."""
    rot = RigidTransform.from_rpy((0, 0, 90), degrees=True).rotation
    assert np.array_equal(rot, [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def test_default_transform_places_person_facing_minus_x() -> None:
    """Default: (x, y, z) -> (0.65 - y, x, z) by hand; mocap +y (facing) becomes cell -x."""
    p = np.array([0.1, 0.2, 0.3])
    assert_allclose(DEFAULT_TRANSFORM.apply(p), [0.65 - 0.2, 0.1, 0.3], atol=1e-15)
    facing = DEFAULT_TRANSFORM.rotation @ np.array([0.0, 1.0, 0.0])
    assert_allclose(facing, [-1.0, 0.0, 0.0])


def test_apply_keeps_nan_rows_and_shape() -> None:
    """Untracked (NaN) points stay NaN; any leading shape is kept."""
    pts = np.array([[[np.nan] * 3, [1.0, 2.0, 3.0]]])
    out = RigidTransform.from_rpy((0.1, 0.2, 0.3), (1, 2, 3)).apply(pts)
    assert out.shape == (1, 2, 3)
    assert np.isnan(out[0, 0]).all() and np.isfinite(out[0, 1]).all()


def test_arrays_are_read_only() -> None:
    """Rotation and translation cannot be modified in place."""
    with pytest.raises(ValueError):
        DEFAULT_TRANSFORM.translation[0] = 1.0


def test_reflection_is_refused() -> None:
    """A matrix with determinant -1 is not a rotation."""
    with pytest.raises(HumanTraceError, match="not a proper rotation"):
        RigidTransform(np.diag([1.0, 1.0, -1.0]), np.zeros(3))


@pytest.mark.parametrize(
    ("rotation", "expected"),
    [
        ({"rpy_deg": [0, 0, 90]}, [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
        ({"rpy": [np.pi, 0, 0]}, [[1, 0, 0], [0, -1, 0], [0, 0, -1]]),
        ({"quaternion_wxyz": [0.0, 1.0, 0.0, 0.0]}, [[1, 0, 0], [0, -1, 0], [0, 0, -1]]),
        ({"matrix": [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]}, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]),
    ],
)
def test_mapping_rotation_kinds(rotation: dict, expected: list) -> None:
    """Each rotation kind of the YAML format gives the hand-derived matrix."""
    tf = transform_from_mapping({"rotation": rotation, "translation": [1, 2, 3]})
    assert_allclose(tf.rotation, expected, atol=1e-15)
    assert_allclose(tf.translation, [1, 2, 3])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"rotation": {"rpy_deg": [0, 0, 90]}, "scale": 2}, "unknown key(s) ['scale']"),
        ({"rotation": {"quaternion_wxyz": [1, 1, 0, 0]}}, "quaternion is not normalised"),
        ({"rotation": {"rpy_deg": [0, 90]}}, "expected a list of 3 finite numbers"),
        ({"rotation": {"rpy_deg": [0, 0, 90], "rpy": [0, 0, 0]}}, "exactly one of"),
        ({"rotation": {"euler": [0, 0, 0]}}, "unknown rotation kind 'euler'"),
        ({"translation": [0, "a", 0]}, "expected a list of 3 finite numbers"),
        ([1, 2, 3], "transform must be a mapping"),
    ],
)
def test_mapping_errors(data: object, message: str) -> None:
    """Invalid transform mappings raise a HumanTraceError with a precise message."""
    with pytest.raises(HumanTraceError) as info:
        transform_from_mapping(data, file="cell.yaml")
    assert message in str(info.value)
    assert str(info.value).startswith("cell.yaml")


def test_load_transform_file(tmp_path) -> None:
    """A YAML file loads; bad YAML and a missing file give one-line errors naming the file."""
    good = tmp_path / "t.yaml"
    good.write_text("rotation: {rpy_deg: [0, 0, 90]}\ntranslation: [0.65, 0, 0]\n")
    tf = load_transform(good)
    assert_allclose(tf.apply([0.0, 0.0, 0.0]), [0.65, 0.0, 0.0])
    bad = tmp_path / "bad.yaml"
    bad.write_text("rotation: {rpy_deg: [0, 0\n")
    with pytest.raises(HumanTraceError, match="invalid YAML") as info:
        load_transform(bad)
    assert "\n" not in str(info.value) and str(bad) in str(info.value)
    with pytest.raises(HumanTraceError, match="cannot read transform file"):
        load_transform(tmp_path / "missing.yaml")


def test_placement_units_are_explicit() -> None:
    """`unit: mm` scales the translation (650 mm = 0.65 m); an unknown unit is refused with
    the field named; no unit means metres."""
    mm = transform_from_mapping({"unit": "mm", "translation": [650, 0, -20]})
    np.testing.assert_allclose(mm.translation, [0.65, 0.0, -0.02])
    np.testing.assert_allclose(
        transform_from_mapping({"translation": [0.65, 0, 0]}).translation, [0.65, 0, 0]
    )
    with pytest.raises(HumanTraceError, match="unknown length unit 'inch'") as info:
        transform_from_mapping({"unit": "inch", "translation": [1, 0, 0]})
    assert info.value.field == "unit"


def test_translation_in_mm_given_as_metres_is_refused(tmp_path) -> None:
    """650 'm' (really mm) is a unit mix-up: refused, naming the file, the field and the fix."""
    path = tmp_path / "placement.yaml"
    path.write_text("rotation: {rpy_deg: [0, 0, 90]}\ntranslation: [650, 0, 0]\n")
    with pytest.raises(HumanTraceError, match="650 m from the cell origin") as info:
        load_transform(path)
    assert info.value.field == "translation" and "unit: mm" in str(info.value)
    assert "placement.yaml" in str(info.value)
