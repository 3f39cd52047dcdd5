"""Tests of the period bound (control.period_bound, docs/robust-planner.md): a certified
command satisfies eq. (6) at every instant of the held period against human motions built to
break it, which the sample-only constraint of the paper does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from ssmcheck.control.linearisation import Lineariser
from ssmcheck.control.period_bound import ChainGeometry, HumanAssumptions, PeriodBound, cone_max
from ssmcheck.geometry.capsule_distance import pairwise_capsule_distance
from ssmcheck.human import HumanCapsules
from ssmcheck.iso15066.ssm import SsmParameters, max_approach_speed
from ssmcheck.path import load_trajectory
from ssmcheck.robot.model import load_robot

ROOT = Path(__file__).parents[1]
DT, LATENCY, V_H_MAX = 0.01, 0.025, 2.0  # [s], [s], [m/s]
PARAMS = SsmParameters(a_max=3.0, T_r=0.15, C=0.05, Z_d=0.05, Z_r=0.02)


@pytest.fixture(scope="module")
def cell():
    """Panda at the reel insertion start, a forearm capsule 0.9 m beside its elbow."""
    trajectory = load_trajectory(ROOT / "trajectories" / "reel_insertion_panda.yaml")
    robot = load_robot("panda", task_frame=trajectory.task_frame)
    q = trajectory.start_configuration(robot)
    lin = Lineariser(robot, 3, 1).evaluate(q[None, :])
    elbow = 0.5 * (lin.capsule_p0[0, 3] + lin.capsule_p1[0, 3])
    away = np.array([0.0, 1.0, 0.0])
    p0 = elbow + 0.9 * away + [0.0, 0.0, -0.1]
    p1 = p0 + [0.0, 0.0, 0.25]
    return robot, q, lin, p0, p1


def _measurement(p0, p1, t_m: float, velocity=None) -> HumanCapsules:
    v = np.zeros((1, 1, 3)) if velocity is None else np.asarray(velocity).reshape(1, 1, 3)
    return HumanCapsules(
        [t_m], p0[None, None], p1[None, None], [[0.05]], v, v, [True], velocity_t=[[t_m]]
    )


def _bound(cell, t, human, a_h_max=None) -> PeriodBound:
    robot, q, lin, _, _ = cell
    return PeriodBound.build(
        t,
        DT,
        lin.capsule_p0[0],
        lin.capsule_p1[0],
        np.array([c.radius for c in robot.capsules]),
        lin.J_p0[0],
        lin.J_p1[0],
        ChainGeometry(robot),
        q,
        human,
        HumanAssumptions(V_H_MAX, a_h_max),
        PARAMS,
    )


def _worst_over_period(cell, u, t, human_motion) -> float:
    """Smallest ``v_max - v_rh`` over 41 instants of the held period, eq. (6) evaluated
    independently: pinocchio placements, the geometry module's distances, the robot point's
    velocity by central differences of the material point, ``v_h`` from the human motion."""
    robot, q, _, _, _ = cell
    model, data = robot.model, robot.model.createData()
    radii = np.array([c.radius for c in robot.capsules])
    worst = np.inf
    for tau in np.linspace(t, t + DT, 41):
        h0, h1, hv0, hv1 = human_motion(tau)
        placements = []
        for delta in (0.0, -1e-6, 1e-6):
            pin.forwardKinematics(model, data, q + (tau - t + delta) * u)
            placements.append([data.oMi[c.joint_id].copy() for c in robot.capsules])
        a0 = np.array([placements[0][i].act(c.p0) for i, c in enumerate(robot.capsules)])
        a1 = np.array([placements[0][i].act(c.p1) for i, c in enumerate(robot.capsules)])
        pair = pairwise_capsule_distance(a0, a1, radii, h0[None], h1[None], np.array([0.05]))
        for i, capsule in enumerate(robot.capsules):
            sa, sb = float(pair.sa[i, 0]), float(pair.sb[i, 0])
            local = (1 - sa) * capsule.p0 + sa * capsule.p1
            v_r = (placements[2][i].act(local) - placements[1][i].act(local)) / 2e-6
            n = pair.normal[i, 0]
            v_h = max(0.0, -n @ ((1 - sb) * hv0 + sb * hv1))
            v_max = max_approach_speed(pair.distance[i, 0], v_h, PARAMS)
            worst = min(worst, float(v_max - n @ v_r))
    return worst


def _motions(p0, p1, t_m, target):
    """Human motions within v_h_max from the measured pose: both endpoints at v_h_max
    towards the robot point ``target`` (and 20 random directions), from ``t_m`` on."""
    rng = np.random.default_rng(3)
    centre = 0.5 * (p0 + p1)
    directions = [(target - centre) / np.linalg.norm(target - centre)]
    directions += list(rng.normal(size=(20, 3)))
    for d in directions:
        v = V_H_MAX * np.asarray(d) / np.linalg.norm(d)
        yield lambda tau, v=v: (p0 + v * (tau - t_m), p1 + v * (tau - t_m), v, v)


def test_certified_command_holds_at_every_instant_for_every_admissible_motion(cell):
    """The certified part of a command towards the person satisfies eq. (6) at all 41
    instants of the held period for each human motion at v_h_max, while the command that only
    the sample constraint of the paper accepts (d, n and v_h of the measurement at t) breaks
    it within the period for the motion straight at the robot."""
    robot, q, lin, p0, p1 = cell
    t = 1.0
    t_m = t - LATENCY
    human = _measurement(p0, p1, t_m)
    u = np.zeros(robot.nq)
    u[0] = 6.0  # [rad/s] the arm swings towards the person (sign chosen below)
    if (lin.J_p1[0, 3] @ u)[1] < 0:
        u = -u
    bound = _bound(cell, t, human)
    lam = bound.largest_scale(u)
    assert 0.0 < lam < 1.0
    elbow = 0.5 * (lin.capsule_p0[0, 3] + lin.capsule_p1[0, 3])
    for motion in _motions(p0, p1, t_m, elbow):
        assert _worst_over_period(cell, lam * u, t, motion) >= 0.0
    # The paper's stage-0 row: n . J_c u <= v_max(d, v_h measured = 0) at t only.
    pair = pairwise_capsule_distance(
        lin.capsule_p0[0],
        lin.capsule_p1[0],
        np.array([c.radius for c in robot.capsules]),
        p0[None],
        p1[None],
        np.array([0.05]),
    )
    sa = pair.sa[:, 0, None, None]
    Jc = (1 - sa) * lin.J_p0[0] + sa * lin.J_p1[0]
    approach = np.einsum("ra,ran,n->r", pair.normal[:, 0], Jc, u)
    v_max = max_approach_speed(pair.distance[:, 0], 0.0, PARAMS)
    naive = min(1.0, float(np.min(v_max[approach > 0] / approach[approach > 0])))
    straight = next(_motions(p0, p1, t_m, elbow))
    assert _worst_over_period(cell, naive * u, t, straight) < -0.01


def test_largest_scale_is_the_certified_edge(cell):
    """``largest_scale`` returns lambda with lambda u certified and (lambda + 1e-6) u not."""
    robot, _, _, p0, p1 = cell
    bound = _bound(cell, 1.0, _measurement(p0, p1, 1.0 - LATENCY))
    u = np.linspace(-6.0, 6.0, robot.nq)  # [rad/s]
    lam = bound.largest_scale(u)
    assert bound.certified(lam * u)
    assert lam < 1.0 and not bound.certified((lam + 1e-6) * u)
    assert bound.certified(np.zeros(robot.nq))  # a stopped robot is always compliant


def test_credited_velocity_lowers_the_human_speed_bound(cell):
    """With a_h_max = 5 m/s^2 and a measured velocity 50 ms old, a still person is taken to
    approach at 5 * (0.05 + dt) = 0.3 m/s (not v_h_max); one moving away at 1 m/s, at most
    that; without a_h_max, at v_h_max."""
    robot, _, _, p0, p1 = cell
    t = 1.0
    still = _measurement(p0, p1, t - 0.05)
    u = np.zeros(robot.nq)
    _, _, v_h = _bound(cell, t, still, a_h_max=5.0).speed_limit(np.zeros(len(robot.capsules)))
    np.testing.assert_allclose(v_h, 5.0 * (0.05 + DT), atol=1e-12)
    _, _, v_h = _bound(cell, t, still).speed_limit(np.zeros(len(robot.capsules)))
    np.testing.assert_allclose(v_h, V_H_MAX)
    away = _measurement(p0, p1, t - 0.05, velocity=[0.0, 1.0, 0.0])
    _, _, v_h = _bound(cell, t, away, a_h_max=5.0).speed_limit(np.zeros(len(robot.capsules)))
    assert np.all(v_h <= 0.3 + 1e-12)
    assert u.shape == (robot.nq,)


def test_cone_max_equals_brute_force():
    """``max n . v`` over the cone equals the maximum over 200000 sampled unit vectors in it
    (to the sampling resolution) for random v, axes and angles."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        v, axis = rng.normal(size=3), rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        c = rng.uniform(-0.9, 0.99)
        samples = rng.normal(size=(200000, 3))
        samples /= np.linalg.norm(samples, axis=1, keepdims=True)
        inside = samples[samples @ axis >= c]
        brute = np.max(inside @ v)
        exact = float(cone_max(v, axis, np.array(c), np.sqrt(1 - c * c)))
        assert brute <= exact + 1e-12
        assert exact - brute < 0.02 * np.linalg.norm(v)
