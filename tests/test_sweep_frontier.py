"""Compliance frontier, worst trace and cycle time vs parameter on a hand-built table."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from ssmcheck.sweep.frontier import summarise
from ssmcheck.sweep.report import render_sweep_html, render_sweep_markdown


def row(T_r, human, verdict, time, margin, controller="mpc"):
    """One point of trajectory 'line' (nominal 6 s) with swept T_r [s]."""
    return {
        "key": f"{T_r}-{human}-{controller}",
        "name": f"line+{human}@{controller} [cell.ssm.T_r={T_r}]",
        "trajectory": "line",
        "human": human,
        "controller": controller,
        "parameters": f"cell.ssm.T_r={T_r}",
        "cell.ssm.T_r": T_r,
        "verdict": verdict,
        "execution_time": time,
        "slowdown": time / 6.0 if not math.isnan(time) else math.nan,
        "worst_ssm_margin": margin,
        "message": "boom" if verdict == "ERROR" else "",
        "failed_check": "ssm" if verdict == "FAIL" else "",
        "reason": "",
    }


@pytest.fixture
def table():
    """T_r 0.1: a FAIL on 'dart'; 0.2: PASS both (worst 7 s); 0.3: PASS both (worst 9 s);
    0.4: an ERROR on 'calm'. Scaling: one set, PASS."""
    return pd.DataFrame(
        [
            row(0.1, "calm", "PASS", 6.0, 0.5),
            row(0.1, "dart", "FAIL", 6.5, -0.2),
            row(0.2, "calm", "PASS", 6.0, 0.4),
            row(0.2, "dart", "PASS", 7.0, 0.1),
            row(0.3, "calm", "PASS", 6.2, 0.3),
            row(0.3, "dart", "PASS", 9.0, 0.2),
            row(0.4, "calm", "ERROR", math.nan, math.nan),
            row(0.4, "dart", "PASS", 9.5, 0.3),
            row(0.2, "calm", "PASS", 11.0, 0.6, "scaling"),
            row(0.2, "dart", "PASS", 12.0, 0.7, "scaling"),
        ]
    )


def test_frontier_is_the_sets_that_pass_every_trace(table):
    """Only T_r 0.2 and 0.3 PASS for both traces; 0.2 (worst 7 s) is the fastest."""
    mpc, scaling = summarise(table, ("cell.ssm.T_r", "controller"))
    assert (mpc.trajectory, mpc.controller, scaling.controller) == ("line", "mpc", "scaling")
    assert [s.label for s in mpc.frontier] == ["cell.ssm.T_r=0.2", "cell.ssm.T_r=0.3"]
    assert [s.worst_time for s in mpc.frontier] == [7.0, 9.0]
    assert [s.fastest for s in mpc.frontier] == [True, False]
    assert mpc.frontier[0].worst_slowdown == pytest.approx(7.0 / 6.0)


def test_worst_trace_is_the_most_severe_then_smallest_margin(table):
    """0.4: the ERROR trace 'calm'; 0.1: the FAIL trace 'dart'; 0.3: 'dart' (margin 0.2 < 0.3)."""
    mpc = summarise(table, ("cell.ssm.T_r",))[0]
    worst = {s.label: (s.worst_trace, s.worst_verdict) for s in mpc.sets}
    assert worst["cell.ssm.T_r=0.4"] == ("calm", "ERROR")
    assert worst["cell.ssm.T_r=0.1"] == ("dart", "FAIL")
    assert mpc.sets[3].worst_check == "ssm"
    assert worst["cell.ssm.T_r=0.3"] == ("dart", "PASS")
    assert [s.label for s in mpc.sets[2:]] == ["cell.ssm.T_r=0.4", "cell.ssm.T_r=0.1"]


def test_a_set_missing_a_trace_is_not_compliant(table):
    """Dropping T_r 0.3's 'dart' point leaves 1/2 traces: not on the frontier."""
    mpc = summarise(table.drop(index=5), ("cell.ssm.T_r",))[0]
    assert [s.label for s in mpc.frontier] == ["cell.ssm.T_r=0.2"]


def test_cycle_time_per_parameter_value(table):
    """Per T_r value one set: worst times 6.5, 7, 9, and NaN for the set with an ERROR."""
    effects = summarise(table, ("cell.ssm.T_r",))[0].effects["cell.ssm.T_r"]
    assert [e.value for e in effects] == [0.1, 0.2, 0.3, 0.4]
    assert [e.time_max for e in effects[:3]] == [6.5, 7.0, 9.0]
    assert math.isnan(effects[3].time_max)
    assert [e.compliant for e in effects] == [0, 1, 1, 0]


def test_reports_show_frontier_and_errors(table):
    """Markdown and HTML name the fastest compliant set and the ERROR point's message."""
    groups = summarise(table, ("cell.ssm.T_r",))
    md = render_sweep_markdown(table, groups, "t")
    assert "| cell.ssm.T_r=0.2 | yes (fastest) | 2/2 | 7 |" in md
    assert "| cell.ssm.T_r=0.1 | no | 1/2 | 6.5 | 1.08 | dart | FAIL (ssm) | -0.2 |" in md
    assert "| line+calm@mpc [cell.ssm.T_r=0.4] | boom |" in md
    html = render_sweep_html(table, groups, "t")
    assert html.count('data-plot="cycle_time"') == 2  # one per group (mpc, scaling)
    assert "yes (fastest)" in html and "http" not in html
