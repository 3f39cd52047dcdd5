"""Tests of ssmcheck.robot.capsules: fitted, cached and explicit link capsules."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import trimesh
from scipy.optimize import minimize_scalar

from ssmcheck.errors import RobotModelError
from ssmcheck.robot import capsules as capsules_module
from ssmcheck.robot.capsules import (
    Capsule,
    box_capsule,
    capsule_endpoints_world,
    capsule_in_link_frame,
    default_cache_dir,
    enclosing_capsule,
)
from ssmcheck.robot.model import load_robot


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One capsule cache folder shared by the tests of this module."""
    return tmp_path_factory.mktemp("capsule-cache")


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] of each point to the segment [a, b] (written here, independent of the code)."""
    ab = b - a
    length2 = float(ab @ ab)
    t = np.zeros(len(points)) if length2 == 0 else np.clip((points - a) @ ab / length2, 0, 1)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def static_links(urdf: Path) -> set[str]:
    """Links joined to the URDF root by fixed joints only (they never move)."""
    root = ET.parse(urdf).getroot()
    children = {j.find("child").get("link") for j in root.findall("joint")}
    base = next(
        link.get("name") for link in root.findall("link") if link.get("name") not in children
    )
    static = {base}
    changed = True
    while changed:
        changed = False
        for joint in root.findall("joint"):
            parent, child = joint.find("parent").get("link"), joint.find("child").get("link")
            if joint.get("type") == "fixed" and parent in static and child not in static:
                static.add(child)
                changed = True
    return static


def collision_links(urdf: Path) -> set[str]:
    """Links that have at least one <collision> element in the URDF."""
    root = ET.parse(urdf).getroot()
    return {link.get("name") for link in root.findall("link") if link.find("collision") is not None}


def write_urdf(path: Path, collision: str, joint_origin: str = 'xyz="0 0 0.2" rpy="0 0 0"') -> Path:
    """A one-joint robot whose moving link ``l1`` carries the given <collision> elements."""
    path.write_text(
        f"""<robot name="one">
  <link name="base"/>
  <link name="l1">{collision}</link>
  <link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin {joint_origin}/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1" effort="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l1"/><child link="tip"/>
    <origin xyz="0 0 0.5"/></joint>
