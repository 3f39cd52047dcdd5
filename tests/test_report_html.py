"""Tests of ssmcheck.report.html: one self-contained file with every plot embedded."""

from __future__ import annotations

import base64
import dataclasses
import re
from html.parser import HTMLParser

import pytest
from report_cases import ERROR_MESSAGE, error_result, fail_result, pass_result, truncated_result

from ssmcheck.report import write_reports
from ssmcheck.report.html import render_html
from ssmcheck.report.plots import PLOT_KINDS
from ssmcheck.verify.result import Verdict

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class _Collector(HTMLParser):
    """Collects every tag with its attributes, and every reference-bearing attribute."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str]]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, {k: v or "" for k, v in attrs}))


def _tags(text: str) -> list[tuple[str, dict[str, str]]]:
    parser = _Collector()
    parser.feed(text)
    parser.close()
    return parser.tags


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The HTML report of a FAIL invocation (pass, fail, error), written by write_reports."""
    out = tmp_path_factory.mktemp("html") / "sub" / "report.html"
    results = [pass_result(), fail_result(), error_result()]
    paths = write_reports(results, [f"html:{out}"], title="cell 3")
    return paths, out, out.read_text(encoding="utf-8")


def test_written_as_one_file_even_when_failing(written):
    """The report is written for a FAIL/ERROR invocation, as exactly one file."""
    paths, out, text = written
    assert paths == [out]
    assert [p.name for p in out.parent.iterdir()] == ["report.html"]
    assert text.startswith("<!DOCTYPE html>")
    assert "<title>cell 3</title>" in text


def test_every_plot_kind_is_an_embedded_png(written):
    """Each scenario with a series embeds each plot kind as a data-URI PNG that decodes."""
    _, _, text = written
    images = [a for tag, a in _tags(text) if tag == "img"]
    kinds = [a["data-plot"] for a in images]
    assert kinds == list(PLOT_KINDS) * 2  # pass and fail carry series; the ERROR run has none
    for a in images:
        prefix = "data:image/png;base64,"
        assert a["src"].startswith(prefix)
        assert base64.b64decode(a["src"][len(prefix) :], validate=True).startswith(PNG_MAGIC)
    assert text.count('<img data-plot="distance" ') == 2
    assert "No plots: the verifier produced no time series." in text


def test_no_network_references(written):
    """No address anywhere: no http(s) URL, no src/href outside data: URIs and #anchors."""
    _, _, text = written
    assert "http://" not in text and "https://" not in text
    assert "<script" not in text and "<link" not in text
    for _, attrs in _tags(text):
        for name in ("src", "href"):
            if name in attrs:
                assert attrs[name].startswith(("data:", "#")), attrs[name]
    assert not re.search(r"url\(", text)


def test_tables_show_verdicts_and_worst_violation(written):
    """The page shows each verdict, the worst SSM violation and the ERROR reason."""
    _, _, text = written
    for verdict in (Verdict.PASS, Verdict.FAIL, Verdict.ERROR):
        assert f">{verdict.value}</span>" in text
    assert "<h1>cell 3 " in text and ">ERROR</span></h1>" in text
    assert "panda_link4" in text and "forearm_right" in text
    assert "-0.12 m/s" in text
    assert "<h3>Violations (4)</h3>" in text
    assert "<td>tol_p</td>" in text
    assert ERROR_MESSAGE in text


def test_names_are_escaped():
    """A scenario name with markup is shown as text, not interpreted."""
    r = dataclasses.replace(error_result(), scenario="<script>alert(1)</script>")
    text = render_html([r])
    assert "<script>" not in text
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text


def test_closest_approach_left_out_without_snapshot():
    """Without snapshot capsules the picture of the closest approach is omitted, others kept."""
    r = fail_result()
    series = dataclasses.replace(
        r.series, robot_segments=r.series.robot_segments[:0], robot_radii=r.series.robot_radii[:0]
    )
    text = render_html([dataclasses.replace(r, series=series)])
    kinds = [a["data-plot"] for tag, a in _tags(text) if tag == "img"]
    assert kinds == [k for k in PLOT_KINDS if k != "closest_approach"]


