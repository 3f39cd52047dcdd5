"""Rules of the verifier's segment distance that the mutation campaign found unstated (issue 17)."""

from __future__ import annotations

import numpy as np
import pytest

from ssmcheck.verify.segments import segment_closest_points


@pytest.mark.parametrize("swap", [False, True])
def test_crossing_segments_of_very_different_lengths_are_exact(swap):
    """A 2 m segment on the x axis and a 1 cm one crossing over it at height 0.1 m, 5 mrad off
    parallel (either way round): the distance is 0.1 m exactly, attained inside both segments
    (s = t = 1/2). The stationary point is well conditioned relative to the segments' own
    lengths (``AC - B^2 = AC sin^2 = 1e-8 > 1e-12 AC``); skipping it, as a threshold that
    compared ``AC - B^2`` with ``A / C`` or ``C / A`` would, leaves only the end points
    of the short segment, 0.1 m + 3.1e-9 m away."""
    theta = 5e-3  # [rad]
    half = 0.5e-2  # [m] half-length of the short segment
    a0, a1 = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    b0 = np.array([-half * np.cos(theta), -half * np.sin(theta), 0.1])
    b1 = np.array([half * np.cos(theta), half * np.sin(theta), 0.1])
    if swap:
        a0, a1, b0, b1 = b0, b1, a0, a1
    c = segment_closest_points(a0, a1, b0, b1)
    assert float(c.distance) == pytest.approx(0.1, abs=1e-15)
    assert float(c.s) == pytest.approx(0.5, abs=1e-6) and float(c.t) == pytest.approx(0.5, abs=1e-6)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("which", range(4))
def test_a_non_finite_coordinate_in_any_end_point_gives_nan(which, bad):
    """One non-finite coordinate in any of the four end points makes the distance, the
    parameters and both closest points NaN (never a finite or infinite distance, which
    eq. (6) would read as a separation), and leaves the other pairs of the batch alone."""
    ends = [np.array([[0.0, 0.0, 0.0]] * 2), np.array([[1.0, 0.0, 0.0]] * 2)]
    ends += [np.array([[0.5, 1.0, -1.0]] * 2), np.array([[0.5, 1.0, 1.0]] * 2)]
    ends[which][0, 1] = bad
    c = segment_closest_points(*ends)
    assert np.isnan(c.distance[0]) and np.isnan(c.s[0]) and np.isnan(c.t[0])
    assert np.isnan(c.ca[0]).all() and np.isnan(c.cb[0]).all()
    assert c.distance[1] == pytest.approx(1.0, abs=1e-15)
