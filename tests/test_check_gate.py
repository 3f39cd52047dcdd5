"""``run_gate`` against a baseline, on hand-built results; one slow end-to-end ``check``."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from ssmcheck.check import read_baseline, run_gate, write_baseline
from ssmcheck.errors import ProjectError, UsageError
from ssmcheck.verify.result import CHECKS, CheckOutcome, Summary, Verdict, VerificationResult

REPO = Path(__file__).parents[1]


def result(name: str, execution_time: float, verdict: Verdict = Verdict.PASS) -> VerificationResult:
    """A verified run of 600 samples whose checks all examined every sample."""
    violations = 1 if verdict is Verdict.FAIL else 0
    checks = tuple(
        CheckOutcome(
            name=c,
            samples_checked=600,
            violations=violations if c == "ssm" else 0,
            worst_margin=-0.1 if violations and c == "ssm" else 0.5,
        )
        for c in CHECKS
    )
    summary = Summary(
        samples=600,
        min_separation=0.4,
        worst_ssm_margin=0.2,
        worst_path_error=1e-5,
        execution_time=execution_time,
        nominal_duration=6.0,
        time_scaled=0.0,
        time_stopped=0.0,
    )
    return VerificationResult(
        run_path=f"/tmp/{name}.parquet",
        scenario=name,
        controller="mpc",
        verdict=verdict,
        checks=checks,
        violations=(),
        summary=summary,
    )


@pytest.fixture
def baseline(tmp_path) -> Path:
    """A baseline with two scenarios at 6.0 s and 8.0 s."""
    path = tmp_path / "baseline.json"
    path.write_text(
        json.dumps(
            {
                "schema": "ssmcheck-baseline/1",
                "scenarios": {
                    "a": {"execution_time": 6.0, "nominal_duration": 6.0, "verdict": "PASS"},
                    "b": {"execution_time": 8.0, "nominal_duration": 6.0, "verdict": "PASS"},
                },
            }
        )
    )
    return path


def test_pass_within_threshold_exits_0(baseline):
    """+4 % on a (6.0 -> 6.24 s) and -2.5 % on b (8.0 -> 7.8 s) are within 5 %: exit 0."""
    outcome = run_gate([result("a", 6.24), result("b", 7.8)], baseline, 0.05)
    assert outcome.exit_code == 0, outcome.messages
    rows = {r.scenario: r for r in outcome.rows}
    assert rows["a"].status == "ok" and rows["a"].change == pytest.approx(0.24 / 6.0)
    assert rows["b"].status == "ok" and rows["b"].change == pytest.approx(-0.2 / 8.0)
    assert not outcome.updated


def test_ten_percent_regression_exits_1(baseline):
    """6.0 -> 6.6 s is +10 % > 5 %: the scenario is 'regressed' and the gate exits 1."""
    outcome = run_gate([result("a", 6.6), result("b", 8.0)], baseline, 0.05)
    assert outcome.exit_code == 1
    rows = {r.scenario: r for r in outcome.rows}
    assert rows["a"].status == "regressed" and rows["a"].fails
    assert rows["b"].status == "ok"
    assert any("a: execution time 6.600 s is +10.0 %" in m for m in outcome.messages)


def test_threshold_is_configurable(baseline):
    """The same +10 % passes with max_regression = 0.15."""
    assert run_gate([result("a", 6.6), result("b", 8.0)], baseline, 0.15).exit_code == 0


def test_fail_scenario_exits_1_even_without_regression(baseline):
    """A FAIL verdict fails the gate although its execution time equals the baseline."""
    outcome = run_gate([result("a", 6.0, Verdict.FAIL), result("b", 8.0)], baseline, 0.05)
    assert outcome.exit_code == 1
    assert {r.scenario: r.status for r in outcome.rows}["a"] == "not-pass"


def test_error_scenario_exits_2(baseline):
    """An ERROR scenario (nothing verified) gives exit 2, as for `verify`."""
    broken = VerificationResult("/tmp/a.parquet", "a", "", Verdict.ERROR, (), (), None)
    assert run_gate([broken, result("b", 8.0)], baseline, 0.05).exit_code == 2


def test_new_and_removed_scenarios_do_not_fail(baseline):
    """A scenario missing from the baseline is 'new', one missing from the run 'removed'."""
    outcome = run_gate([result("a", 6.0), result("c", 30.0)], baseline, 0.05)
    assert outcome.exit_code == 0
    status = {r.scenario: r.status for r in outcome.rows}
    assert status == {"a": "ok", "c": "new", "b": "removed"}
    assert any("c: not in the baseline (new)" in m for m in outcome.messages)


def test_faster_beyond_threshold_is_reported_not_failed(baseline):
    """8.0 -> 7.0 s (-12.5 %) is reported 'faster' and passes."""
    outcome = run_gate([result("a", 6.0), result("b", 7.0)], baseline, 0.05)
    assert outcome.exit_code == 0
    assert {r.scenario: r.status for r in outcome.rows}["b"] == "faster"


def test_update_baseline_writes_the_file(tmp_path):
    """--update-baseline creates the file with each scenario's times; it reads back."""
    path = tmp_path / "reports" / "baseline.json"
    outcome = run_gate([result("a", 6.6), result("b", 7.25)], path, 0.05, True, project="x.yaml")
    assert outcome.exit_code == 0 and outcome.updated
    data = json.loads(path.read_text())
    assert data["schema"] == "ssmcheck-baseline/1" and data["project"] == "x.yaml"
    assert data["scenarios"]["a"] == {
        "execution_time": 6.6,
        "nominal_duration": 6.0,
        "verdict": "PASS",
        "controller": "mpc",
    }
    assert read_baseline(path)["b"]["execution_time"] == 7.25


