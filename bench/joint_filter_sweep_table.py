#!/usr/bin/env python3
"""The table of docs/joint-guard.md ("Evidence for the filter") from the sweeps
scenarios/sweeps/joint-filter-n{1..5}.yaml, each run with `ntrailer sweep FILE -o DIR/nN`.

    python3 bench/joint_filter_sweep_table.py DIR

Per N, limit and law, over the draws whose unlimited run converges (the feasible starts; the
draws are paired, every grid point sees the same starts): how many converge, how many exceed a
limit at a logged instant (max_abs_beta > beta_max), how many converge within 1.5x the unlimited
run's convergence time with no violation, and the median ratio of the convergence times.
"""
import csv
import statistics
import sys
from pathlib import Path


def limit_of(trailers: str):
    marker = "joint_limit"
    if marker not in trailers:
        return None
    after = trailers.split(marker, 1)[1]
    digits = "".join(ch for ch in after.split(",")[0].split("}")[0] if ch in "0123456789.")
    return float(digits)


def main(root: Path) -> None:
    print("| N | beta_max | law | feasible starts | converged | runs with violations "
          "| within 1.5x, no violation | median time ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for n in range(1, 6):
        path = root / f"n{n}" / "runs.csv"
        if not path.exists():
            continue
        rows = list(csv.DictReader(path.open()))
        tr_key = next(k for k in rows[0] if k.startswith("vehicle.trailers"))
        mode_key = next(k for k in rows[0] if k.startswith("controller.joint_guard.mode"))
        unlimited = {}
        for r in rows:
            if limit_of(r[tr_key]) is None and r["converged"] in ("1", "true"):
                unlimited.setdefault(r["draw"], float(r["convergence_time"]))
        groups = {}
        for r in rows:
            lim = limit_of(r[tr_key])
            if lim is not None:
                groups.setdefault((lim, r[mode_key]), []).append(r)
        for (lim, mode), runs in sorted(groups.items()):
            feasible = [r for r in runs if r["draw"] in unlimited]
            conv = [r for r in feasible if r["converged"] in ("1", "true")]
            viol = [r for r in runs if r["max_abs_beta"] and float(r["max_abs_beta"]) > lim]
            ratios = [float(r["convergence_time"]) / unlimited[r["draw"]] for r in conv]
            fast = [r for r, q in zip(conv, ratios)
                    if q <= 1.5 and float(r["max_abs_beta"]) <= lim]
            med = f"{statistics.median(ratios):.2f}" if ratios else "n/a"
            nf = len(feasible)
            pct = (lambda k: f"{k} ({100.0 * k / nf:.0f} %)") if nf else (lambda k: str(k))
            print(f"| {n} | {lim} | {mode} | {nf} | {pct(len(conv))} | {len(viol)} "
                  f"| {pct(len(fast))} | {med} |")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
