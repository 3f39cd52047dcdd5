"""``ssmcheck verify``: verdict and exit code, one-line errors, --json and --report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from verify_fixtures import HandRun, Human, build_run

from ssmcheck.cli import main


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("verify_cli")
    clean = build_run(folder, name="clean.parquet")
    front = build_run(
        folder,
        human=Human(p0=(0.85, 0.0, 0.0), p1=(0.85, 0.0, 1.4), radius=0.1),
        name="front.parquet",
    )
    empty = HandRun(
        folder / "empty.parquet",
        clean.table.iloc[:0],
        clean.metadata,
        clean.trajectory,
        clean.human,
    ).write()
    truncated = folder / "truncated.parquet"
    truncated.write_bytes(clean.path.read_bytes()[:1000])
    short = HandRun(
        folder / "short.parquet",
        clean.table.iloc[:200],
        clean.metadata,
        clean.trajectory,
        clean.human,
    ).write(status="incomplete")
    return {
        "folder": folder,
        "clean": clean.path,
        "front": front.path,
        "empty": empty,
        "truncated": truncated,
        "short": short,
    }


def ssmcheck(monkeypatch, capsys, *args: str) -> tuple[int, str, str]:
    """Run the console entry point in-process; return (exit code, stdout, stderr)."""
    monkeypatch.setattr(sys, "argv", ["ssmcheck", *args])
    monkeypatch.setenv("COLUMNS", "160")
    with pytest.raises(SystemExit) as done:
        main()
    out, err = capsys.readouterr()
    return int(done.value.code or 0), out, err


def test_clean_run_exits_0(runs, monkeypatch, capsys):
    """A clean run prints PASS with the checks table and exits 0."""
    code, out, err = ssmcheck(monkeypatch, capsys, "verify", str(runs["clean"]))
    assert code == 0, out + err
    assert "PASS" in out and "path_curve_distance" in out and "FAIL" not in out


def test_violation_exits_1_and_names_it(runs, monkeypatch, capsys):
    """An SSM violation prints FAIL and the worst violation (check, link) and exits 1."""
    code, out, _ = ssmcheck(monkeypatch, capsys, "verify", str(runs["front"]))
    assert code == 1
    assert "FAIL" in out and "ssm" in out and "panda_" in out


def test_incomplete_exits_1(runs, monkeypatch, capsys):
    """An unfinished run is INCOMPLETE, exit 1."""
    code, out, _ = ssmcheck(monkeypatch, capsys, "verify", str(runs["short"]))
    assert code == 1 and "INCOMPLETE" in out


@pytest.mark.parametrize(
    ("key", "message"),
    [("empty", "zero samples"), ("truncated", "not a readable Parquet file")],
)
def test_unusable_run_exits_2_with_one_line(runs, monkeypatch, capsys, key, message):
    """Zero samples and a truncated Parquet are one-line errors on stderr, exit 2, no PASS."""
    code, out, err = ssmcheck(monkeypatch, capsys, "verify", str(runs[key]))
    assert code == 2
    assert message in err and err.count("\n") == 1 and err.startswith("error: ")
    assert "PASS" not in out + err and "Traceback" not in err


def test_json_output(runs, monkeypatch, capsys):
    """--json prints the versioned JSON report on stdout with the verdict and exit code."""
    code, out, _ = ssmcheck(monkeypatch, capsys, "verify", str(runs["front"]), "--json")
    data = json.loads(out)
    assert code == 1 and data["overall_verdict"] == "FAIL" and data["exit_code"] == 1
    scenario = data["scenarios"][0]
    checks = {v["check"] for v in scenario["violations"]}
    assert checks == {"ssm", "ssm_between_samples"}


def test_reports_written_even_on_fail_and_on_error(runs, monkeypatch, capsys):
    """--report json:PATH (repeatable) writes the reports for a FAIL, and an ERROR report for
    an unusable run (still exit 2)."""
    pytest.importorskip("ssmcheck.report")
    folder = runs["folder"]
    out_json, out_md = folder / "r" / "front.json", folder / "r" / "front.md"
    code, _, _ = ssmcheck(
        monkeypatch,
        capsys,
        "verify",
        str(runs["front"]),
        "--report",
        f"json:{out_json}",
        "--report",
        f"md:{out_md}",
    )
    assert code == 1
    assert json.loads(out_json.read_text())["overall_verdict"] == "FAIL"
    assert "ssm" in out_md.read_text()
    err_json = folder / "r" / "empty.json"
    code, _, err = ssmcheck(
        monkeypatch, capsys, "verify", str(runs["empty"]), "--report", f"json:{err_json}"
    )
    assert code == 2 and "zero samples" in err
    report = json.loads(err_json.read_text())
    assert report["overall_verdict"] == "ERROR"
    assert "zero samples" in report["scenarios"][0]["messages"][0]


def test_bad_report_spec_is_a_usage_error(runs, monkeypatch, capsys):
    """A malformed --report is refused before verifying (exit 2, names --report)."""
    code, _, err = ssmcheck(monkeypatch, capsys, "verify", str(runs["clean"]), "--report", "pdf")
    assert code == 2 and "--report" in err


def test_python_m_exit_codes(runs):
    """`python -m ssmcheck verify` returns 0 on the clean run and 2 on a truncated file."""
    for key, expected in (("clean", 0), ("truncated", 2)):
        done = subprocess.run(
            [sys.executable, "-m", "ssmcheck", "verify", str(runs[key])],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == expected, done.stdout + done.stderr
