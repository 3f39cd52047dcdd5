"""Tests of the 3-D replay in the HTML report (ssmcheck.report.replay).

The scene's closest distances are checked against the verifier's own recomputed distances
(an independent implementation: its own kinematics path and segment distance). The page is
loaded in headless Chromium (tests/chromium_cdp.py): it must load offline, throw no
JavaScript error, draw a non-blank scene, and change the scene when the slider moves.
"""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from report_cases import fail_result

from ssmcheck.report.html import render_html
from ssmcheck.report.replay import MAX_FRAMES, build_replay, render_replays

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def verified(tmp_path_factory):
    """A baseline-scaling run of the reel insertion with the elbow-hindering person, verified."""
    from ssmcheck.verify import verify_run

    folder = tmp_path_factory.mktemp("replay")
    run = folder / "run.parquet"
    proc = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "simulate", "--robot", "panda"]
        + ["--trajectory", str(ROOT / "trajectories" / "reel_insertion_panda.yaml")]
        + ["--human", str(ROOT / "human_traces" / "elbow_hinder.csv")]
        + ["--controller", "scaling", "-o", str(run)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr
    result = verify_run(run)
    report = folder / "report.html"
    report.write_text(render_html([result]), encoding="utf-8")
    return result, report


def test_missing_run_gives_a_note_and_no_script() -> None:
    """A result whose run file is gone: a one-line note, no script in the page."""
    script, sections = render_replays([fail_result()])
    assert script == ""
    assert sections[0].startswith('<p class="note">No 3-D replay: ') and "run" in sections[0]


@pytest.mark.slow
def test_scene_distances_agree_with_the_verifier(verified) -> None:
    """At every frame, the replay's closest surface distance equals the verifier's minimum
    over robot capsules at that sample (to 1e-6 m); frames are at most MAX_FRAMES + 1 and
    include the closest approach."""
    result, _ = verified
    scene = build_replay(result)
    series = result.series
    assert scene.t.size <= MAX_FRAMES + 1
    idx = np.searchsorted(series.t, scene.t)
    np.testing.assert_allclose(series.t[idx], scene.t, atol=1e-12)
    expected = np.nanmin(series.distance[idx], axis=1)
    known = np.isfinite(scene.distance)
    assert known.sum() > 0.9 * scene.t.size
    np.testing.assert_allclose(scene.distance[known], expected[known], atol=1e-6)
    assert np.nanmin(scene.distance) == pytest.approx(np.nanmin(series.distance), abs=1e-6)
    assert scene.robot_p0.shape == (scene.t.size, len(scene.robot_labels), 3)


def _image(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("chromium") is None, reason="Debian chromium not installed")
def test_replay_page_in_headless_chromium(verified) -> None:
    """The report loads from file:// with no JS error and no request to any address; the
    scene is drawn (many colours, not blank); moving the slider to the closest approach
    changes the robot mesh, the caption and the picture; Play advances the frames."""
    from chromium_cdp import Chromium

    _, report = verified
    with Chromium() as browser:
        browser.open(report.as_uri())
        browser.wait_for("document.querySelector('.replay').dataset.ready === '1'")
        assert browser.errors == []
        assert all(u.startswith(("file:", "data:")) for u in browser.requests), browser.requests
        before = _image(browser.screenshot(".replay-plot"))
        white = (before > 245).all(axis=2).mean()
        colours = len(np.unique(before.reshape(-1, 3), axis=0))
        assert white < 0.97 and colours > 100, (white, colours)
        x0 = browser.evaluate("document.querySelector('.replay-plot').data[0].x")
        caption0 = browser.evaluate("document.querySelector('.replay-caption').textContent")
        browser.evaluate(
            "(() => { const s = document.querySelector('.replay-slider');"
            " s.value = Math.floor(s.max / 2); s.dispatchEvent(new Event('input')); })()"
        )
        browser.wait_for("document.querySelector('.replay').dataset.frame !== '0'")
        x1 = browser.evaluate("document.querySelector('.replay-plot').data[0].x")
        caption1 = browser.evaluate("document.querySelector('.replay-caption').textContent")
        assert x1 != x0 and caption1 != caption0 and caption1.startswith("t = ")
        after = _image(browser.screenshot(".replay-plot"))
        assert np.abs(after - before).max(axis=2).__gt__(30).mean() > 0.002
        browser.evaluate(
            "(() => { const s = document.querySelector('.replay-slider'); s.value = 0;"
            " s.dispatchEvent(new Event('input'));"
            " document.querySelector('.replay-play').click(); })()"
        )
        browser.wait_for("+document.querySelector('.replay').dataset.frame >= 3", timeout=30)
        assert browser.errors == []


@pytest.mark.slow
def test_changed_human_file_gives_a_note(verified, tmp_path) -> None:
    """A run whose human file no longer has the recorded SHA-256 is not replayed with the new
    motion: the section is a note naming the change."""
    import dataclasses

    from ssmcheck.sim.run_file import read_run, write_run

    result, _ = verified
    run = read_run(Path(result.run_path))
    copy = tmp_path / "human.csv"
    copy.write_text(Path(run.metadata.human.path).read_text() + "\n")
    meta = run.metadata.model_copy(
        update={"human": run.metadata.human.model_copy(update={"path": str(copy)})}
    )
    moved = tmp_path / "run.parquet"
    write_run(moved, run.table, meta)
    _, sections = render_replays([dataclasses.replace(result, run_path=str(moved))])
    assert sections[0].startswith('<p class="note">No 3-D replay: ')
    assert "human file changed since the run" in sections[0]
