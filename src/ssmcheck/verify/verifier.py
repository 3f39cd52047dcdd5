"""``verify_run``: check every sample of a run against the original inputs.

What is checked: docs/design.md#verification.

The verifier trusts nothing the simulator computed. It reloads the inputs
(:mod:`.inputs`), recomputes kinematics with pinocchio (:mod:`.kinematics`), robot and human
capsules, closest points with its own segment routine (:mod:`.segments`), and checks at every
sample eq. (6) on every robot capsule x human capsule pair (:mod:`.ssm_check`), the path, the
progress, the joint limits, the consistency of the log and "human unknown => robot stopped"
(:mod:`.checks`). Logged ``d``, ``v_max`` and ``v_rh`` columns are never read.

Long tracking gaps. A causal controller (:meth:`ssmcheck.human.HumanTrace.measure`) can only
know that a gap is longer than ``max_bridge`` at ``t_last + max_bridge + sensor_latency``
(``t_last`` the last observation); it stops at its next control instant, and the command of
its previous instant is held until then, up to one period ``dt`` longer. The human is
therefore sampled with ``grace = sensor_latency + dt`` (the cell's
``sensor_latency`` from the run metadata, the run's ``dt``): for the first
``max_bridge + grace`` after ``t_last`` the segment is a *reach region*, held at its last
observation with its radius grown by ``v_h_max (t - t_last)`` (everywhere the person can have
got to), and only after that is the human unknown (``human_unknown_stopped``). Eq. (6) against
a reach region takes the human approach speed ``v_h = v_h_max`` (at least ``v_h_constant`` in
``constant`` mode), whatever the last measured velocity: the person's speed is not observed
and may be anything up to ``v_h_max`` in any direction, so only that bound is conservative.
(The controller gets less from ``measure``: the radius grown by ``v_h_max`` times the
*delayed* staleness and the last measured velocity; it has to be robust to the difference,
as it has to be to its constant-velocity prediction of a tracked person.) Bridged (short)
gaps are unchanged: chord velocity, radius grown by ``v_h_max`` times the gap's duration.

Verdict: FAIL when any check found a violation; otherwise INCOMPLETE when the run's status is
not ``complete`` or the final ``s`` is short of ``s_max`` by more than 1e-6 m; otherwise PASS.
A run that cannot be verified (unreadable, zero samples, inputs missing or changed, another
robot) raises :class:`~ssmcheck.errors.RunFileError` (or the input's own
:class:`~ssmcheck.errors.InputError`); :func:`error_result` turns such an error into an ERROR
result for reports.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from ssmcheck.errors import RunFileError, SsmcheckError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.iso15066.ssm import SsmParameters
from ssmcheck.sim.run_file import Run, read_run, required_columns
from ssmcheck.verify import checks as C
from ssmcheck.verify.between import (
    MAX_DEPTH,
    BetweenResult,
    check_between_samples,
    unknown_onsets,
)
from ssmcheck.verify.inputs import VerifierInputs, load_inputs
from ssmcheck.verify.kinematics import RunKinematics, run_kinematics
from ssmcheck.verify.result import (
    CHECKS,
    SLOWED_ALPHA,
    CheckOutcome,
    Series,
    Summary,
    Verdict,
    VerificationResult,
    Violation,
)
from ssmcheck.verify.ssm_check import RobotCapsules, SsmEvaluation, evaluate_ssm

__all__ = [
    "COMPLETE_TOL",
    "MAX_LISTED",
    "error_result",
    "evaluate_pairs",
    "reach_parameters",
    "verify_loaded",
    "verify_run",
]

COMPLETE_TOL = 1e-6  # [m] final s within a micrometre of s_max counts as complete
MAX_LISTED = 10_000  # violations listed per check (all are counted; the worst is always listed)


def verify_run(
    path: str | Path, *, allow_changed_inputs: bool = False, requirement=None
) -> VerificationResult:
    """Verify a run file against the inputs it names.

    Args:
        path: the run (Parquet) written by ``ssmcheck simulate``.
        allow_changed_inputs: accept input files whose SHA-256 differs from the recorded one
            (reported in ``messages``) instead of refusing them.
        requirement: the declared :class:`~ssmcheck.requirement.Requirement` (from
            ``--project`` or ``--cell``); None: the run is checked against its own declared
            parameters, and every report says so.

    Returns:
        The verification result (PASS, FAIL or INCOMPLETE).

    Raises:
        RunFileError: the run is unreadable, has zero samples, names inputs that are missing
            or changed, is of another robot, or logged other capsules.
        InputError: an input file is itself invalid.
    """
    run = read_run(Path(path))
    if len(run.table) == 0:
        raise RunFileError(
            "the run has zero samples; nothing can be verified",
            file=path,
            fix="re-create it with `ssmcheck simulate`",
        )
    inputs = load_inputs(run, allow_changed_inputs=allow_changed_inputs, requirement=requirement)
    return verify_loaded(inputs)


def error_result(path: str | Path, error: SsmcheckError, scenario: str = "") -> VerificationResult:
    """An ERROR result for a run that could not be verified (for reports)."""
    return VerificationResult(
        run_path=str(path),
        scenario=scenario or Path(path).stem,
        controller="",
        verdict=Verdict.ERROR,
        checks=(),
        violations=(),
        summary=None,
        messages=(str(error),),
    )


def _column(run: Run, name: str) -> np.ndarray:
    try:
        return run.table[name].to_numpy(dtype=float, na_value=np.nan)
    except (TypeError, ValueError) as error:
        raise RunFileError(
            f"column {name} is not numeric ({type(error).__name__})",
            file=run.source,
            field=name,
            fix="the file is not a valid ssmcheck run",
        ) from error


def _nonfinite_cells(run: Run, numeric: dict[str, np.ndarray]) -> list[tuple[int, str]]:
    cells = []
    for name, values in numeric.items():
        for k in np.flatnonzero(~np.isfinite(values)):
            cells.append((int(k), name))
    status = run.table["solver_status"]
    for k in np.flatnonzero(status.isna().to_numpy()):
        cells.append((int(k), "solver_status"))
    return sorted(cells)


def _robot_capsules(inputs: VerifierInputs) -> tuple[RobotCapsules, tuple[int, ...]]:
    capsules = inputs.robot.capsules
    joint_ids = tuple(sorted({c.joint_id for c in capsules}))
    index = {j: i for i, j in enumerate(joint_ids)}
    arrays = RobotCapsules(
        labels=inputs.capsule_labels,
        joint_index=np.array([index[c.joint_id] for c in capsules], dtype=int),
        p0=np.array([c.p0 for c in capsules], dtype=float).reshape(-1, 3),
        p1=np.array([c.p1 for c in capsules], dtype=float).reshape(-1, 3),
        radius=np.array([c.radius for c in capsules], dtype=float),
    )
    return arrays, joint_ids


def reach_parameters(params: SsmParameters, v_h_max: float) -> SsmParameters:
    """Eq. (6) constants for pairs with a reach region: human approach speed ``v_h_max`` [m/s].

    In ``constant`` mode the larger of ``v_h_constant`` and ``v_h_max``; with ``v_h_max = 0``
    the person cannot move and the region's zero velocity gives ``v_h = 0`` in either mode.
    """
    v_h = max(v_h_max, params.v_h_constant if params.v_h_mode == "constant" else 0.0)
    if v_h <= 0.0:
        return params
    return dataclasses.replace(params, v_h_mode="constant", v_h_constant=v_h)


def evaluate_pairs(
    kin: RunKinematics,
    capsules: RobotCapsules,
    human,
    checked: np.ndarray,
    params: SsmParameters,
    reach_params: SsmParameters,
) -> SsmEvaluation:
    """Eq. (6) on every pair, with ``reach_params`` for the pairs whose human capsule is a
    reach region (``human.reach``) and ``params`` for all others.

    Without reach regions this is one :func:`evaluate_ssm`. Otherwise the segments that are a
    reach region somewhere are evaluated on their own (once at the samples where they are one,
    once elsewhere), the others together, and the parts are reduced as :func:`evaluate_ssm`
    reduces over human capsules: smallest separation, worst-margin pair (ties go to the first
    part), violations ordered by (sample, robot capsule, human capsule).
    """
    reach = np.asarray(human.reach, dtype=bool) & checked[:, None]

    def part(cols: np.ndarray, rows: np.ndarray, p: SsmParameters) -> tuple:
        arrays = (human.p0, human.p1, human.radius, human.v0, human.v1)
        return cols, evaluate_ssm(kin, capsules, *(x[:, cols] for x in arrays), rows, p)

    every = np.arange(reach.shape[1])
    if not reach.any():
        return part(every, checked, params)[1]
    held = reach.any(axis=0)
    parts = [part(every[~held], checked, params)] if (~held).any() else []
    for j in every[held]:
        parts.append(part(np.array([j]), checked & ~reach[:, j], params))
        parts.append(part(np.array([j]), reach[:, j], reach_params))
    K, R = kin.origin.shape[0], len(capsules.labels)
    rows = np.stack([ev.checked for _, ev in parts])[:, :, None]  # (P, K, 1)
    distance = np.min(np.where(rows, [ev.distance for _, ev in parts], np.inf), axis=0)
    key = np.stack([np.where(np.isnan(ev.margin), -np.inf, ev.margin) for _, ev in parts])
    best = np.argmin(np.where(rows, key, np.inf), axis=0)  # (K, R) part of the worst pair

    def pick(per_part: list[np.ndarray]) -> np.ndarray:
        return np.take_along_axis(np.stack(per_part), best[None], axis=0)[0]

    worst_h = pick([np.where(ev.worst_human >= 0, cols[ev.worst_human], -1) for cols, ev in parts])
    margin, v_max, v_rh = (
        pick([getattr(ev, x) for _, ev in parts]) for x in ("margin", "v_max", "v_rh")
    )
    none = ~np.broadcast_to(checked[:, None], (K, R))
    for x in (distance, margin, v_max, v_rh):
        x[none] = np.nan
    worst_h[none] = -1
    found = [
        np.column_stack([ev.violations[:, :2], cols[ev.violations[:, 2]]]) for cols, ev in parts
    ]
    violations = np.concatenate(found).astype(int)
    values = np.concatenate([ev.violation_values for _, ev in parts])
    order = np.lexsort((violations[:, 2], violations[:, 1], violations[:, 0]))
    per_sample = (
        np.where(np.isnan(distance), np.inf, distance).min(axis=1) if R else np.full(K, np.inf)
    )
    return SsmEvaluation(
        checked=checked,
        distance=distance,
        margin=margin,
        v_max=v_max,
        v_rh=v_rh,
        worst_human=worst_h,
        violations=violations[order],
        violation_values=values[order],
        forms_disagree=sum(ev.forms_disagree for _, ev in parts),
        closest_sample=int(np.argmin(per_sample)) if np.isfinite(per_sample).any() else -1,
        robot_segments=parts[0][1].robot_segments,
    )


def _human_speed(human, known, segments, v_h_max: float) -> C.Finding:
    """Every tracked endpoint no faster than ``v_h_max`` [m/s] at the checked samples (the
    velocity model of the ssm check; reach regions excluded: their speed is not observed)."""
    rows = np.flatnonzero(known)
    if not segments:
        return C.Finding("human_speed", "m/s", int(rows.size), float("nan"))
    speed = np.maximum(
        np.linalg.norm(human.v0[rows], axis=-1), np.linalg.norm(human.v1[rows], axis=-1)
    )
    speed = np.where(np.asarray(human.reach)[rows], 0.0, speed)  # (n, S) [m/s]
    kk, jj = np.nonzero(speed > v_h_max)
    values = speed[kk, jj]
    return C.Finding(
        name="human_speed",
        unit="m/s",
        samples_checked=int(rows.size),
        worst_margin=float(v_h_max - speed.max()) if speed.size else float("nan"),
        k=rows[kk],
        value=values,
        bound=np.full(kk.size, v_h_max),
        link=("",) * kk.size,
        human=tuple(segments[j] for j in jj),
        detail=tuple(
            f"human faster than assumed: {segments[j]} at {x:.3g} m/s > v_h_max = {v_h_max:g} m/s"
            for j, x in zip(jj, values, strict=True)
        ),
    )


def _unknown_inside(inputs, t, known, finite, dt) -> np.ndarray:
    """(K,) time [s] at which the human becomes unknown inside the period held from sample k
    (known at ``t_k``), NaN where it does not."""
    from ssmcheck.human.gaps import TIME_EPS

    onsets = unknown_onsets(inputs.human, inputs.policy, inputs.gap_grace)
    out = np.full(t.size, np.nan)
    if not inputs.human.segments or t.size < 2:
        return out
    j = np.searchsorted(onsets, t - TIME_EPS, side="left")
    has = j < onsets.size
    first = onsets[np.minimum(j, onsets.size - 1)]
    inside = has & (first < t + dt - TIME_EPS) & known & finite
    inside[-1] = False  # the last row holds no command
    out[inside] = first[inside]
    return out


def _between_finding(
    inputs, robot, joint_ids, capsules, t, q, u, finite, human, onset, dt, segments
) -> tuple[BetweenResult, C.Finding]:
    """The continuous-time SSM check over every period with the robot moving and the human
    known throughout."""
    from ssmcheck.verify.fk import BatchFk, supports

    K = t.size
    known = np.asarray(human.known, bool)
    moving = np.any(u != 0.0, axis=1) if u.shape[1] else np.zeros(K, bool)
    ok = np.zeros(K, dtype=bool)  # periods examined; stopped ones hold trivially (v_rh = 0)
    if K >= 2:
        ok[:-1] = finite[:-1] & finite[1:] & known[:-1] & known[1:]
    ok &= np.isnan(onset)
    periods = np.flatnonzero(ok & moving)
    if not supports(robot.model):
        raise RunFileError(
            "the continuous-time check supports robots with revolute joints only",
            file=inputs.run.source,
            field="metadata.robot",
        )
    result = check_between_samples(
        fk=BatchFk.from_model(robot.model),
        joint_ids=joint_ids,
        capsules=capsules,
        human=inputs.human,
        policy=inputs.policy,
        grace=inputs.gap_grace,
        params=inputs.params,
        reach_params=reach_parameters(inputs.params, inputs.policy.v_h_max),
        t=t,
        q=q,
        u=u,
        periods=periods,
        dt=dt,
    )
    tol_v = inputs.params.tol_v

    def detail(x: int) -> str:
        if not result.certified[x]:
            return (
                f"held command of the period from t = {t[result.k[x]]:.6g} s not certified: "
                f"g = v_rh - v_max "
                f"may reach {result.value[x] - result.bound[x] + tol_v:.4g} m/s"
            )
        return (
            f"held command of the period from t = {t[result.k[x]]:.6g} s, worst at "
            f"t = {result.t[x]:.6g} s: v_rh = {result.value[x]:.4g} m/s, "
            f"v_max = {result.bound[x] - tol_v:.4g} m/s"
        )

    n = result.k.size
    finding = C.Finding(
        name="ssm_between_samples",
        unit="m/s",
        samples_checked=int(np.count_nonzero(ok)),
        worst_margin=result.worst_margin,
        k=result.k,
        value=result.value,
        bound=result.bound,
        link=tuple(capsules.labels[i] for i in result.robot),
        human=tuple(segments[j] for j in result.human) if n else (),
        detail=detail,
        t=result.t,
    )
    return result, finding


def _ssm_finding(
    ev: SsmEvaluation, labels: tuple[str, ...], segments: tuple[str, ...], tol_v: float
) -> C.Finding:
    k, i, j = ev.violations.T if ev.violations.size else (np.zeros(0, dtype=int),) * 3
    v_rh, v_max, d, v_h = ev.violation_values.T if ev.violation_values.size else (np.zeros(0),) * 4
    margins = ev.margin[ev.checked]

    def detail(x: int) -> str:
        return (
            f"d = {d[x]:.4g} m, v_h = {v_h[x]:.4g} m/s, v_max = {v_max[x]:.4g} m/s, "
            f"v_rh = {v_rh[x]:.4g} m/s"
        )

    return C.Finding(
        name="ssm",
        unit="m/s",
        samples_checked=int(np.count_nonzero(ev.checked)),
        worst_margin=float(np.nanmin(margins)) if np.isfinite(margins).any() else float("nan"),
        k=k,
        value=v_rh,
        bound=v_max + tol_v,
        link=tuple(labels[x] for x in i),
        human=tuple(segments[x] for x in j),
        detail=detail,
    )


def _outcome(f: C.Finding, t: np.ndarray) -> tuple[CheckOutcome, list[Violation], int]:
    """CheckOutcome of a finding, its listed violations and how many were not listed.

    The first :data:`MAX_LISTED` violations in time are listed, and the worst one always.
    """
    n = int(f.k.size)
    margins = f.bound - f.value
    describe = f.detail if callable(f.detail) else f.detail.__getitem__
    worst_index = int(np.argmin(np.where(np.isnan(margins), -np.inf, margins))) if n else -1
    chosen = list(range(min(n, MAX_LISTED)))
    if worst_index >= MAX_LISTED:
        chosen.append(worst_index)
    listed = [
        Violation(
            check=f.name,
            t=float(t[f.k[x]] if f.t is None else f.t[x]),
            value=float(f.value[x]),
            bound=float(f.bound[x]),
            margin=float(margins[x]),
            link=f.link[x],
            human_segment=f.human[x],
            detail=describe(x),
        )
        for x in chosen
    ]
    worst = listed[chosen.index(worst_index)] if n else None
    outcome = CheckOutcome(
        name=f.name,
        samples_checked=f.samples_checked,
        violations=n,
        worst_margin=float(worst.margin) if worst is not None else float(f.worst_margin),
        worst=worst,
        unit=f.unit,
    )
    return outcome, listed, n - len(listed)


def _path_findings(
    inputs: VerifierInputs, s_eval: np.ndarray, kin: RunKinematics, finite: np.ndarray
) -> tuple[np.ndarray, np.ndarray, list[C.Finding]]:
    """Desired positions, position errors and the path checks (position, orientation for
    pose tasks, distance to the curve)."""
    path = inputs.trajectory.path
    tol_p, tol_o = inputs.tolerances["tol_p"], inputs.tolerances["tol_o"]
    desired = np.asarray(path.position(s_eval), dtype=float)
    path_error = np.linalg.norm(desired - kin.ee_position, axis=1)
    path_error[~finite] = np.nan
    findings = [
        C.upper_bound_check(
            "path_position", "m", path_error, tol_p, finite, "|x_des(s) - FK(q)| = {value:.4g} m"
        )
    ]
    if path.kind == "pose":
        angle = C.rotation_angle(np.asarray(path.orientation(s_eval), float), kin.ee_rotation)
        findings.append(
            C.upper_bound_check(
                "path_orientation",
                "rad",
                angle,
                tol_o,
                finite,
                "angle(R_des(s)^T R(q)) = {value:.4g} rad",
            )
        )
    curve = np.full(s_eval.size, np.nan)
    if finite.any():
        curve[finite] = path.distance_to_curve(kin.ee_position[finite])
    findings.append(
        C.upper_bound_check(
            "path_curve_distance",
            "m",
            curve,
            tol_p,
            finite,
            "distance of the EE to the path curve = {value:.4g} m",
        )
    )
    return desired, path_error, findings


def _motion_findings(inputs, t, s, s_eval, alpha, q, u, finite, nonfinite) -> list[C.Finding]:
    """Progress, joint limits and log consistency."""
    robot, timing = inputs.robot, inputs.trajectory.timing
    dt = float(inputs.run.metadata.dt)
    s_max = float(inputs.trajectory.path.length)
    sdot_hat = np.asarray(timing.sdot_hat(s_eval), dtype=float)
    with np.errstate(invalid="ignore"):
        s_next = np.column_stack(
            [
                np.where(finite, timing.advance(s_eval, np.where(finite, alpha, 0.0), dt), np.nan),
                np.minimum(s_max, s + dt * alpha * sdot_hat),
            ]
        )
    return [
        C.s_monotonic(s, s_max, finite),
        C.joint_position_limits(q, robot.q_min, robot.q_max, finite, robot.joint_names),
        C.joint_velocity_limits(u, robot.qdot_max, finite, robot.joint_names),
        C.log_consistency(t, s, alpha, q, u, s_next, dt, nonfinite, robot.joint_names),
    ]


def verify_loaded(inputs: VerifierInputs) -> VerificationResult:
    """Verify a run whose inputs are already loaded and checked (see :func:`verify_run`)."""
    run, meta, robot = inputs.run, inputs.run.metadata, inputs.robot
    path_model = inputs.trajectory.path
    timing = inputs.trajectory.timing
    s_max = float(path_model.length)
    dt = float(meta.dt)
    joints = tuple(meta.joint_names)

    numeric = {c: _column(run, c) for c in required_columns(list(joints)) if c != "solver_status"}
    t, s, alpha = numeric["t"], numeric["s"], numeric["alpha"]
    q = np.column_stack([numeric[f"q.{j}"] for j in joints])
    u = np.column_stack([numeric[f"u.{j}"] for j in joints])
    nonfinite = _nonfinite_cells(run, numeric)
    finite = (
        np.isfinite(t)
        & np.isfinite(s)
        & np.isfinite(alpha)
        & np.all(np.isfinite(q), axis=1)
        & np.all(np.isfinite(u), axis=1)
    )

    capsules, joint_ids = _robot_capsules(inputs)
    kin = run_kinematics(robot.model, robot.task_frame_id, q, u, joint_ids)

    s_eval = np.clip(np.where(np.isfinite(s), s, 0.0), 0.0, s_max)
    desired, path_error, findings = _path_findings(inputs, s_eval, kin, finite)

    # human
    t_eval = np.where(np.isfinite(t), t, np.nanmin(t) if np.isfinite(t).any() else 0.0)
    human = inputs.human.sample(t_eval, inputs.policy, grace=inputs.gap_grace)
    known = np.asarray(human.known, dtype=bool) & finite
    ev = evaluate_pairs(
        kin,
        capsules,
        human,
        known,
        inputs.params,
        reach_parameters(inputs.params, inputs.policy.v_h_max),
    )
    segments = tuple(inputs.human.segments)
    findings.append(_ssm_finding(ev, capsules.labels, segments, inputs.params.tol_v))
    onset = _unknown_inside(inputs, t, np.asarray(human.known, bool), finite, dt)
    findings.append(C.human_unknown_stopped(u, alpha, np.asarray(human.known, bool), finite, onset))
    findings.append(_human_speed(human, known, segments, inputs.policy.v_h_max))
    between, between_finding = _between_finding(
        inputs, robot, joint_ids, capsules, t, q, u, finite, human, onset, dt, segments
    )
    findings.append(between_finding)

    findings += _motion_findings(inputs, t, s, s_eval, alpha, q, u, finite, nonfinite)
    findings += _declared_findings(inputs, dt)

    order = {name: i for i, name in enumerate(CHECKS)}
    findings.sort(key=lambda f: order[f.name])
    outcomes, violations, messages = [], [], list(inputs.messages)
    messages += list(getattr(inputs.human, "notes", ()))
    if inputs.human.segments and np.isfinite(t).any() and np.nanmax(t) > inputs.human.t[-1]:
        messages.append(
            f"the human recording ends at t = {inputs.human.t[-1]:.3f} s, before the run "
            f"(t = {np.nanmax(t):.3f} s): after it the person is unknown, so only a stopped "
            "robot passes"
        )
    for f in findings:
        outcome, listed, hidden = _outcome(f, t)
        outcomes.append(outcome)
        violations.extend(listed)
        if hidden:
            messages.append(
                f"{f.name}: {outcome.violations} violations, the first {MAX_LISTED} in time "
                "and the worst are listed"
            )
    violations.sort(key=lambda v: (v.t, order[v.check]))
    if ev.forms_disagree:
        messages.append(
            f"internal cross-check: eq. (6) and its forward form disagreed on {ev.forms_disagree} "
            "pair(s); the pair counts as violated when either form says so"
        )
    reach_time = float(np.count_nonzero(np.asarray(human.reach).any(axis=1) & known)) * dt
    if reach_time > 0:
        messages.append(
            f"long tracking gap: for {reach_time:.3g} s of the run a human segment was checked "
            f"as the region reachable since its last observation (radius grown and approach "
            f"speed taken at v_h_max = {inputs.policy.v_h_max:g} m/s, for up to max_bridge + "
            f"sensor latency + dt = {inputs.policy.max_bridge + inputs.gap_grace:.3g} s)"
        )
    if between.uncertified:
        messages.append(
            f"ssm_between_samples: {between.uncertified} period(s) could not be certified "
            f"within {2**MAX_DEPTH} sub-intervals (counted as violations)"
        )
    unknown_time = float(np.count_nonzero(~np.asarray(human.known, bool) & finite)) * dt
    if unknown_time > 0:
        messages.append(
            f"human unknown (long tracking gap or outside the recording) for "
            f"{unknown_time:.3g} s of the run"
        )

    final_s = s[-1]
    complete = (
        meta.status == "complete" and np.isfinite(final_s) and final_s >= s_max - COMPLETE_TOL
    )
    if any(o.violations for o in outcomes):
        verdict = Verdict.FAIL
    elif not complete:
        verdict = Verdict.INCOMPLETE
        messages.append(
            f"task not finished: status {excerpt(meta.status)}, final s = {final_s:.6g} m of "
            f"s_max = {s_max:.6g} m"
        )
    else:
        verdict = Verdict.PASS

    summary = _summary(t, s, alpha, u, finite, ev, path_error, s_max, dt, timing)
    series = _series(t, s, alpha, kin, desired, path_error, ev, capsules, human, segments)
    return VerificationResult(
        run_path=str(run.source) if run.source is not None else "",
        scenario=meta.scenario or (run.source.stem if run.source is not None else ""),
        controller=meta.controller,
        verdict=verdict,
        checks=tuple(outcomes),
        violations=tuple(violations),
        summary=summary,
        series=series,
        messages=tuple(messages),
        inputs=dict(inputs.files),
        tolerances=dict(inputs.tolerances),
        basis=_basis(inputs),
        parameters=tuple(_parameters(inputs)),
    )


def _parameters(inputs: VerifierInputs) -> list[tuple[str, str]]:
    from ssmcheck.requirement import declared_parameters

    return declared_parameters(inputs.cell.model_dump(mode="json"), inputs.tolerances)


def _basis(inputs: VerifierInputs) -> str:
    """One sentence: what the run was checked against."""
    if inputs.requirement is not None:
        return f"checked against the requirement declared in {inputs.requirement.source}"
    return (
        "checked against its own declared parameters (the run's metadata), not against a "
        "project or cell file: pass --project or --cell to verify against the requirement"
    )


def _declared_findings(inputs: VerifierInputs, dt: float) -> list[C.Finding]:
    """``requirements`` (with a requirement) and ``reaction_time``."""
    findings = []
    if inputs.requirement is not None:
        bad = list(inputs.mismatches)
        n = len(bad)
        findings.append(
            C.Finding(
                name="requirements",
                unit="",
                samples_checked=1,
                worst_margin=-1.0 if n else 0.0,
                k=np.zeros(n, dtype=int),
                value=np.full(n, np.nan),
                bound=np.full(n, np.nan),
                link=tuple(m.field for m in bad),
                human=("",) * n,
                detail=tuple(m.describe() for m in bad),
            )
        )
    cell = inputs.cell
    needed = float(cell.sensor_latency) + float(dt)
    T_r = float(cell.ssm.T_r)
    short = T_r + 1e-12 < needed
    findings.append(
        C.Finding(
            name="reaction_time",
            unit="s",
            samples_checked=1,
            worst_margin=T_r - needed,
            k=np.zeros(int(short), dtype=int),
            value=np.full(int(short), T_r),
            bound=np.full(int(short), needed),
            link=("",) * int(short),
            human=("",) * int(short),
            detail=(
                f"T_r = {T_r:g} s does not cover sensor latency {cell.sensor_latency:g} s + "
                f"one control period {dt:g} s = {needed:g} s",
            )
            * int(short),
        )
    )
    return findings


def _summary(t, s, alpha, u, finite, ev, path_error, s_max, dt, timing) -> Summary:
    K = t.size
    done = np.flatnonzero(finite & (s >= s_max - COMPLETE_TOL))
    k_done = int(done[0]) if done.size else K - 1
    execution_time = float(t[k_done] - t[0])
    active = np.arange(K) < k_done  # commands held before completion
    stopped = np.max(np.abs(u), axis=1) <= C.STOP_TOL if u.shape[1] else np.ones(K, bool)
    dist = ev.distance[ev.checked]
    margins = ev.margin[ev.checked]
    errors = path_error[finite]
    return Summary(
        samples=int(K),
        min_separation=float(np.nanmin(dist)) if np.isfinite(dist).any() else float("nan"),
        worst_ssm_margin=float(np.nanmin(margins)) if np.isfinite(margins).any() else float("nan"),
        worst_path_error=float(np.max(errors)) if errors.size else float("nan"),
        execution_time=execution_time,
        nominal_duration=float(timing.nominal_duration),
        time_scaled=float(np.count_nonzero(active & finite & (alpha < SLOWED_ALPHA)) * dt),
        time_stopped=float(np.count_nonzero(active & finite & stopped) * dt),
    )


def _series(t, s, alpha, kin, desired, path_error, ev, capsules, human, segments) -> Series:
    k = ev.closest_sample
    snapshot: dict = {}
    if k >= 0:
        snapshot = {
            "snapshot_t": float(t[k]),
            "robot_segments": ev.robot_segments[k].copy(),
            "robot_radii": capsules.radius.copy(),
            "human_segments": np.stack([human.p0[k], human.p1[k]], axis=1),
            "human_radii": np.array(human.radius[k], dtype=float),
            "human_labels": segments,
        }
    return Series(
        t=t,
        capsule_labels=capsules.labels,
        distance=ev.distance,
        v_max=ev.v_max,
        v_rh=ev.v_rh,
        alpha=alpha,
        s=s,
        ee_position=kin.ee_position,
        desired_position=desired,
        path_error=path_error,
        **snapshot,
    )
