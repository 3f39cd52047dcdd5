"""The CI recipes, run as written, in a cell repository that holds no ssmcheck source (issue 12).

A wheel is built from this checkout; each recipe's shell lines run in a fresh virtual
environment with that wheel as ``$SSMCHECK_SPEC`` (the configurable source), in a repository
made by ``ssmcheck init``. Nothing is downloaded: pip runs with ``--no-index``, and the new
environment holds the dependencies already installed here as symlinks to this interpreter's
site-packages (every entry except ssmcheck itself).
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from test_cli_recipes import shell_lines

REPO = Path(__file__).parents[1]
pytestmark = pytest.mark.slow


def _run(argv, cwd: Path, env: dict[str, str], shell: bool = False) -> subprocess.CompletedProcess:
    done = subprocess.run(
        argv, cwd=cwd, env=env, shell=shell, capture_output=True, text=True, timeout=900
    )
    assert done.returncode == 0, f"{argv}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """A wheel of this checkout (hatchling from the test environment, no build isolation)."""
    out = tmp_path_factory.mktemp("wheel")
    _run(
        [sys.executable, "-m", "pip", "wheel", "--no-build-isolation", "--no-deps", "-q", "-w"]
        + [str(out), str(REPO)],
        REPO,
        {**os.environ, "PIP_NO_INDEX": "1"},
    )
    (built,) = out.glob("ssmcheck-*.whl")
    return built


def _venv(path: Path, cache: Path) -> dict[str, str]:
    """A new virtual environment holding this interpreter's packages (as symlinks) but not
    ssmcheck; the process environment to run in it."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(path)], check=True)
    (purelib,) = path.glob("lib/python*/site-packages")
    for folder in site.getsitepackages():
        for entry in Path(folder).iterdir():
            name = entry.name.lower()
            if "ssmcheck" in name or name.startswith("__editable__"):
                continue
            if not (purelib / entry.name).exists():
                (purelib / entry.name).symlink_to(entry)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env.pop("GITHUB_ACTIONS", None)
    env.pop("GITHUB_STEP_SUMMARY", None)
    env.update(
        VIRTUAL_ENV=str(path),
        PATH=f"{path / 'bin'}{os.pathsep}{os.environ['PATH']}",
        PIP_NO_INDEX="1",  # nothing may be downloaded: the dependencies are already there
        PIP_CACHE_DIR=str(cache),
        PIP_DISABLE_PIP_VERSION_CHECK="1",
    )
    return env


@pytest.fixture(scope="module")
def cell(tmp_path_factory, wheel) -> Path:
    """A cell repository from `ssmcheck init --ci both` with its baseline recorded.

    Only the "nobody" recording is kept: this test is about installing and running the
    recipes, not about the controller's verdicts (tested in test_experiments.py and
    test_gate_scenarios.py), and one scenario keeps it short.
    """
    root = tmp_path_factory.mktemp("template")
    env = _venv(root / "venv", root / "cache")
    _run(["python", "-m", "pip", "install", "-q", str(wheel)], root, env)
    _run(["ssmcheck", "init", "cell", "--ci", "both"], root, env)
    (root / "cell" / "human_traces" / "elbow_hinder.csv").unlink()
    _run(["ssmcheck", "gate", "--update-baseline"], root / "cell", env)
    assert (root / "cell" / "reports" / "baseline.json").is_file()
    # the example project bundled in the wheel loads from site-packages (what `demo` runs)
    code = (
        "from ssmcheck.project import load_project; from ssmcheck.resources import example_root;"
        " p = load_project(example_root() / 'ssmcheck.yaml');"
        " print(example_root(), len(p.scenarios))"
    )
    where, count = _run(["python", "-c", code], root, env).stdout.split()
    assert where.startswith(str(root / "venv")) and int(count) >= 4
    return root / "cell"


def test_the_wheel_carries_the_example_project(wheel):
    """The wheel ships the example project, trajectories, traces, baseline and CI recipes."""
    import zipfile

    names = set(zipfile.ZipFile(wheel).namelist())
    for name in (
        "ssmcheck/examples/ssmcheck.yaml",
        "ssmcheck/examples/trajectories/reel_insertion_panda.yaml",
        "ssmcheck/examples/human_traces/handover_0.csv",
        "ssmcheck/examples/reports/baseline.json",
        "ssmcheck/examples/cli/github-actions.yml",
        "ssmcheck/templates/ssmcheck.yaml",
    ):
        assert name in names, name


@pytest.mark.parametrize("recipe", ["github-actions.yml", "gitlab-ci.yml"])
def test_recipe_runs_in_a_repository_without_ssmcheck_source(tmp_path, recipe, wheel, cell):
    """Each shell line of the recipe runs green in a copy of the scaffolded repository: the
    pinned install from $SSMCHECK_SPEC (here the wheel), then the gate; ssmcheck is imported
    from the new environment, the reports are written, and on GitHub the job summary gets
    the Markdown report and the gate table."""
    repo = tmp_path / "repo"
    shutil.copytree(cell, repo)
    assert not (repo / "src").exists() and not (repo / "pyproject.toml").exists()
    env = _venv(tmp_path / "venv", tmp_path / "cache")
    document = yaml.safe_load((REPO / "cli" / recipe).read_text())
    if recipe == "github-actions.yml":
        summary = tmp_path / "step_summary.md"
        variables = dict(document["env"])
        env.update(GITHUB_ACTIONS="true", GITHUB_STEP_SUMMARY=str(summary))
    else:
        variables = dict(document["ssmcheck-gate"]["variables"])
        env.update(CI_PROJECT_DIR=str(repo))
    assert "SSMCHECK_SPEC" in variables and "PIP_CACHE_DIR" in variables
    env["SSMCHECK_SPEC"] = str(wheel)  # the configurable source, set as a CI variable would

    lines = shell_lines(recipe)
    assert any('pip install "$SSMCHECK_SPEC"' in line for line in lines), lines
    for line in lines:
        done = _run(line, repo, env, shell=True)
    assert "ssmcheck gate: passed" in done.stdout
    where = _run(["python", "-c", "import ssmcheck; print(ssmcheck.__file__)"], repo, env)
    assert where.stdout.strip().startswith(str(tmp_path / "venv")), where.stdout
    for name in ("report.html", "report.md", "report.json", "junit.xml", "gate.md"):
        assert (repo / "reports" / name).is_file(), name
    if recipe == "github-actions.yml":
        text = summary.read_text()
        assert "## ssmcheck compliance report: ssmcheck.yaml: ✅ PASS" in text
        assert "## ssmcheck gate: passed" in text
        assert "::error" not in done.stdout
