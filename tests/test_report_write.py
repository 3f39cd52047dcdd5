"""Tests of ssmcheck.report.write_reports: --report FORMAT:PATH specs and safe writing."""

from __future__ import annotations

import dataclasses
import json
import xml.etree.ElementTree as ET

import pytest
from report_cases import error_result, fail_result, pass_result

from ssmcheck.errors import UsageError
from ssmcheck.report import parse_report_spec, write_reports
from ssmcheck.verify.result import CHECKS

VALID = "json, markdown (or md), junit, html"


@pytest.mark.parametrize(
    ("spec", "problem"),
    [
        ("xml:out.xml", "unknown report format 'xml' in 'xml:out.xml'"),
        ("report.json", "'report.json' is not FORMAT:PATH"),
        ("json:", "'json:' is not FORMAT:PATH"),
        (":out.json", "unknown report format '' in ':out.json'"),
    ],
)
def test_bad_spec_names_option_and_valid_formats(spec, problem):
    """A bad spec raises UsageError naming --report, the problem and the valid formats."""
    with pytest.raises(UsageError) as info:
        parse_report_spec(spec)
    message = str(info.value)
    assert message.startswith(f"--report: {problem} (")
    assert VALID in message and "FORMAT:PATH" in message
    assert "\n" not in message


def test_aliases_and_case():
    """md is markdown; format names are case-insensitive; the path is kept."""
    assert parse_report_spec("md:a/b.md") == ("markdown", parse_report_spec("markdown:a/b.md")[1])
    assert parse_report_spec("HTML:x.html").format == "html"


def test_bad_spec_writes_nothing(tmp_path):
    """Specs are all validated first: one bad spec means no file is written."""
    good = tmp_path / "r.json"
    with pytest.raises(UsageError, match="unknown report format 'pdf'"):
        write_reports([fail_result()], [f"json:{good}", f"pdf:{tmp_path / 'r.pdf'}"])
    assert list(tmp_path.iterdir()) == []


def test_all_formats_written_for_failing_results(tmp_path):
    """Every format is written when the verdict is FAIL, parsable, into created directories."""
    specs = {
        "json": tmp_path / "out" / "r.json",
        "md": tmp_path / "out" / "r.md",
        "junit": tmp_path / "junit" / "r.xml",
        "html": tmp_path / "r.html",
    }
    results = [pass_result(), fail_result()]
    paths = write_reports(results, [f"{k}:{p}" for k, p in specs.items()], title="T")
    assert paths == list(specs.values())
    assert json.loads(specs["json"].read_text())["overall_verdict"] == "FAIL"
    assert specs["md"].read_text().startswith("## T: ❌ FAIL")
    assert len(ET.parse(specs["junit"]).getroot().findall("testsuite/testcase")) == 2 * len(CHECKS)
    assert specs["html"].read_text().startswith("<!DOCTYPE html>")
    leftovers = [p.name for p in tmp_path.rglob("*") if p.name.endswith(".tmp")]
    assert leftovers == []


def test_existing_report_is_replaced(tmp_path):
    """Writing over an earlier report replaces it completely (rename, not append)."""
    target = tmp_path / "r.md"
    target.write_text("old content that is longer than the new report " * 200)
    write_reports([error_result()], [f"md:{target}"])
    text = target.read_text()
    assert "old content" not in text and "ERROR" in text
    assert oct(target.stat().st_mode & 0o777) == "0o644"


def test_refuses_to_overwrite_an_input(tmp_path):
    """A report path equal to a verified run's input is refused and the input is untouched."""
    run = tmp_path / "run.parquet"
    run.write_bytes(b"PAR1 data")
    r = dataclasses.replace(
        fail_result(), run_path=str(run), inputs={"urdf": str(tmp_path / "p.urdf")}
    )
    with pytest.raises(UsageError) as info:
        write_reports([r], [f"json:{run}"])
    assert "would overwrite an input (run of scenario 'reel_fast_human')" in str(info.value)
    assert run.read_bytes() == b"PAR1 data"
    with pytest.raises(UsageError, match=r"urdf of scenario 'reel_fast_human'"):
        write_reports([r], [f"html:{tmp_path / 'sub' / '..' / 'p.urdf'}"])


def test_duplicate_targets_and_directories_are_refused(tmp_path):
    """Two specs for one file, or a directory as target, raise UsageError."""
    with pytest.raises(UsageError, match="write the same file"):
        write_reports([pass_result()], [f"json:{tmp_path}/a", f"md:{tmp_path}/a"])
    with pytest.raises(UsageError, match="names a directory"):
        write_reports([pass_result()], [f"json:{tmp_path}"])


def test_unwritable_target_is_a_usage_error(tmp_path):
    """A target below a regular file cannot be created: UsageError naming the file."""
    blocker = tmp_path / "file"
    blocker.write_text("x")
    target = blocker / "r.json"
    with pytest.raises(UsageError) as info:
        write_reports([pass_result()], [f"json:{target}"])
    assert str(info.value).startswith(f"{target}: --report: cannot write the json report: ")
