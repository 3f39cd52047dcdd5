"""The human trace: body capsules over time, and the queries the verifier and controller make.

Two ways to ask where the human is:

- :meth:`HumanTrace.sample` (offline, the verifier): linear interpolation between frames, with
  velocities from a centred regression window over the recording (:mod:`.velocity`).
- :meth:`HumanTrace.measure` (causal, the controller): only frames stamped at or before
  ``t - latency`` are used (sample-and-hold of the newest one, backward velocities), followed
  by :func:`predict` (constant velocity) over the horizon.

Tracking gaps follow :class:`~ssmcheck.human.gaps.GapPolicy` (docs/design.md#verification).
When the human is unknown at a time (``known`` False), every capsule value at that time is NaN
and only a stopped robot is compliant. A causal controller only learns that a gap is long
``max_bridge`` plus its latency after the last observation; :meth:`HumanTrace.sample` takes a
``grace`` [s] for which a long gap is still a *reach region* (the capsule grown at
``v_h_max``) before the human becomes unknown. A trace with no segments means nobody is in
the cell: it is known (empty) at every time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.gaps import TIME_EPS, Gap, GapPolicy, find_gaps, last_tracked, next_tracked
from ssmcheck.human.skeleton import SEGMENT_NAME
from ssmcheck.human.velocity import VELOCITY_WINDOW, frame_velocities

__all__ = ["Gap", "GapPolicy", "HumanCapsules", "HumanTrace", "predict"]


def _frozen(array: npt.ArrayLike, dtype: type = float) -> np.ndarray:
    out: np.ndarray = np.array(array, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class HumanCapsules:
    """Human capsules at T query times (vectorised), in the cell frame.

    Attributes:
        t: (T,) query times [s] (for :meth:`HumanTrace.measure`: the stamp of the frame used).
        p0: (T, S, 3) first endpoints of the capsule segments [m].
        p1: (T, S, 3) second endpoints [m].
        radius: (T, S) radii [m], already grown for bridged gaps.
        v0: (T, S, 3) velocities of the first endpoints [m/s].
        v1: (T, S, 3) velocities of the second endpoints [m/s].
        known: (T,) False where the human is unknown (long gap, outside the recording): all
            values at that time are NaN and only a stopped robot is compliant.
        reach: (T, S) True where the capsule is a *reach region* (set only by
            :meth:`HumanTrace.sample`, inside the grace window of a long gap): the segment is
            held at its last observation, its radius grown by ``v_h_max (t - t_last)``, its
            velocity zero; the person's approach speed there is unknown and must be taken as
            ``v_h_max``. :meth:`HumanTrace.measure` sets it for a segment held over a short
            gap (causal: the controller cannot know where the person went). Default: False.
        growth: (T, S) rate [m/s] at which a reach region keeps growing with time:
            ``v_h_max`` where ``reach``, else 0; :func:`predict` grows the radius with it and a
            controller takes ``v_h >= growth``. Default: 0 everywhere.
        velocity_t: (T, S) time [s] at which ``v0``/``v1`` equal the velocity the verifier
            uses (:meth:`HumanTrace.sample`, centred window); NaN where no such velocity is
            known (set by :meth:`HumanTrace.measure`; default NaN everywhere).
    """

    t: np.ndarray
    p0: np.ndarray
    p1: np.ndarray
    radius: np.ndarray
    v0: np.ndarray
    v1: np.ndarray
    known: np.ndarray
    reach: np.ndarray | None = None
    growth: np.ndarray | None = None
    velocity_t: np.ndarray | None = None

    def __post_init__(self) -> None:
        t = _frozen(self.t)
        n = t.shape[0] if t.ndim == 1 else -1
        p0 = _frozen(self.p0)
        s = p0.shape[1] if p0.ndim == 3 else -1
        reach = self.reach
        if reach is None:
            reach = np.zeros((max(n, 0), max(s, 0)), dtype=bool)
        growth = self.growth
        if growth is None:
            growth = np.zeros((max(n, 0), max(s, 0)))
        velocity_t = self.velocity_t
        if velocity_t is None:
            velocity_t = np.full((max(n, 0), max(s, 0)), np.nan)
        shapes = {
            "t": (t, (n,)),
            "p0": (p0, (n, s, 3)),
            "p1": (_frozen(self.p1), (n, s, 3)),
            "radius": (_frozen(self.radius), (n, s)),
            "v0": (_frozen(self.v0), (n, s, 3)),
            "v1": (_frozen(self.v1), (n, s, 3)),
            "known": (_frozen(self.known, bool), (n,)),
            "reach": (_frozen(reach, bool), (n, s)),
            "growth": (_frozen(growth), (n, s)),
            "velocity_t": (_frozen(velocity_t), (n, s)),
        }
        for name, (value, shape) in shapes.items():
            if n < 0 or s < 0 or value.shape != shape:
                raise HumanTraceError(
                    f"HumanCapsules.{name} has shape {value.shape}, expected {shape}",
                    field=name,
                )
            object.__setattr__(self, name, value)

    @property
    def segment_count(self) -> int:
        """Number of segments S."""
        return self.p0.shape[1]


@dataclass(frozen=True, eq=False)
class HumanTrace:
    """Recorded human body capsules, in the cell frame.

    Attributes:
        t: (K,) frame times [s], strictly increasing.
        segments: S segment names (e.g. ``"torso"``, ``"right_forearm"``).
        p0: (K, S, 3) first endpoints [m]; a whole row is NaN where the segment is untracked.
        p1: (K, S, 3) second endpoints [m]; NaN exactly where ``p0`` is.
        radius: (S,) radii [m], constant per segment.
        source: the file the trace came from, if any.
    """

    t: np.ndarray
    segments: tuple[str, ...]
    p0: np.ndarray
    p1: np.ndarray
    radius: np.ndarray
    source: str | None = None

    def __post_init__(self) -> None:
        where = {"file": self.source}
        t = _frozen(self.t)
        if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
            raise HumanTraceError("t must be a non-empty 1-D array of finite times [s]", **where)
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            raise HumanTraceError(
                f"t must be strictly increasing; t[{bad[0] + 1}] = {float(t[bad[0] + 1])!r} "
                f"follows t[{bad[0]}] = {float(t[bad[0]])!r}",
                **where,
                field="t",
            )
        segments = tuple(str(s) for s in self.segments)
        for name in segments:
            if not SEGMENT_NAME.match(name):
                raise HumanTraceError(f"invalid segment name {name!r}", **where, field="segments")
        if len(set(segments)) != len(segments):
            raise HumanTraceError("duplicated segment names", **where, field="segments")
        k, s = t.size, len(segments)
        p0, p1 = _frozen(self.p0), _frozen(self.p1)
        radius = _frozen(self.radius)
        for name, value, shape in (
            ("p0", p0, (k, s, 3)),
            ("p1", p1, (k, s, 3)),
            ("radius", radius, (s,)),
        ):
            if value.shape != shape:
                raise HumanTraceError(
                    f"{name} has shape {value.shape}, expected {shape}", **where, field=name
                )
        if np.isinf(p0).any() or np.isinf(p1).any():
            raise HumanTraceError("endpoints must be finite or NaN (untracked)", **where)
        lost = np.isnan(p0).any(axis=2)
        if not (
            np.array_equal(lost, np.isnan(p0).all(axis=2))
            and np.array_equal(lost, np.isnan(p1).any(axis=2))
            and np.array_equal(lost, np.isnan(p1).all(axis=2))
        ):
            raise HumanTraceError(
                "a segment must be untracked as a whole: all six endpoint coordinates NaN or none",
                **where,
            )
        if not np.all(np.isfinite(radius)) or np.any(radius < 0):
            raise HumanTraceError("radii must be finite and >= 0 [m]", **where, field="radius")
        object.__setattr__(self, "segments", segments)
        for name, value in (("t", t), ("p0", p0), ("p1", p1), ("radius", radius)):
            object.__setattr__(self, name, value)
        tracked = ~lost
        tracked.setflags(write=False)
        object.__setattr__(self, "_tracked", tracked)
        object.__setattr__(self, "_last", last_tracked(tracked))
        object.__setattr__(self, "_next", next_tracked(tracked))
        object.__setattr__(self, "_values", np.concatenate([p0, p1], axis=2))
        object.__setattr__(self, "_velocity_cache", {})

    # --- plain properties -------------------------------------------------------------------

    @property
    def tracked(self) -> np.ndarray:
        """(K, S) True where a segment is tracked."""
        return self._tracked  # type: ignore[attr-defined]

    @property
    def frame_count(self) -> int:
        """Number of frames K."""
        return int(self.t.size)

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def rate(self) -> float | None:
        """Median frame rate [Hz], None for a single frame."""
        if self.t.size < 2:
            return None
        return float(1.0 / np.median(np.diff(self.t)))

    def gaps(self, policy: GapPolicy | None = None) -> list[Gap]:
        """Every tracking gap (see :mod:`ssmcheck.human.gaps` for the definitions)."""
        return find_gaps(self.t, self.tracked, self.segments, policy or GapPolicy())

    def frame_velocities(self, window: float = VELOCITY_WINDOW) -> tuple[np.ndarray, np.ndarray]:
        """Endpoint velocities at every frame (centred window), (K, S, 3) each [m/s].

        NaN where untracked or not estimable (:func:`ssmcheck.human.velocity.frame_velocities`).
        """
        vel = self._offline_velocities(window)
        return vel[..., :3], vel[..., 3:]

    def _offline_velocities(self, window: float) -> np.ndarray:
        """(K, S, 6) centred-window velocities of both endpoints at every frame [m/s]."""
        return self._cached_velocities("centred", frame_velocities, window)

    def _cached_velocities(self, kind: str, estimator, window: float) -> np.ndarray:
        """Velocities by ``estimator``, computed once per (kind, window) and kept read-only."""
        cache = self._velocity_cache  # type: ignore[attr-defined]
        key = (kind, window)
        if key not in cache:
            vel = estimator(self.t, self._values, self.tracked, window)  # type: ignore[attr-defined]
            vel.setflags(write=False)
            cache[key] = vel
        return cache[key]

    # --- queries ----------------------------------------------------------------------------

    def _empty(self, t: np.ndarray) -> HumanCapsules:
        n = t.size
        z = np.zeros((n, 0, 3))
        return HumanCapsules(t, z, z, np.zeros((n, 0)), z, z, np.ones(n, dtype=bool))

    def sample(
        self,
        times: npt.ArrayLike,
        policy: GapPolicy | None = None,
        *,
        grace: float | None = None,
        velocity_window: float = VELOCITY_WINDOW,
    ) -> HumanCapsules:
        """Capsules at arbitrary times, using the whole recording (offline, the verifier).

        Between two frames in which a segment is tracked, endpoints and velocities are
        interpolated linearly. Inside a bridged gap the endpoints are interpolated between the
        frames around it (held at the nearest tracked frame for a gap at either end), the
        velocity is the chord velocity across the gap (the held frame's velocity at an end), and
        the radius grows by ``v_h_max * duration`` of the gap.

        Inside a longer gap (interior, or closing the recording), when ``grace`` is given, the
        first ``max_bridge + grace`` after the last observation ``t_last`` form the *grace
        window*:
        the capsule is the region the person can have reached, held at the last observation
        with its radius grown by ``v_h_max * (t - t_last)``, velocity zero, marked in
        ``reach`` (its approach speed must be taken as ``v_h_max``). A causal observer only
        learns that a gap is long at ``t_last + max_bridge`` plus its latency, and a
        controller's last command before that is held for up to one control period:
        ``grace = latency + control period`` covers both. After the
        window (without ``grace``: from ``t_last`` on), in a gap that opens the recording, and
        outside ``[t[0], t[-1]]`` the human is unknown.

        Args:
            times: (T,) query times [s].
            policy: gap policy (default :class:`GapPolicy`).
            grace: how much longer than ``max_bridge`` [s], >= 0, a long gap is a reach
                region before the human becomes unknown; None (default): no grace window, a
                long gap is unknown from its last observation on.
            velocity_window: width of the centred velocity regression window [s].

        Returns:
            Capsules at ``times``.
        """
        policy = policy or GapPolicy()
        if grace is not None and not (np.isfinite(grace) and grace >= 0):
            raise HumanTraceError(
                f"grace = {grace!r} must be finite and >= 0 [s]",
                field="grace",
                fix="pass sensor latency + control period, or 0",
            )
        tq = np.atleast_1d(np.asarray(times, dtype=float))
        if tq.ndim != 1 or not np.all(np.isfinite(tq)):
            raise HumanTraceError("query times must be a 1-D array of finite numbers [s]")
        if not self.segments:
            return self._empty(tq)
        t, k, s = self.t, self.t.size, len(self.segments)
        seg = np.arange(s)[None, :]
        inside = (tq >= t[0] - TIME_EPS) & (tq <= t[-1] + TIME_EPS)
        j = np.clip(np.searchsorted(t, tq + TIME_EPS, side="right") - 1, 0, k - 1)
        snap = tq - t[j] <= TIME_EPS
        lo = j
        hi = np.where(snap, j, np.minimum(j + 1, k - 1))
        a = self._last[lo]  # type: ignore[attr-defined]
        b = self._next[hi]  # type: ignore[attr-defined]
        normal = (a == lo[:, None]) & (b == hi[:, None])
        has_a, has_b = a >= 0, b < k
        a_c, b_c = np.clip(a, 0, k - 1), np.clip(b, 0, k - 1)
        ta = np.where(has_a, t[a_c], t[0])
        tb = np.where(has_b, t[b_c], t[-1])
        span = tb - ta  # [s] frame interval, or gap duration
        bridged = ~normal & (has_a | has_b) & (span <= policy.max_bridge + TIME_EPS)
        unseen = np.maximum(tq[:, None] - ta, 0.0)  # [s] since the last observation
        window = -np.inf if grace is None else policy.max_bridge + grace + TIME_EPS  # [s]
        reach = ~normal & ~bridged & has_a & (unseen <= window)
        both = has_a & has_b
        with np.errstate(invalid="ignore", divide="ignore"):
            lam = np.where(both & (span > 0), (tq[:, None] - ta) / span, 0.0)
            lam = np.clip(lam, 0.0, 1.0)[..., None]
            xa = self._values[a_c, seg]  # type: ignore[attr-defined]
            xb = self._values[b_c, seg]  # type: ignore[attr-defined]
            held = np.where(has_a[..., None], xa, xb)
            pos = np.where((both & ~reach)[..., None], xa + lam * (xb - xa), held)
            vel_k = self._offline_velocities(velocity_window)
            va, vb = vel_k[a_c, seg], vel_k[b_c, seg]
            chord = (xb - xa) / span[..., None]
        vel_gap = np.where(both[..., None], chord, np.where(has_a[..., None], va, vb))
        vel = np.where(normal[..., None], va + lam * (vb - va), vel_gap)
        vel = np.where(reach[..., None], 0.0, vel)
        growth = np.where(bridged, span, np.where(reach, unseen, 0.0))  # [s]
        radius = self.radius[None, :] + policy.v_h_max * growth
        ok = inside[:, None] & (normal | bridged | reach)
        ok &= np.isfinite(pos).all(axis=2) & np.isfinite(vel).all(axis=2)
        known = ok.all(axis=1)
        pos[~known] = np.nan
        vel[~known] = np.nan
        radius[~known] = np.nan
        reach &= known[:, None]
        return HumanCapsules(
            tq,
            pos[..., :3],
            pos[..., 3:],
            radius,
            vel[..., :3],
            vel[..., 3:],
            known,
            reach,
            np.where(reach, policy.v_h_max, 0.0),
        )

    def measure(
        self,
        t: float,
        latency: float,
        policy: GapPolicy | None = None,
        *,
        velocity_window: float = VELOCITY_WINDOW,
    ) -> HumanCapsules:
        """What a sensor with ``latency`` delivers at time ``t`` (causal, the controller).

        Only frames stamped at or before ``t - latency`` are used (a 1 ns tolerance absorbs
        floating-point noise in the stamps): the newest such frame, held. The velocity of a
        tracked segment is the verifier's (centred window, :meth:`sample`) at the newest
        frame whose whole window is available, stamped in ``velocity_t`` (NaN, velocity zero,
        when there is none yet). A segment whose newest frames are missing — including after
        the last frame of the recording, which a causal observer cannot tell from a gap — is
        held at its last tracked frame with its radius grown by
        ``v_h_max * (t - latency - t_last)`` while that is at most ``max_bridge``; beyond, before
        a segment is first seen, or before the recording starts, the human is unknown. A held
        segment is a reach region: zero velocity, ``reach`` True and ``growth = v_h_max``, so
        that the prediction keeps growing it and the controller takes the person's approach
        speed as ``v_h_max`` there (as the verifier does).

        Args:
            t: current time [s].
            latency: sensor latency [s], >= 0.
            policy: gap policy (default :class:`GapPolicy`).
            velocity_window: width of the centred velocity window [s] (the verifier's).

        Returns:
            Capsules with T = 1; ``t`` is the stamp of the frame used (``t - latency`` when no
            frame is available).
        """
        policy = policy or GapPolicy()
        if not (np.isfinite(t) and np.isfinite(latency) and latency >= 0):
            raise HumanTraceError(
                f"measure needs a finite time and a latency >= 0 [s] "
                f"(got t={t!r}, latency={latency!r})",
                field="latency",
            )
        avail = float(t) - float(latency)
        frames, s = self.t, len(self.segments)
        started = frames[0] - TIME_EPS <= avail
        ended = avail > frames[-1] + TIME_EPS
        j = int(np.searchsorted(frames, avail + TIME_EPS, side="right")) - 1
        stamp = np.array([frames[j] if started else avail])
        if s == 0:
            return self._empty(stamp)
        nan3 = np.full((1, s, 3), np.nan)
        unknown = HumanCapsules(
            stamp, nan3, nan3, np.full((1, s), np.nan), nan3, nan3, np.array([False])
        )
        if not started:
            return unknown
        seg = np.arange(s)
        a = self._last[j]  # type: ignore[attr-defined]
        if np.any(a < 0):
            return unknown
        stale = np.where((a == j) & ~ended, 0.0, avail - frames[a])  # [s]
        if np.any(stale > policy.max_bridge + TIME_EPS):
            return unknown
        held = stale > 0
        # The verifier's velocity at the newest frame whose centred window is complete.
        j_w = int(np.searchsorted(frames, avail - velocity_window / 2 + TIME_EPS, "right")) - 1
        f = self._last[max(j_w, 0)] if j_w >= 0 else np.full(s, -1)  # type: ignore[attr-defined]
        vel = self._offline_velocities(velocity_window)[np.maximum(f, 0), seg]
        credit = (f >= 0) & ~held & np.isfinite(vel).all(axis=1)
        vel = np.where(credit[:, None], vel, 0.0)
        velocity_t = np.where(credit, frames[np.maximum(f, 0)], np.nan)
        pos = self._values[a, seg]  # type: ignore[attr-defined]
        radius = self.radius + policy.v_h_max * stale
        return HumanCapsules(
            stamp,
            pos[None, :, :3],
            pos[None, :, 3:],
            radius[None],
            vel[None, :, :3],
            vel[None, :, 3:],
            np.array([True]),
            held[None],
            np.where(held, policy.v_h_max, 0.0)[None],
            velocity_t[None],
        )


def predict(measurement: HumanCapsules, times: npt.ArrayLike) -> HumanCapsules:
    """Constant-velocity prediction ``p + v (tau - t_meas)`` of a measurement (T = 1).

    Args:
        measurement: the output of :meth:`HumanTrace.measure`.
        times: (T,) future times tau [s].

    Returns:
        Capsules at ``times``; velocity, ``known`` and ``reach`` are those of the measurement;
        the radius grows by ``growth (tau - t_meas)`` for reach regions (never shrinks).
    """
    if measurement.t.size != 1:
        raise HumanTraceError(
            f"predict needs a single measurement (T = 1), got T = {measurement.t.size}",
            fix="use HumanTrace.measure(t, latency) to get one",
        )
    tau = np.atleast_1d(np.asarray(times, dtype=float))
    if tau.ndim != 1 or not np.all(np.isfinite(tau)):
        raise HumanTraceError("prediction times must be a 1-D array of finite numbers [s]")
    n = tau.size
    dt = (tau - measurement.t[0])[:, None, None]
    return HumanCapsules(
        tau,
        measurement.p0 + measurement.v0 * dt,
        measurement.p1 + measurement.v1 * dt,
        measurement.radius + measurement.growth * np.maximum(dt[..., 0], 0.0),
        np.repeat(measurement.v0, n, axis=0),
        np.repeat(measurement.v1, n, axis=0),
        np.repeat(measurement.known, n),
        np.repeat(measurement.reach, n, axis=0),
        np.repeat(measurement.growth, n, axis=0),
        np.repeat(measurement.velocity_t, n, axis=0),
    )