def test_unlisted_violations_are_noted():
    """A verifier that counted 6 but listed 4 violations is reported as such."""
    text = render_html([truncated_result()])
    assert "<h3>Violations (6)</h3>" in text
    assert "4 of 6 shown; the verifier listed 4 (JSON report), counted the rest." in text


def _many_violations(n: int):
    """The failing run with ``n`` listed SSM violations, 10 ms apart, margins -0.001 * k."""
    from ssmcheck.verify.result import CheckOutcome, Violation

    r = fail_result("reel_darting")
    listed = tuple(
        Violation("ssm", 0.01 * k, 0.3 + 0.001 * k, 0.3, -0.001 * k, "panda_link4", "hand")
        for k in range(1, n + 1)
    )
    checks = tuple(
        CheckOutcome("ssm", c.samples_checked, n, -0.001 * n, listed[-1], "m/s")
        if c.name == "ssm"
        else dataclasses.replace(c, violations=0, worst=None)
        for c in r.checks
    )
    return dataclasses.replace(r, checks=checks, violations=listed)


def test_long_violation_table_is_folded_below_the_plots():
    """60 violations: 20 rows open, 40 folded in a closed <details>, the count stated, and
    the list comes after the plots (issue 12: a 500-row table pushed the plots 20,000 px
    down)."""
    from ssmcheck.report.html import SHOWN_VIOLATION_ROWS

    text = render_html([_many_violations(60)])
    section = text.split("<h3>Violations (60)</h3>")[1]
    open_part, folded = section.split("<details>", 1)
    assert open_part.count("<tr>") == SHOWN_VIOLATION_ROWS + 1  # + header row
    assert "<summary>40 more violation(s)</summary>" in folded
    assert folded.split("</details>")[0].count("<tr>") == 40 + 1
    assert "60 violations; all are in the JSON report." in section
    assert text.index('<img data-plot="distance"') < text.index("<h3>Violations (60)</h3>")
    assert "<details open" not in text


def test_a_short_violation_table_is_not_folded():
    """Four violations are shown in full, without a <details> element."""
    text = render_html([fail_result()])
    assert "<h3>Violations (4)</h3>" in text and "<details>" not in text


def test_nobody_in_the_cell_says_so_instead_of_empty_axes():
    """A run whose human is never present (NaN distances, no human capsules, no unknown
    sample) gets the message and no distance, speeds or closest-approach plot; alpha/s and
    the path remain. A person untracked throughout is not "nobody"."""
    import numpy as np

    from ssmcheck.report.digest import nobody_in_cell

    r = pass_result("reel_nobody")
    nan = np.full_like(r.series.distance, np.nan)
    empty = dataclasses.replace(
        r.series,
        distance=nan,
        v_max=nan,
        v_rh=np.zeros_like(nan),
        human_segments=np.zeros((0, 2, 3)),
        human_radii=np.zeros(0),
        human_labels=(),
    )

    def unknown_margin(margin: float):  # NaN: the human was never unknown
        return tuple(
            dataclasses.replace(c, worst_margin=margin) if c.name == "human_unknown_stopped" else c
            for c in r.checks
        )

    nobody = dataclasses.replace(r, series=empty, checks=unknown_margin(float("nan")))
    assert nobody_in_cell(nobody) and not nobody_in_cell(r)
    assert not nobody_in_cell(dataclasses.replace(nobody, checks=unknown_margin(1e-9)))
    text = render_html([nobody])
    assert "Nobody was in the cell during this run" in text
    kinds = [a["data-plot"] for tag, a in _tags(text) if tag == "img"]
    assert kinds == ["alpha_s", "ee_path"]
    assert "Nobody was in the cell" not in render_html([r])
