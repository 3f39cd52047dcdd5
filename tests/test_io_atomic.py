"""ssmcheck.io.atomic.write_atomic: all or nothing, never through a planted link (issue 11)."""

from __future__ import annotations

import errno
import os
import threading
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from ssmcheck.errors import EXIT_INPUT
from ssmcheck.io.atomic import OutputError, check_writable, write_atomic


def test_writes_text_bytes_and_callables(tmp_path: Path) -> None:
    """Text is UTF-8, bytes are verbatim, a callable receives the open binary file."""
    write_atomic(tmp_path / "a.txt", "µ\n")
    write_atomic(tmp_path / "b.bin", b"\x00\x01")
    write_atomic(tmp_path / "c.bin", lambda f: f.write(b"xyz"))
    assert (tmp_path / "a.txt").read_bytes() == "µ\n".encode()
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    assert (tmp_path / "c.bin").read_bytes() == b"xyz"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.bin", "c.bin"]


def test_a_planted_symlink_at_the_target_is_replaced_not_followed(tmp_path: Path) -> None:
    """Issue 11: ``<output>`` (or the old fixed ``<output>.tmp``) as a symlink to a victim file:
    the victim keeps its content; the target becomes a regular file."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    target = tmp_path / "run.parquet"
    target.symlink_to(victim)
    (tmp_path / "run.parquet.tmp").symlink_to(victim)
    write_atomic(target, "new")
    assert victim.read_text() == "precious"
    assert not target.is_symlink() and target.read_text() == "new"


def test_failure_keeps_the_old_file_and_removes_the_temporary(tmp_path: Path) -> None:
    """A writer that raises half-way: the previous content stays, no temporary file remains."""
    target = tmp_path / "report.md"
    target.write_text("old")

    def half(handle) -> None:
        handle.write(b"partial")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OutputError) as info:
        write_atomic(target, half, field="--out")
    assert info.value.exit_code == EXIT_INPUT
    assert str(info.value) == (
        f"{target}: --out: cannot write the output (No space left on device) "
        "(check that the folder exists, is writable and has free space)"
    )
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["report.md"]


def test_missing_folder_and_folder_target_are_one_line_errors(tmp_path: Path) -> None:
    """No such folder, or a folder as the target: OutputError (exit 2), nothing created."""
    with pytest.raises(OutputError, match="No such file or directory"):
        write_atomic(tmp_path / "absent" / "x.txt", "x")
    with pytest.raises(OutputError, match="the output is a folder"):
        write_atomic(tmp_path, "x")
    assert list(tmp_path.iterdir()) == []


def test_concurrent_writers_leave_one_complete_file(tmp_path: Path) -> None:
    """Issue 11: two writers of one run file at once; the result is one of the two complete
    Parquet files (readable, 1000 rows of one writer), never a mix, and no temporary file."""
    target = tmp_path / "run.parquet"
    tables = [pa.table({"t": [float(k)] * 1000}) for k in (1, 2)]
    errors: list[BaseException] = []

    def write(table: pa.Table) -> None:
        try:
            for _ in range(20):
                write_atomic(target, lambda f, table=table: pq.write_table(table, f))
        except BaseException as error:  # noqa: BLE001 - reported below
            errors.append(error)

    threads = [threading.Thread(target=write, args=(t,)) for t in tables]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert errors == []
    column = pq.read_table(target)["t"].to_pylist()
    assert len(column) == 1000 and len(set(column)) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["run.parquet"]


def test_permissions_follow_the_umask(tmp_path: Path) -> None:
    """The file gets 0666 & ~umask (like open()), not mkstemp's private 0600."""
    mask = os.umask(0o022)
    try:
        write_atomic(tmp_path / "r.json", "{}")
    finally:
        os.umask(mask)
    assert (tmp_path / "r.json").stat().st_mode & 0o777 == 0o644


def test_check_writable_creates_the_folder_and_refuses_a_file(tmp_path: Path) -> None:
    """A new folder is created (empty afterwards); a path below a regular file is refused."""
    assert check_writable(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert list((tmp_path / "a" / "b").iterdir()) == []
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="cannot write into the output folder"):
        check_writable(tmp_path / "file" / "runs", field="--out")
