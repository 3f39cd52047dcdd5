"""ssmcheck.io.paths: files named in a project stay in the project (issue 11)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ssmcheck.errors import ProjectError
from ssmcheck.io.paths import confine, confined_glob, project_roots


@pytest.fixture()
def project(tmp_path: Path) -> Path:
    """proj/ with a.csv, sub/b.csv and a shared folder beside it."""
    proj = tmp_path / "proj"
    (proj / "sub").mkdir(parents=True)
    (proj / "a.csv").write_text("a")
    (proj / "sub" / "b.csv").write_text("b")
    (tmp_path / "shared").mkdir()
    (tmp_path / "shared" / "c.csv").write_text("c")
    return proj


def _confine(value: str, proj: Path, *roots: Path) -> Path:
    return confine(
        value,
        base=proj,
        roots=roots or (proj,),
        file=proj / "p.yaml",
        field="f",
        error=ProjectError,
    )


def test_inside_passes_outside_refused(project: Path) -> None:
    """A relative file inside resolves; ``..``, absolute paths and links out are refused."""
    assert _confine("sub/b.csv", project) == project / "sub" / "b.csv"
    (project / "link.csv").symlink_to(project.parent / "shared" / "c.csv")
    for value in ("../shared/c.csv", str(project.parent / "shared/c.csv"), "link.csv"):
        with pytest.raises(ProjectError, match="is outside the project"):
            _confine(value, project)


def test_allow_list_admits_a_folder(project: Path) -> None:
    """With the shared folder as a root, its files are admitted."""
    shared = project.parent / "shared"
    assert _confine("../shared/c.csv", project, project, shared) == shared / "c.csv"


def test_special_and_missing_files(project: Path) -> None:
    """/proc, /dev and a FIFO are refused by kind; a missing file says not found."""
    os.mkfifo(project / "pipe.csv")
    with pytest.raises(ProjectError, match="special file"):
        _confine("/proc/self/environ", project)
    with pytest.raises(ProjectError, match="not a regular file"):
        _confine("pipe.csv", project)
    with pytest.raises(ProjectError, match="'nope.csv' not found"):
        _confine("nope.csv", project)


def _glob(pattern: str, proj: Path) -> list[Path]:
    return confined_glob(
        pattern, base=proj, roots=(proj,), file=proj / "p.yaml", field="g", error=ProjectError
    )


def test_globs_match_inside_and_refuse_escapes(project: Path) -> None:
    """``**/*.csv`` finds both files; ``/**``, ``../**`` and ``*/../..`` are refused."""
    assert _glob("**/*.csv", project) == [project / "a.csv", project / "sub" / "b.csv"]
    for pattern, message in (
        ("/**/*.csv", "reaches outside"),
        ("../**/*.csv", "reaches outside"),
        ("sub/*/../../*.csv", "'..' after a wildcard"),
    ):
        with pytest.raises(ProjectError, match=message):
            _glob(pattern, project)


def test_recursive_glob_does_not_follow_a_link_loop_or_a_link_out(project: Path) -> None:
    """A symlink to ``/`` and one to the project itself: ``**`` does not descend into them,
    so the walk stays finite and inside (pathlib does not recurse into symlinked folders)."""
    (project / "root").symlink_to("/")
    (project / "loop").symlink_to(project)
    assert _glob("**/*.csv", project) == [project / "a.csv", project / "sub" / "b.csv"]


def test_a_link_match_pointing_out_is_refused(project: Path) -> None:
    """A file link in the project pointing outside is an error, not silently skipped."""
    (project / "out.csv").symlink_to(project.parent / "shared" / "c.csv")
    with pytest.raises(ProjectError, match="outside the project"):
        _glob("*.csv", project)


def test_too_many_matches_are_refused(project: Path, monkeypatch) -> None:
    """More matches than SSMCHECK_LIMIT_GLOB_MATCHES: refused, naming the variable."""
    monkeypatch.setenv("SSMCHECK_LIMIT_GLOB_MATCHES", "1")
    with pytest.raises(ProjectError, match="more than 1 files.*SSMCHECK_LIMIT_GLOB_MATCHES"):
        _glob("**/*.csv", project)


def test_project_roots_find_the_project_and_its_allow_list(project: Path) -> None:
    """A file under a folder with ssmcheck.yaml gets that folder plus allow_paths as roots;
    a file with no project above gets its own folder."""
    (project / "ssmcheck.yaml").write_text("allow_paths: [../shared]\n")
    assert project_roots(project / "sub" / "b.csv") == (project, project.parent / "shared")
    lonely = project.parent / "shared" / "c.csv"
    assert project_roots(lonely) == (lonely.parent,)
