"""docs/comparison.md from the outputs of `ntrailer compare` (scripts/comparison-study.sh).

    comparison_report.py --meta META.json --template TEMPLATE.md -o FILE RUN_DIR[=SUFFIX] ...

Each RUN_DIR holds a comparison.csv (one row per scenario x controller x seed) and a timing.json
(CPU time per control step). SUFFIX, when given, is appended to the controller's name in the
tables (e.g. `@40ms` for the runs at a longer control period). Scenario names follow the study's
`n<N>-<task>` (scenarios/compare/). META.json, written by the study script, says what the study
ran on and how. The template's `{{name}}` fields are filled from the data; anything else in it is
prose kept as written. A number that is missing is written as `-`, never as NaN.
"""

import argparse
import csv
import json
import math
import pathlib
import re
import sys

TASKS = [  # (scenario suffix, heading)
    ("parking", "E2A-like backward parking (set-point)"),
    ("parking-joint-limits", "Backward parking with joint limits"),
    ("eight", "E4's eight followed backward (tracking)"),
    ("bay-path", "Waypoint path with a cusp (path)"),
]
ORDER = ["vfo", "nmpc", "lqr", "pure_pursuit"]
NAME = re.compile(r"^n(\d+)-(.+)$")


def col(row, *names):
    for n in names:
        if n in row and row[n] not in (None, ""):
            return row[n]
    return None


def num(v):
    if v is None:
        return None
    try:
        x = float(v)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def truthy(v):
    return str(v).strip().lower() in ("1", "true", "yes")


def quantile(xs, q):
    """Linear interpolation between order statistics (as the sweeps' aggregate.json)."""
    xs = sorted(xs)
    if not xs:
        return None
    h = (len(xs) - 1) * q
    lo = math.floor(h)
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (h - lo) * (xs[hi] - xs[lo])


def mean(xs):
    return sum(xs) / len(xs) if xs else None


def fmt(x, scale=1.0, digits=3):
    if x is None or not math.isfinite(x):
        return "-"
    return f"{x * scale:.{digits}g}"