</robot>"""
    )
    return path


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF rpy convention written out by hand: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


# --------------------------------------------------------------------------------------------
# Fitted capsules of real robots
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["panda", "ur10"])
def test_every_mesh_vertex_is_inside_its_link_capsule(name: str, cache: Path) -> None:
    """Each STL vertex (read by trimesh, scaled, placed) is within radius of its capsule segment.

    The vertices come from the mesh files themselves, not from the geometry the fitter used,
    and the fit is tight: the farthest vertex touches the capsule surface.
    """
    robot = load_robot(name, capsule_cache=cache)
    by_link = {c.link: c for c in robot.capsules}
    checked = 0
    for obj in robot.collision_model.geometryObjects:
        link = robot.model.frames[obj.parentFrame].name
        if not obj.meshPath.endswith(".stl") or link not in by_link:
            continue
        mesh = trimesh.load(obj.meshPath, force="mesh")
        vertices = np.asarray(mesh.vertices) * np.asarray(obj.meshScale)
        in_joint = vertices @ obj.placement.rotation.T + obj.placement.translation
        capsule = by_link[link]
        assert capsule.joint_id == obj.parentJoint
        excess = segment_distance(in_joint, capsule.p0, capsule.p1) - capsule.radius
        assert excess.max() <= 1e-9, f"{name}/{link}: vertex outside by {excess.max()} m"
        assert excess.max() >= -1e-9, f"{name}/{link}: capsule not tight ({excess.max()} m)"
        checked += 1
    assert checked == {"panda": 8, "ur10": 6}[name]


@pytest.mark.parametrize("name", ["panda", "ur10", "kinova"])
def test_every_collision_object_is_inside_its_link_capsule(name: str, cache: Path) -> None:
    """Every vertex / box corner of the loaded collision geometry lies inside its capsule."""
    import coal

    robot = load_robot(name, capsule_cache=cache)
    by_link = {c.link: c for c in robot.capsules}
    for obj in robot.collision_model.geometryObjects:
        link = robot.model.frames[obj.parentFrame].name
        if link not in by_link:
            continue
        if isinstance(obj.geometry, coal.Box):
            h = np.asarray(obj.geometry.halfSide)
            points = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
        else:
            points = np.asarray(obj.geometry.vertices())
        in_joint = points @ obj.placement.rotation.T + obj.placement.translation
        capsule = by_link[link]
        excess = segment_distance(in_joint, capsule.p0, capsule.p1) - capsule.radius
        assert excess.max() <= 1e-9, f"{name}/{obj.name}: outside by {excess.max()} m"


@pytest.mark.parametrize(
    ("name", "expected_count"), [("panda", 10), ("ur5", 7), ("ur10", 7), ("kinova", 10)]
)
def test_one_capsule_per_moving_link_and_none_on_the_base(
    name: str, expected_count: int, cache: Path
) -> None:
    """Fitted capsules cover exactly the URDF links with collision geometry that move."""
    robot = load_robot(name, capsule_cache=cache)
    expected = collision_links(robot.urdf_path) - static_links(robot.urdf_path)
    links = [c.link for c in robot.capsules]
    assert sorted(links) == sorted(expected)
    assert len(links) == expected_count
    assert all(c.joint_id > 0 for c in robot.capsules)


def test_panda_hand_and_fingers_ride_on_joint_7(cache: Path) -> None:
    """Links locked onto joint 7 (hand, fingers) are moving links with capsules on joint 7."""
    robot = load_robot("panda", capsule_cache=cache)
    joint7 = robot.model.getJointId("panda_joint7")
    by_link = {c.link: c for c in robot.capsules}
    for link in ("panda_hand", "panda_leftfinger", "panda_rightfinger"):
        assert by_link[link].joint_id == joint7
    assert "panda_link0" not in by_link


def test_capsule_endpoints_are_read_only(cache: Path) -> None:
    """Capsule endpoint arrays cannot be modified in place."""
    capsule = load_robot("panda", capsule_cache=cache).capsules[0]
    with pytest.raises(ValueError, match="read-only"):
        capsule.p0[0] = 1.0


# --------------------------------------------------------------------------------------------
# Primitives, by hand
# --------------------------------------------------------------------------------------------


def test_cylinder_gives_its_axis_radius_and_length(tmp_path: Path) -> None:
    """A cylinder of radius r, length L gives radius r and the axis segment of length L.

    Hand calculation: the cylinder axis is the z axis of its origin frame, so the endpoints
    are ``origin ± R(rpy) (0, 0, L/2)`` in the link frame (= joint frame here).
    """
    r, L = 0.04, 0.3
    xyz, rpy = np.array([0.01, -0.02, 0.05]), (0.3, -0.2, 0.5)
    urdf = write_urdf(
        tmp_path / "cyl.urdf",
        f'<collision><origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>'
        f'<geometry><cylinder radius="{r}" length="{L}"/></geometry></collision>',
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=tmp_path).capsules
    half = rpy_matrix(*rpy) @ np.array([0, 0, L / 2])
    assert capsule.radius == pytest.approx(r, abs=1e-12)
    assert capsule.length == pytest.approx(L, abs=1e-12)
    ends = sorted([capsule.p0, capsule.p1], key=lambda p: float(p @ half))
    np.testing.assert_allclose(ends[0], xyz - half, atol=1e-12)
    np.testing.assert_allclose(ends[1], xyz + half, atol=1e-12)


def test_sphere_gives_a_degenerate_capsule(tmp_path: Path) -> None:
    """A sphere gives p0 = p1 = its centre and its radius."""
    urdf = write_urdf(
        tmp_path / "sphere.urdf",
        '<collision><origin xyz="0.1 0.2 -0.3"/><geometry><sphere radius="0.07"/></geometry>'
        "</collision>",
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=tmp_path).capsules
    np.testing.assert_allclose(capsule.p0, [0.1, 0.2, -0.3], atol=1e-12)
    np.testing.assert_allclose(capsule.p1, [0.1, 0.2, -0.3], atol=1e-12)
    assert capsule.radius == pytest.approx(0.07, abs=1e-12)


def test_box_capsule_matches_the_hand_derived_optimum() -> None:
    """The box capsule is the minimum-volume one along the longest axis.

    Derivation: half-extents A >= B, C; rho^2 = B^2 + C^2; corners bind:
    (A - h)^2 + rho^2 = r^2. With s = A - h = sqrt(r^2 - rho^2),
    V(r) = 2 pi r^2 (A - s) + 4/3 pi r^3 and dV/dr = 2 pi r (2 (A - s) - r^2 / s + 2 r) = 0
    gives A = (3 s^2 + rho^2 - 2 s r) / (2 s). Choosing rho = 0.03 and s = 0.01 (so
    r = 0.01 sqrt(10)) gives A = 0.01 (6 - sqrt(10)) and h = A - s = 0.01 (5 - sqrt(10)).
    """
    A = 0.01 * (6 - math.sqrt(10))
    B = C = 0.03 / math.sqrt(2)
    p0, p1, radius = box_capsule([B, A, C])  # longest axis is y
    assert radius == pytest.approx(0.01 * math.sqrt(10), rel=1e-12)
    h = 0.01 * (5 - math.sqrt(10))
    np.testing.assert_allclose(sorted([p0[1], p1[1]]), [-h, h], rtol=1e-10)
    np.testing.assert_allclose([p0[0], p0[2], p1[0], p1[2]], 0.0, atol=1e-15)


@pytest.mark.parametrize("half", [(0.1, 0.025, 0.025), (0.02, 0.05, 0.01), (0.03, 0.03, 0.03)])
def test_box_capsule_has_the_least_volume_of_all_enclosing_capsules_on_that_axis(
    half: tuple[float, float, float],
) -> None:
    """A brute-force minimisation of the volume over r gives the same capsule.

    For each radius r >= rho the shortest enclosing half-segment is A - sqrt(r^2 - rho^2).
    """
    h = np.asarray(half)
    axis = int(np.argmax(h))
    A, rho = h[axis], float(np.hypot(*np.delete(h, axis)))

    def volume(r: float) -> float:
        half_segment = A - math.sqrt(max(r * r - rho * rho, 0.0))
        return 2 * math.pi * r * r * half_segment + 4 / 3 * math.pi * r**3

    best = minimize_scalar(
        volume, bounds=(rho, math.hypot(A, rho)), method="bounded", options={"xatol": 1e-12}
    )
    p0, p1, radius = box_capsule(half)
    assert radius == pytest.approx(best.x, rel=1e-6)
    assert volume(radius) <= best.fun * (1 + 1e-12)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    excess = segment_distance(corners, p0, p1) - radius
    np.testing.assert_allclose(excess, 0.0, atol=1e-12)  # every corner on the surface


def test_box_in_urdf_is_placed_by_its_origin(tmp_path: Path) -> None:
    """A box link's capsule is the box-frame optimum moved by the collision origin."""
    size = (0.05, 0.2, 0.08)
    xyz, rpy = np.array([0.0, 0.1, 0.02]), (0.0, 0.0, math.pi / 2)
    urdf = write_urdf(
        tmp_path / "box.urdf",
        f'<collision><origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>'
        f'<geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry></collision>',
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=tmp_path).capsules
    # yaw 90 deg turns the box's y (longest) axis onto the link's -x axis
    np.testing.assert_allclose(capsule.p0[1:], xyz[1:], atol=1e-12)
    np.testing.assert_allclose(capsule.p1[1:], xyz[1:], atol=1e-12)
    np.testing.assert_allclose((capsule.p0[0] + capsule.p1[0]) / 2, xyz[0], atol=1e-12)
    R = rpy_matrix(*rpy)
    corners = (
        np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
        * np.array(size)
        / 2
    ) @ R.T + xyz
    excess = segment_distance(corners, capsule.p0, capsule.p1) - capsule.radius
    np.testing.assert_allclose(excess, 0.0, atol=1e-12)


