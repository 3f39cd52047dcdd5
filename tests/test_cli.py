"""The command line itself: declared commands, light start-up, help texts, exit codes (issue 10,
issue 12)."""

from __future__ import annotations

import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import ssmcheck.commands
from ssmcheck import cli

REPO = Path(__file__).parents[1]
HEAVY = ("numpy", "scipy", "casadi", "pinocchio", "pandas", "pyarrow", "matplotlib")
runner = CliRunner()


def run_main(argv: list[str], monkeypatch, capsys) -> tuple[int, str, str]:
    """Run ``ssmcheck.cli.main`` in process (exit code, stdout, stderr)."""
    monkeypatch.setattr(sys, "argv", ["ssmcheck", *argv])
    with pytest.raises(SystemExit) as done:
        cli.main()
    captured = capsys.readouterr()
    return done.value.code, captured.out, captured.err


def imported_after(argv: list[str], cwd: Path) -> tuple[int, list[str]]:
    """Exit code and the heavy top-level modules imported by ``ssmcheck ARGV`` in a fresh
    interpreter (read from ``sys.modules`` at exit)."""
    code = (
        "import sys\n"
        f"sys.argv = ['ssmcheck', *{argv!r}]\n"
        "from ssmcheck.cli import main\n"
        "try:\n    main()\nexcept SystemExit as done:\n    code = done.code\n"
        f"heavy = sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r}))\n"
        "print('HEAVY=' + ','.join(heavy) + ' CODE=' + str(code), file=sys.stderr)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120
    )
    line = next(x for x in done.stderr.splitlines() if x.startswith("HEAVY="))
    heavy, exit_code = line.removeprefix("HEAVY=").split(" CODE=")
    return int(exit_code), [m for m in heavy.split(",") if m]


def test_every_command_module_is_declared():
    """Each module of ssmcheck.commands is named in cli.COMMANDS (no discovery at start-up)."""
    modules = {i.name for i in pkgutil.iter_modules(ssmcheck.commands.__path__)}
    declared = {module for module, _ in cli.COMMANDS.values()}
    assert modules == declared, f"declare {sorted(modules - declared)} in ssmcheck.cli.COMMANDS"


def test_declared_commands_are_the_registered_ones():
    """Loading every declared module yields exactly the declared command names."""
    loaded: dict[str, object] = {}
    for module in {m for m, _ in cli.COMMANDS.values()}:
        loaded.update(cli.load_commands(module))
    assert set(loaded) == set(cli.COMMANDS)


@pytest.mark.parametrize(
    "argv", [["--help"], ["--version"], ["init", "--help"], ["check"], ["gate"]]
)
def test_light_commands_import_no_numerics(tmp_path, argv):
    """--help, --version, init's help and a check/gate without a project file import none of
    numpy, scipy, casadi, pinocchio, pandas, pyarrow, matplotlib (issue 10: fast start)."""
    code, heavy = imported_after(argv, tmp_path)
    assert heavy == [], f"ssmcheck {' '.join(argv)} imported {heavy}"
    assert code == (2 if argv[0] in ("check", "gate") else 0)


def test_init_imports_no_casadi_or_pinocchio(tmp_path):
    """`ssmcheck init` scaffolds a repository without loading the solver or kinematics."""
    code, heavy = imported_after(["init", str(tmp_path / "cell")], tmp_path)
    assert code == 0
    assert not {"casadi", "pinocchio", "scipy"} & set(heavy), heavy
    assert (tmp_path / "cell" / "ssmcheck.yaml").is_file()


def test_root_help_lists_every_command_with_its_line():
    """`ssmcheck --help` lists the declared commands and their one-line help."""
    result = runner.invoke(cli.app, ["--help"])
    assert result.exit_code == 0, result.output
    for name, (_, line) in cli.COMMANDS.items():
        assert f"{name}" in result.output and line in result.output, name


def _leaf_commands() -> list[list[str]]:
    """Every runnable command as its argv prefix (group members expanded)."""
    paths = []
    for name in cli.COMMANDS:
        result = runner.invoke(cli.app, [name, "--help"])
        if "Commands:" in result.output:
            members = result.output.split("Commands:")[1].split()
            group = cli.load_commands(cli.COMMANDS[name][0])[name]
            paths += [[name, m] for m in members if m in group.commands]
        else:
            paths.append([name])
    return paths


