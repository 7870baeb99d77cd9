#!/usr/bin/python3
"""Markdown tables of docs/estimation.md from the runs.csv of its sweeps.

Usage: estimation_tables.py DIR [DIR ...]   (each DIR an `ntrailer sweep ... -o DIR` result)
       estimation_tables.py --compare WEIGHTS_DIR ESTIMATORS_DIR

One row per grid point: the varied values, then over the point's seeds the mean and worst RMS
tracking error, the mean RMS estimation error, the mean omega_0 variation, the mean saturated
share and the converged count (with the mean convergence time). Rows whose scenario was invalid
(a latency at or past the camera period) are counted as such.

The second form puts, at every camera period and latency, the best hand-tuned w_2 (lowest mean
RMS tracking error) of the estimation-weights sweep beside the EKF (with latency compensation) of
the estimation sweep.
"""
import csv
import sys
from collections import OrderedDict

FIXED = {"run", "group", "draw", "seed"}
METRICS_START = "success"


def mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return "(no runs)\n"
    names = list(rows[0].keys())
    params = [n for n in names[: names.index(METRICS_START)] if n not in FIXED]
    groups = OrderedDict()
    for r in rows:
        groups.setdefault(r["group"], []).append(r)
    short = [p.split(".")[-1] for p in params]
    head = short + ["runs", "RMS track. mean [mm]", "RMS track. worst [mm]", "RMS est. [mm]",
                    "omega_0 var. [rad/s^2]", "saturated", "converged (mean time [s])"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for rs in groups.values():
        ok = [r for r in rs if not r["error"]]
        vals = [rs[0][p] for p in params]
        if not ok:
            out.append("| " + " | ".join(vals + [str(len(rs))] + ["invalid"] * 6) + " |")
            continue
        track = [1000 * float(r["rms_position_error"]) for r in ok if r["rms_position_error"]]
        est = [1000 * float(r["rms_estimation_position_error"]) for r in ok
               if r["rms_estimation_position_error"]]
        var = [float(r["omega_0_variation"]) for r in ok]
        sat = [float(r["saturation_fraction"]) for r in ok]
        conv = [float(r["convergence_time"]) for r in ok if r["converged"] == "1"]
        cells = vals + [str(len(ok)),
                        f"{mean(track):.3f}" if track else "-",
                        f"{max(track):.3f}" if track else "-",
                        f"{mean(est):.3f}" if est else "-",
                        f"{mean(var):.2f}", f"{mean(sat):.3f}",
                        f"{len(conv)} ({mean(conv):.1f})" if conv else "0"]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def point_means(path, keep):
    """{(period, latency): (label, mean RMS tracking [mm], mean omega_0 variation)} of the valid
    groups whose row passes keep(row)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if not r["error"] and keep(r)]
    acc = OrderedDict()
    for r in rows:
        key = (r["sensors.vision.period"], r["sensors.vision.latency"])
        label = r.get("estimation.vision_weight", r.get("estimation.method"))
        acc.setdefault(key, OrderedDict()).setdefault(label, []).append(r)
    out = OrderedDict()
    for key, by_label in acc.items():
        best = None
        for label, rs in by_label.items():
            track = mean([1000 * float(r["rms_position_error"]) for r in rs])
            var = mean([float(r["omega_0_variation"]) for r in rs])
            if best is None or track < best[1]:
                best = (label, track, var, len(rs))
        out[key] = best
    return out


def compare(weights_dir, estimators_dir):
    best = point_means(weights_dir.rstrip("/") + "/runs.csv", lambda r: True)
    ekf = point_means(estimators_dir.rstrip("/") + "/runs.csv",
                      lambda r: r["estimation.method"] == "ekf"
                      and r["estimation.latency_compensation"] == "true")
    out = ["| period [s] | latency [s] | best w_2 | its RMS track. [mm] | its omega_0 var. | "
           "EKF RMS track. [mm] | EKF omega_0 var. | EKF at least as good |",
           "|---|---|---|---|---|---|---|---|"]
    for key, b in best.items():
        e = ekf.get(key)
        if e is None:
            continue
        verdict = "yes" if e[1] <= b[1] else f"no (+{e[1] - b[1]:.3f} mm)"
        out.append(f"| {key[0]} | {key[1]} | {b[0]} | {b[1]:.3f} | {b[2]:.2f} | {e[1]:.3f} | "
                   f"{e[2]:.2f} | {verdict} |")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) == 4 and argv[1] == "--compare":
        print(compare(argv[2], argv[3]))
        return 0
    if len(argv) < 2 or argv[1].startswith("-"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    for d in argv[1:]:
        print(f"### {d.rstrip('/').split('/')[-1]}\n")
        print(table(d.rstrip("/") + "/runs.csv"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