def test_several_objects_on_one_link_are_all_enclosed(tmp_path: Path) -> None:
    """Two boxes, a sphere and a cylinder on one link: one capsule enclosing all of them.

    Checked on random points inside each solid (not only the vertices the fitter saw).
    """
    urdf = write_urdf(
        tmp_path / "union.urdf",
        '<collision><origin xyz="0 0 0.1"/><geometry><box size="0.04 0.04 0.2"/></geometry>'
        "</collision>"
        '<collision><origin xyz="0 0.03 0.25" rpy="0.4 0 0"/><geometry><box size="0.02 0.05 0.03"/>'
        "</geometry></collision>"
        '<collision><origin xyz="0 0 -0.02"/><geometry><sphere radius="0.045"/></geometry>'
        "</collision>"
        '<collision><origin xyz="0.02 0 0.15" rpy="0 1.2 0"/><geometry>'
        '<cylinder radius="0.015" length="0.08"/></geometry></collision>',
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=tmp_path).capsules
    rng = np.random.default_rng(7)
    solids = []
    u = rng.uniform(-1, 1, size=(4000, 3))
    solids.append(u * [0.02, 0.02, 0.1] + [0, 0, 0.1])
    solids.append(u * [0.01, 0.025, 0.015] @ rpy_matrix(0.4, 0, 0).T + [0, 0.03, 0.25])
    ball = u / np.maximum(1, np.linalg.norm(u, axis=1))[:, None]
    solids.append(ball * 0.045 + [0, 0, -0.02])
    disc = u[:, :2] / np.maximum(1, np.linalg.norm(u[:, :2], axis=1))[:, None] * 0.015
    cylinder = np.column_stack([disc, u[:, 2] * 0.04])
    solids.append(cylinder @ rpy_matrix(0, 1.2, 0).T + [0.02, 0, 0.15])
    for points in solids:
        assert (segment_distance(points, capsule.p0, capsule.p1) - capsule.radius).max() <= 1e-9
    # Not wasteful: every solid lies within 0.075 m of the link's z axis (sphere 0.045,
    # box 1 0.028, box 2 <= hypot(0.01, 0.03 + 0.025 cos 0.4 + 0.015 sin 0.4) = 0.060,
    # cylinder <= 0.02 + 0.04 sin 1.2 + 0.015 = 0.072), so a good fit is no wider.
    assert 0.045 <= capsule.radius <= 0.075


