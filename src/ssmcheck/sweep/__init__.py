"""Parameter sweeps: settings grid x the project's scenarios, simulated + verified on Dask.

``run_sweep(project, "sweep.yaml", out_dir=...)`` expands the grid (:mod:`.grid`), addresses
every point by the SHA-256 of its inputs and settings (:mod:`.points`), computes the missing
ones on a Dask cluster (:mod:`.execute`, :mod:`.compute`), keeps one record and run file per
point (:mod:`.store`), and writes the table ``sweep.parquet`` (:mod:`.table`) and the report
with the compliance frontier (:mod:`.frontier`, :mod:`.report`). Documented in docs/sweeps.md.
"""

from ssmcheck.sweep.grid import ParameterSet, SweepGrid, load_grid

__all__ = ["ParameterSet", "SweepGrid", "SweepResult", "load_grid", "run_sweep"]


def __getattr__(name: str):
    """Import the runner (pandas, rich, the simulator on workers) on first use."""
    if name in ("run_sweep", "SweepResult"):
        from ssmcheck.sweep import run

        return getattr(run, name)
    raise AttributeError(f"module 'ssmcheck.sweep' has no attribute {name!r}")
