"""Benchmark of ``ssmcheck verify``: samples verified per second on a 60 s run.

Builds (in a temporary folder) a 60 s run by hand, without the simulator: the Panda follows
the bundled reel-insertion line at 0.005 m/s (nominal 60 s, dt = 10 ms, 6001 samples) by
resolved-rate control (``tests/verify_fixtures.py``), next to a synthetic 9-capsule human
(torso, head, upper arms, forearms, hands, hip) swaying 0.6-0.9 m from the path, recorded at
100 Hz. Then it times ``verify_run`` (median of ``--repeats``) and, when the simulator is
available, ``simulate`` of the same trajectory and human, and prints verify time as a
fraction of simulate time (target <= 10 %).

    .venv/bin/python bench/verify.py [--repeats 5] [--controller mpc] [--no-simulate]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from verify_fixtures import DT, build_run, sha256, write_segments_csv  # noqa: E402

from ssmcheck.sim.run_file import InputFile  # noqa: E402

SPEED = 0.005  # [m/s] 0.30 m in 60 s
DURATION = 66.0  # [s] human recording (longer than the run)


def synthetic_human(path: Path) -> Path:
    """A 9-capsule person swaying in front of the robot (canonical CSV, 100 Hz)."""
    t = np.arange(0.0, DURATION + 1e-9, 0.01)
    base = np.column_stack(
        [0.55 + 0.15 * np.sin(0.3 * t), -0.85 + 0.1 * np.sin(0.7 * t), np.zeros_like(t)]
    )

    def at(x: float, y: float, z: float, wobble: float = 0.0) -> np.ndarray:
        return base + np.column_stack(
            [np.full_like(t, x), y + wobble * np.sin(1.3 * t), np.full_like(t, z)]
        )

    segments = {
        "torso": (at(0, 0, 1.0), at(0, 0, 1.45), 0.18),
        "head": (at(0, 0, 1.62), at(0, 0, 1.62), 0.12),
        "hip": (at(0, 0, 0.95), at(0, 0, 0.95), 0.16),
        "left_upper_arm": (at(-0.2, 0, 1.42), at(-0.25, 0.2, 1.2, 0.05), 0.06),
        "right_upper_arm": (at(0.2, 0, 1.42), at(0.25, 0.2, 1.2, 0.05), 0.06),
        "left_forearm": (at(-0.25, 0.2, 1.2, 0.05), at(-0.2, 0.45, 1.1, 0.1), 0.05),
        "right_forearm": (at(0.25, 0.2, 1.2, 0.05), at(0.2, 0.45, 1.1, 0.1), 0.05),
        "left_hand": (at(-0.2, 0.45, 1.1, 0.1), at(-0.2, 0.45, 1.1, 0.1), 0.06),
        "right_hand": (at(0.2, 0.45, 1.1, 0.1), at(0.2, 0.45, 1.1, 0.1), 0.06),
    }
    return write_segments_csv(path, t, segments)


def time_verify(run_path: Path, repeats: int) -> tuple[float, object]:
    """Median wall time of ``verify_run`` [s] and the last result."""
    from ssmcheck.verify import verify_run

    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = verify_run(run_path)
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def time_simulate(folder: Path, trajectory: Path, human: Path, controller: str, repeats: int):
    """HOOK: median wall time of ``ssmcheck.sim.simulate`` on the same inputs, or None.

    Returns ``(seconds, run_path)`` or ``(None, reason)`` when the simulator is unavailable.
    """
    try:
        from ssmcheck.cell import CellSettings
        from ssmcheck.sim.simulate import SimulationRequest, simulate
    except ImportError as error:  # the simulator is not there yet
        return None, f"ssmcheck.sim.simulate not importable ({error})"
    request = SimulationRequest(
        robot="panda",
        trajectory=trajectory,
        human=human,
        cell=CellSettings(control_period=DT),
        controller=controller,  # type: ignore[arg-type]
        scenario="bench",
    )
    times, output = [], folder / f"simulated_{controller}.parquet"
    for _ in range(repeats):
        start = time.perf_counter()
        try:
            simulate(request, output)
        except Exception as error:  # noqa: BLE001 - report and carry on with what we have
            return None, f"simulate failed: {type(error).__name__}: {error}"
        times.append(time.perf_counter() - start)
    return statistics.median(times), output


def main() -> None:
    """Build the run, time verify (and simulate), print medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed repetitions (median)")
    parser.add_argument("--sim-repeats", type=int, default=1, help="simulate repetitions")
    parser.add_argument("--controller", default="mpc", help="controller for simulate")
    parser.add_argument("--no-simulate", action="store_true", help="skip the simulate timing")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        human = synthetic_human(folder / "human_9_capsules.csv")
        start = time.perf_counter()
        run = build_run(folder, speed=SPEED, name="hand_60s.parquet")
        built = time.perf_counter() - start
        run.human.unlink()  # the run must name the 9-capsule human: rewrite its metadata
        run.write(human=InputFile(path=str(human), sha256=sha256(human)))
        samples = len(run.table)
        print(f"hand-made run: {samples} samples, {samples * DT:.1f} s, built in {built:.2f} s")

        verify_time, result = time_verify(run.path, args.repeats)
        capsules = len(result.series.capsule_labels)
        print(
            f"verify (hand-made run): median {verify_time:.3f} s over {args.repeats} runs, "
            f"{samples / verify_time:,.0f} samples/s, {1e3 * verify_time / samples:.3f} ms per "
            f"sample ({capsules} robot x 9 human capsules), verdict {result.verdict.value}"
        )

        if args.no_simulate:
            print("simulate: skipped (--no-simulate)")
            return
        # ---- HOOK: simulate time for the same trajectory and human ------------------------
        sim_time, sim_out = time_simulate(
            folder, run.trajectory, human, args.controller, args.sim_repeats
        )
        if sim_time is None:
            print(f"simulate: not measured: {sim_out}")
            print(
                "verify / simulate: not available (budget: verify <= 10 % of simulate, "
                f"i.e. simulate must take >= {10 * verify_time:.2f} s for this run)"
            )
            return
        sim_verify, sim_result = time_verify(sim_out, args.repeats)
        sim_samples = len(sim_result.series.t)
        print(
            f"simulate ({args.controller}): median {sim_time:.2f} s over {args.sim_repeats} "
            f"run(s), {sim_samples} samples, {1e3 * sim_time / sim_samples:.2f} ms per step"
        )
        print(
            f"verify (simulated run): median {sim_verify:.3f} s, {sim_samples / sim_verify:,.0f} "
            f"samples/s, verdict {sim_result.verdict.value}"
        )
        print(f"verify / simulate: {100 * sim_verify / sim_time:.1f} % (target <= 10 %)")


if __name__ == "__main__":
    main()
