"""ssmcheck.io.limits: every read bounded, limits configurable from the environment (issue 11)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ssmcheck.errors import HumanTraceError, InputError
from ssmcheck.io.limits import LIMITS, check_work, limit, read_bytes, read_text


def test_defaults_and_environment_overrides(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each limit has its documented default; ``SSMCHECK_LIMIT_<NAME>`` with k/M/G overrides."""
    monkeypatch.delenv("SSMCHECK_LIMIT_HUMAN", raising=False)
    assert limit("human") == LIMITS["human"][0] == 256 * 1024 * 1024
    monkeypatch.setenv("SSMCHECK_LIMIT_HUMAN", "3k")
    assert limit("human") == 3 * 1024
    monkeypatch.setenv("SSMCHECK_LIMIT_HUMAN", "2G")
    assert limit("human") == 2 * 1024**3
    monkeypatch.setenv("SSMCHECK_LIMIT_HUMAN", "-5")
    with pytest.raises(InputError, match="SSMCHECK_LIMIT_HUMAN: not a positive integer"):
        limit("human")


def test_a_file_above_the_limit_is_refused_before_reading(tmp_path: Path, monkeypatch) -> None:
    """1025 bytes against a 1 KiB limit: refused, naming the variable that raises it;
    1024 bytes pass."""
    monkeypatch.setenv("SSMCHECK_LIMIT_YAML", "1k")
    (tmp_path / "ok.yaml").write_bytes(b"a" * 1024)
    (tmp_path / "big.yaml").write_bytes(b"a" * 1025)
    assert len(read_bytes(tmp_path / "ok.yaml", "yaml")) == 1024
    with pytest.raises(InputError, match="larger than the limit of 1 KiB.*SSMCHECK_LIMIT_YAML"):
        read_bytes(tmp_path / "big.yaml", "yaml")


@pytest.mark.parametrize("path", ["/dev/zero", "/dev/urandom", "/proc/self/environ", "/sys/kernel"])
def test_special_files_are_refused(path: str) -> None:
    """Pseudo files (size 0 or endless) are never read."""
    if not os.path.exists(path):
        pytest.skip(f"{path} does not exist here")
    with pytest.raises(HumanTraceError, match="special file"):
        read_bytes(path, "human", error=HumanTraceError)


def test_a_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    """A FIFO with no writer: refused at once (O_NONBLOCK), not a hang."""
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        read_bytes(fifo, "human")


def test_text_refuses_nul_bytes_and_invalid_utf8(tmp_path: Path) -> None:
    """Binary content is one line naming the problem, not a decode traceback."""
    (tmp_path / "nul.csv").write_bytes(b"t\n\x00\x00")
    (tmp_path / "latin.csv").write_bytes(b"caf\xe9")
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbft\n")
    with pytest.raises(InputError, match="contains NUL bytes"):
        read_text(tmp_path / "nul.csv", "human")
    with pytest.raises(InputError, match="not UTF-8 text .byte 3."):
        read_text(tmp_path / "latin.csv", "human")
    assert read_text(tmp_path / "bom.csv", "human") == "t\n"


def test_check_work_refuses_above_the_limit_and_nan(monkeypatch: pytest.MonkeyPatch) -> None:
    """3600 s passes the simulated-time limit, 3601 s and NaN do not."""
    monkeypatch.delenv("SSMCHECK_LIMIT_SIM_TIME", raising=False)
    check_work("sim_time", 3600.0, problem="timeout", fix="shorter")
    for amount in (3601.0, float("nan")):
        with pytest.raises(InputError, match="exceeds the limit of 3600 s.*SSMCHECK_LIMIT_SIM"):
            check_work("sim_time", amount, problem="timeout", fix="shorter")
