"""Tests of xacro robot descriptions (ssmcheck.robot.xacro, through load_robot).

The reference is a URDF written out by hand with the same joints; its forward kinematics,
computed by pinocchio from that independent file, must equal the xacro model's.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import numpy as np
import pytest
from cli_run import assert_one_line_exit_2, ssmcheck
from numpy.testing import assert_allclose

from ssmcheck.errors import RobotModelError
from ssmcheck.robot.model import load_robot
from ssmcheck.robot.xacro import expand_xacro

MAIN = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="arm">
  <xacro:arg name="length" default="0.4"/>
  <xacro:property name="L" value="$(arg length)"/>
  <xacro:include filename="parts/seg.xacro"/>
  <link name="base"/>
  <xacro:seg name="l1" parent="base" z="0.1" axis="0 0 1"/>
  <xacro:seg name="l2" parent="l1" z="${L}" axis="0 1 0"/>
</robot>
"""
PART = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="seg" params="name parent z axis">
    <link name="${name}"><collision><origin xyz="0 0 0.15"/>
      <geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
    <joint name="j_${name}" type="revolute"><parent link="${parent}"/><child link="${name}"/>
      <origin xyz="0 0 ${z}"/><axis xyz="${axis}"/>
      <limit lower="-2" upper="2" velocity="1.5" effort="10"/></joint>
  </xacro:macro>
</robot>
"""


def _joint(name: str, parent: str, z: float, axis: str) -> str:
    return (
        f'<link name="{name}"><collision><origin xyz="0 0 0.15"/><geometry>'
        '<cylinder radius="0.05" length="0.3"/></geometry></collision></link>'
        f'<joint name="j_{name}" type="revolute"><parent link="{parent}"/>'
        f'<child link="{name}"/><origin xyz="0 0 {z}"/><axis xyz="{axis}"/>'
        '<limit lower="-2" upper="2" velocity="1.5" effort="10"/></joint>'
    )


HAND_WRITTEN = (
    '<?xml version="1.0"?><robot name="arm"><link name="base"/>'
    + _joint("l1", "base", 0.1, "0 0 1")
    + _joint("l2", "l1", 0.4, "0 1 0")
    + "</robot>"
)


@pytest.fixture
def arm(tmp_path: Path) -> Path:
    """arm.urdf.xacro with a relative include in a sub-folder."""
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "seg.xacro").write_text(PART)
    path = tmp_path / "arm.urdf.xacro"
    path.write_text(MAIN)
    return path


def test_xacro_model_equals_the_hand_written_urdf(arm: Path, tmp_path: Path, monkeypatch) -> None:
    """Same joints, limits, capsules and forward kinematics as the URDF written by hand; the
    include resolves relative to the file, whatever the working directory."""
    monkeypatch.chdir("/")
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(HAND_WRITTEN)
    cache = tmp_path / "cache"
    ours = load_robot(arm, task_frame="l2", capsule_cache=cache)
    ref = load_robot(urdf, task_frame="l2", capsule_cache=cache)
    assert ours.joint_names == ref.joint_names == ("j_l1", "j_l2")
    assert_allclose(ours.q_max, ref.q_max) and ours.urdf_path == arm.resolve()
    rng = np.random.default_rng(7)
    for q in rng.uniform(-2, 2, size=(5, 2)):
        assert_allclose(ours.task_pose(q).homogeneous, ref.task_pose(q).homogeneous, atol=1e-12)
    for a, b in zip(ours.capsules, ref.capsules, strict=True):
        assert_allclose([*a.p0, *a.p1, a.radius], [*b.p0, *b.p1, b.radius], atol=1e-9)


def test_arguments_and_their_defaults(arm: Path) -> None:
    """<xacro:arg> takes its default (0.4 m) unless given (0.5 m)."""
    assert '<origin xyz="0 0 0.4"/>' in expand_xacro(arm)
    assert '<origin xyz="0 0 0.5"/>' in expand_xacro(arm, {"length": "0.5"})


def test_changing_an_included_file_changes_the_capsule_cache_key(arm: Path, tmp_path) -> None:
    """The fitted-capsule cache keys on the expansion: a thicker cylinder in the included
    file gives new capsules (radius 0.05 -> 0.08 m), not stale cached ones."""
    cache = tmp_path / "cache"
    before = load_robot(arm, task_frame="l2", capsule_cache=cache)
    part = arm.parent / "parts" / "seg.xacro"
    part.write_text(PART.replace('radius="0.05"', 'radius="0.08"'))
    after = load_robot(arm, task_frame="l2", capsule_cache=cache)
    assert before.capsules[0].radius == pytest.approx(0.05, abs=1e-3)
    assert after.capsules[0].radius == pytest.approx(0.08, abs=1e-3)


def test_real_public_xacro_from_example_robot_data(tmp_path: Path) -> None:
    """The hector quadrotor macro shipped in example-robot-data expands to its base link with
    the package:// collision mesh it declares."""
    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"
    real = share / "example-robot-data/robots/hector_description/robots/quadrotor_base.urdf.xacro"
    top = tmp_path / "quad.xacro"
    top.write_text(
        '<?xml version="1.0"?><robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="q">'
        f'<xacro:include filename="{real}"/><xacro:quadrotor_base_macro/></robot>'
    )
    text = expand_xacro(top)
    assert '<link name="base_link">' in text
    assert "package://example-robot-data/robots/hector_description/meshes/quadrotor/" in text


def test_bad_xacro_exits_2_in_one_line(tmp_path: Path) -> None:
    """An undefined macro: exit 2 from `robot inspect`, the file named, no traceback."""
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text(MAIN.replace('<xacro:include filename="parts/seg.xacro"/>', ""))
    with pytest.raises(RobotModelError, match="xacro cannot expand it"):
        expand_xacro(bad)
    proc = ssmcheck("robot", "inspect", str(bad))
    assert_one_line_exit_2(proc, "bad.urdf.xacro")