def read_runs(spec):
    """A compare directory's rows, or (VFO only) an `ntrailer sweep` directory's runs.csv, whose
    rows are the draws of the scenario the directory is named after."""
    path, _, suffix = spec.partition("=")
    d = pathlib.Path(path)
    if not (d / "comparison.csv").exists() and (d / "runs.csv").exists():
        with open(d / "runs.csv", newline="") as f:
            rows = [dict(r, scenario=d.name, controller="vfo") for r in csv.DictReader(f)]
        return rows, {}, suffix
    with open(d / "comparison.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    timing = {}
    if (d / "timing.json").exists():
        timing = json.loads((d / "timing.json").read_text())
    return rows, timing, suffix


def label_of(controller, suffix):
    return controller + suffix


def sort_key(label):
    base = label.split("@")[0]
    return (ORDER.index(base) if base in ORDER else len(ORDER), label)


def step_times(timing):
    """(scenario, controller) -> {p50, p99, max} in seconds, from timing.json's entries.

    Accepts entries as a list of objects naming their scenario and controller, or nested maps
    scenario -> controller -> stats; a stats object has p50 / p99 / max (s) or *_us (us)."""
    out = {}

    def stats(d):
        s = {}
        for q in ("p50", "p99", "max"):
            for k, scale in ((q, 1.0), (q + "_s", 1.0), (q + "_us", 1e-6), (q + "_ms", 1e-3)):
                if isinstance(d.get(k), (int, float)):
                    s[q] = d[k] * scale
        return s

    def walk(node, names):
        if isinstance(node, dict):
            s = stats(node)
            sc = node.get("scenario")
            ct = node.get("controller")
            if s and (sc or len(names) >= 2):
                key = (sc or names[-2], ct or names[-1])
                out[key] = s
                return
            for k, v in node.items():
                walk(v, names + [k])
        elif isinstance(node, list):
            for v in node:
                walk(v, names)

    walk(timing, [])
    return out


def aggregate(rows, suffix):
    groups = {}
    for r in rows:
        sc = col(r, "scenario", "scenario_name")
        ct = col(r, "controller", "type")
        if sc is None or ct is None:
            raise SystemExit("comparison.csv: a row without scenario or controller")
        g = groups.setdefault((sc, label_of(ct, suffix)), {"controller": ct, "rows": []})
        g["rows"].append(r)
    result = {}
    for key, g in groups.items():
        rs = g["rows"]
        # `refused` holds the reason the type refused the task (empty for a run).
        refused = [r for r in rs if str(col(r, "refused") or "").strip().lower() not in ("", "0",
                                                                                         "false")
                   or col(r, "status") == "refused"]
        ran = [r for r in rs if r not in refused]
        a = {"controller": g["controller"], "seeds": len(rs), "refused": len(refused) == len(rs),
             "refusal": (col(refused[0], "reason", "error", "message") or
                         col(refused[0], "refused")) if refused else None}
        if ran:
            ok = [r for r in ran if truthy(col(r, "success"))]
            conv = [num(col(r, "convergence_time")) for r in ok]
            rms = [num(col(r, "rms_position_error", "rms_error", "rms_tracking_error")) for r in ok]
            mx = [num(col(r, "max_position_error", "max_error", "max_tracking_error")) for r in ok]
            beta = [num(col(r, "max_abs_beta")) for r in ran]
            viol = [num(col(r, "joint_limit_violations", "violations")) for r in ran]
            sat = [num(col(r, "saturation_fraction")) for r in ran]
            var = [num(col(r, "omega_0_variation")) for r in ran]
            settle = [num(col(r, "settling_time")) for r in ran]
            conv = [x for x in conv if x is not None]
            rms = [x for x in rms if x is not None]
            mx = [x for x in mx if x is not None]
            a.update({
                "runs": len(ran), "success": len(ok) / len(ran),
                "conv_p50": quantile(conv, 0.5), "conv_p95": quantile(conv, 0.95),
                "rms_mean": mean(rms), "rms_p95": quantile(rms, 0.95),
                "max_err": max(mx) if mx else None,
                "max_beta": max([x for x in beta if x is not None], default=None),
                "violations": sum(x for x in viol if x is not None) if any(
                    x is not None for x in viol) else None,
                "saturation": mean([x for x in sat if x is not None]),
                "variation": quantile([x for x in var if x is not None], 0.5),
                "settling": quantile([x for x in settle if x is not None], 0.5),
            })
        result[key] = a
    return result


def table(entries, times):
    head = ["controller", "runs", "success", "conv. p50 / p95 [s]", "RMS err. mean / p95 [mm]",
            "max err. [mm]", "max abs(beta) [rad]", "limit viol.", "saturated",
            "omega_0 var. p50", "CPU/step p50 / p99 / max [us]"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, a in entries:
        t = times.get(label, {})
        cpu = " / ".join(fmt(t.get(q), 1e6) for q in ("p50", "p99", "max"))
        if a["refused"]:
            out.append(f"| {label} | refused: {a['refusal'] or 'task not accepted'} |" +
                       " |" * (len(head) - 2))
            continue
        out.append("| " + " | ".join([
            label, str(a["runs"]), f"{100 * a['success']:.0f} %",
            f"{fmt(a['conv_p50'])} / {fmt(a['conv_p95'])}",
            f"{fmt(a['rms_mean'], 1e3)} / {fmt(a['rms_p95'], 1e3)}",
            fmt(a["max_err"], 1e3), fmt(a["max_beta"]),
            "-" if a["violations"] is None else str(int(a["violations"])),
            f"{100 * a['saturation']:.1f} %" if a["saturation"] is not None else "-",
            fmt(a["variation"]), cpu]) + " |")
    return "\n".join(out)


def verdicts(by_scenario):
    """One line per scenario: VFO (at the paper's period) against each comparator."""
    lines = []
    for sc in sorted(by_scenario, key=scenario_order):
        entries = dict(by_scenario[sc])
        vfo = entries.get("vfo")
        if vfo is None or vfo["refused"]:
            continue
        parts = []
        for label, a in sorted(entries.items(), key=lambda e: sort_key(e[0])):
            if label == "vfo":
                continue
            if a["refused"]:
                parts.append(f"{label} refuses the task")
                continue
            if abs(a["success"] - vfo["success"]) > 1e-12:
                won = vfo["success"] > a["success"]
                parts.append(f"VFO {'wins' if won else 'loses'} on success against {label} "
                             f"({100 * vfo['success']:.0f} % vs {100 * a['success']:.0f} %)")
            elif vfo["rms_mean"] is not None and a["rms_mean"] is not None:
                won = vfo["rms_mean"] <= a["rms_mean"]
                parts.append(f"VFO {'wins' if won else 'loses'} on RMS error against {label} "
                             f"({fmt(vfo['rms_mean'], 1e3)} vs {fmt(a['rms_mean'], 1e3)} mm)")
            elif vfo["conv_p50"] is not None and a["conv_p50"] is not None:
                won = vfo["conv_p50"] <= a["conv_p50"]
                parts.append(f"VFO {'wins' if won else 'loses'} on convergence time against {label} "
                             f"(p50 {fmt(vfo['conv_p50'])} vs {fmt(a['conv_p50'])} s)")
        if parts:
            lines.append(f"- `{sc}`: " + "; ".join(parts) + ".")
    return "\n".join(lines) if lines else "(no scenario ran VFO and a comparator)"


def scenario_order(sc):
    m = NAME.match(sc)
    if not m:
        return (10**6, 99, sc)
    tasks = [t for t, _ in TASKS]
    return (int(m.group(1)), tasks.index(m.group(2)) if m.group(2) in tasks else 99, sc)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR[=SUFFIX]")
    ap.add_argument("--meta", type=pathlib.Path, required=True)
    ap.add_argument("--template", type=pathlib.Path, required=True)
    ap.add_argument("-o", "--output", type=pathlib.Path, required=True)
    args = ap.parse_args(argv)
    meta = json.loads(args.meta.read_text())

    by_scenario = {}
    cpu = {}
    for spec in args.runs:
        rows, timing, suffix = read_runs(spec)
        for (sc, label), a in aggregate(rows, suffix).items():
            by_scenario.setdefault(sc, []).append((label, a))
        for (sc, ct), s in step_times(timing).items():
            cpu.setdefault(sc, {})[label_of(ct, suffix)] = s

    sections = []
    ns = sorted({scenario_order(sc)[0] for sc in by_scenario})
    for n in ns:
        sections.append(f"### N = {n}\n")
        for sc in sorted((s for s in by_scenario if scenario_order(s)[0] == n), key=scenario_order):
            m = NAME.match(sc)
            heading = dict(TASKS).get(m.group(2), m.group(2)) if m else sc
            entries = sorted(by_scenario[sc], key=lambda e: sort_key(e[0]))
            settle = [a["settling"] for _, a in entries if a.get("settling") is not None]
            note = f" Settling time {fmt(settle[0])} s." if settle else ""
            sections.append(f"#### {heading}: `{sc}`\n\n{table(entries, cpu.get(sc, {}))}\n{note}\n")

    # The median over scenarios hides a controller whose step costs differ by task (NMPC's
    # parking steps only hold once converged): the range of the scenarios' p50 goes beside it.
    cpu_rows = ["| controller | scenarios | CPU/step p50 (median over scenarios) [us] | "
                "p50 range over scenarios [us] | worst p99 [us] | worst max [us] |",
                "|---|---|---|---|---|---|"]
    labels = sorted({lb for per in cpu.values() for lb in per}, key=sort_key)
    for lb in labels:
        st = [per[lb] for per in cpu.values() if lb in per]
        p50s = [s["p50"] for s in st if "p50" in s]
        p50 = quantile(p50s, 0.5)
        lo, hi = min(p50s, default=None), max(p50s, default=None)
        span = fmt(lo, 1e6) if lo == hi else f"{fmt(lo, 1e6)} to {fmt(hi, 1e6)}"
        p99 = max((s["p99"] for s in st if "p99" in s), default=None)
        mx = max((s["max"] for s in st if "max" in s), default=None)
        cpu_rows.append(f"| {lb} | {len(st)} | {fmt(p50, 1e6)} | {span} | {fmt(p99, 1e6)} | "
                        f"{fmt(mx, 1e6)} |")

    fields = dict(meta.get("fields", {}))
    fields["results"] = "\n".join(sections) if sections else "(no runs)"
    fields["cpu_table"] = "\n".join(cpu_rows) if labels else "(timing.json held no step times)"
    fields["verdicts"] = verdicts({sc: dict(e) for sc, e in by_scenario.items()})
    text = args.template.read_text()

    def fill(m):
        key = m.group(1)
        if key not in fields:
            raise SystemExit(f"{args.template}: no value for {{{{{key}}}}}")
        return str(fields[key])

    text = re.sub(r"\{\{(\w+)\}\}", fill, text)
    if re.search(r"\bnan\b", text, re.IGNORECASE):
        raise SystemExit(f"{args.output}: a NaN would be written")
    args.output.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
