#!/usr/bin/env python3
"""The kinematic-vs-physics table of docs/physics.md: each scenario run on the kinematic plant
and on the MuJoCo plant (plant.model: mujoco, every key at its default) by the CLI, with the
figures of both summaries and the largest slip and skid of the physics run.

    tools/physics_table.py build/release/bin/ntrailer e1a e1b e1c e2a e2b e2c e3 e4
"""
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path


def run(cli, yaml_text, out):
    src = out.with_suffix(".yaml")
    src.write_text(yaml_text)
    subprocess.run([cli, "simulate", str(src), "-o", str(out), "--force", "-q"], check=True)
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    return summary, rows


def fmt(v, scale=1.0, digits=2):
    return "-" if v is None else f"{v * scale:.{digits}f}"


def main():
    cli, names = sys.argv[1], sys.argv[2:]
    print("| scenario | task | plant | converged at [s] | final error | RMS position [mm] "
          "| max slip [m/s] | max skid [m/s] |")
    print("|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            text = subprocess.run([cli, "show", name], check=True, capture_output=True,
                                  text=True).stdout
            for plant in ("kinematic", "mujoco"):
                extra = "" if plant == "kinematic" else "plant:\n  model: mujoco\n"
                s, rows = run(cli, text + extra, Path(tmp) / f"{name}-{plant}")
                task = s.get("task", "")
                final = s.get("final_error_norm")
                slip = skid = None
                if plant == "mujoco":
                    slip = max(max(abs(float(r["slip_R"])), abs(float(r["slip_L"]))) for r in rows)
                    skid = max(abs(float(v)) for r in rows for k, v in r.items()
                               if k.startswith("skid_"))
                conv = s.get("convergence_time") if s.get("converged") else None
                print(f"| {name} | {task} | {plant} | {fmt(conv)} | {fmt(final, 1, 4)} | "
                      f"{fmt(s.get('rms_position_error'), 1000)} | {fmt(slip, 1, 3)} | "
                      f"{fmt(skid, 1, 3)} |")


if __name__ == "__main__":
    main()
