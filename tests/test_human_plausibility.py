"""Physical plausibility of human traces (issue 8 §3): refuse the impossible, glitches are gaps.

Numbers by hand: a person written in millimetres reaches 1400 "m" from the origin; a
segment moving 0.2 m per 10 ms frame moves at 20 m/s; a keypoint glitch of 0.11 m for one
10 ms frame leaves and returns at 11 m/s while its neighbours agree.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest
from verify_fixtures import Human, build_run, sha256, write_segments_csv

from ssmcheck.cli import main
from ssmcheck.errors import HumanTraceError
from ssmcheck.human import load_human_trace
from ssmcheck.sim.run_file import InputFile
from ssmcheck.verify import verify_run

T = np.arange(0.0, 8.0 + 1e-9, 0.01)  # [s] 100 Hz


def _standing(scale: float = 1.0, glitch: float = 0.0, speed: float = 0.0):
    """The fixtures' torso 0.9 m beside the path; ``scale`` its unit (1000: mm); a glitch
    of ``glitch`` [m] at the frame t = 2.00 s; walking at ``speed`` [m/s] along +x."""
    p0 = np.tile([0.55, -0.9, 0.0], (T.size, 1)) + np.outer(T, [speed, 0, 0])
    p1 = p0 + [0.0, 0.0, 1.4]
    p0[200, 1] += glitch
    p1[200, 1] += glitch
    return {"torso": (p0 * scale, p1 * scale, 0.2 * scale)}


def test_millimetre_trace_is_refused_naming_file_unit_and_fix(tmp_path, monkeypatch, capsys):
    """A run naming a trace in mm: verify exits 2 with one line naming the file, the likely
    unit (millimetres) and the fix; nothing reports a separation of hundreds of metres."""
    run = build_run(tmp_path, name="mm.parquet")
    mm = write_segments_csv(tmp_path / "person_mm.csv", T, _standing(scale=1000.0))
    run.write(human=InputFile(path=str(mm), sha256=sha256(mm)))
    monkeypatch.setattr(sys, "argv", ["ssmcheck", "verify", str(run.path)])
    with pytest.raises(SystemExit) as done:
        main()
    _, err = capsys.readouterr()
    assert done.value.code == 2
    assert err.count("\n") == 1 and "person_mm.csv" in err
    assert "millimetres (divide by 1000)" in err and "metres" in err.split("fix")[-1]
    assert "Traceback" not in err


def test_sustained_impossible_speed_is_refused(tmp_path):
    """A segment moving 0.2 m per frame (20 m/s) for 0.1 s is refused; the same jump over a
    single frame is not (it becomes a gap)."""
    segments = _standing()
    p0, p1, r = segments["torso"]
    p0, p1 = p0.copy(), p1.copy()
    shift = np.clip(np.arange(T.size) - 300, 0, 10)[:, None] * np.array([0.2, 0.0, 0.0])
    p0 += shift
    p1 += shift
    path = write_segments_csv(tmp_path / "fast.csv", T, {"torso": (p0 - 1.0, p1 - 1.0, r)})
    with pytest.raises(HumanTraceError, match="faster than 10 m/s") as error:
        load_human_trace(path)
    assert "fast.csv" in str(error.value)


def test_single_frame_glitch_becomes_a_gap(tmp_path):
    """An 11 cm keypoint glitch at t = 2.00 s is untracked afterwards (a bridged gap), the
    trace says so in its notes, and the verifier reports it; the clean trace is unchanged."""
    clean = load_human_trace(write_segments_csv(tmp_path / "clean.csv", T, _standing()))
    assert clean.tracked.all() and getattr(clean, "notes", ()) == ()
    path = write_segments_csv(tmp_path / "glitch.csv", T, _standing(glitch=0.11))
    trace = load_human_trace(path)
    assert np.flatnonzero(~trace.tracked[:, 0]).tolist() == [200]
    assert "torso at t = 2.000 s" in trace.notes[0]
    run = build_run(tmp_path, name="glitch.parquet")
    run.write(human=InputFile(path=str(path), sha256=sha256(path)))
    r = verify_run(run.path)
    assert any("single-frame jump" in m for m in r.messages)


def test_person_faster_than_v_h_max_is_its_own_finding(tmp_path):
    """A person walking at 2.5 m/s (> v_h_max = 2 m/s) far from the robot: human_speed fails
    with "human faster than assumed" at the samples where the trace is known; at 1.0 m/s it
    passes."""
    fast = Human(p0=(-8.0, -3.0, 0.0), p1=(-8.0, -3.0, 1.4), velocity=(2.5, 0.0, 0.0))
    r = verify_run(build_run(tmp_path, human=fast, name="fast.parquet").path)
    check = next(c for c in r.checks if c.name == "human_speed")
    assert check.violations > 0
    assert check.worst.value == pytest.approx(2.5, abs=1e-6) and check.worst.bound == 2.0
    assert "human faster than assumed" in check.worst.detail
    calm = Human(p0=(-8.0, -3.0, 0.0), p1=(-8.0, -3.0, 1.4), velocity=(1.0, 0.0, 0.0))
    r = verify_run(build_run(tmp_path, human=calm, name="calm.parquet").path)
    assert next(c for c in r.checks if c.name == "human_speed").violations == 0
