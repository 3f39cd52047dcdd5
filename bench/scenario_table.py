"""The README scenario table: every bundled scenario with the NMPC and the baseline scaling.

Runs ``ssmcheck check`` on a copy of the bundled project with ``controllers: [mpc, scaling]``
(plus the bead task with the pick-and-place recording), then prints one Markdown row per
trajectory x human: verdict and execution time per controller, nominal duration, and the
NMPC's minimum separation and worst SSM margin (the verifier's figures).

    .venv/bin/python bench/scenario_table.py [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONTROLLERS = ("mpc", "scaling")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="keep the reports here")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="ssmcheck-table-"))
    out.mkdir(parents=True, exist_ok=True)
    project = yaml.safe_load((ROOT / "ssmcheck.yaml").read_text())
    for group in project["scenarios"]:
        group.pop("controller", None)
        group["trajectories"] = [str(ROOT / p) for p in group["trajectories"]]
        group["humans"] = [str(ROOT / p.split("#")[0].strip()) for p in group["humans"]]
    project["scenarios"].append(
        {
            "trajectories": [str(ROOT / "trajectories" / "dispense_bead_panda.yaml")],
            "humans": [str(ROOT / "human_traces" / "pickplace_close_0.csv")],
        }
    )
    project["controllers"] = list(CONTROLLERS)
    project.pop("gate", None)
    path = out / "ssmcheck.yaml"
    path.write_text(yaml.safe_dump(project, sort_keys=False))
    subprocess.run(
        [sys.executable, "-m", "ssmcheck", "check", str(path), "--out", str(out / "reports")],
        cwd=out,
        check=False,
    )
    report = json.loads((out / "reports" / "report.json").read_text())
    rows: dict[str, dict[str, dict]] = {}
    for scenario in report["scenarios"]:
        name, controller = scenario["scenario"].rsplit("@", 1)
        rows.setdefault(name, {})[controller] = scenario
    print(
        "| scenario | NMPC | scaling | nominal | nominal time | NMPC min sep. | NMPC worst margin |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, by in rows.items():
        cells = []
        for controller in CONTROLLERS:
            s = by.get(controller)
            if s is None:
                cells.append("—")
                continue
            time = s["summary"].get("execution_time")
            cells.append(f"{s['verdict']} {time:.2f} s" if time else s["verdict"])
        mpc = by.get("mpc", {}).get("summary", {})
        nominal = mpc.get("nominal_duration")
        print(
            f"| {name} | {' | '.join(cells)} | {nominal:.2f} s | "
            f"{mpc.get('min_separation', float('nan')):.3f} m | "
            f"{mpc.get('worst_ssm_margin', float('nan')):.4f} m/s |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