def test_mesh_scale_is_applied(tmp_path: Path) -> None:
    """A mesh with scale (2, 2, 3) is fitted at that scale: scaled vertices touch the capsule."""
    robot = load_robot("panda", capsules=None)
    stl = next(o.meshPath for o in robot.collision_model.geometryObjects if "link3" in o.meshPath)
    urdf = write_urdf(
        tmp_path / "scaled.urdf",
        f'<collision><origin xyz="0 0 0.1"/><geometry><mesh filename="{stl}" scale="2 2 3"/>'
        "</geometry></collision>",
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=tmp_path).capsules
    vertices = np.asarray(trimesh.load(stl, force="mesh").vertices) * [2, 2, 3] + [0, 0, 0.1]
    excess = segment_distance(vertices, capsule.p0, capsule.p1) - capsule.radius
    assert -1e-9 <= excess.max() <= 1e-9


def test_enclosing_capsule_of_a_segment_of_points_is_that_segment() -> None:
    """Collinear points give radius 0 and the segment spanning them."""
    points = np.outer(np.linspace(-0.3, 0.5, 9), [0.6, 0.0, 0.8])
    p0, p1, radius = enclosing_capsule(points)
    assert radius == pytest.approx(0.0, abs=1e-12)
    assert float(np.linalg.norm(p1 - p0)) == pytest.approx(0.8, abs=1e-12)


# --------------------------------------------------------------------------------------------
# Cache
# --------------------------------------------------------------------------------------------


