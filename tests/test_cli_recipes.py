"""The CI recipes in ``cli/`` call ``ssmcheck`` commands and options that exist."""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from ssmcheck.cli import app

CLI = Path(__file__).parents[1] / "cli"


def shell_lines(recipe: str) -> list[str]:
    """The shell lines a recipe runs: GitHub `run:` blocks, GitLab `script:`, the hook body."""
    path = CLI / recipe
    if recipe.endswith(".sh"):
        return path.read_text().replace("\\\n", " ").splitlines()  # join continued lines
    document = yaml.safe_load(path.read_text())
    lines: list[str] = []
    if recipe == "github-actions.yml":
        for job in document["jobs"].values():
            for step in job["steps"]:
                lines += step.get("run", "").splitlines()
    else:
        for job in document.values():
            if isinstance(job, dict):
                for key in ("before_script", "script", "after_script"):
                    lines += job.get(key, [])
    return lines


def ssmcheck_calls(recipe: str) -> list[list[str]]:
    """Every ``ssmcheck ...`` invocation (arguments after the program name) in a recipe."""
    calls = []
    for line in shell_lines(recipe):
        lexer = shlex.shlex(line, posix=True, punctuation_chars=True)
        lexer.whitespace_split = True
        lexer.commenters = "#"
        command: list[str] = []
        for token in [*lexer, ";"]:
            if token in (";", "&&", "||", "|", "(", ")"):
                while command and command[0] in ("if", "!", "then", "else", "elif"):
                    command.pop(0)
                if command and command[0] == "ssmcheck":
                    calls.append(command[1:])
                command = []
            else:
                command.append(token)
    return calls


RECIPES = ["github-actions.yml", "gitlab-ci.yml", "pre-commit-hook.sh"]


@pytest.mark.parametrize("recipe", RECIPES)
def test_recipe_commands_exist(recipe):
    """Each ssmcheck call, with its options, parses: `<call> --help` exits 0 with the usage."""
    calls = ssmcheck_calls(recipe)
    assert calls, f"{recipe} calls no ssmcheck command"
    runner = CliRunner()
    for call in calls:
        result = runner.invoke(app, [*call, "--help"])
        assert result.exit_code == 0, f"{recipe}: ssmcheck {' '.join(call)}: {result.output}"
        assert f"Usage: ssmcheck {call[0]} " in result.output, result.output
    assert ["gate", "ssmcheck.yaml", "--out", "reports"] in calls


def test_a_misspelt_option_would_be_caught():
    """The check above is not vacuous: an unknown option makes `--help` fail."""
    result = CliRunner().invoke(app, ["gate", "--max-regresion", "0.1", "--help"])
    assert result.exit_code != 0
    assert "No such option" in result.output


def test_python_m_gate_help():
    """`python -m ssmcheck gate --help` and `check --help` exit 0 in a fresh interpreter."""
    for command in ("gate", "check"):
        done = subprocess.run(
            [sys.executable, "-m", "ssmcheck", command, "--help"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 0, done.stderr
        assert "--jobs" in done.stdout and "--out" in done.stdout


def test_github_job_always_publishes_reports():
    """The upload step runs `if: always()` and carries report.md, HTML and JUnit (the job
    summary is written by ssmcheck itself on GitHub, see tests/test_report_github.py)."""
    steps = yaml.safe_load((CLI / "github-actions.yml").read_text())["jobs"]["gate"]["steps"]
    upload = next(s for s in steps if s.get("uses", "").startswith("actions/upload-artifact"))
    assert upload["if"] == "always()"
    assert "reports/report.html" in upload["with"]["path"]
    assert "reports/junit.xml" in upload["with"]["path"]
    assert "reports/report.md" in upload["with"]["path"]


def test_recipes_install_a_pinned_source_with_a_pip_cache():
    """Both recipes install `$SSMCHECK_SPEC` (a pinned default, overridable as a CI variable),
    never `pip install -e .`, and cache pip's download folder (issue 12)."""
    github = yaml.safe_load((CLI / "github-actions.yml").read_text())
    assert github["env"]["SSMCHECK_SPEC"].startswith("${{ vars.SSMCHECK_SPEC || 'ssmcheck==")
    steps = github["jobs"]["gate"]["steps"]
    cache = next(s for s in steps if s.get("uses", "").startswith("actions/cache@"))
    assert cache["with"]["path"] == ".cache/pip"
    assert github["env"]["PIP_CACHE_DIR"].endswith("/.cache/pip")
    assert "${{ env.SSMCHECK_SPEC }}" in cache["with"]["key"]  # a new pin, a new cache
    gitlab = yaml.safe_load((CLI / "gitlab-ci.yml").read_text())["ssmcheck-gate"]
    assert gitlab["variables"]["SSMCHECK_SPEC"].startswith("ssmcheck==")
    assert gitlab["variables"]["PIP_CACHE_DIR"] == "$CI_PROJECT_DIR/.cache/pip"
    assert gitlab["cache"]["paths"] == [".cache/pip"] and "/" not in gitlab["cache"]["key"]
    for recipe in ("github-actions.yml", "gitlab-ci.yml"):
        lines = shell_lines(recipe)
        assert 'python -m pip install "$SSMCHECK_SPEC"' in lines, recipe
        assert not any("install -e" in line for line in lines), recipe


def test_gitlab_job_publishes_junit_always():
    """The GitLab job declares the JUnit report and keeps artifacts on failure."""
    job = yaml.safe_load((CLI / "gitlab-ci.yml").read_text())["ssmcheck-gate"]
    assert job["artifacts"]["when"] == "always"
    assert job["artifacts"]["reports"]["junit"] == "reports/junit.xml"


@pytest.mark.skipif(shutil.which("git") is None, reason="git not installed")
@pytest.mark.parametrize(
    ("staged", "runs"),
    [
        ("trajectories/new.yaml", True),
        ("human_traces/walk.csv", True),
        ("ssmcheck.yaml", True),
        ("src/module.py", False),
        ("docs/ssmcheck.yaml", False),
    ],
)
def test_pre_commit_hook_runs_gate_only_for_scenario_inputs(tmp_path, staged, runs):
    """The hook calls `ssmcheck gate` iff a staged path is a scenario input; its code passes."""
    repo = tmp_path / "repo"
    (repo / Path(staged).parent).mkdir(parents=True)
    (repo / staged).write_text("x\n")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "calls.log"
    fake = bin_dir / "ssmcheck"
    fake.write_text(f'#!/bin/sh\necho "$@" >> {log}\nexit 1\n')
    fake.chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
    git = ["git", "-c", "user.email=t@t", "-c", "user.name=t"]
    subprocess.run([*git, "init", "-q"], cwd=repo, check=True)
    subprocess.run([*git, "add", staged], cwd=repo, check=True)
    done = subprocess.run(
        ["sh", str(CLI / "pre-commit-hook.sh")], cwd=repo, env=env, capture_output=True, text=True
    )
    if runs:
        assert log.read_text().split() == ["gate", "ssmcheck.yaml", "--out", "reports"]
        assert done.returncode == 1 and "ssmcheck gate failed" in done.stderr
    else:
        assert not log.exists()
        assert done.returncode == 0, done.stderr