def test_update_baseline_refused_when_not_all_pass(baseline):
    """A FAIL scenario leaves the baseline untouched and the gate fails."""
    before = baseline.read_text()
    outcome = run_gate([result("a", 9.0, Verdict.FAIL), result("b", 8.0)], baseline, 0.05, True)
    assert outcome.exit_code == 1 and not outcome.updated
    assert baseline.read_text() == before
    assert any("baseline NOT updated" in m for m in outcome.messages)


def test_update_overrides_a_regression(baseline):
    """Updating accepts the new times: +10 % exits 0 and becomes the reference."""
    outcome = run_gate([result("a", 6.6), result("b", 8.0)], baseline, 0.05, True)
    assert outcome.exit_code == 0
    assert read_baseline(baseline)["a"]["execution_time"] == 6.6


def test_missing_baseline_is_a_clear_error(tmp_path):
    """No baseline file: ProjectError (exit 2) naming the file and the fix."""
    missing = tmp_path / "baseline.json"
    with pytest.raises(ProjectError) as info:
        run_gate([result("a", 6.0)], missing, 0.05)
    assert info.value.exit_code == 2
    assert str(info.value) == (
        f"{missing}: baseline file not found (create it with `ssmcheck gate --update-baseline`)"
    )


def test_malformed_baseline_is_a_clear_error(tmp_path):
    """A baseline of another schema or with a non-positive time is rejected by name."""
    path = tmp_path / "baseline.json"
    path.write_text('{"schema": "other"}')
    with pytest.raises(ProjectError, match="not an ssmcheck baseline"):
        read_baseline(path)
    path.write_text('{"schema": "ssmcheck-baseline/1", "scenarios": {"a": {"execution_time": 0}}}')
    with pytest.raises(ProjectError, match=r"scenarios\.a\.execution_time: .* > 0"):
        read_baseline(path)


def test_negative_threshold_is_a_usage_error(baseline):
    """max_regression < 0 is refused, naming --max-regression."""
    with pytest.raises(UsageError, match="--max-regression"):
        run_gate([result("a", 6.0)], baseline, -0.01)


def test_write_baseline_sorted_and_rounded(tmp_path):
    """Scenarios are written in name order, times rounded to 1 µs."""
    path = tmp_path / "b.json"
    write_baseline(path, [result("z", 6.0000004), result("m", 7.0)])
    data = json.loads(path.read_text())
    assert list(data["scenarios"]) == ["m", "z"]
    assert data["scenarios"]["z"]["execution_time"] == 6.0


def test_gate_cli_missing_baseline_exits_2_before_simulating(tmp_path):
    """`ssmcheck gate` without a baseline fails at once with exit 2 and the fix."""
    project = tmp_path / "ssmcheck.yaml"
    project.write_text(
        f"robot: panda\nallow_paths: [{REPO}]\nscenarios:\n"
        f"  - trajectories: [{REPO / 'trajectories' / 'reel_insertion_panda.yaml'}]\n"
        f"    humans: [{REPO / 'human_traces' / 'nobody.csv'}]\n"
    )
    done = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "gate", str(project), "--out", str(tmp_path / "r")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 2, done.stderr
    assert "baseline file not found" in done.stderr
    assert "--update-baseline" in done.stderr
    assert not (tmp_path / "r" / "runs").exists()


def test_default_project_is_the_local_file_and_nothing_else(tmp_path, monkeypatch):
    """Without PROJECT, ./ssmcheck.yaml is used; with none there, a usage error naming the fix
    (issue 12: a CI job started in the wrong folder must not run the bundled demo)."""
    from ssmcheck.commands.check import _project_path

    monkeypatch.chdir(tmp_path)
    with pytest.raises(UsageError) as caught:
        _project_path(None)
    assert caught.value.exit_code == 2
    assert f"no ssmcheck.yaml in {tmp_path}" in str(caught.value)
    assert "ssmcheck init" in str(caught.value) and "ssmcheck demo" in str(caught.value)
    (tmp_path / "ssmcheck.yaml").write_text("robot: panda\n")
    assert _project_path(None) == tmp_path / "ssmcheck.yaml"
    assert _project_path(Path("other.yaml")) == Path("other.yaml")


@pytest.mark.slow
def test_check_end_to_end_on_a_tiny_project(tmp_path):
    """`ssmcheck check` on reel insertion x nobody: exit 0, PASS, all four reports written."""
    project = tmp_path / "ssmcheck.yaml"
    project.write_text(
        f"robot: panda\nallow_paths: [{REPO}]\nscenarios:\n"
        f"  - trajectories: [{REPO / 'trajectories' / 'reel_insertion_panda.yaml'}]\n"
        f"    humans: [{REPO / 'human_traces' / 'nobody.csv'}]\n"
    )
    out = tmp_path / "reports"
    done = subprocess.run(
        [sys.executable, "-m", "ssmcheck", "check", str(project), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        env={**__import__("os").environ, "COLUMNS": "160"},
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "PASS" in done.stdout
    for name in ("report.json", "report.md", "junit.xml", "report.html"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "runs" / "reel_insertion_panda+nobody@mpc.parquet").is_file()
    report = json.loads((out / "report.json").read_text())
    assert "reel_insertion_panda+nobody@mpc" in json.dumps(report)
