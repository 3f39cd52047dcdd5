"""Eq. (6) at every instant of every control period: the ``ssm_between_samples`` check.

Over period ``k`` the command is held (zero-order hold): ``q(tau) = q_k + tau u_k``,
``tau in [0, dt]``; the person moves as the trace says (:meth:`HumanTrace.sample`: capsule
endpoints interpolated linearly between frames, velocities from the same model as the sample
check). For every robot capsule x human capsule pair, ``g(tau) = v_rh(tau) - v_max(tau)`` must
stay ``<= tol_v`` on the whole period.

The check is a branch-and-bound over time. Each sub-interval ``[a, b]`` (half-width
``delta``) has exact evaluations of every pair at both ends; from each end ``e`` a sound
upper bound of ``g`` over the half of the interval next to it is

    U_e = v_rh(e) + dv_rh  -  v_max(d(e) - dd, v_h(e) + dv_h),

with ``dv_rh``, ``dd`` and ``dv_h`` bounds on how much ``v_rh`` can rise and ``d`` fall and
``v_h`` rise within ``delta`` of ``e`` (derived in ``docs/verification.md`` from the joint
speeds, the link geometry, the human endpoint speeds, and the strong convexity of the
segment-distance problem; ``v_max`` is monotone in ``d`` and ``v_h``, so no derivative of
eq. (6) is needed). The interval is *certified* when ``max(U_a, U_b) <= tol_v`` for every pair,
otherwise it is halved, up to :data:`MAX_DEPTH` times. An exact evaluation with
``g > tol_v`` is a violation (the worst instant found is reported); an interval still not
certified at the depth cap is reported as a failure too, never as a pass.

Periods skipped: the robot exactly stopped (``u_k = 0``: ``v_rh = 0 <= v_max``), a non-finite
row, and periods in which the human is unknown at some instant (the
``human_unknown_stopped`` check covers those, see :func:`unknown_onsets`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ssmcheck.human.gaps import TIME_EPS
from ssmcheck.human.velocity import VELOCITY_WINDOW
from ssmcheck.iso15066.ssm import SsmParameters, human_approach_speed, max_approach_speed
from ssmcheck.verify.fk import BatchFk
from ssmcheck.verify.segments import segment_closest_points

__all__ = ["MAX_DEPTH", "BetweenResult", "check_between_samples", "unknown_onsets"]

MAX_DEPTH = 12  # halvings of a period at most (dt / 4096: 2.4 us at dt = 10 ms)
VIOLATED_DEPTH = 6  # a period with a violation is refined this deep to locate its worst
TOUCH_EPS = 1e-12  # [m] centre distance below which the normal is undefined (as ssm_check)
CHUNK = 256  # evaluation points per vectorised block


@dataclass(frozen=True)
class BetweenResult:
    """Outcome of the continuous-time check (``P`` failed periods).

    Attributes:
        periods_checked: number of periods examined (robot moving, human known throughout).
        k: (P,) sample index starting each failed period.
        t: (P,) time of its worst instant found [s].
        value: (P,) ``v_rh`` there [m/s] (for an uncertified period: the upper bound of ``g``
            plus ``v_max``, i.e. what could not be excluded).
        bound: (P,) ``v_max + tol_v`` there [m/s].
        robot: (P,) robot capsule index of the worst pair.
        human: (P,) human capsule index of the worst pair.
        certified: (P,) False where the period failed only because it could not be
            certified (no violating instant found).
        worst_margin: smallest ``tol_v - g`` over every evaluated instant [m/s] (NaN: none).
        evaluations: number of instants evaluated.
        uncertified: number of periods failing because a sub-interval stayed uncertified.
        deepest: largest subdivision depth used.
    """

    periods_checked: int
    k: np.ndarray
    t: np.ndarray
    value: np.ndarray
    bound: np.ndarray
    robot: np.ndarray
    human: np.ndarray
    certified: np.ndarray
    worst_margin: float
    evaluations: int
    uncertified: int
    deepest: int


def unknown_onsets(human, policy, grace: float) -> np.ndarray:
    """Times [s] at which the human becomes unknown between samples, sorted.

    The end of every long tracking gap's grace window
    (``t_last + max_bridge + grace``, when the gap lasts beyond it) and the end of the
    recording. (A gap opening the recording makes the human unknown from its first frame,
    which the sample check sees at every sample before it.)
    """
    onsets = [float(human.t[-1])]
    for gap in human.gaps(policy):
        if gap.bridged or gap.first_frame == 0:
            continue
        onset = gap.start + policy.max_bridge + grace
        if onset < gap.end:
            onsets.append(float(onset))
    return np.unique(np.array(onsets))


@dataclass(frozen=True)
class _Robot:
    """Per-capsule geometry and the per-period robot bounds."""

    fk: BatchFk
    joint_ids: tuple[int, ...]
    joint_index: np.ndarray  # (R,)
    p0: np.ndarray  # (R, 3) [m] joint frame
    p1: np.ndarray  # (R, 3)
    radius: np.ndarray  # (R,) [m]
    length: np.ndarray  # (R,) [m]
    rho: np.ndarray  # (R, n) [m] bound on |p - o_j| for every point p of capsule i


def _robot(fk: BatchFk, joint_ids, capsules) -> _Robot:
    n = len(fk.q_index) - 1
    rho = np.zeros((len(capsules.labels), n))
    for i, ji in enumerate(capsules.joint_index):
        joint = joint_ids[ji]
        lever = fk.reach(joint)
        upstream = np.zeros(n, dtype=bool)
        j = joint
        while j > 0:
            upstream[fk.q_index[j]] = True
            j = fk.parents[j]
        local = max(np.linalg.norm(capsules.p0[i]), np.linalg.norm(capsules.p1[i]))
        rho[i] = np.where(upstream, lever + local, 0.0)
    return _Robot(
        fk,
        tuple(joint_ids),
        np.asarray(capsules.joint_index),
        np.asarray(capsules.p0, float),
        np.asarray(capsules.p1, float),
        np.asarray(capsules.radius, float),
        np.linalg.norm(np.asarray(capsules.p1) - np.asarray(capsules.p0), axis=1),
        rho,
    )


def _unit(x: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    return np.where(norm > 0.0, x / np.where(norm > 0.0, norm, 1.0), 0.0)


def _evaluate(robot: _Robot, human, policy, grace, params, reach_params, times, q, u) -> dict:
    """Exact pair quantities at ``N`` instants (``times`` (N,), ``q``, ``u`` (N, n))."""
    o, R, v, w = robot.fk.evaluate(q, u, robot.joint_ids)
    ji = robot.joint_index
    o, R, v, w = o[:, ji], R[:, ji], v[:, ji], w[:, ji]
    P0 = o + np.einsum("nrij,rj->nri", R, robot.p0)
    P1 = o + np.einsum("nrij,rj->nri", R, robot.p1)
    V0 = v + np.cross(w, P0 - o)
    V1 = v + np.cross(w, P1 - o)
    h = human.sample(times, policy, grace=grace)
    c = segment_closest_points(P0[:, :, None], P1[:, :, None], h.p0[:, None], h.p1[:, None])
    sigma = c.s[..., None]
    dV = (V1 - V0)[:, :, None]
    v_r = V0[:, :, None] + sigma * dV
    tt = c.t[..., None]
    v_hp = (1.0 - tt) * h.v0[:, None] + tt * h.v1[:, None]
    touching = c.distance < TOUCH_EPS
    n = _unit(c.cb - c.ca)
    n_r = np.where(touching[..., None], _unit(v_r), n)
    n_h = np.where(touching[..., None], -_unit(v_hp), n)
    v_rh = np.einsum("...i,...i->...", n_r, v_r)
    reach = np.broadcast_to(h.reach[:, None, :], c.distance.shape)
    v_h = np.where(
        reach,
        human_approach_speed(n_h, v_hp, reach_params),
        human_approach_speed(n_h, v_hp, params),
    )
    r_h = h.radius[:, None, :]
    d = np.maximum(0.0, c.distance - robot.radius[None, :, None] - r_h)
    v_max = max_approach_speed(d, v_h, params)
    proj = np.where(
        touching, np.linalg.norm(dV, axis=-1), np.abs(np.einsum("...i,...i->...", n, dV))
    )
    db = h.p1 - h.p0
    da = (P1 - P0)[:, :, None]
    return {
        "g": v_rh - v_max,
        "v_rh": v_rh,
        "v_max": v_max,
        "D": c.distance,
        "d": d,
        "v_h": v_h,
        "r_h": np.broadcast_to(r_h, d.shape),
        "proj": proj,
        "Vc": np.linalg.norm(v_r, axis=-1),
        "dV": np.broadcast_to(np.linalg.norm(dV, axis=-1), d.shape),
        "Vend": np.maximum(np.linalg.norm(V0, axis=-1), np.linalg.norm(V1, axis=-1))[..., None],
        "Vh": np.linalg.norm(v_hp, axis=-1),
        "B": np.einsum("...i,...i->...", da, db[:, None]),
        "Lb": np.broadcast_to(np.linalg.norm(db, axis=-1)[:, None, :], d.shape),
        "reach": reach,
        "known": h.known,
    }


def _human_bounds(human, policy, grace, t0, t1) -> dict:
    """Per period (P periods ``[t0, t1]``) and human capsule, bounds valid over the period.

    ``W`` endpoint speed [m/s], ``Wd`` rate of change of ``p1 - p0`` [m/s], ``Hv`` endpoint
    velocity magnitude [m/s], ``Hdv`` ``|v1 - v0|`` [m/s], ``Hacc`` rate of the velocity
    model [m/s^2], ``Lb`` largest segment length [m], ``r`` largest radius [m], ``regular``
    every frame around the period tracked (velocity model continuous, piecewise linear);
    each (P, S).
    """
    tf, k = human.t, human.t.size
    S = len(human.segments)
    lo = np.clip(np.searchsorted(tf, t0 + TIME_EPS, side="right") - 1, 0, k - 1)
    hi = np.clip(np.searchsorted(tf, t1 - TIME_EPS, side="left"), 0, k - 1)
    X = human._values  # (F, S, 6)
    V = human._offline_velocities(VELOCITY_WINDOW)  # the model HumanTrace.sample uses
    tracked = human.tracked
    span = int(np.max(hi - lo)) if lo.size else 0
    P = t0.size
    W = np.zeros((P, S))
    Wd = np.zeros((P, S))
    Hv = np.zeros((P, S))
    Hdv = np.zeros((P, S))
    Hacc = np.zeros((P, S))
    Lb = np.zeros((P, S))
    regular = np.ones((P, S), dtype=bool)
    with np.errstate(invalid="ignore", divide="ignore"):
        for off in range(span + 1):
            m = np.minimum(lo + off, hi)
            regular &= tracked[m]
            Hv = np.fmax(Hv, np.maximum(_norm(V[m, :, :3]), _norm(V[m, :, 3:])))
            Hdv = np.fmax(Hdv, _norm(V[m, :, 3:] - V[m, :, :3]))
            Lb = np.fmax(Lb, _norm(X[m, :, 3:] - X[m, :, :3]))
            if off < span:
                m1 = np.minimum(m + 1, hi)
                gap = (tf[m1] - tf[m])[:, None]
                step = np.where(gap > 0, 1.0 / np.where(gap > 0, gap, 1.0), 0.0)
                dX, dV = X[m1] - X[m], V[m1] - V[m]
                W = np.fmax(W, step * np.maximum(_norm(dX[..., :3]), _norm(dX[..., 3:])))
                Wd = np.fmax(Wd, step * _norm(dX[..., 3:] - dX[..., :3]))
                Hacc = np.fmax(Hacc, step * np.maximum(_norm(dV[..., :3]), _norm(dV[..., 3:])))
    regular &= np.isfinite(Hv) & np.isfinite(Hacc) & np.isfinite(W) & np.isfinite(Wd)
    r = np.broadcast_to(human.radius[None, :], (P, S)).copy()
    irregular = np.flatnonzero(~regular.all(axis=1))
    if irregular.size:
        _irregular_bounds(human, policy, grace, t0, t1, irregular, W, Hv, Hdv, Lb, r)
        Wd[irregular] = 2.0 * W[irregular]
    return {
        "W": W, "Wd": Wd, "Hv": Hv, "Hdv": Hdv, "Hacc": Hacc, "Lb": Lb, "r": r,
        "regular": regular,
    }  # fmt: skip


def _norm(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("...i,...i->...", x, x))


def _irregular_bounds(human, policy, grace, t0, t1, periods, W, Hv, Hdv, Lb, r) -> None:
    """Range bounds for periods touching a tracking gap (in place).

    Positions are piecewise linear in time with breakpoints at frame times; velocities are
    linear (tracked), constant (bridged chord) or zero (reach region) on each piece. So the
    chords between consecutive breakpoints bound the endpoint speeds, and the values at the
    breakpoints and piece midpoints bound the velocities; radii grow at most at ``v_h_max``
    inside a piece (reach region) or step at a frame (bridged gap), so the largest radius at
    the breakpoints plus ``v_h_max`` times the longest piece bounds them.
    """
    tf = human.t
    for p in periods:
        inside = tf[(tf > t0[p] + TIME_EPS) & (tf < t1[p] - TIME_EPS)]
        cuts = np.concatenate([[t0[p]], inside, [t1[p]]])
        mids = 0.5 * (cuts[1:] + cuts[:-1])
        at = human.sample(np.concatenate([cuts, mids]), policy, grace=grace)
        nc = cuts.size
        ends = np.concatenate([at.p0, at.p1], axis=2)[:nc]
        chord = np.diff(ends, axis=0) / np.diff(cuts)[:, None, None]
        with np.errstate(invalid="ignore"):
            W[p] = np.nanmax(
                np.maximum(_norm(chord[..., :3]), _norm(chord[..., 3:])), axis=0, initial=0.0
            )
            speed = np.maximum(_norm(at.v0), _norm(at.v1))
            Hv[p] = np.nanmax(speed, axis=0, initial=0.0)
            Hdv[p] = np.nanmax(_norm(at.v1 - at.v0), axis=0, initial=0.0)
            Lb[p] = np.nanmax(_norm(at.p1 - at.p0), axis=0, initial=0.0)
            r[p] = np.nanmax(at.radius, axis=0, initial=0.0) + policy.v_h_max * np.max(
                np.diff(cuts)
            )


def _upper_bound(ev: dict, rb: dict, hb: dict, delta: np.ndarray, params, vh_cap) -> np.ndarray:
    """``U_e``: an upper bound of ``g`` within ``delta`` [s] (N,) of the evaluated instants.

    ``rb``: robot bounds per instant, ``W`` (N, R) speed of any capsule point [m/s], ``A``
    (N, R) its acceleration [m/s^2], ``Om`` (N, R) angular speed of the capsule's link
    [rad/s], ``La`` (R,) capsule length [m]; ``hb``: human bounds per instant (N, S) (see
    :func:`_human_bounds`). Derivation: ``docs/verification.md``, section "Between samples".
    """
    dl = delta[:, None, None]
    A_r = rb["A"][:, :, None]
    WR = np.minimum(rb["W"][:, :, None], ev["Vend"] + A_r * dl)  # any robot point [m/s]
    WH = hb["W"][:, None, :]
    La = rb["La"][None, :, None]
    Lb = hb["Lb"][:, None, :]
    Vrel = WR + WH
    D = ev["D"]
    dda = rb["Om"][:, :, None] * La * dl  # change of P1 - P0 [m]
    ddb = hb["Wd"][:, None, :] * dl  # change of Q1 - Q0 [m]
    far = D + Vrel * dl  # |psi(z_e)| at the other instant, at most [m]
    g_s = dda * far + La * Vrel * dl
    g_t = ddb * far + Lb * Vrel * dl
    A = La * La
    C = ev["Lb"] ** 2
    B = ev["B"]
    robot_seg = La > 1e-12
    human_seg = Lb > 1e-12
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mu2 = 0.5 * (A + C) - np.sqrt((0.5 * (A - C)) ** 2 + B * B)  # lambda_min(M_e)
        dB = dda * Lb + La * ddb
        dC = 2.0 * ev["Lb"] * ddb + ddb * ddb
        mu2 = mu2 - np.sqrt(2.0 * dB * dB + dC * dC)  # lambda_min(M) over the interval
        mu_h = np.maximum(ev["Lb"] - ddb, 0.0) ** 2
        dz = np.where(
            robot_seg & human_seg,
            np.where(mu2 > 1e-12 * (A + C), np.hypot(g_s, g_t) / mu2, np.inf),
            np.where(
                robot_seg,
                g_s / np.where(robot_seg, A, 1.0),
                np.where(mu_h > 0, g_t / np.where(mu_h > 0, mu_h, 1.0), np.inf),
            ),
        )
    d_sigma = np.where(robot_seg, np.minimum(1.0, dz), 0.0)
    d_t = np.where(human_seg, np.minimum(1.0, dz), 0.0)
    # |J (z - z_e)| from the variational inequality, then |w - w_e| and |n - n_e|
    vd = Vrel * dl
    X = 0.5 * (vd + np.sqrt(vd * vd + 4.0 * D * (dda * d_sigma + ddb * d_t)))
    dw = X + vd
    with np.errstate(invalid="ignore", divide="ignore"):
        dn = np.where(D > dw, np.minimum(2.0, 2.0 * dw / np.where(D > 0, D, 1.0)), 2.0)
    v_mag = ev["Vc"] + A_r * dl + d_sigma * ev["dV"]  # |velocity of the robot's closest point|
    dv_rh = dn * v_mag + A_r * dl + d_sigma * ev["proj"]
    dd = vd + np.maximum(hb["r"][:, None, :] - ev["r_h"], 0.0)  # fall of d [m]
    measured = params.v_h_mode == "measured"
    regular = hb["regular"][:, None, :]
    dch = d_t * hb["Hdv"][:, None, :] + hb["Hacc"][:, None, :] * dl  # change of c_h' [m/s]
    dv_h_regular = dn * (ev["Vh"] + dch) + dch
    dv_h = np.where(
        regular & ~ev["reach"],
        dv_h_regular if measured else 0.0,
        np.maximum(vh_cap(hb)[:, None, :] - ev["v_h"], 0.0),
    )
    v_max_lo = max_approach_speed(np.maximum(ev["d"] - dd, 0.0), ev["v_h"] + dv_h, params)
    return ev["v_rh"] + dv_rh - v_max_lo


def check_between_samples(
    *,
    fk: BatchFk,
    joint_ids: tuple[int, ...],
    capsules,
    human,
    policy,
    grace: float,
    params: SsmParameters,
    reach_params: SsmParameters,
    t: np.ndarray,
    q: np.ndarray,
    u: np.ndarray,
    periods: np.ndarray,
    dt: float,
) -> BetweenResult:
    """Certify eq. (6) over every listed period, or find where it breaks.

    Args:
        fk: batched kinematics of the robot model.
        joint_ids: joints carrying capsules (``capsules.joint_index`` indexes into them).
        capsules: :class:`~ssmcheck.verify.ssm_check.RobotCapsules`.
        human: the :class:`~ssmcheck.human.HumanTrace`.
        policy, grace: gap policy and grace window [s] (as the sample check).
        params, reach_params: eq. (6) constants for tracked segments and reach regions.
        t: (K,) sample times [s]; q (K, n) [rad], u (K, n) [rad/s].
        periods: sample indices ``k`` whose period ``[t_k, t_k + dt]`` is checked.
        dt: control period [s].
    """
    robot = _robot(fk, joint_ids, capsules)
    S = len(human.segments)
    empty = np.zeros(0)
    if periods.size == 0 or S == 0 or robot.length.size == 0:
        return BetweenResult(
            int(periods.size), empty.astype(int), empty, empty, empty, empty.astype(int),
            empty.astype(int), empty.astype(bool), float("nan"), 0, 0, 0,
        )  # fmt: skip
    tol_v = params.tol_v
    absu = np.abs(u[periods])
    Om = absu @ (robot.rho > 0).T  # (P, R) [rad/s] angular speed bound of each link
    Wr = absu @ robot.rho.T  # (P, R) [m/s] speed bound of every capsule point
    Ar = 3.0 * Om * Wr  # (P, R) [m/s^2] acceleration bound
    t0 = t[periods]
    hb_all = _human_bounds(human, policy, grace, t0, t0 + dt)
    v_cap = max(policy.v_h_max, params.v_h_constant if params.v_h_mode == "constant" else 0.0)

    def vh_cap(hb):
        return np.maximum(hb["Hv"], v_cap)

    P = periods.size
    worst_g = np.full(P, -np.inf)  # largest exact g found per period
    worst_at = np.zeros(P)
    worst_pair = np.zeros((P, 2), dtype=int)
    worst_vals = np.zeros((P, 2))  # v_rh, v_max at the worst instant
    open_bound = np.full(P, -np.inf)  # largest uncertified upper bound left per period
    evaluations = 0
    deepest = 0

    def evaluate(pidx: np.ndarray, tau: np.ndarray) -> dict:
        nonlocal evaluations
        evaluations += int(tau.size)
        out: dict = {}
        for s in range(0, tau.size, CHUNK):
            sl = slice(s, s + CHUNK)
            k = periods[pidx[sl]]
            ev = _evaluate(
                robot, human, policy, grace, params, reach_params,
                t[k] + tau[sl], q[k] + tau[sl, None] * u[k], u[k],
            )  # fmt: skip
            for key, value in ev.items():
                out.setdefault(key, []).append(np.asarray(value))
        ev = {key: np.concatenate(value) for key, value in out.items()}
        g = np.where(np.isnan(ev["g"]), np.inf, ev["g"])
        flat = g.reshape(g.shape[0], -1)
        j = np.argmax(flat, axis=1)
        gmax = flat[np.arange(flat.shape[0]), j]
        for x in np.flatnonzero(gmax > worst_g[pidx]):  # few: the running worst per period
            p = pidx[x]
            if gmax[x] > worst_g[p]:
                i_r, i_h = divmod(int(j[x]), S)
                worst_g[p] = gmax[x]
                worst_at[p] = t[periods[p]] + tau[x]
                worst_pair[p] = (i_r, i_h)
                worst_vals[p] = (ev["v_rh"][x, i_r, i_h], ev["v_max"][x, i_r, i_h])
        return ev

    def bound(ev: dict, pidx: np.ndarray, delta: np.ndarray) -> np.ndarray:
        rb = {"W": Wr[pidx], "A": Ar[pidx], "Om": Om[pidx], "La": robot.length}
        hb = {key: value[pidx] for key, value in hb_all.items()}
        U = _upper_bound(ev, rb, hb, delta, params, vh_cap)
        return np.where(np.isnan(U), np.inf, U).reshape(U.shape[0], -1).max(axis=1)

    # level 0: one interval per period, evaluated at both ends
    pidx = np.arange(P)
    left = evaluate(pidx, np.zeros(P))
    right = evaluate(pidx, np.full(P, dt))
    a, b = np.zeros(P), np.full(P, dt)
    depth = 0
    while pidx.size:
        delta = 0.5 * (b - a)
        U = np.maximum(bound(left, pidx, delta), bound(right, pidx, delta))
        violated = worst_g[pidx] > tol_v
        limit = np.where(violated, VIOLATED_DEPTH, MAX_DEPTH)
        refine = (U > tol_v) & (depth < limit)
        stuck = (U > tol_v) & (depth >= limit) & ~violated
        np.maximum.at(open_bound, pidx[stuck], U[stuck])
        if not refine.any():
            break
        depth += 1
        deepest = depth
        keep = np.flatnonzero(refine)
        pidx, a, b = pidx[keep], a[keep], b[keep]
        left = {key: value[keep] for key, value in left.items()}
        right = {key: value[keep] for key, value in right.items()}
        mid = 0.5 * (a + b)
        middle = evaluate(pidx, mid)
        pidx = np.concatenate([pidx, pidx])
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        left = {key: np.concatenate([left[key], middle[key]]) for key in left}
        right = {key: np.concatenate([middle[key], right[key]]) for key in right}

    violated = worst_g > tol_v
    uncertain = ~violated & (open_bound > tol_v)
    failed = np.flatnonzero(violated | uncertain)
    value = np.where(
        violated[failed],
        worst_vals[failed, 0],
        worst_vals[failed, 1] + open_bound[failed],
    )
    finite_g = worst_g[np.isfinite(worst_g)]
    return BetweenResult(
        periods_checked=int(P),
        k=periods[failed],
        t=worst_at[failed],
        value=value,
        bound=worst_vals[failed, 1] + tol_v,
        robot=worst_pair[failed, 0],
        human=worst_pair[failed, 1],
        certified=~uncertain[failed],
        worst_margin=float(tol_v - finite_g.max()) if finite_g.size else float("nan"),
        evaluations=evaluations,
        uncertified=int(np.count_nonzero(uncertain)),
        deepest=deepest,
    )
