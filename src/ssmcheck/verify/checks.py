"""The per-sample checks other than eq. (6): path, progress, joint limits, log, human gaps.

Each function returns a :class:`Finding`: how many samples it examined, the margin at every
examined sample (``bound - value``, negative = violated) and the violations. Values that
are not finite count as violations of :func:`log_consistency`; the physical checks skip the
samples whose row holds a non-finite number (they are not *verified*, and the run FAILs on
``log_consistency`` anyway).

Tolerances (fixed, not configurable; they only absorb floating-point rounding):

* :data:`LIMIT_TOL` 1e-9 on joint positions [rad] and speeds [rad/s];
* :data:`STOP_TOL` 1e-9 rad/s: a robot is *stopped* when every ``|u_j| <= STOP_TOL`` (the
  simulator's safe stop is exactly 0), and ``alpha`` must be exactly 0;
* :data:`LOG_Q_TOL` 1e-9 rad on ``q_{k+1} - (q_k + dt u_k)``; :data:`LOG_S_TOL` 1e-9 m on
  ``s_{k+1}`` against the step of ``sdot = alpha sdot_hat(s)`` (see :func:`log_consistency`);
  :data:`LOG_T_TOL` 1e-9 s on
  ``t_{k+1} - t_k - dt``; :data:`S_TOL` 1e-9 m on backward steps of ``s`` and on ``s``
  outside ``[0, s_max]``; ``alpha`` in ``[0, 1]`` within 1e-9.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "LIMIT_TOL",
    "LOG_Q_TOL",
    "LOG_S_TOL",
    "LOG_T_TOL",
    "STOP_TOL",
    "S_TOL",
    "Finding",
    "human_unknown_stopped",
    "joint_position_limits",
    "joint_velocity_limits",
    "log_consistency",
    "rotation_angle",
    "s_monotonic",
    "upper_bound_check",
]

LIMIT_TOL = 1e-9  # [rad], [rad/s]
STOP_TOL = 1e-9  # [rad/s]
LOG_Q_TOL = 1e-9  # [rad]
LOG_S_TOL = 1e-9  # [m]
LOG_T_TOL = 1e-9  # [s]
S_TOL = 1e-9  # [m]
ALPHA_TOL = 1e-9  # [-]


@dataclass(frozen=True)
class Finding:
    """Outcome of one check over a run (internal form, turned into a CheckOutcome).

    Attributes:
        name: check name (one of ``ssmcheck.verify.result.CHECKS``).
        unit: unit of value, bound and margin.
        samples_checked: number of samples examined.
        worst_margin: smallest margin over the examined samples (NaN when none).
        k: (V,) sample index of each violation.
        value, bound: (V,) the violating value and its bound.
        link: per violation, joint or capsule label ("" where it does not apply).
        human: per violation, human segment ("" where it does not apply).
        detail: per violation, a short text (or a function of the violation's index, for
            checks with very many violations).
        t: per violation, the instant it occurs [s] (between samples); None: at ``t[k]``.
    """

    name: str
    unit: str
    samples_checked: int
    worst_margin: float
    k: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    value: np.ndarray = field(default_factory=lambda: np.zeros(0))
    bound: np.ndarray = field(default_factory=lambda: np.zeros(0))
    link: tuple[str, ...] = ()
    human: tuple[str, ...] = ()
    detail: tuple[str, ...] | Callable[[int], str] = ()
    t: np.ndarray | None = None  # (V,) time of each violation [s], when not its sample's


def _worst(margins: np.ndarray) -> float:
    margins = np.asarray(margins, dtype=float).ravel()
    return float(np.min(margins)) if margins.size else float("nan")


def upper_bound_check(
    name: str,
    unit: str,
    value: np.ndarray,
    bound: float,
    examined: np.ndarray,
    detail: str,
) -> Finding:
    """A check ``value_k <= bound`` at the examined samples (NaN values violate).

    Args:
        name: check name.
        unit: unit of the value.
        value: (K,) per-sample value.
        bound: the bound (the tolerance).
        examined: (K,) which samples to check.
        detail: text for each violation; ``{value}`` is replaced by the value.
    """
    idx = np.flatnonzero(examined)
    v = value[idx]
    bad = ~(v <= bound)
    k = idx[bad]
    return Finding(
        name=name,
        unit=unit,
        samples_checked=int(idx.size),
        worst_margin=_worst(bound - np.where(np.isnan(v), np.inf, v)),
        k=k,
        value=v[bad],
        bound=np.full(k.size, bound),
        link=("",) * k.size,
        human=("",) * k.size,
        detail=tuple(detail.format(value=x) for x in v[bad]),
    )


def rotation_angle(R_des: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Angle of ``R_des^T R`` [rad], ``atan2(|axis|, cos)`` form (accurate near 0 and pi).

    Args:
        R_des, R: rotation matrices (..., 3, 3).
    """
    M = np.einsum("...ji,...jk->...ik", R_des, R)
    vee = np.stack(
        [M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]],
        axis=-1,
    )
    sin = 0.5 * np.linalg.norm(vee, axis=-1)
    cos = 0.5 * (np.trace(M, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(sin, cos)


def s_monotonic(s: np.ndarray, s_max: float, finite: np.ndarray) -> Finding:
    """``s`` never steps back (by more than S_TOL) and stays in ``[0, s_max]``.

    Args:
        s: (K,) path parameter [m].
        s_max: path length [m].
        finite: (K,) rows whose values are all finite.
    """
    K = s.size
    back = np.full(K, -np.inf)  # s_{k-1} - s_k, at sample k
    pair = finite[1:] & finite[:-1]
    back[1:] = np.where(pair, s[:-1] - s[1:], -np.inf)
    outside = np.where(finite, np.maximum(-s, s - s_max), -np.inf)
    idx = np.flatnonzero(finite)
    margins = S_TOL - np.maximum(back, outside)[idx]
    ks, values, details = [], [], []
    for k in idx[back[idx] > S_TOL]:
        ks.append(k)
        values.append(back[k])
        details.append(f"s stepped back from {s[k - 1]:.9g} m to {s[k]:.9g} m")
    for k in idx[outside[idx] > S_TOL]:
        ks.append(k)
        values.append(outside[k])
        details.append(f"s = {s[k]:.9g} m outside [0, {s_max:.9g}] m")
    order = np.argsort(np.array(ks, dtype=int), kind="stable")
    n = len(ks)
    return Finding(
        name="s_monotonic",
        unit="m",
        samples_checked=int(idx.size),
        worst_margin=_worst(margins),
        k=np.array(ks, dtype=int)[order],
        value=np.array(values, dtype=float)[order],
        bound=np.full(n, S_TOL),
        link=("",) * n,
        human=("",) * n,
        detail=tuple(details[i] for i in order),
    )


def _per_joint(
    name: str,
    unit: str,
    excess: np.ndarray,
    bound: np.ndarray,
    examined: np.ndarray,
    joint_names: tuple[str, ...],
    describe,
) -> Finding:
    """Violations of ``excess[k, j] <= bound[j]`` at the examined rows, one per joint."""
    idx = np.flatnonzero(examined)
    sub = excess[idx]
    margins = bound[None, :] - sub
    kk, jj = np.nonzero(~(sub <= bound[None, :]))
    return Finding(
        name=name,
        unit=unit,
        samples_checked=int(idx.size),
        worst_margin=_worst(margins),
        k=idx[kk],
        value=sub[kk, jj],
        bound=bound[jj],
        link=tuple(joint_names[j] for j in jj),
        human=("",) * kk.size,
        detail=tuple(describe(idx[k], j) for k, j in zip(kk, jj, strict=True)),
    )


def joint_position_limits(
    q: np.ndarray,
    q_min: np.ndarray,
    q_max: np.ndarray,
    examined: np.ndarray,
    joint_names: tuple[str, ...],
) -> Finding:
    """``q_min - LIMIT_TOL <= q <= q_max + LIMIT_TOL``; value = distance past the limit [rad].

    Args:
        q: (K, n) joint positions [rad].
        q_min, q_max: (n,) limits [rad] (``±inf`` for continuous joints).
        examined: (K,) rows to check.
        joint_names: n joint names.
    """
    with np.errstate(invalid="ignore"):
        excess = np.maximum(q_min[None, :] - q, q - q_max[None, :])
    excess = np.where(np.isnan(excess), -np.inf, excess)  # inf - inf: continuous joint

    def describe(k: int, j: int) -> str:
        return f"q = {q[k, j]:.9g} rad outside [{q_min[j]:.9g}, {q_max[j]:.9g}] rad"

    return _per_joint(
        "joint_position_limits",
        "rad",
        excess,
        np.full(q.shape[1], LIMIT_TOL),
        examined,
        joint_names,
        describe,
    )


def joint_velocity_limits(
    u: np.ndarray, qdot_max: np.ndarray, examined: np.ndarray, joint_names: tuple[str, ...]
) -> Finding:
    """``|u_j| <= qdot_max_j + LIMIT_TOL`` [rad/s].

    Args:
        u: (K, n) joint velocity commands [rad/s].
        qdot_max: (n,) speed limits [rad/s].
        examined: (K,) rows to check.
        joint_names: n joint names.
    """

    def describe(k: int, j: int) -> str:
        return f"u = {u[k, j]:.9g} rad/s, limit {qdot_max[j]:.9g} rad/s"

    return _per_joint(
        "joint_velocity_limits",
        "rad/s",
        np.abs(u),
        qdot_max + LIMIT_TOL,
        examined,
        joint_names,
        describe,
    )


def human_unknown_stopped(
    u: np.ndarray,
    alpha: np.ndarray,
    known: np.ndarray,
    finite: np.ndarray,
    onset: np.ndarray | None = None,
) -> Finding:
    """Where the human is unknown, the robot is stopped: ``max |u| <= STOP_TOL``, ``alpha = 0``.

    At every instant: the command held over the period from sample ``k`` must be a stop when
    the human is unknown at ``t_k`` or becomes unknown before ``t_{k+1}`` (``onset``). Every
    finite sample is examined (the implication holds trivially where the human is known);
    the margin is ``STOP_TOL - max |u_k|`` at the unknown samples.

    Args:
        u: (K, n) joint velocity commands [rad/s].
        alpha: (K,) path speed scaling [-].
        known: (K,) True where the human is known.
        finite: (K,) rows whose values are all finite.
        onset: (K,) time [s] the human becomes unknown inside period ``k``, NaN if not.
    """
    inside = np.zeros(known.shape, bool) if onset is None else ~np.isnan(onset)
    unknown = finite & (~known | inside)
    speed = np.max(np.abs(u), axis=1) if u.shape[1] else np.zeros(u.shape[0])
    idx = np.flatnonzero(unknown)
    bad = idx[(speed[idx] > STOP_TOL) | (alpha[idx] != 0.0)]
    return Finding(
        name="human_unknown_stopped",
        unit="rad/s",
        samples_checked=int(np.count_nonzero(finite)),
        worst_margin=_worst(STOP_TOL - speed[idx]) if idx.size else float("nan"),
        k=bad,
        value=speed[bad],
        bound=np.full(bad.size, STOP_TOL),
        link=("",) * bad.size,
        human=("",) * bad.size,
        detail=tuple(
            (
                f"human unknown from t = {onset[k]:.4g} s, inside the period held from this sample"
                if known[k]
                else "human unknown (tracking gap or outside the recording)"
            )
            + f"; max |u| = {speed[k]:.3g} rad/s, alpha = {alpha[k]:.3g}"
            for k in bad
        ),
    )


def log_consistency(
    t: np.ndarray,
    s: np.ndarray,
    alpha: np.ndarray,
    q: np.ndarray,
    u: np.ndarray,
    s_next_expected: np.ndarray,
    dt: float,
    nonfinite_columns: list[tuple[int, str]],
    joint_names: tuple[str, ...],
) -> Finding:
    """The log is a consistent Euler integration of its own commands at a constant period.

    Sample ``k + 1`` is checked against sample ``k``: ``t_{k+1} - t_k = dt``,
    ``q_{k+1} = q_k + dt u_k`` per joint, ``s_{k+1}`` equal to one of the candidates
    ``s_next_expected[k]`` (the integrations of ``sdot = alpha_k sdot_hat(s)`` over ``dt``
    the verifier accepts: ``Timing.advance``, exact, and the explicit Euler step
    ``min(s_max, s_k + dt alpha_k sdot_hat(s_k))`` of docs/design.md#nmpc); every sample:
    ``alpha`` in ``[0, 1]`` and no non-finite value in a required column. The violation is
    reported at sample ``k + 1`` (where the inconsistency shows). Value = residual [s, rad or
    m: see detail], bound = its tolerance.

    Args:
        t, s, alpha: (K,) time [s], path parameter [m], scaling [-].
        q, u: (K, n) joints [rad] and commands [rad/s].
        s_next_expected: (K, c) accepted values of ``s_{k+1}`` given sample ``k`` [m].
        dt: control period [s].
        nonfinite_columns: ``(k, column)`` of every non-finite or missing required cell.
        joint_names: n joint names.
    """
    K = t.size
    ks: list[int] = []
    values: list[float] = []
    bounds: list[float] = []
    links: list[str] = []
    details: list[str] = []
    margins: list[np.ndarray] = []

    def add(k: int, value: float, bound: float, link: str, detail: str) -> None:
        ks.append(int(k))
        values.append(float(value))
        bounds.append(bound)
        links.append(link)
        details.append(detail)

    for k, column in nonfinite_columns:
        add(k, np.inf, 0.0, "", f"non-finite or missing value in column {column}")
    if K >= 2:
        step_t = np.abs(np.diff(t) - dt)
        step_q = np.abs(q[1:] - (q[:-1] + dt * u[:-1]))
        step_s = np.min(np.abs(s[1:, None] - s_next_expected[:-1]), axis=1)
        for residual, tol in ((step_t, LOG_T_TOL), (step_s, LOG_S_TOL)):
            margins.append(tol - residual[np.isfinite(residual)])
        margins.append((LOG_Q_TOL - step_q[np.isfinite(step_q)]).ravel())
        for k in np.flatnonzero(step_t > LOG_T_TOL):
            add(
                k + 1,
                step_t[k],
                LOG_T_TOL,
                "",
                f"time step {t[k + 1] - t[k]:.9g} s, expected dt = {dt:.9g} s "
                "(dropped, repeated or reordered row?)",
            )
        kk, jj = np.nonzero(step_q > LOG_Q_TOL)
        for k, j in zip(kk, jj, strict=True):
            add(
                k + 1,
                step_q[k, j],
                LOG_Q_TOL,
                joint_names[j],
                f"q_(k+1) - (q_k + dt u_k) = {q[k + 1, j] - q[k, j] - dt * u[k, j]:.3g} rad",
            )
        for k in np.flatnonzero(step_s > LOG_S_TOL):
            add(
                k + 1,
                step_s[k],
                LOG_S_TOL,
                "",
                f"s_(k+1) = {s[k + 1]:.9g} m, but the step of sdot = alpha sdot_hat(s) "
                f"from s_k = {s[k]:.9g} m gives {s_next_expected[k, 0]:.9g} m",
            )
    with np.errstate(invalid="ignore"):
        out = np.maximum(-alpha, alpha - 1.0)
    margins.append(ALPHA_TOL - out[np.isfinite(out)])
    for k in np.flatnonzero(out > ALPHA_TOL):
        add(k, out[k], ALPHA_TOL, "", f"alpha = {alpha[k]:.9g} outside [0, 1]")
    order = np.argsort(np.array(ks, dtype=int), kind="stable")
    all_margins = np.concatenate(margins) if margins else np.zeros(0)
    worst = _worst(all_margins)
    if nonfinite_columns:
        worst = float("-inf")
    return Finding(
        name="log_consistency",
        unit="",
        samples_checked=int(K),
        worst_margin=worst,
        k=np.array(ks, dtype=int)[order],
        value=np.array(values, dtype=float)[order],
        bound=np.array(bounds, dtype=float)[order],
        link=tuple(links[i] for i in order),
        human=("",) * len(ks),
        detail=tuple(details[i] for i in order),
    )
