"""Figures of one verified run, rendered off-screen (Agg) to base64 PNG for the HTML report.

Each function takes the verifier's recomputed :class:`~ssmcheck.verify.result.Series` (never
the controller's log) and returns a PNG as base64 text. Figures are small (dpi
:data:`DPI`) so that a report of a few scenarios renders in well under a second each.
Matplotlib's pyplot is never used: every figure is a :class:`matplotlib.figure.Figure` with its
own Agg canvas, so nothing global (backend, open figures) changes.

Plot kinds (:data:`PLOT_KINDS`), after the paper's Figs. 5–6:

- ``distance``: per robot capsule, the distance to the nearest human capsule [m] over time;
- ``speeds``: per robot capsule, ``v_max`` (eq. 6 bound) and ``v_rh`` [m/s] over time, with
  ``v_rh > v_max + tol_v`` (a violation) shaded;
- ``alpha_s``: the path-speed scaling ``alpha`` [-] and the path parameter ``s`` [m] over time;
- ``ee_path``: end-effector path against the desired one in top (x-y) and side (x-z) views,
  and the path error [mm] over time with ``tol_p``;
- ``closest_approach``: robot and human capsules at the closest approach in top and side views.
"""

from __future__ import annotations

import base64
import io
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ssmcheck.verify.result import Series, Violation

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["DPI", "PLOT_KINDS", "render_plots"]

DPI = 80
"""Resolution of every figure [dots per inch]."""

_WIDTH = 9.0  # [in] figure width
_ROBOT = "tab:blue"
_HUMAN = "tab:orange"
_VIOLATION = "tab:red"


def _figure(width: float, height: float, **margins: float) -> Figure:
    """A figure with its own Agg canvas and fixed margins (fractions of the figure).

    Fixed margins instead of a layout engine: ``constrained`` layout doubles the render time.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    fig.subplots_adjust(**margins)
    return fig


def _png(fig: Figure) -> str:
    """Return the figure as base64 PNG (no metadata: the file names no software or address)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _mark_violations(ax: Axes, violations: Sequence[Violation]) -> None:
    """Draw a red tick along the bottom of ``ax`` at the time of each violation."""
    times = np.array([v.t for v in violations], dtype=float)
    times = times[np.isfinite(times)]
    if times.size:
        ax.plot(
            times,
            np.zeros_like(times),
            "|",
            color=_VIOLATION,
            markersize=10,
            transform=ax.get_xaxis_transform(),
            clip_on=False,
            label="violation",
        )


