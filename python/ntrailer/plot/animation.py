"""RUN_DIR/animation.html: one self-contained file (inline script, style and data; no network) that
plays a run: the vehicle to scale, the guidance point's trail, the reference, play/pause, speed,
a time slider and time plots whose cursor follows it.

Long runs and many trailers are decimated here, never in the browser: at most `max_frames`
instants of the vehicle (fewer as N grows, so the file stays a few MB at N = 20) and at most
2 x PLOT_BUCKETS points per time-plot series (min/max per bucket, so spikes survive).
"""

from __future__ import annotations

import contextlib
import html
import json
import math
import os
import re
from importlib import resources

import numpy as np

from .figures import (FINAL_COLOR, INITIAL_COLOR, LIMIT_COLOR, PATH_COLOR, REFERENCE_COLOR,
                      TRACTOR_PATH_COLOR, dock_mark, reversal_rows)
from .geometry import segment_templates, vehicle_extent
from .run_data import Run, as_run, printable

ANIMATION_FILE = "animation.html"
#: Numbers of vehicle postures the file may carry in total (frames x 3 (N + 1)).
POSE_BUDGET = 240_000
MIN_FRAMES = 600
MAX_FRAMES = 4000
#: Buckets per plotted series (each gives its min and max).
PLOT_BUCKETS = 700
#: Decimals kept: 1e-5 m and 1e-5 rad are far below a pixel.
DECIMALS = 5
STATUS_CODES = {"ok": 0, "goal_reached": 1, "invalid_input": 2, "numerical_failure": 3}