def test_second_load_reads_the_cache_instead_of_refitting(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """After one fit, a second load succeeds with the fitter disabled and gives equal capsules."""
    first = load_robot("panda", capsule_cache=tmp_path).capsules
    files = list(tmp_path.glob("*.json"))
    assert len(files) == 1
    assert json.loads(files[0].read_text())["algorithm"] == capsules_module.FIT_ALGORITHM

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("fitter called although the cache is warm")

    monkeypatch.setattr(capsules_module, "_fit_link", refuse)
    second = load_robot("panda", capsule_cache=tmp_path).capsules
    assert second == first


def test_changed_urdf_or_corrupt_cache_is_refitted(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A different URDF content changes the key; an unreadable cache file is refitted."""
    calls: list[str] = []
    real_fit = capsules_module._fit_link

    def counting(link, objects, frames):  # type: ignore[no-untyped-def]
        calls.append(link)
        return real_fit(link, objects, frames)

    monkeypatch.setattr(capsules_module, "_fit_link", counting)
    collision = '<collision><geometry><sphere radius="0.05"/></geometry></collision>'
    urdf = write_urdf(tmp_path / "a.urdf", collision)
    cache = tmp_path / "cache"
    load_robot(urdf, task_frame="tip", capsule_cache=cache)
    load_robot(urdf, task_frame="tip", capsule_cache=cache)
    assert calls == ["l1"]
    urdf.write_text(urdf.read_text() + "\n<!-- edited -->\n")
    load_robot(urdf, task_frame="tip", capsule_cache=cache)
    assert calls == ["l1", "l1"]
    assert len(list(cache.glob("*.json"))) == 2
    for path in cache.glob("*.json"):
        path.write_text("{ not json")
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=cache).capsules
    assert calls == ["l1", "l1", "l1"]
    assert capsule.radius == pytest.approx(0.05)


def test_default_cache_folder_follows_the_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """$SSMCHECK_CACHE_DIR/capsules is used when capsule_cache is not given."""
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path / "root"))
    assert default_cache_dir() == tmp_path / "root" / "capsules"
    urdf = write_urdf(
        tmp_path / "a.urdf", '<collision><geometry><sphere radius="0.05"/></geometry></collision>'
    )
    load_robot(urdf, task_frame="tip")
    assert len(list((tmp_path / "root" / "capsules").glob("*.json"))) == 1
    monkeypatch.delenv("SSMCHECK_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache_dir() == tmp_path / "xdg" / "ssmcheck" / "capsules"


def test_unwritable_cache_folder_still_gives_capsules(tmp_path: Path) -> None:
    """A cache path that cannot be created (a file is in the way) only costs the refit."""
    blocker = tmp_path / "file"
    blocker.write_text("x")
    urdf = write_urdf(
        tmp_path / "a.urdf", '<collision><geometry><sphere radius="0.05"/></geometry></collision>'
    )
    (capsule,) = load_robot(urdf, task_frame="tip", capsule_cache=blocker / "sub").capsules
    assert capsule.radius == pytest.approx(0.05)


# --------------------------------------------------------------------------------------------
# Explicit capsules
# --------------------------------------------------------------------------------------------


def test_yaml_capsules_replace_named_links_and_keep_fitted_others(
    tmp_path: Path, cache: Path
) -> None:
    """Links named in the file get exactly its capsules (link frame); others stay fitted.

    The cell-frame position is checked against pinocchio's frame placement of the link.
    """
    spec = tmp_path / "caps.yaml"
    spec.write_text(
        "- {link: panda_link4, p0: [0, 0, -0.05], p1: [0, 0, 0.05], radius: 0.09}\n"
        "- {link: panda_hand, p0: [0, -0.1, 0.02], p1: [0, 0.1, 0.02], radius: 0.05}\n"
        "- {link: panda_hand, p0: [0, 0, 0.06], p1: [0, 0, 0.06], radius: 0.03}\n"
    )
    fitted = load_robot("panda", capsule_cache=cache)
    robot = load_robot("panda", capsules=spec, capsule_cache=cache)
    links = [c.link for c in robot.capsules]
    assert links.count("panda_hand") == 2 and links.count("panda_link4") == 1
    assert len(robot.capsules) == len(fitted.capsules) + 1
    kept = {c.link: c for c in fitted.capsules if c.link not in ("panda_link4", "panda_hand")}
    for capsule in robot.capsules:
        if capsule.link in kept:
            assert capsule == kept[capsule.link]
    q = np.array([0.3, -0.4, 0.2, -1.8, 0.5, 1.6, -0.7])
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    oMf = data.oMf[robot.model.getFrameId("panda_hand")]
    P0, P1 = capsule_endpoints_world(robot, q)
    i = links.index("panda_hand")
    np.testing.assert_allclose(P0[i], oMf.act(np.array([0, -0.1, 0.02])), atol=1e-12)
    np.testing.assert_allclose(P1[i], oMf.act(np.array([0, 0.1, 0.02])), atol=1e-12)
    p0, p1 = capsule_in_link_frame(robot, robot.capsules[i])
    np.testing.assert_allclose([p0, p1], [[0, -0.1, 0.02], [0, 0.1, 0.02]], atol=1e-12)


def test_yaml_mapping_without_fit_others_gives_only_its_capsules(tmp_path: Path) -> None:
    """``fit_others: false`` means the file's capsules are all there is."""
    spec = tmp_path / "caps.yaml"
    spec.write_text(
        "fit_others: false\ncapsules:\n"
        "  - {link: panda_link4, p0: [0, 0, -0.05], p1: [0, 0, 0.05], radius: 0.09}\n"
    )
    robot = load_robot("panda", capsules=spec, capsule_cache=tmp_path)
    assert [(c.link, c.radius) for c in robot.capsules] == [("panda_link4", 0.09)]
    assert not list(tmp_path.glob("*.json"))  # nothing was fitted


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (
            "- {link: panda_link99, p0: [0, 0, 0], p1: [0, 0, 1], radius: 0.1}\n",
            "unknown link 'panda_link99' (use one of: panda_link0, panda_link1,",
        ),
        (
            "- {link: panda_link4, p0: [0, 0, 0], p1: [0, 0, 1], radius: 0.1, colour: red}\n",
            "capsules[0].colour: Extra inputs are not permitted",
        ),
        (
            "- {link: panda_link4, p0: [0, 0], p1: [0, 0, 1], radius: 0.1}\n",
            "capsules[0].p0[2]: Field required",
        ),
        (
            "- {link: panda_link4, p0: [0, 0, 0], p1: [0, 0, 1], radius: -0.1}\n",
            "capsules[0].radius: Value error, radius must be finite and >= 0 [m]",
        ),
        ("- {link: panda_link4, p0: [0, 0, 0]\n", "not valid YAML at line"),
        ("capsule: []\n", "capsules: Field required"),
    ],
)
def test_invalid_capsule_file_is_refused_with_a_clear_message(
    tmp_path: Path, content: str, expected: str
) -> None:
    """Unknown link, unknown key, wrong shape, bad radius, bad YAML: an error naming the cause."""
    spec = tmp_path / "caps.yaml"
    spec.write_text(content)
    with pytest.raises(RobotModelError) as info:
        load_robot("panda", capsules=spec, capsule_cache=tmp_path)
    message = str(info.value)
    assert expected in message
    assert str(spec) in message
    assert "\n" not in message


