"""The requirement model (issue 8 §1): a run file is evidence, the project sets the bar.

A failing run (a person standing where the end effector goes) whose metadata is edited so
that it would pass against its own parameters — ``tol_v: 1.0``; ``C = Z_d = Z_r = T_r = 0``;
a human transform that moves the person 5 m away — is caught by ``verify --project``
(failed check ``requirements`` naming the field, exit 1), and the motion is still checked
against the declared cell and human. Without a requirement every report says the run was
checked against its own declared parameters.
"""

from __future__ import annotations

import json
import sys

import pytest
from verify_fixtures import Human, build_run

from ssmcheck.cli import main
from ssmcheck.verify import Verdict, verify_run

FRONT = Human(p0=(0.85, 0.0, 0.0), p1=(0.85, 0.0, 1.4), radius=0.1)  # where the EE goes


def ssmcheck(monkeypatch, capsys, *args: str) -> tuple[int, str, str]:
    """Run the console entry point in-process; return (exit code, stdout, stderr)."""
    monkeypatch.setattr(sys, "argv", ["ssmcheck", *args])
    monkeypatch.setenv("COLUMNS", "200")
    with pytest.raises(SystemExit) as done:
        main()
    out, err = capsys.readouterr()
    return int(done.value.code or 0), out, err


@pytest.fixture(scope="module")
def front(tmp_path_factory):
    """The failing run, and a project declaring exactly its scenario (default cell)."""
    folder = tmp_path_factory.mktemp("requirement")
    run = build_run(folder, human=FRONT, name="front.parquet")
    project = folder / "ssmcheck.yaml"
    project.write_text(
        "version: 1\nrobot: panda\ncell:\n  control_period: 0.01\nscenarios:\n"
        f"  - trajectories: [{run.trajectory.name}]\n    humans: [{run.human.name}]\n",
        encoding="utf-8",
    )
    return run, project


def _failed(result) -> set[str]:
    return {c.name for c in result.checks if c.violations}


def _requirement_fields(result) -> set[str]:
    return {v.link for v in result.violations if v.check == "requirements"}


def test_unedited_run_meets_the_requirement(front, monkeypatch, capsys):
    """The run as simulated: ``requirements`` passes (no field differs), the verdict is the
    motion's (FAIL on ssm), the report names the project as the basis."""
    run, project = front
    code, out, _ = ssmcheck(monkeypatch, capsys, "verify", str(run.path), "--project", str(project))
    assert code == 1
    assert "checked against the requirement declared in" in out and "requirements" in out
    from ssmcheck.requirement import requirement_from_project

    r = verify_run(run.path, requirement=requirement_from_project(project))
    assert "requirements" not in _failed(r) and "ssm" in _failed(r)


@pytest.mark.parametrize(
    ("edit", "fields"),
    [
        ("tol_v", {"tolerances.tol_v", "cell.ssm.tol_v"}),
        ("constants", {"cell.ssm.C", "cell.ssm.Z_d", "cell.ssm.Z_r", "cell.ssm.T_r"}),
        ("transform", {"human_options.transform"}),
    ],
)
def test_edited_metadata_is_caught_by_the_project(front, edit, fields, monkeypatch, capsys):
    """Each edit of the issue is a failed ``requirements`` check naming the edited fields
    with both values (exit 1), and ssm still fails: the motion is checked against the
    declared cell and the person where the project puts them, never the run's edit."""
    run, project = front
    meta = run.metadata
    cell = json.loads(json.dumps(meta.cell))
    changes: dict = {}
    if edit == "tol_v":
        cell["ssm"]["tol_v"] = 1.0
        changes = {"cell": cell, "tolerances": {**meta.tolerances, "tol_v": 1.0}}
    elif edit == "constants":
        cell["ssm"].update(C=0.0, Z_d=0.0, Z_r=0.0, T_r=0.0)
        changes = {"cell": cell}
    else:
        changes = {"human_options": {"transform": {"translation": [0.0, 5.0, 0.0]}}}
    path = run.path.with_name(f"edited_{edit}.parquet")
    from ssmcheck.sim.run_file import write_run

    write_run(path, run.table, meta.model_copy(update=changes))
    code, out, err = ssmcheck(monkeypatch, capsys, "verify", str(path), "--project", str(project))
    assert code == 1, err
    from ssmcheck.requirement import requirement_from_project

    r = verify_run(path, requirement=requirement_from_project(project))
    assert r.verdict is Verdict.FAIL
    assert {"requirements", "ssm"} <= _failed(r)
    assert _requirement_fields(r) == fields
    detail = next(v.detail for v in r.violations if v.check == "requirements")
    assert "the requirement says" in detail and "the run used" in detail