def frame_rows(rows: int, n: int, max_frames: int | None = None) -> np.ndarray:
    """Rows kept as animation frames: evenly strided, first and last always kept."""
    if max_frames is None:
        max_frames = int(min(MAX_FRAMES, max(MIN_FRAMES, POSE_BUDGET // (3 * (n + 1)))))
    if rows <= max_frames:
        return np.arange(rows)
    stride = math.ceil((rows - 1) / (max_frames - 1))
    idx = np.arange(0, rows, stride)
    if idx[-1] != rows - 1:
        idx = np.append(idx, rows - 1)
    return idx


def minmax_decimate(t: np.ndarray, y: np.ndarray, buckets: int = PLOT_BUCKETS):
    """(t, y) reduced to the min and max of each of `buckets` time buckets, in time order."""
    n = len(t)
    if n <= 2 * buckets:
        return t, y
    edges = np.linspace(0, n, buckets + 1).astype(int)
    ti, yi = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        seg = y[a:b]
        i0, i1 = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        for i in sorted({i0, i1}):
            ti.append(t[i])
            yi.append(y[i])
    ti[0], yi[0] = t[0], y[0]
    ti[-1], yi[-1] = t[-1], y[-1]
    return np.asarray(ti), np.asarray(yi)


def _r(a, decimals: int = DECIMALS) -> list:
    """Rounded, JSON-ready (non-finite values become null)."""
    a = np.round(np.asarray(a, dtype=float), decimals)
    return [None if not math.isfinite(v) else (int(v) if v == int(v) else v) for v in a.tolist()]


def _series(run: Run, name: str, label: str, color: str, dash: bool = False) -> dict:
    t, y = minmax_decimate(run.t, run.col(name))
    return {"label": label, "color": color, "dash": dash, "t": _r(t, 4), "y": _r(y)}


def _plots(run: Run) -> list[dict]:
    n = run.n
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
               "#7f7f7f", "#bcbd22", "#17becf"]

    def beta_color(i: int) -> str:
        if n <= len(palette):
            return palette[i]
        h = 270 * i / max(1, n - 1)  # hue ramp for many trailers
        return f"hsl({h:.0f},70%,42%)"

    def limits(key: str) -> list[float]:
        v = run.limit(key)
        return [] if v is None else [v, -v]

    plots = [
        {"title": "posture errors", "unit": "rad, m",
         "series": [_series(run, "e_theta", "e_θ", palette[0]),
                    _series(run, "e_x", "e_x", palette[1]),
                    _series(run, "e_y", "e_y", palette[2])], "limits": []},
        {"title": "joint angles β_i", "unit": "rad",
         "series": [_series(run, f"beta_{i + 1}", f"β_{i + 1}", beta_color(i)) for i in range(n)],
         "limits": []},
        {"title": "tractor ω_0", "unit": "rad/s",
         "series": [_series(run, "omega_0", "ω_0", palette[0])], "limits": limits("omega_0_max")},
        {"title": "tractor v_0", "unit": "m/s",
         "series": [_series(run, "v_0", "v_0", palette[1])], "limits": limits("v_0_max")},
        {"title": "wheel speeds", "unit": "rad/s",
         "series": [_series(run, "omega_R", "ω_R", palette[2]),
                    _series(run, "omega_L", "ω_L", palette[4])],
         "limits": limits("max_wheel_speed")},
    ]
    if run.tracking:
        plots.append({"title": f"last trailer ω_{n}", "unit": "rad/s",
                      "series": [_series(run, "omega_N", f"ω_{n}", palette[0]),
                                 _series(run, "omega_Nr", f"ω_{n}r", "#000000", True)],
                      "limits": []})
        plots.append({"title": f"last trailer v_{n}", "unit": "m/s",
                      "series": [_series(run, "v_N", f"v_{n}", palette[1]),
                                 _series(run, "v_Nr", f"v_{n}r", "#000000", True)],
                      "limits": []})
    return plots


def animation_data(run: Run, max_frames: int | None = None) -> dict:
    """Everything the page needs, decimated (see the module's docstring)."""
    rows = frame_rows(len(run), run.n, max_frames)
    poses = run.postures()
    t = run.t
    sel = poses[rows]
    boxes = [vehicle_extent(run, poses[r]) for r in rows[:: max(1, len(rows) // 200)]]
    xs = [b[0] for b in boxes] + [b[1] for b in boxes]
    ys = [b[2] for b in boxes] + [b[3] for b in boxes]
    ref: dict
    sp = run.set_point
    if sp is not None:
        m = dock_mark(run, *sp)
        ref = {"kind": "set_point", "posture": list(sp), "bar": _r(m["bar"].ravel()),
               "arrow": _r(m["arrow"].ravel())}
        xs += list(m["bar"][:, 0]) + list(m["arrow"][:, 0])
        ys += list(m["bar"][:, 1]) + list(m["arrow"][:, 1])
    else:
        ref = {"kind": "path", "x": _r(run.col("x_r")[rows]), "y": _r(run.col("y_r")[rows])}
        xs += [run.col("x_r").min(), run.col("x_r").max()]
        ys += [run.col("y_r").min(), run.col("y_r").max()]
    s = run.summary
    info = {
        "name": run.name,
        "description": s.get("description", ""),
        "task": s.get("task"),
        "task_label": run.task_label,
        "sigma": run.sigma,
        "trailers": run.n,
        "duration": float(t[-1]),
        "rows": len(run),
        "frames": len(rows),
        "converged": s.get("converged"),
        "convergence_time": s.get("convergence_time"),
        "tractor_reversals": s.get("tractor_reversals"),
        "folded": s.get("folded"),
        "folding_angle": s.get("folding_angle"),
        "max_abs_beta": s.get("max_abs_beta"),
        "omega_0_max": run.limit("omega_0_max"),
        "v_0_max": run.limit("v_0_max"),
        "max_wheel_speed": run.limit("max_wheel_speed"),
        "wheel_base": run.wheel_base,
    }
    status = [STATUS_CODES.get(run.status[r], 0) for r in rows]
    rev = reversal_rows(run)
    return {
        "info": info,
        "colors": {"initial": INITIAL_COLOR, "reference": REFERENCE_COLOR, "path": PATH_COLOR,
                   "tractor_path": TRACTOR_PATH_COLOR, "vehicle": FINAL_COLOR,
                   "limit": LIMIT_COLOR},
        "shapes": segment_templates(run),
        "extent": [float(min(xs)), float(max(xs)), float(min(ys)), float(max(ys))],
        "t": _r(t[rows], 4),
        "pose": _r(sel.reshape(len(rows), -1).ravel()),
        "tractor": {"x": _r(sel[:, 0, 1]), "y": _r(sel[:, 0, 2])},
        "status": status,
        "reversals": {"t": _r(t[rev], 4), "x": _r(poses[rev, 0, 1]), "y": _r(poses[rev, 0, 2])},
        "reference": ref,
        "plots": _plots(run),
    }


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


#: Characters escaped in the embedded JSON. None of them can then end the script element or
#: move the HTML tokenizer into another state ("</script", "<!--", "<script" in a name), and
#: U+2028/U+2029 stay escaped for any consumer that reads the block as JavaScript source.
_SCRIPT_ESCAPES = {ord("<"): "\\u003c", ord(">"): "\\u003e", ord("&"): "\\u0026",
                   0x2028: "\\u2028", 0x2029: "\\u2029"}


def script_safe_json(value) -> str:
    """`value` as JSON text that is inert inside <script type="application/json">: the same
    JSON (json.loads gives `value` back) with <, >, & and U+2028/U+2029 as \\u escapes."""
    text = json.dumps(value, separators=(",", ":"), allow_nan=False)  # ASCII only
    # Outside strings JSON has none of these characters, so only string contents change.
    return text.translate(_SCRIPT_ESCAPES)


def animation_html(run: Run, max_frames: int | None = None) -> str:
    """The page as text. `run`: a Run, a run directory or a SimulationResult."""
    run = as_run(run)
    data = script_safe_json(animation_data(run, max_frames))
    title = html.escape(printable(f"ntrailer: {run.name}"))
    parts = {"TITLE": title, "STYLE": _asset("animation.css"), "DATA": data,
             "SCRIPT": _asset("animation.js")}
    # one pass, so that nothing substituted is searched again
    return re.sub(r"\{\{(TITLE|STYLE|DATA|SCRIPT)\}\}", lambda m: parts[m.group(1)],
                  _asset("animation_template.html"))


def write_animation(run: Run, out_dir: str, max_frames: int | None = None) -> str:
    """Writes out_dir/animation.html; returns its path. `run`: a Run, a run directory or a
    SimulationResult."""
    run = as_run(run)
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, ANIMATION_FILE)
    text = animation_html(run, max_frames)
    tmp = path + ".partial"
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise
    return path