def plot_distance(
    series: Series, violations: Sequence[Violation], tolerances: Mapping[str, float]
) -> str:
    """Distance of each robot capsule to the nearest human capsule [m] over time."""
    fig = _figure(_WIDTH, 3.0, left=0.08, right=0.8, bottom=0.16, top=0.9)
    ax = fig.add_subplot()
    for i, label in enumerate(series.capsule_labels):
        ax.plot(series.t, series.distance[:, i], lw=1.0, label=label)
    _mark_violations(ax, [v for v in violations if v.check == "ssm"])
    if np.isfinite(series.snapshot_t):
        ax.axvline(series.snapshot_t, ls=":", color="grey", lw=1.0, label="closest approach")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance [m]")
    ax.set_title("robot capsule to nearest human capsule")
    ax.grid(alpha=0.3)
    if series.capsule_labels:
        ncols = 1 if len(series.capsule_labels) <= 10 else 2
        ax.legend(fontsize="x-small", ncols=ncols, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return _png(fig)


def plot_speeds(
    series: Series, violations: Sequence[Violation], tolerances: Mapping[str, float]
) -> str:
    """Per robot capsule: v_max (dashed) and v_rh (solid) [m/s]; v_rh > v_max + tol_v shaded."""
    n = max(len(series.capsule_labels), 1)
    cols = min(n, 4)
    rows = -(-n // cols)
    height = 1.7 * rows + 0.6
    fig = _figure(
        _WIDTH,
        height,
        left=0.08,
        right=0.98,
        bottom=0.45 / height,
        top=1.0 - 0.3 / height,
        hspace=0.45,
        wspace=0.25,
    )
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True)
    ssm = [v for v in violations if v.check == "ssm"]
    tol_v = float(tolerances.get("tol_v", 0.0))
    for i, label in enumerate(series.capsule_labels):
        ax = axes[i // cols][i % cols]
        v_max, v_rh = series.v_max[:, i], series.v_rh[:, i]
        ax.plot(series.t, v_max, "--", lw=1.0, color="black", label="v_max")
        ax.plot(series.t, v_rh, lw=1.0, color=_ROBOT, label="v_rh")
        over = np.nan_to_num(v_rh - (v_max + tol_v), nan=0.0) > 0.0
        if over.any():
            ax.fill_between(series.t, v_max, v_rh, where=over, color=_VIOLATION, alpha=0.5)
        _mark_violations(ax, [v for v in ssm if v.link == label])
        ax.set_title(label, fontsize="small")
        ax.tick_params(labelsize="x-small")
        ax.grid(alpha=0.3)
    for j in range(len(series.capsule_labels), rows * cols):
        axes[j // cols][j % cols].set_axis_off()
    axes[0][0].legend(fontsize="x-small")
    fig.supxlabel("t [s]", fontsize="small", y=0.02)
    fig.supylabel("speed [m/s]", fontsize="small", x=0.01)
    return _png(fig)


def plot_alpha_s(
    series: Series, violations: Sequence[Violation], tolerances: Mapping[str, float]
) -> str:
    """Path-speed scaling alpha [-] and path parameter s [m] over time."""
    fig = _figure(_WIDTH, 3.2, left=0.08, right=0.98, bottom=0.15, top=0.96, hspace=0.1)
    ax_a, ax_s = fig.subplots(2, 1, sharex=True)
    ax_a.plot(series.t, series.alpha, lw=1.0, color=_ROBOT)
    ax_a.set_ylabel("alpha [-]")
    ax_a.set_ylim(-0.05, max(1.05, float(np.nanmax(series.alpha, initial=1.0)) + 0.05))
    ax_a.grid(alpha=0.3)
    ax_s.plot(series.t, series.s, lw=1.0, color=_ROBOT)
    _mark_violations(ax_s, [v for v in violations if v.check == "s_monotonic"])
    ax_s.set_ylabel("s [m]")
    ax_s.set_xlabel("t [s]")
    ax_s.grid(alpha=0.3)
    return _png(fig)


def plot_ee_path(
    series: Series, violations: Sequence[Violation], tolerances: Mapping[str, float]
) -> str:
    """End-effector path vs desired, top (x-y) and side (x-z) views, and path error [mm]."""
    fig = _figure(_WIDTH, 3.2, left=0.08, right=0.98, bottom=0.16, top=0.9, wspace=0.4)
    ax_xy, ax_xz, ax_e = fig.subplots(1, 3)
    ee, des = series.ee_position, series.desired_position
    for ax, (i, j), name in ((ax_xy, (0, 1), "top (x-y)"), (ax_xz, (0, 2), "side (x-z)")):
        ax.plot(des[:, i], des[:, j], "--", lw=1.5, color="black", label="desired")
        ax.plot(ee[:, i], ee[:, j], lw=1.0, color=_ROBOT, label="end effector")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]" if j == 1 else "z [m]")
        ax.set_title(name, fontsize="small")
        ax.grid(alpha=0.3)
    ax_xy.legend(fontsize="x-small")
    ax_e.plot(series.t, series.path_error * 1e3, lw=1.0, color=_ROBOT)
    tol_p = tolerances.get("tol_p")
    if tol_p is not None and np.isfinite(tol_p):
        ax_e.axhline(tol_p * 1e3, ls="--", color=_VIOLATION, lw=1.0, label="tol_p")
        ax_e.legend(fontsize="x-small")
    path_checks = ("path_position", "path_curve_distance")
    _mark_violations(ax_e, [v for v in violations if v.check in path_checks])
    ax_e.set_xlabel("t [s]")
    ax_e.set_ylabel("path error [mm]")
    ax_e.set_title("path error", fontsize="small")
    ax_e.grid(alpha=0.3)
    return _png(fig)


def _stadium(a: np.ndarray, b: np.ndarray, r: float, n: int = 17) -> np.ndarray:
    """Outline of a 2D capsule (segment a-b swept by a disc of radius r), shape (2n, 2).

    ``n`` is odd so that the two apexes (along the segment axis) are outline points.

    The orthographic projection of a 3D capsule is exactly the 2D capsule of its projected
    segment with the same radius.
    """
    d = b - a
    phi = float(np.arctan2(d[1], d[0])) if np.hypot(d[0], d[1]) > 0.0 else 0.0
    cap = np.linspace(-np.pi / 2, np.pi / 2, n)
    around_b = b + r * np.column_stack([np.cos(phi + cap), np.sin(phi + cap)])
    around_a = a + r * np.column_stack([np.cos(phi + np.pi + cap), np.sin(phi + np.pi + cap)])
    return np.vstack([around_b, around_a])


def _closest_pair(series: Series) -> tuple[np.ndarray, np.ndarray, float] | None:
    """Closest points (robot, human) [m] and distance [m] of the snapshot, or None."""
    from ssmcheck.geometry.capsule_distance import pairwise_capsule_distance

    rs, hs = series.robot_segments, series.human_segments
    if not (len(rs) and len(hs)) or not (np.isfinite(rs).all() and np.isfinite(hs).all()):
        return None
    d = pairwise_capsule_distance(
        rs[:, 0], rs[:, 1], series.robot_radii, hs[:, 0], hs[:, 1], series.human_radii
    )
    i, j = np.unravel_index(int(np.argmin(d.distance)), d.distance.shape)
    return np.asarray(d.ca[i, j]), np.asarray(d.cb[i, j]), float(d.distance[i, j])


def plot_closest_approach(
    series: Series, violations: Sequence[Violation], tolerances: Mapping[str, float]
) -> str:
    """Robot (blue) and human (orange) capsules at the closest approach, top and side views."""
    from matplotlib.patches import Polygon

    fig = _figure(_WIDTH, 4.0, left=0.08, right=0.98, bottom=0.13, top=0.88, wspace=0.25)
    views = fig.subplots(1, 2)
    pair = _closest_pair(series)
    groups = (
        (series.robot_segments, series.robot_radii, _ROBOT, "robot"),
        (series.human_segments, series.human_radii, _HUMAN, "human"),
    )
    for ax, (i, j), name in zip(views, ((0, 1), (0, 2)), ("top (x-y)", "side (x-z)"), strict=True):
        points = []
        for segments, radii, colour, who in groups:
            for k, (seg, r) in enumerate(zip(segments, radii, strict=True)):
                outline = _stadium(seg[0, [i, j]], seg[1, [i, j]], float(r))
                ax.add_patch(
                    Polygon(
                        outline,
                        closed=True,
                        facecolor=colour,
                        edgecolor=colour,
                        alpha=0.35,
                        label=who if k == 0 else None,
                    )
                )
                ax.plot(seg[:, i], seg[:, j], "-", color=colour, lw=1.0)
                points.append(outline)
        if pair is not None:
            cr, ch, _ = pair
            ax.plot([cr[i], ch[i]], [cr[j], ch[j]], ":", color=_VIOLATION, lw=1.5, marker=".")
        if points:
            allp = np.vstack(points)
            lo, hi = allp.min(axis=0), allp.max(axis=0)
            pad = 0.05 * float(max(hi - lo)) + 1e-3
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]" if j == 1 else "z [m]")
        ax.set_title(name, fontsize="small")
        ax.grid(alpha=0.3)
    views[0].legend(fontsize="x-small", loc="best")
    title = f"closest approach at t = {series.snapshot_t:.3g} s"
    if pair is not None:
        title += f", distance {pair[2]:.3g} m (dotted)"
    fig.suptitle(title, fontsize="small")
    return _png(fig)


Plotter = Callable[[Series, Sequence[Violation], Mapping[str, float]], str]

PLOT_KINDS: dict[str, tuple[str, Plotter]] = {
    "distance": ("Distance to the human per robot capsule", plot_distance),
    "speeds": ("ISO/TS 15066 bound v_max and robot speed towards the human v_rh", plot_speeds),
    "alpha_s": ("Path-speed scaling alpha and path parameter s", plot_alpha_s),
    "ee_path": ("End-effector path against the desired path", plot_ee_path),
    "closest_approach": ("Robot and human capsules at the closest approach", plot_closest_approach),
}
"""Plot kind → (caption, function); the HTML report shows them in this order."""


def has_snapshot(series: Series) -> bool:
    """True when the series carries capsules of the closest approach to draw."""
    return len(series.robot_segments) > 0 and len(series.human_segments) > 0


def render_plots(
    series: Series,
    violations: Sequence[Violation],
    tolerances: Mapping[str, float] | None = None,
    skip: Sequence[str] = (),
) -> dict[str, str]:
    """Render every applicable plot kind of one run; return kind → base64 PNG.

    ``tolerances`` (``VerificationResult.tolerances``) adds the ``tol_p`` line to the path
    error plot. Kinds named in ``skip`` are not drawn.

    ``closest_approach`` is left out when the series has no snapshot capsules; every other kind
    is always drawn.
    """
    out: dict[str, str] = {}
    for kind, (_, draw) in PLOT_KINDS.items():
        if kind in skip or (kind == "closest_approach" and not has_snapshot(series)):
            continue
        out[kind] = draw(series, violations, tolerances or {})
    return out