@pytest.mark.parametrize("argv", _leaf_commands(), ids=" ".join)
def test_every_command_help_has_an_example(argv):
    """Each command's --help shows an `ssmcheck <command>` example line (issue 12)."""
    result = runner.invoke(cli.app, [*argv, "--help"])
    assert result.exit_code == 0, result.output
    assert "Example" in result.output, result.output
    assert f"ssmcheck {' '.join(argv)}" in result.output.split("Example")[1], result.output


def test_bracketed_units_survive_in_help():
    """Help texts print [m], [s], [m/s] as written (no rich markup eats them)."""
    result = runner.invoke(cli.app, ["human", "inspect", "--help"])
    assert result.exit_code == 0, result.output
    assert "[m/s]" in result.output and "[s]" in result.output and "[m]" in result.output


def test_check_without_project_file_exits_2_with_the_fix(tmp_path, monkeypatch, capsys):
    """`ssmcheck check` in a folder without ssmcheck.yaml: exit 2, one line naming the fixes,
    nothing simulated, nothing written (issue 12: no silent bundled demo)."""
    monkeypatch.chdir(tmp_path)
    for command in ("check", "gate"):
        code, out, err = run_main([command], monkeypatch, capsys)
        assert code == 2
        assert err.startswith(f"error: PROJECT: no ssmcheck.yaml in {tmp_path}")
        assert "ssmcheck init" in err and "ssmcheck demo" in err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert out == ""
    assert list(tmp_path.iterdir()) == []


def test_unknown_command_suggests_the_closest(monkeypatch, capsys):
    """A misspelt command is a usage error (exit 2) with a suggestion."""
    code, _, err = run_main(["chek"], monkeypatch, capsys)
    assert code == 2
    assert "No such command 'chek'" in err and "Did you mean 'check'?" in err


def test_quiet_verbose_json_exclude_each_other(tmp_path, monkeypatch, capsys):
    """Two output modes at once is a usage error before any work."""
    (tmp_path / "ssmcheck.yaml").write_text("robot: panda\n")
    monkeypatch.chdir(tmp_path)
    code, _, err = run_main(["check", "--quiet", "--json"], monkeypatch, capsys)
    assert code == 2 and "--quiet: --quiet, --verbose and --json exclude each other" in err


def test_init_scaffolds_a_project_that_loads(tmp_path, monkeypatch, capsys):
    """`ssmcheck init DIR` writes a project that validates (2 scenarios), a GitHub workflow
    pinned to a version, a .gitignore, and says what to do next."""
    from ssmcheck.project import load_project

    code, out, err = run_main(["init", str(tmp_path / "cell")], monkeypatch, capsys)
    assert code == 0, err
    cell = tmp_path / "cell"
    project = load_project(cell / "ssmcheck.yaml")
    assert [s.name for s in project.scenarios] == [
        "reel_insertion_panda+elbow_hinder@mpc",
        "reel_insertion_panda+nobody@mpc",
    ]
    assert "# [m/s^2] guaranteed robot deceleration" in (cell / "ssmcheck.yaml").read_text()
    workflow = (cell / ".github" / "workflows" / "ssmcheck.yml").read_text()
    assert "SSMCHECK_SPEC: ${{ vars.SSMCHECK_SPEC || 'ssmcheck==" in workflow
    assert not (cell / ".gitlab-ci.yml").exists()
    assert "!/reports/baseline.json" in (cell / ".gitignore").read_text()
    assert f"cd {cell}" in out and "ssmcheck gate --update-baseline" in out


