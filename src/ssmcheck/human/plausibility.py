"""Physical plausibility of a human trace: refuse the impossible, never smooth it into credit.

Called by the trace loaders (:func:`ssmcheck.human.files.read_human_file`) on every trace in
the cell frame:

* **Refused** (:class:`~ssmcheck.errors.HumanTraceError`, exit 2), naming the file, the likely
  unit and the fix: a coordinate farther than :data:`MAX_EXTENT` from the cell origin (no
  robot cell is that large: millimetres or centimetres read as metres), or a segment endpoint
  faster than :data:`MAX_SPEED` for at least :data:`SUSTAIN` (no person moves like that).
* **Single-frame jumps become gaps**: a frame whose endpoint leaves and returns faster than
  :data:`JUMP_SPEED` while its two neighbours agree (a marker swap, a keypoint glitch) is
  marked untracked for that segment, so the gap policy bridges it conservatively (radius grown
  at ``v_h_max``) instead of a velocity estimate averaging the glitch in. The frames changed
  are listed in the trace's ``notes``.

A person faster than the cell's assumed ``v_h_max`` is not refused here (the cell's value is
not known to a loader); the verifier reports it as the failed check ``human_speed``.
"""

from __future__ import annotations

import numpy as np

from ssmcheck.errors import HumanTraceError

__all__ = ["JUMP_SPEED", "MAX_EXTENT", "MAX_SPEED", "SUSTAIN", "screen"]

MAX_EXTENT = 20.0  # [m] farthest plausible coordinate from the cell origin
MAX_SPEED = 10.0  # [m/s] no body segment moves faster for SUSTAIN
SUSTAIN = 0.05  # [s]
JUMP_SPEED = 5.0  # [m/s] in-and-out speed of a single-frame glitch


def _likely_unit(scale: float) -> str:
    """The unit that would bring a length ``scale`` [file units] into a cell's range."""
    for unit, factor in (("millimetres", 1000.0), ("centimetres", 100.0)):
        if scale / factor <= MAX_EXTENT:
            return f"{unit} (divide by {factor:g})"
    return "not metres"


def screen(trace, *, file=None):
    """Refuse an impossible trace; return it with single-frame jumps turned into gaps.

    Args:
        trace: a :class:`~ssmcheck.human.HumanTrace` in the cell frame [m].
        file: the file it came from (for messages).

    Returns:
        The same trace, or a copy with the jump frames untracked; ``notes`` (tuple of str)
        says what was changed.

    Raises:
        HumanTraceError: extent beyond :data:`MAX_EXTENT` or a sustained speed beyond
            :data:`MAX_SPEED`.
    """
    from ssmcheck.human.trace import HumanTrace

    if not trace.segments or trace.t.size < 2:
        return trace
    X = np.concatenate([trace.p0, trace.p1], axis=2)  # (K, S, 6) [m]
    with np.errstate(invalid="ignore"):
        far = np.nanmax(np.abs(X)) if np.isfinite(X).any() else 0.0
    if far > MAX_EXTENT:
        j = int(np.nanargmax(np.nanmax(np.abs(X), axis=(0, 2))))
        raise HumanTraceError(
            f"segment {trace.segments[j]} reaches {far:.4g} m from the cell origin, beyond "
            f"any cell ({MAX_EXTENT:g} m): the coordinates are likely {_likely_unit(far)}",
            file=file,
            field=trace.segments[j],
            fix="write the trace in metres (canonical CSV) or give the transform that maps it "
            "into the cell",
        )
    dt = np.diff(trace.t)[:, None]
    step = np.diff(X, axis=0)
    speed = np.maximum(
        np.linalg.norm(step[..., :3], axis=-1), np.linalg.norm(step[..., 3:], axis=-1)
    ) / np.maximum(dt, 1e-12)  # (K-1, S) [m/s], NaN across untracked frames
    _refuse_sustained(trace, speed, dt[:, 0], file)
    jumps = _single_frame_jumps(speed, X, trace.t)
    if not jumps.any():
        return trace
    p0, p1 = np.array(trace.p0), np.array(trace.p1)
    p0[jumps] = np.nan
    p1[jumps] = np.nan
    out = HumanTrace(trace.t, trace.segments, p0, p1, trace.radius, source=trace.source)
    k, s = np.nonzero(jumps)
    places = [f"{trace.segments[b]} at t = {trace.t[a]:.3f} s" for a, b in zip(k, s, strict=True)]
    shown = ", ".join(places[:5]) + (", ..." if len(places) > 5 else "")
    note = (
        f"{len(k)} single-frame jump(s) faster than {JUMP_SPEED:g} m/s in and out "
        f"(marker swap or keypoint glitch) treated as tracking gaps: {shown}"
    )
    object.__setattr__(out, "notes", (*getattr(trace, "notes", ()), note))
    return out


def _refuse_sustained(trace, speed: np.ndarray, dt: np.ndarray, file) -> None:
    """Raise when an endpoint moves faster than MAX_SPEED over SUSTAIN or longer."""
    fast = np.where(np.isnan(speed), False, speed > MAX_SPEED)
    for s in np.flatnonzero(fast.any(axis=0)):
        run = 0.0
        for k in range(fast.shape[0]):
            run = run + dt[k] if fast[k, s] else 0.0
            if run >= SUSTAIN - 1e-12:
                top = float(np.nanmax(speed[:, s]))
                raise HumanTraceError(
                    f"segment {trace.segments[s]} moves faster than {MAX_SPEED:g} m/s for "
                    f"{run:.3g} s from t = {trace.t[k + 1] - run:.3f} s (up to {top:.4g} m/s): "
                    f"the coordinates are likely {_likely_unit(top)}, or the times are not "
                    "in seconds",
                    file=file,
                    field=trace.segments[s],
                    fix="write positions in metres and times in seconds",
                )


def _single_frame_jumps(speed: np.ndarray, X: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(K, S) frames that jump out and back faster than JUMP_SPEED, neighbours consistent."""
    K = X.shape[0]
    out = np.zeros(X.shape[:2], dtype=bool)
    if K < 3:
        return out
    into, away = speed[:-1], speed[1:]  # at frames 1..K-2
    across = X[2:] - X[:-2]
    span = (t[2:] - t[:-2])[:, None]
    through = (
        np.maximum(
            np.linalg.norm(across[..., :3], axis=-1), np.linalg.norm(across[..., 3:], axis=-1)
        )
        / span
    )
    with np.errstate(invalid="ignore"):
        jump = (into > JUMP_SPEED) & (away > JUMP_SPEED) & (through <= JUMP_SPEED)
    out[1:-1] = np.where(np.isnan(into) | np.isnan(away) | np.isnan(through), False, jump)
    return out
