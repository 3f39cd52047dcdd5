"""Tests of the `ssmcheck human` command group (ssmcheck.commands.human)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ssmcheck import cli

REPO = Path(__file__).resolve().parents[1]
RAW = REPO / "human_traces" / "raw"
PICKPLACE = RAW / "PickPlaceCloseHuman_0.csv"
BUNDLED = REPO / "human_traces" / "handover_0.csv"
runner = CliRunner()


def run_main(monkeypatch, capsys, *args: str) -> tuple[int, str, str]:
    """Run the console entry point in-process: (exit code, stdout, stderr)."""
    monkeypatch.setattr(sys, "argv", ["ssmcheck", *args])
    with pytest.raises(SystemExit) as info:
        cli.main()
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.fixture(scope="module")
def pickplace() -> Path:
    """The real pick-and-place recording."""
    if not PICKPLACE.exists():
        pytest.fail(f"real Vicon data missing: {PICKPLACE}")
    return PICKPLACE


def test_inspect_table(pickplace: Path) -> None:
    """The table shows format, frames, rate, duration, gaps and extent; no traceback."""
    result = runner.invoke(cli.app, ["human", "inspect", str(pickplace)], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    for part in (
        "vicon-objects",
        "2155",
        "100 Hz",
        "21.540 s",
        "7: 6 bridged (0.160 s), 1 human unknown (0.200 s)",  # incl. the 2.99 s glitch
        "right_forearm",
        "extent",
    ):
        assert part in result.output, part
    assert "Traceback" not in result.output


def test_inspect_json(pickplace: Path) -> None:
    """--json prints only JSON with the numbers of the summary."""
    result = runner.invoke(cli.app, ["human", "inspect", str(pickplace), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["frames"] == 2155 and data["rate_hz"] == 100.0
    assert data["gaps"]["count"] == 7 and data["gaps"]["unknown"]["count"] == 1
    first = data["gaps"]["list"][0]  # the right shoulder's one-frame glitch at 2.99 s
    assert (first["first_frame"], first["last_frame"], first["bridged"]) == (299, 299, True)
    unknown = next(g for g in data["gaps"]["list"] if not g["bridged"])
    assert (unknown["first_frame"], unknown["last_frame"]) == (683, 701)
    assert len(data["extent_m"]["min"]) == 3


def test_inspect_policy_options(pickplace: Path) -> None:
    """--max-bridge 0.25 bridges the 0.20 s gap too."""
    result = runner.invoke(
        cli.app, ["human", "inspect", str(pickplace), "--json", "--max-bridge", "0.25"]
    )
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["gaps"]["unknown"]["count"] == 0


def test_convert_then_force(monkeypatch, capsys, tmp_path, pickplace: Path) -> None:
    """convert writes the canonical CSV; again without --force: exit 2 and the file is kept;
    with --force: replaced."""
    out = tmp_path / "pp.csv"
    code, stdout, _ = run_main(monkeypatch, capsys, "human", "convert", str(pickplace), str(out))
    assert code == 0 and "wrote" in stdout and "2155 frames, 8 segments" in stdout
    first = out.read_bytes()
    out.write_text("keep")
    code, _, err = run_main(monkeypatch, capsys, "human", "convert", str(pickplace), str(out))
    assert code == 2 and "output file already exists" in err and "--force" in err
    assert out.read_text() == "keep"
    code, _, _ = run_main(
        monkeypatch, capsys, "human", "convert", str(pickplace), str(out), "--force"
    )
    assert code == 0 and out.read_bytes() == first


def test_convert_with_transform_options(monkeypatch, capsys, tmp_path, pickplace: Path) -> None:
    """--rpy-deg 0 0 0 --translation 0 0 1 places raw mm / 1000 positions 1 m higher."""
    out = tmp_path / "raw.csv"
    args = ["human", "convert", str(pickplace), str(out), "--rpy-deg", "0", "0", "0"]
    code, _, err = run_main(monkeypatch, capsys, *args, "--translation", "0", "0", "1")
    assert code == 0, err
    row = out.read_text().splitlines()
    header = next(line for line in row if line.startswith("t,")).split(",")
    first = row[row.index(",".join(header)) + 1].split(",")
    # first row, collar TZ = 552.918335 mm -> torso.p0.z = 1.552918335 m
    assert float(first[header.index("torso.p0.z")]) == pytest.approx(1.552918335, abs=1e-9)


@pytest.mark.parametrize(
    ("extra", "part"),
    [
        (["--rpy-deg", "0", "0", "0", "--quat-wxyz", "1", "0", "0", "0"], "both given"),
        (["--transform", "t.yaml", "--translation", "0", "0", "0"], "cannot be combined"),
        (["--quat-wxyz", "1", "1", "0", "0"], "quaternion is not normalised"),
    ],
)
def test_bad_transform_options_exit_2(monkeypatch, capsys, tmp_path, extra, part) -> None:
    """Conflicting or invalid transform options: exit 2, one-line message, no output."""
    out = tmp_path / "o.csv"
    code, _, err = run_main(monkeypatch, capsys, "human", "convert", str(BUNDLED), str(out), *extra)
    assert code == 2 and part in err and err.count("\n") == 1
    assert not out.exists()


def _corrupt(tmp_path: Path, src: Path, line: int, edit) -> Path:
    lines = src.read_bytes().decode("utf-8-sig").split("\n")
    lines[line] = edit(lines[line])
    out = tmp_path / "corrupt.csv"
    out.write_text("\n".join(lines), encoding="utf-8")
    return out


@pytest.mark.parametrize(
    ("line", "edit", "part"),
    [
        (200, lambda s: s[: len(s) // 2].rsplit(",", 1)[0], "line 201:"),
        (200, lambda s: s.replace(",", ",oops", 3).replace(",oops", ",", 2), "is not a number"),
        (3, lambda s: s.replace("RX,RY", "RY,RX", 1), "line 4, column 3 is 'RY'"),
        (
            200,
            lambda s: s.split(",", 1)[0].replace("196", "195") + "," + s.split(",", 1)[1],
            "duplicated frame number 195",
        ),
    ],
    ids=["truncated row", "text in number", "shuffled header", "duplicated timestamp"],
)
def test_corrupted_vicon_exit_2(monkeypatch, capsys, tmp_path, pickplace, line, edit, part):
    """Corrupted copies of a real file: inspect and convert exit 2 with a one-line error."""
    bad = _corrupt(tmp_path, pickplace, line, edit)
    for args in (["inspect", str(bad)], ["convert", str(bad), str(tmp_path / "o.csv")]):
        code, out, err = run_main(monkeypatch, capsys, "human", *args)
        assert code == 2, (args, err)
        assert err.startswith("error: ") and part in err and err.count("\n") == 1, err
        assert str(bad) in err and "Traceback" not in err + out
    assert not (tmp_path / "o.csv").exists()


def test_python_m_inspect_bundled() -> None:
    """`python -m ssmcheck human inspect --json` on a bundled trace exits 0 (subprocess)."""
    proc = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "human", "inspect", str(BUNDLED), "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["format"] == "canonical-csv" and data["frames"] == 1454
    assert data["gaps"]["bridged"]["count"] == 2 and data["gaps"]["unknown"]["count"] == 0


def test_missing_file_exit_2(monkeypatch, capsys, tmp_path) -> None:
    """A missing input is an input error (exit 2), not an internal error."""
    code, _, err = run_main(monkeypatch, capsys, "human", "inspect", str(tmp_path / "no.csv"))
    assert code == 2 and "cannot read file" in err
