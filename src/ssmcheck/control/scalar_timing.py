"""Scalar evaluation of a :class:`~ssmcheck.path.Timing` for the controller's inner loop.

:class:`Timing` is vectorised with numpy; called with one ``s`` at a time (the NMPC rolls
the path coordinate out stage by stage, a sequential recursion), each call costs tens of
microseconds of numpy overhead. :class:`ScalarTiming` evaluates the *same formulas in the
same order* on Python floats (IEEE double, like numpy's float64): ``sdot_hat``, ``time_at``,
``s_at`` and ``advance`` agree with :class:`Timing` to the last bit for finite input (tested
against it for the constant, toppra and csv profiles). Only what the controller needs is
here; :class:`Timing` stays the reference (run files and the verifier use it).
"""

from __future__ import annotations

import math
from bisect import bisect_right

from ssmcheck.path import Timing


def _clip(x: float, lo: float, hi: float) -> float:
    """``np.clip`` for one finite float (NaN passes through, as in numpy)."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


class ScalarTiming:
    """A :class:`Timing` profile evaluated on Python floats (one ``s`` per call)."""

    def __init__(self, timing: Timing) -> None:
        self.kind = timing.kind
        self.length = float(timing.length)  # [m]
        self.duration = float(timing.nominal_duration)  # [s]
        self._step = timing.kind == "csv"
        self._knots_s = [float(v) for v in timing.knots_s]  # [m]
        self._knots_t = [float(v) for v in timing.knots_t]  # [s]
        self._speeds = [float(v) for v in timing.speeds]  # [m/s]
        self._last = len(self._knots_s) - 2

    def _piece(self, arc: float) -> int:
        """Index of the profile piece holding ``arc`` (``Timing._piece``)."""
        return min(max(bisect_right(self._knots_s, arc) - 1, 0), self._last)

    def _sdot_on_piece(self, arc: float, i: int) -> float:
        """``sdot_hat`` [m/s] at an already clipped ``arc`` [m] on piece ``i``."""
        v = self._speeds
        if self._step:
            return v[i]
        x_lo, x_hi = v[i] * v[i], v[i + 1] * v[i + 1]
        ds = self._knots_s[i + 1] - self._knots_s[i]
        x = x_lo + (x_hi - x_lo) * (arc - self._knots_s[i]) / ds
        return math.sqrt(x if x > 0.0 else 0.0)

    def sdot_hat(self, s: float) -> float:
        """Nominal path speed [m/s] at ``s`` [m] (clipped to ``[0, length]``)."""
        arc = _clip(s, 0.0, self.length)
        return self._sdot_on_piece(arc, self._piece(arc))

    def time_at(self, s: float) -> float:
        """Nominal time [s] to reach ``s`` [m] from ``s = 0``."""
        arc = _clip(s, 0.0, self.length)
        i = self._piece(arc)
        offset = arc - self._knots_s[i]
        if self._step:
            return self._knots_t[i] + offset / self._speeds[i]
        if not offset > 0.0:
            return self._knots_t[i] + 0.0
        mean_speed = 0.5 * (self._speeds[i] + self._sdot_on_piece(arc, i))
        return self._knots_t[i] + offset / mean_speed

    def s_at(self, t: float) -> float:
        """Arc length [m] reached at nominal time ``t`` [s]."""
        time = _clip(t, 0.0, self.duration)
        i = min(max(bisect_right(self._knots_t, time) - 1, 0), len(self._knots_t) - 2)
        tau = time - self._knots_t[i]
        s0, v = self._knots_s[i], self._speeds
        if self._step:
            s = s0 + v[i] * tau
        else:
            ds = self._knots_s[i + 1] - s0
            sddot = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2.0 * ds)
            s = s0 + v[i] * tau + 0.5 * sddot * (tau * tau)
        return _clip(s, s0, self._knots_s[i + 1])

    def advance(self, s: float, alpha: float, dt: float) -> float:
        """Solution of ``sdot = alpha sdot_hat(s)`` after ``dt`` [s] (:meth:`Timing.advance`)."""
        arc = _clip(s, 0.0, self.length)
        target = self.time_at(arc) + alpha * dt
        nxt = self.s_at(target)
        return nxt if nxt >= arc else arc