def test_missing_capsule_file_is_refused(tmp_path: Path) -> None:
    """A capsule path that does not exist is a RobotModelError naming the file."""
    with pytest.raises(RobotModelError, match="cannot read capsule file"):
        load_robot("panda", capsules=tmp_path / "nope.yaml", capsule_cache=tmp_path)


def test_sequence_of_capsules_is_used_as_given(tmp_path: Path) -> None:
    """Capsule objects and link-frame mappings are used exactly; a wrong joint_id is refused."""
    robot = load_robot("panda", capsules=None)
    joint4 = robot.model.getJointId("panda_joint4")
    given = Capsule("panda_link4", joint4, np.zeros(3), np.array([0, 0, 0.1]), 0.08)
    result = load_robot(
        "panda",
        capsules=[
            given,
            {"link": "panda_link5", "p0": [0, 0, 0], "p1": [0, 0, -0.2], "radius": 0.07},
        ],
        capsule_cache=tmp_path,
    ).capsules
    assert result[0] == given
    assert (result[1].link, result[1].radius) == ("panda_link5", 0.07)
    wrong = Capsule("panda_link4", joint4 + 1, np.zeros(3), np.zeros(3), 0.08)
    with pytest.raises(RobotModelError, match="moves with joint 4 \\(panda_joint4\\)"):
        load_robot("panda", capsules=[wrong])


# --------------------------------------------------------------------------------------------
# Cell frame
# --------------------------------------------------------------------------------------------


def test_capsules_in_the_cell_frame_follow_the_base_pose(cache: Path) -> None:
    """With base pose T, every cell-frame endpoint is T applied to the identity-base endpoint."""
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(0.1, -0.3, 1.2)
    T[:3, 3] = [0.8, -0.4, 0.75]
    plain = load_robot("ur10", capsule_cache=cache)
    moved = load_robot("ur10", base_pose=T, capsule_cache=cache)
    rng = np.random.default_rng(3)
    q = rng.uniform(plain.q_min, plain.q_max, size=(5, plain.nq))
    P0, P1 = capsule_endpoints_world(plain, q)
    Q0, Q1 = capsule_endpoints_world(moved, q)
    np.testing.assert_allclose(Q0, P0 @ T[:3, :3].T + T[:3, 3], atol=1e-12)
    np.testing.assert_allclose(Q1, P1 @ T[:3, :3].T + T[:3, 3], atol=1e-12)
    single = capsule_endpoints_world(moved, q[2])
    np.testing.assert_array_equal(single[0], Q0[2])
    assert Q0.shape == (5, len(plain.capsules), 3)
