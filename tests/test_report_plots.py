"""Tests of ssmcheck.report.plots: capsule outlines and PNG rendering."""

from __future__ import annotations

import base64

import numpy as np
from report_cases import SSM_VIOLATIONS, series

from ssmcheck.report.plots import PLOT_KINDS, _closest_pair, _stadium, render_plots


def test_stadium_outline_of_horizontal_segment():
    """Segment (0,0)-(2,0), r = 0.5: outline spans x in [-0.5, 2.5], y in [-0.5, 0.5]."""
    outline = _stadium(np.array([0.0, 0.0]), np.array([2.0, 0.0]), 0.5)
    np.testing.assert_allclose(outline.min(axis=0), [-0.5, -0.5], atol=1e-12)
    np.testing.assert_allclose(outline.max(axis=0), [2.5, 0.5], atol=1e-12)
    # every outline point is at distance r from the segment
    x = np.clip(outline[:, 0], 0.0, 2.0)
    dist = np.hypot(outline[:, 0] - x, outline[:, 1])
    np.testing.assert_allclose(dist, 0.5, atol=1e-12)


def test_stadium_of_point_is_circle():
    """A degenerate segment (a = b) gives a circle of radius r around the point."""
    outline = _stadium(np.array([1.0, 2.0]), np.array([1.0, 2.0]), 0.3)
    np.testing.assert_allclose(np.hypot(outline[:, 0] - 1.0, outline[:, 1] - 2.0), 0.3)


def test_closest_pair_of_snapshot():
    """The drawn closest pair has the distance of a brute-force search over both segments.

    Brute force: 401 points along every robot and every human capsule axis; capsule distance =
    min point distance - r_robot - r_human. Its nearest human point is the forearm's end
    (0.6, 0.1, 1.1), and the distance is about 0.39 m.
    """
    s = series()
    cr, ch, d = _closest_pair(s)
    u = np.linspace(0.0, 1.0, 401)[:, None]
    best, best_h = np.inf, None
    for seg_r, rr in zip(s.robot_segments, s.robot_radii, strict=True):
        pr = seg_r[0] + u * (seg_r[1] - seg_r[0])
        for seg_h, rh in zip(s.human_segments, s.human_radii, strict=True):
            ph = seg_h[0] + u * (seg_h[1] - seg_h[0])
            gaps = np.linalg.norm(pr[:, None, :] - ph[None, :, :], axis=2) - rr - rh
            i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
            if gaps[i, j] < best:
                best, best_h = gaps[i, j], ph[j]
    assert abs(d - best) < 1e-4
    np.testing.assert_allclose(ch, best_h, atol=1e-9)
    np.testing.assert_allclose(ch, [0.6, 0.1, 1.1], atol=1e-9)
    assert 0.38 < d < 0.40


def test_render_plots_gives_one_png_per_kind():
    """Every plot kind renders to base64 PNG."""
    out = render_plots(series(), SSM_VIOLATIONS)
    assert list(out) == list(PLOT_KINDS)
    for png in out.values():
        assert base64.b64decode(png).startswith(b"\x89PNG")
