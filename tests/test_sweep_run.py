"""run_sweep on Dask: a real 2-worker LocalCluster equals the default local pool; killed
workers are retried; crashing points are ERROR rows, never dropped; completed points are
skipped (content addressing). Tiny grids of 0.6 s runs (see sweep_cases.py)."""

from __future__ import annotations

import shutil

import pandas as pd
import pytest
import sweep_cases
from sweep_cases import Faults, KillOnce, Refuse, make_grid, make_project

from ssmcheck.sweep import run_sweep

pytestmark = pytest.mark.slow

GRID = "grid: {cell.ssm.T_r: [0.15, 0.3]}\n"
FIGURES = [
    "key",
    "name",
    "verdict",
    "samples",
    "execution_time",
    "min_separation",
    "worst_ssm_margin",
    "worst_path_error",
]


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    """The tiny project, its 4-point grid, and a first sweep on the default local pool."""
    sweep_cases.by_value()
    folder = tmp_path_factory.mktemp("sweep")
    project = make_project(folder)
    grid = make_grid(folder, GRID)
    local = run_sweep(project, grid, out_dir=folder / "local", workers=2)
    return folder, project, grid, local


def test_local_pool_sweep_is_complete_and_verified(case):
    """4 points (2 T_r x 2 traces), all PASS, a run file each, table and reports written."""
    folder, _, _, local = case
    table = pd.read_parquet(folder / "local" / "sweep.parquet")
    assert len(table) == 4 and set(table["verdict"]) == {"PASS"}
    assert list(table["cell.ssm.T_r"]) == [0.15, 0.15, 0.3, 0.3]
    assert all((folder / "local" / f).is_file() for f in table["run_file"])
    assert local.computed == 4 and local.skipped == 0
    assert (folder / "local" / "sweep.md").read_text().count("yes (fastest)") == 2


def test_distributed_cluster_gives_the_local_pool_results(case):
    """A real distributed.LocalCluster (2 workers, loopback) reached by address: same table."""
    from distributed import LocalCluster

    folder, project, grid, local = case
    with LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        remote = run_sweep(
            project, grid, out_dir=folder / "remote", scheduler=cluster.scheduler_address
        )
    assert remote.computed == 4
    pd.testing.assert_frame_equal(remote.table[FIGURES], local.table[FIGURES])
    assert remote.table["worker"].str.len().min() > 0


def test_completed_points_are_not_recomputed(case, tmp_path):
    """A re-run computes nothing; after deleting one record only that point is computed; an
    added grid value computes only its own points."""
    folder, project, grid, local = case
    out = tmp_path / "again"
    shutil.copytree(folder / "local", out)
    again = run_sweep(project, grid, out_dir=out, runner=Refuse())
    assert (again.computed, again.skipped) == (0, 4)
    pd.testing.assert_frame_equal(again.table[FIGURES], local.table[FIGURES])
    (out / "points" / f"{local.table['key'][1]}.json").unlink()
    one = run_sweep(project, grid, out_dir=out, workers=1)
    assert (one.computed, one.skipped) == (1, 3)
    pd.testing.assert_frame_equal(one.table[FIGURES], local.table[FIGURES])
    bigger = make_grid(tmp_path, "grid: {cell.ssm.T_r: [0.15, 0.3, 0.45]}\n")
    more = run_sweep(project, bigger, out_dir=out, workers=1)
    assert (more.computed, more.skipped) == (2, 4)


def test_killed_worker_is_retried(case, tmp_path):
    """The worker computing one point dies mid-point once; the point is re-run and PASSes
    with the same figures as without the failure."""
    folder, project, grid, local = case
    runner = KillOnce(tmp_path, "elbow_hinder@mpc [cell.ssm.T_r=0.3]")
    swept = run_sweep(project, grid, out_dir=tmp_path / "out", workers=2, runner=runner)
    assert len(list(tmp_path.glob("killed-*"))) == 1  # it did die once
    pd.testing.assert_frame_equal(swept.table[FIGURES], local.table[FIGURES])


def test_crashing_points_are_recorded_as_error(case, tmp_path):
    """A point raising on every attempt and one killing its worker on every attempt are ERROR
    rows with their message after 1 + retries attempts; the other points PASS."""
    _, project, _, _ = case
    grid = make_grid(tmp_path, GRID)
    runner = Faults(tmp_path)
    swept = run_sweep(project, grid, out_dir=tmp_path / "out", workers=2, retries=1, runner=runner)
    assert len(swept.table) == 4
    table = swept.table.set_index("name")
    crashed = table.loc["short+nobody@mpc [cell.ssm.T_r=0.3]"]
    assert crashed["verdict"] == "ERROR"
    assert "RuntimeError: injected crash in short+nobody@mpc" in crashed["message"]
    assert [p.read_text() for p in tmp_path.glob("attempts-*")] == ["xx"]  # 1 + 1 retry
    killed = table.loc["short+elbow_hinder@mpc [cell.ssm.T_r=0.15]"]
    assert killed["verdict"] == "ERROR" and "a worker died" in killed["message"]
    assert (table["verdict"] == "PASS").sum() == 2
    report = (tmp_path / "out" / "sweep.md").read_text()
    assert "injected crash" in report and "a worker died" in report


def test_interrupted_sweep_keeps_what_finished_and_resumes(case, tmp_path, monkeypatch):
    """Ctrl-C after the second finished point: the table of those 2 points is written on the
    way out; the next run computes only the other 2 and gives the uninterrupted table."""
    from ssmcheck.sweep.store import SweepStore

    folder, project, grid, local = case
    save = SweepStore.save
    saved = []

    def save_then_interrupt(self, record, run_bytes):
        save(self, record, run_bytes)
        saved.append(record["key"])
        if len(saved) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(SweepStore, "save", save_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(project, grid, out_dir=tmp_path / "out", workers=2)
    monkeypatch.setattr(SweepStore, "save", save)
    partial = pd.read_parquet(tmp_path / "out" / "sweep.parquet")
    assert sorted(partial["key"]) == sorted(saved)
    resumed = run_sweep(project, grid, out_dir=tmp_path / "out", workers=2)
    assert (resumed.computed, resumed.skipped) == (2, 2)
    pd.testing.assert_frame_equal(resumed.table[FIGURES], local.table[FIGURES])