def test_init_never_overwrites_without_force(tmp_path, monkeypatch, capsys):
    """A second init names the existing file and exits 2 without writing; --force rewrites
    the scaffold but leaves the user's .gitignore alone."""
    cell = tmp_path / "cell"
    assert run_main(["init", str(cell), "--ci", "gitlab"], monkeypatch, capsys)[0] == 0
    (cell / "ssmcheck.yaml").write_text("mine\n")
    (cell / ".gitignore").write_text("my ignores\n")
    code, _, err = run_main(["init", str(cell), "--ci", "gitlab"], monkeypatch, capsys)
    assert code == 2 and f"{cell / 'ssmcheck.yaml'}: exists already" in err and "--force" in err
    assert (cell / "ssmcheck.yaml").read_text() == "mine\n"
    code, _, err = run_main(["init", str(cell), "--ci", "gitlab", "--force"], monkeypatch, capsys)
    assert code == 0, err
    assert (cell / "ssmcheck.yaml").read_text().startswith("# ssmcheck project of this cell")
    assert (cell / ".gitignore").read_text() == "my ignores\n"
    assert "ssmcheck gate ssmcheck.yaml" in (cell / ".gitlab-ci.yml").read_text()


def test_init_rejects_an_unknown_ci(tmp_path, monkeypatch, capsys):
    """--ci jenkins is a usage error naming the choices; nothing is written."""
    code, _, err = run_main(["init", str(tmp_path / "c"), "--ci", "jenkins"], monkeypatch, capsys)
    assert code == 2 and "--ci: unknown CI system 'jenkins'" in err and "gitlab" in err
    assert not (tmp_path / "c").exists()


def test_recipes_pin_the_package_version():
    """The CI recipes pin the version pyproject.toml declares (init substitutes it)."""
    import tomllib

    version = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    for recipe in ("github-actions.yml", "gitlab-ci.yml"):
        assert f"ssmcheck=={version}" in (REPO / "cli" / recipe).read_text(), recipe


def test_bundled_example_is_the_repository_project_in_a_checkout():
    """From a source checkout the bundled example is the repository root (one project)."""
    from ssmcheck.resources import example_root

    assert example_root() == REPO.resolve()


def test_demo_help_names_its_output_folder():
    """`ssmcheck demo --help` exists and writes to its own folder by default."""
    result = runner.invoke(cli.app, ["demo", "--help"])
    assert result.exit_code == 0, result.output
    assert "ssmcheck-demo" in result.output


def test_declared_lines_fit_80_columns():
    """Each declared one-line help fits an 80-column `ssmcheck --help` without wrapping."""
    for name, (module, line) in cli.COMMANDS.items():
        assert isinstance(module, str) and len(name) + len(line) <= 70, line


@pytest.fixture
def fake_check(tmp_path, monkeypatch):
    """A project folder whose `run_check` returns hand-built results (no simulation): one
    PASS, one FAIL, reported through the real callbacks and report writers."""
    import shutil

    from report_cases import fail_result, pass_result

    import ssmcheck.check
    from ssmcheck.report import write_reports

    for sub, name in (
        ("trajectories", "reel_insertion_panda.yaml"),
        ("human_traces", "nobody.csv"),
    ):
        (tmp_path / sub).mkdir()
        shutil.copy(REPO / sub / name, tmp_path / sub / name)
    (tmp_path / "ssmcheck.yaml").write_text(
        "robot: panda\nscenarios:\n  - trajectories: [trajectories/*.yaml]\n"
        "    humans: [human_traces/*.csv]\n"
    )

    def run_check(project, *, jobs=None, out_dir, reports=(), on_result=None):
        results = [pass_result(), fail_result()]
        for i, r in enumerate(results, start=1):
            on_result(r, i, len(results), 1.5 * i)
        specs = [f"markdown:{out_dir}/report.md", f"json:{out_dir}/report.json"]
        write_reports(results, specs, title="cell")
        return results

    monkeypatch.setattr(ssmcheck.check, "run_check", run_check)
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    return tmp_path


def test_check_quiet_prints_one_line_per_scenario(fake_check, monkeypatch, capsys):
    """--quiet: exactly the scenario lines and the verdict on stdout, nothing on stderr;
    the exit code follows the FAIL."""
    code, out, err = run_main(["check", "--quiet"], monkeypatch, capsys)
    assert code == 1
    assert out.splitlines() == [
        "PASS  reel_pass (1.5 s)",
        "FAIL  reel_fast_human: ssm 3, joint_velocity_limits 1 (3.0 s)",
        "overall: FAIL  (2 scenario(s): 1 PASS, 1 FAIL) · failing: "
        "reel_fast_human [ssm 3, joint_velocity_limits 1]",
    ]
    assert err == ""


