"""Progress without a terminal: one line per N points and one at the end, no bar."""

from __future__ import annotations

import io

from rich.console import Console

from ssmcheck.sweep.progress import SweepProgress


def test_a_line_every_n_points_and_at_the_end():
    """5 points, every 2: lines after points 2, 4 and 5, with counts, rate and ETA."""
    out = io.StringIO()
    console = Console(file=out, force_terminal=False, width=200)
    with SweepProgress(5, console, every=2, skipped=3) as progress:
        for verdict in ("PASS", "PASS", "FAIL", "PASS", "ERROR"):
            progress.advance(verdict)
    lines = out.getvalue().splitlines()
    assert lines[0] == "sweep: 5 point(s) to compute, 3 already complete"
    assert [line.split(" (")[0] for line in lines[1:]] == [
        "sweep: 2/5",
        "sweep: 4/5",
        "sweep: 5/5",
    ]
    assert "points/s ETA" in lines[1]
    assert lines[-1].endswith("ERROR 1 FAIL 1 PASS 3")
    assert "━" not in out.getvalue()  # no bar drawn


def test_a_terminal_gets_a_bar_with_eta():
    """On a terminal the bar shows M/N and the ETA column instead of lines."""
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=120)
    with SweepProgress(2, console, every=1) as progress:
        progress.advance("PASS")
        progress.advance("PASS")
    text = out.getvalue()
    assert "2/2" in text and "ETA" in text
    assert "sweep: 1/2 (" not in text
