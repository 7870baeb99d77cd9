"""Score the comparison study's tuning grids and pick each controller's parameters.

Reads DIR/<controller>-<task>/runs.csv, written by `ntrailer sweep` from
scenarios/compare/tuning/sweeps/<controller>-<task>.yaml (scripts/comparison-tune.sh runs them).
Every sweep of one controller has the same grid in the same order, so a grid point is one
`group` index across that controller's training scenarios. The score of a grid point, compared
in this order (docs/comparison.md, "Fair tuning"):

1. successes over all its training runs (success: the one rule per task kind, docs/outputs.md), more
   is better;
2. the geometric mean over its successful runs of the task's error figure, smaller is better:
   the RMS position error after settling (tracking) or over the tracking instants (path), the
   convergence time (set-point); a geometric mean compares grid points by their ratios on each
   scenario, so the figures' units do not matter;
3. the mean saturation fraction (share of instants with k_s < 1), smaller is better.

Writes DIR/tuning.md (every grid point's score, the chosen one marked) and DIR/tuned.json
({controller: {key: value}}); with --apply FILE..., writes the chosen values into those scenario
files: controller.k_p / controller.k_a for vfo, the flow mapping `controller.<type>: {...}` for
the others (replaced in place, other keys kept).
"""

import argparse
import csv
import json
import math
import pathlib
import re
import sys

CONTROLLERS = ("vfo", "nmpc", "lqr", "pure_pursuit")
FIRST_METRIC = "success"  # runs.csv: the varied values sit between `seed` and `success`


def read_sweep(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no runs")
    header = list(rows[0].keys())
    varied = header[header.index("seed") + 1:header.index(FIRST_METRIC)]
    return rows, [k for k in varied if k != "controller.type"]


def figure(row, task):
    key = "convergence_time" if task == "parking" else "rms_position_error"
    v = row.get(key, "")
    return float(v) if v not in ("", "null", "nan") else None


def score_controller(out, ctl):
    sweeps = sorted(out.glob(f"{ctl}-*/runs.csv"))
    if not sweeps:
        return None
    points = {}  # group -> accumulators
    keys = None
    for path in sweeps:
        task = path.parent.name[len(ctl) + 1:]
        rows, varied = read_sweep(path)
        if keys is None:
            keys = varied
        elif varied != keys:
            raise SystemExit(f"{path}: grid keys {varied} differ from {keys}")
        for r in rows:
            p = points.setdefault(int(r["group"]), {
                "values": {k: r[k] for k in keys}, "runs": 0, "successes": 0, "logs": [],
                "saturation": [], "errors": 0})
            p["runs"] += 1
            if r.get("error"):
                p["errors"] += 1
                continue
            ok = r["success"] == "1"
            p["successes"] += ok
            f = figure(r, task)
            if ok and f is not None and f > 0:
                p["logs"].append(math.log(f))
            p["saturation"].append(float(r["saturation_fraction"]))
    table = []
    for g in sorted(points):
        p = points[g]
        gm = math.exp(sum(p["logs"]) / len(p["logs"])) if p["logs"] else math.inf
        sat = sum(p["saturation"]) / len(p["saturation"]) if p["saturation"] else math.inf
        table.append({"group": g, **p, "geomean": gm, "mean_saturation": sat})
    best = min(table, key=lambda p: (-p["successes"], p["geomean"], p["mean_saturation"]))
    tasks = [s.parent.name[len(ctl) + 1:] for s in sweeps]
    return {"keys": keys, "table": table, "best": best, "tasks": tasks}


def number(text):
    v = float(text)
    return int(v) if v.is_integer() and "." not in text else v


def tuned_values(result):
    """{field: value} of the chosen point's controller keys; a `paths:` axis (runs.csv column
    `a.x|a.y`) sets every key it names. An axis outside controller. with a single value (the
    NMPC's simulation.control_period) is a condition of the tuning, not a tuned value."""
    return {key.rsplit(".", 1)[1]: number(v) for k, v in result["best"]["values"].items()
            for key in k.split("|") if key.startswith("controller.")}


def write_report(out, results):
    lines = ["# Tuning grids of the comparison study", "",
             "Score: successes (more is better), then the geometric mean of the error figure over "
             "the successful runs (RMS position error after settling for tracking and path, "
             "convergence time for set-point), then the mean saturation fraction.", ""]
    for ctl, res in results.items():
        lines += [f"## {ctl}", "", f"training scenarios: {', '.join(res['tasks'])}", ""]
        lines.append("| " + " | ".join(k.replace("|", " = ") for k in res["keys"]) +
                     " | successes | geomean error figure | mean saturation | |")
        lines.append("|" + "---|" * (len(res["keys"]) + 4))
        for p in res["table"]:
            mark = "chosen" if p is res["best"] else ""
            gm = "-" if math.isinf(p["geomean"]) else f"{p['geomean']:.4g}"
            sat = "-" if math.isinf(p["mean_saturation"]) else f"{p['mean_saturation']:.3f}"
            lines.append("| " + " | ".join(p["values"][k] for k in res["keys"]) +
                         f" | {p['successes']}/{p['runs']} | {gm} | {sat} | {mark} |")
        lines.append("")
    (out / "tuning.md").write_text("\n".join(lines))
    tuned = {ctl: tuned_values(res) for ctl, res in results.items()}
    (out / "tuned.json").write_text(json.dumps(tuned, indent=2, sort_keys=True) + "\n")
    return tuned


def flow(mapping):
    return "{" + ", ".join(f"{k}: {json.dumps(v)}" for k, v in mapping.items()) + "}"


def apply(path, tuned):
    text = path.read_text()
    for ctl, values in tuned.items():
        if ctl == "vfo":
            for k, v in values.items():
                text, n = re.subn(rf"(?m)^(  {k}: )\S+", rf"\g<1>{v}", text, count=1)
                if n != 1:
                    raise SystemExit(f"{path}: no controller.{k} line to set")
            continue
        m = re.search(rf"(?m)^  {ctl}: (\{{.*\}})$", text)
        if m is None:  # no block yet: an empty one opens the controller section
            head = re.search(r"(?m)^controller:\n", text)
            if head is None:
                raise SystemExit(f"{path}: no controller section to set controller.{ctl} in")
            text = text[:head.end()] + f"  {ctl}: {{}}\n" + text[head.end():]
            m = re.search(rf"(?m)^  {ctl}: (\{{.*\}})$", text)
        items = dict(re.findall(r"(\w+): ([^,}]+)", m.group(1)))
        items = {k: number(v.strip()) for k, v in items.items()}
        items.update(values)
        text = text[:m.start(1)] + flow(items) + text[m.end(1):]
    path.write_text(text)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=pathlib.Path, help="the tuning sweeps' output directory")
    ap.add_argument("--apply", nargs="*", type=pathlib.Path, default=[], metavar="FILE",
                    help="scenario files to write the chosen values into")
    args = ap.parse_args(argv)
    results = {}
    for ctl in CONTROLLERS:
        res = score_controller(args.dir, ctl)
        if res is not None:
            results[ctl] = res
    if not results:
        raise SystemExit(f"{args.dir}: no <controller>-<task>/runs.csv")
    tuned = write_report(args.dir, results)
    for ctl, values in tuned.items():
        print(f"{ctl}: {flow(values)}")
    for path in args.apply:
        apply(path, tuned)
    return 0


if __name__ == "__main__":
    sys.exit(main())