def test_check_default_output_progress_and_failing_section(fake_check, monkeypatch, capsys):
    """Default: a plain progress line per scenario on stderr (with its time); on stdout the
    FAIL scenario's section but not the PASS one's, then the summary."""
    code, out, err = run_main(["check"], monkeypatch, capsys)
    assert code == 1
    lines = err.splitlines()
    assert lines[1:] == [
        "[1/2] PASS  reel_pass (1.5 s)",
        "[2/2] FAIL  reel_fast_human: ssm 3, joint_velocity_limits 1 (3.0 s)",
    ]
    assert "== reel_fast_human  FAIL" in out and "== reel_pass" not in out
    assert "worst violation per check" in out and "ran in 1.5 s" in out


def test_check_json_prints_only_the_report(fake_check, monkeypatch, capsys):
    """--json: stdout is one JSON document (the report), progress stays on stderr."""
    import json

    code, out, err = run_main(["check", "--json"], monkeypatch, capsys)
    assert code == 1
    document = json.loads(out)
    assert [s["scenario"] for s in document["scenarios"]] == ["reel_pass", "reel_fast_human"]
    assert out == (fake_check / "reports" / "report.json").read_text()  # the same document
    assert "[2/2] FAIL" in err


def test_check_on_github_annotates_and_writes_the_job_summary(fake_check, monkeypatch, capsys):
    """With GITHUB_ACTIONS=true: an ::error line for the FAIL scenario on stdout and the
    Markdown report appended to $GITHUB_STEP_SUMMARY."""
    summary = fake_check / "summary.md"
    monkeypatch.setenv("GITHUB_ACTIONS", "true")
    monkeypatch.setenv("GITHUB_STEP_SUMMARY", str(summary))
    code, out, _ = run_main(["check", "--quiet"], monkeypatch, capsys)
    assert code == 1
    errors = [line for line in out.splitlines() if line.startswith("::error ")]
    assert errors == [
        "::error file=ssmcheck.yaml,title=ssmcheck FAIL%3A reel_fast_human"
        "::reel_fast_human: FAIL: ssm 3, joint_velocity_limits 1"
    ]
    assert summary.read_text().startswith("## cell: ❌ FAIL")


def test_demo_runs_the_bundled_project_into_its_own_folder(fake_check, monkeypatch, capsys):
    """`ssmcheck demo` (run_check faked) loads the bundled example, not ./ssmcheck.yaml, and
    writes to ./ssmcheck-demo by default."""
    import ssmcheck.check
    from ssmcheck.resources import example_root

    seen = {}
    fake = ssmcheck.check.run_check

    def spy(project, **kwargs):
        seen["project"], seen["out"] = project.path, kwargs["out_dir"]
        return fake(project, **kwargs)

    monkeypatch.setattr(ssmcheck.check, "run_check", spy)
    code, out, _ = run_main(["demo", "--quiet"], monkeypatch, capsys)
    assert code == 1 and out.splitlines()[-1].startswith("overall: FAIL")
    assert seen["project"] == (example_root() / "ssmcheck.yaml").resolve()
    assert seen["out"] == Path("ssmcheck-demo")
    assert (fake_check / "ssmcheck-demo" / "report.md").is_file()


def test_gate_quiet_ends_with_the_gate_verdict(fake_check, monkeypatch, capsys):
    """`gate --quiet`: the scenario lines, then the gate's verdict and its reasons, no table."""
    import json

    baseline = fake_check / "reports" / "baseline.json"
    baseline.parent.mkdir()
    entry = {"execution_time": 11.5, "nominal_duration": 10.0, "verdict": "PASS"}
    baseline.write_text(
        json.dumps({"schema": "ssmcheck-baseline/1", "scenarios": {"reel_pass": entry}})
    )
    code, out, _ = run_main(["gate", "--quiet"], monkeypatch, capsys)
    lines = out.splitlines()
    assert code == 1
    assert lines[-2].startswith("overall: FAIL") and lines[-1] == "ssmcheck gate: FAILED"
    assert "| scenario |" not in out