def test_without_a_requirement_the_edits_do_not_pass_silently(front, monkeypatch, capsys):
    """Without --project: tol_v = 1.0 is above its ceiling (exit 2, naming the field and the
    ceiling); T_r = 0 fails reaction_time (exit 1); the transform edit can only be reported
    as what it is: the header says the run was checked against its own parameters."""
    run, _ = front
    meta = run.metadata
    cell = json.loads(json.dumps(meta.cell))
    cell["ssm"]["tol_v"] = 1.0
    loose = run.path.with_name("loose.parquet")
    from ssmcheck.sim.run_file import write_run

    write_run(loose, run.table, meta.model_copy(update={"cell": cell}))
    code, _, err = ssmcheck(monkeypatch, capsys, "verify", str(loose))
    assert code == 2
    assert "tol_v" in err and "ceiling 0.005" in err and err.count("\n") == 1
    cell = json.loads(json.dumps(meta.cell))
    cell["ssm"].update(C=0.0, Z_d=0.0, Z_r=0.0, T_r=0.0)
    quick = run.path.with_name("quick.parquet")
    write_run(quick, run.table, meta.model_copy(update={"cell": cell}))
    r = verify_run(quick)
    assert "reaction_time" in _failed(r)
    worst = next(c for c in r.checks if c.name == "reaction_time").worst
    assert worst.value == 0.0 and worst.bound == pytest.approx(0.02 + 0.01)
    code, out, _ = ssmcheck(monkeypatch, capsys, "verify", str(quick), "--json")
    scenario = json.loads(out)["scenarios"][0]
    assert scenario["basis"].startswith("checked against its own declared parameters")
    assert scenario["parameters"]["T_r [s]"] == "0"


def test_cell_file_requirement_and_ceilings(front, tmp_path, monkeypatch, capsys):
    """--cell with the run's own cell: no mismatch; a cell file declaring another latency is
    a mismatch of cell.sensor_latency; a cell file above a ceiling is exit 2 naming it;
    --project with --cell is a usage error."""
    run, project = front
    same = tmp_path / "cell.yaml"
    same.write_text("control_period: 0.01\n", encoding="utf-8")
    from ssmcheck.requirement import requirement_from_cell

    r = verify_run(run.path, requirement=requirement_from_cell(same))
    assert "requirements" not in _failed(r)
    other = tmp_path / "slow_sensor.yaml"
    other.write_text("control_period: 0.01\nsensor_latency: 0.05\n", encoding="utf-8")
    r = verify_run(run.path, requirement=requirement_from_cell(other))
    assert _requirement_fields(r) == {"cell.sensor_latency"}
    loose = tmp_path / "loose.yaml"
    loose.write_text("ssm: {tol_v: 0.01}\n", encoding="utf-8")
    code, _, err = ssmcheck(monkeypatch, capsys, "verify", str(run.path), "--cell", str(loose))
    assert code == 2 and "ssm.tol_v" in err and "loose.yaml" in err
    code, _, err = ssmcheck(
        monkeypatch, capsys, "verify", str(run.path), "--cell", str(same), "--project",
        str(project),
    )  # fmt: skip
    assert code == 2 and "exclusive" in err
