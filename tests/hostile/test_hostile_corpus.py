"""Issue 11: every hostile input of the corpus fails cleanly (``hostile_corpus.CASES``).

Per case, run in process through ``ssmcheck.cli.main`` (fd-level capture, so C++ output on fd
2 counts too): the exit code is the expected one (2: input error); stderr is exactly one line
``error: ...`` naming the file, the field and the fix; no traceback; no file under the case's
folder is created, changed or left as a temporary; and no 41-character window of the planted
secret appears on stdout, stderr or in any file written. A few subprocess tests run the real
console entry point.
"""

from __future__ import annotations

import errno
import hashlib
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from hostile_corpus import CASES, SECRET, Case, build, leaked, simulate_argv

_LIMIT_VARIABLES = [k for k in os.environ if k.startswith("SSMCHECK_LIMIT_")]


@pytest.fixture(autouse=True)
def _isolated(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch):
    """Own capsule cache; limit variables a case sets are undone afterwards."""
    monkeypatch.setenv("SSMCHECK_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "hostile-cache"))
    saved = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(saved)


def snapshot(root: Path) -> dict[str, str]:
    """Relative path -> SHA-256 of every regular file under ``root`` (links not followed)."""
    out = {}
    for folder, _, files in os.walk(root):
        for name in files:
            path = Path(folder) / name
            info = path.lstat()
            if stat.S_ISREG(info.st_mode):
                out[str(path.relative_to(root))] = hashlib.sha256(path.read_bytes()).hexdigest()
            else:
                out[str(path.relative_to(root))] = f"special {stat.S_IFMT(info.st_mode)}"
    return out


def run_in_process(argv: list[str], capfd: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``ssmcheck <argv>`` through the console entry point, in this process."""
    from ssmcheck.cli import main

    capfd.readouterr()
    saved = sys.argv
    sys.argv = ["ssmcheck", *argv]
    try:
        main()
        code = 0
    except SystemExit as done:
        code = done.code if isinstance(done.code, int) else 1
    finally:
        sys.argv = saved
    out, err = capfd.readouterr()
    return code, out, err


def _restore_modes(root: Path) -> None:
    for folder, dirs, _ in os.walk(root):
        for name in dirs:
            os.chmod(Path(folder) / name, 0o755)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_input(case: Case, tmp_path: Path, capfd, monkeypatch) -> None:
    """The case exits with its code, one stderr line naming file/field/fix, writes nothing
    and quotes at most 40 characters of the planted secret."""
    proj = build(tmp_path)
    argv = case.make(proj)
    if "ro" in {Path(a).parent.name for a in argv} and os.geteuid() == 0:
        _read_only_for_root(monkeypatch)  # root ignores mode bits: inject the kernel's answer
    before = snapshot(tmp_path)
    try:
        code, out, err = run_in_process(argv, capfd)
    finally:
        _restore_modes(tmp_path)
    after = snapshot(tmp_path)
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in out + err, err
    assert code == case.code, f"exit {code}\n{err}"
    assert not [p for p in after if p.endswith(".tmp")], after
    written = {p: h for p, h in after.items() if p not in before or before[p] != h}
    texts = [out, err]
    if case.reports:
        assert all(p.startswith("proj/out/") for p in written), written
        report = tmp_path / "proj" / "out" / "report.md"
        assert report.is_file(), written
        md = report.read_text()
        for needle in case.needles:
            assert needle in md, md
        texts += [(tmp_path / p).read_text(errors="replace") for p in written]
    else:
        assert written == {}, written
        assert len(lines) == 1, err
        assert lines[0].startswith("error: "), err
        assert lines[0].endswith(")"), f"no fix in parentheses: {lines[0]}"
        for needle in case.needles:
            assert needle in lines[0], lines[0]
    assert not any(leaked(t) for t in texts), "more than 40 characters of the secret leaked"


def _read_only_for_root(monkeypatch: pytest.MonkeyPatch) -> None:
    import ssmcheck.io.atomic as atomic

    def refuse(*args, **kwargs):
        raise OSError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)


def test_corpus_covers_every_input_kind() -> None:
    """At least 60 cases, and every input kind of issue 11 is represented."""
    kinds = {c.kind for c in CASES}
    assert len(CASES) >= 60
    assert {"urdf", "trajectory", "human", "vicon", "cell", "project", "run", "cli"} <= kinds
    assert len({c.id for c in CASES}) == len(CASES)


def test_secret_detector_catches_a_leak_and_allows_an_excerpt() -> None:
    """The leak detector fires on 41 characters of the secret and not on 40."""
    assert leaked(f"x {SECRET[3:44]} y")
    assert not leaked(f"x {SECRET[:40]} y {SECRET[7:47]}")


def test_disk_full_while_writing_the_run_file_exits_2_and_leaves_nothing(
    tmp_path: Path, capfd, monkeypatch
) -> None:
    """ENOSPC at fsync of the run file: exit 2, one line, no run file, no temporary file."""
    import ssmcheck.io.atomic as atomic

    proj = build(tmp_path)

    def full(fd: int) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(atomic.os, "fsync", full)
    out_dir = proj / "out"
    argv = simulate_argv(proj, out=str(out_dir / "run.parquet"))
    code, out, err = run_in_process(argv, capfd)
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "No space left on device" in lines[0], err
    assert "--output" in lines[0] and "free space" in lines[0]
    assert list(out_dir.iterdir()) == []


def test_short_reaction_time_warning_is_one_line_without_source(tmp_path: Path, capfd) -> None:
    """The short-T_r warning is printed as 'warning: ...' on one line, no Python source line
    (the run itself then fails for its own reason: here an existing output without --force)."""
    proj = build(tmp_path)
    (proj / "cell.yaml").write_text("ssm: {T_r: 0.001}\n")
    (proj / "out").mkdir()
    (proj / "out" / "run.parquet").write_bytes(b"old")
    argv = simulate_argv(proj, "--cell", str(proj / "cell.yaml"))
    code, out, err = run_in_process(argv, capfd)
    lines = [line for line in err.splitlines() if line.strip()]
    warnings = [line for line in lines if "T_r" in line]
    assert all(line.startswith("warning: ") for line in warnings), err
    assert not any("warnings.warn" in line or "stacklevel" in line for line in lines), err
    assert code == 2 and lines[-1].startswith("error: ") and "output exists" in lines[-1], err


def _subprocess(*argv: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *argv],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


def test_subprocess_proc_environ_as_trajectory_csv_is_refused(tmp_path: Path) -> None:
    """The issue's leak, as a user runs it: exit 2, one line, no environment variable."""
    proj = build(tmp_path)
    bead = proj / "trajectories" / "bead.yaml"
    bead.write_text(bead.read_text().replace("dispense_bead_panda.csv", "/proc/self/environ"))
    env_secret = os.environ.get("PATH", "")
    done = _subprocess("trajectory", "inspect", str(bead), cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "special file" in done.stderr
    assert env_secret[:41] not in done.stderr + done.stdout


def test_subprocess_nan_urdf_prints_one_line(tmp_path: Path) -> None:
    """NaN in a URDF: one line from ssmcheck, none of urdfdom's C++ lines."""
    from hostile_corpus import urdf

    path = tmp_path / "nan.urdf"
    path.write_text(urdf(tip="0 nan 0"))
    done = _subprocess("robot", "inspect", str(path), "--frame", "tip", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    assert "joint[tip_joint].origin.xyz" in done.stderr and ".cpp" not in done.stderr


def test_subprocess_usage_error_is_one_line(tmp_path: Path) -> None:
    """A usage error: exit 2 and one line (click prints three by default)."""
    done = _subprocess("simulate", "--robot", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "--robot" in done.stderr, done.stderr


def test_sweep_speed_scale_does_not_copy_a_csv_from_outside(tmp_path: Path) -> None:
    """A sweep's derived trajectory copies the original's CSV: ``csv: ../../etc/passwd`` (or
    /proc/self/environ) is refused as load_trajectory refuses it, not copied into the sweep."""
    from ssmcheck.errors import TrajectoryError
    from ssmcheck.sweep.speed_scale import scaled_trajectory

    proj = build(tmp_path)
    bead = proj / "trajectories" / "bead.yaml"
    original = bead.read_text()
    for reference, message in (
        ("../../../../../../etc/passwd", "outside the project"),
        ("/proc/self/environ", "special file"),
    ):
        bead.write_text(original.replace("dispense_bead_panda.csv", reference))
        with pytest.raises(TrajectoryError, match=message):
            scaled_trajectory(bead, 2.0, tmp_path / "inputs")
    assert not (tmp_path / "inputs").exists()
