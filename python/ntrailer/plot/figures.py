"""The paper's figures of a run (Figs. 8-13): the task-space plot with the vehicle drawn to scale,
and the time plots of errors, joint angles, controls with their limits (Eq. 41), wheel speeds and,
for tracking, the last trailer's velocities against the reference ones.

matplotlib with the Agg backend; nothing compiled. Every function takes a loaded Run.
"""

from __future__ import annotations

import contextlib
import math
import os
import textwrap

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

from .geometry import place, segment_templates, vehicle_extent  # noqa: E402
from .options import DEFAULT_SNAPSHOTS, DPI, FORMATS  # noqa: E402,F401
from .run_data import Run, as_run, printable  # noqa: E402

#: Colours as in the paper: initial configuration magenta, reference green, guidance path blue.
INITIAL_COLOR = "#d400d4"
REFERENCE_COLOR = "#00a000"
PATH_COLOR = "#1f4fd8"
TRACTOR_PATH_COLOR = "#8c8c8c"
SNAPSHOT_COLOR = "#404040"
FINAL_COLOR = "#000000"
LIMIT_COLOR = "#d62728"
#: Figure sizes [in] (the resolution, snapshots and formats are in options.py).
TASK_SPACE_SIZE = (7.0, 7.0)
TIME_PLOT_WIDTH = 11.0
TIME_PLOT_ROW_HEIGHT = 2.2

TASK_SPACE = "task_space"
TIME_PLOTS = "time_plots"


def _title(run: Run, width: int = 70) -> str:
    """'name (what ran): description', wrapped to lines of at most `width` characters: the
    run's own name, task and description as its summary.json has them."""
    desc = run.summary.get("description") or ""
    head = f"{run.name} ({run.task_label})"
    text = textwrap.fill(f"{head}: {desc}" if desc else head, width)
    # The run's own text, shown as it is: no control characters, and a '$' is a dollar sign,
    # never the start of mathtext (which would fail to parse or draw something else).
    return printable(text, keep="\n").replace("$", r"\$")


def draw_vehicle(ax, run: Run, poses: np.ndarray, color: str, *, fill_alpha: float = 0.25,
                 zorder: float = 3.0, lw: float = 1.0) -> None:
    """Draws the vehicle at one instant (postures (N + 1, 3)) to scale on `ax`."""
    for i, shapes in enumerate(segment_templates(run)):
        for s in shapes:
            pts = place(s["points"], poses[i])
            role = s["role"]
            if role == "body":
                ax.add_patch(Polygon(pts, closed=True, facecolor=color, alpha=fill_alpha,
                                     edgecolor="none", zorder=zorder))
                ax.add_patch(Polygon(pts, closed=True, fill=False, edgecolor=color, lw=lw,
                                     zorder=zorder + 0.1))
            elif role in ("wheel", "front"):
                ax.add_patch(Polygon(pts, closed=True, facecolor=color, edgecolor=color, lw=0.5,
                                     zorder=zorder + 0.2))
            elif role == "bar":
                ax.plot(pts[:, 0], pts[:, 1], color=color, lw=1.6 * lw, zorder=zorder + 0.3,
                        solid_capstyle="round")
            elif role == "hitch":
                ax.add_patch(Circle(pts[0], s["radius"], facecolor="white", edgecolor=color,
                                    lw=lw, zorder=zorder + 0.4))
            elif role == "guidance":
                ax.add_patch(Circle(pts[0], s["radius"], facecolor=color, edgecolor=color,
                                    zorder=zorder + 0.4))


def dock_mark(run: Run, theta: float, x: float, y: float) -> dict[str, np.ndarray]:
    """The green dock mark of a set-point q_Nr = (theta, x, y): a bar across the reference
    axle (one wheel base wide) and an arrow along theta_Nr, in world coordinates."""
    b = run.wheel_base
    bar = place([[0.0, -0.75 * b], [0.0, 0.75 * b]], (theta, x, y))
    arrow = place([[0.0, 0.0], [1.5 * b, 0.0]], (theta, x, y))
    return {"bar": bar, "arrow": arrow}


def draw_dock_mark(ax, run: Run, sp, color: str, zorder: int) -> dict[str, np.ndarray]:
    """Draws the dock mark of set-point `sp` = (theta, x, y) in `color`; returns its points."""
    m = dock_mark(run, *sp)
    ax.plot(m["bar"][:, 0], m["bar"][:, 1], color=color, lw=3.0, zorder=zorder,
            solid_capstyle="butt")
    (a0, a1) = m["arrow"]
    ax.annotate("", xy=a1, xytext=a0, zorder=zorder,
                arrowprops=dict(arrowstyle="-|>", color=color, lw=2.0,
                                mutation_scale=14, shrinkA=0, shrinkB=0))
    return m


#: Minimum |v_0| [m/s] for an instant to count in a reversal (kReversalSpeedThreshold, run.hpp).
REVERSAL_SPEED_THRESHOLD = 1e-4


def reversal_rows(run: Run) -> np.ndarray:
    """Rows at which the tractor's v_0 changes sign, instants with |v_0| <= the threshold left
    out (the rule of summary.json's tractor_reversals)."""
    v0 = run.col("v_0")
    moving = np.flatnonzero(np.abs(v0) > REVERSAL_SPEED_THRESHOLD)
    if len(moving) < 2:
        return np.array([], dtype=int)
    sign = np.sign(v0[moving])
    return moving[1:][sign[1:] != sign[:-1]]


def snapshot_rows(run: Run, count: int = DEFAULT_SNAPSHOTS) -> list[int]:
    """Rows of `count` later instants, evenly spaced along the tractor's travelled distance (so
    that they fall where the vehicle moves), the last one the final instant."""
    rows = len(run)
    if count <= 0 or rows < 2:
        return []
    p0 = np.column_stack((run.col("x_0") if run.n else run.col("x_N"),
                          run.col("y_0") if run.n else run.col("y_N")))
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(p0, axis=0).T))))
    if s[-1] <= 0:
        return [rows - 1]
    out: list[int] = []
    for k in range(1, count + 1):
        r = int(np.searchsorted(s, s[-1] * k / count))
        r = min(max(r, 1), rows - 1)
        if not out or r != out[-1]:
            out.append(r)
    out[-1] = rows - 1
    return out


def task_space_figure(run: Run, snapshots: int = DEFAULT_SNAPSHOTS) -> Figure:
    """The X-Y plot: guidance path, tractor path, the reference (dock mark or dashed path), the
    vehicle at q(0) in magenta and at later instants; equal axes in metres. `run`: a Run, a run
    directory or a SimulationResult."""
    run = as_run(run)
    fig = plt.figure(figsize=TASK_SPACE_SIZE, dpi=DPI, layout="constrained")
    ax = fig.add_subplot(1, 1, 1, label="task_space")
    poses = run.postures()
    xN, yN = run.col("x_N"), run.col("y_N")
    handles = []

    # reference
    sp = run.set_point
    if sp is not None:
        # above the later instants (the final one sits on it), below q(0)
        draw_dock_mark(ax, run, sp, REFERENCE_COLOR, 9)
        ax.plot([sp[1]], [sp[2]], "o", color=REFERENCE_COLOR, ms=5, zorder=9)
        handles.append(Line2D([], [], color=REFERENCE_COLOR, lw=3,
                              label=r"reference posture $q_{Nr}$ (dock mark)"))
    else:
        # wide and pale under the guidance path, so both stay visible where they coincide
        ax.plot(run.col("x_r"), run.col("y_r"), "--", color=REFERENCE_COLOR, lw=3.2, alpha=0.7,
                zorder=2)
        handles.append(Line2D([], [], color=REFERENCE_COLOR, ls="--", lw=3.2, alpha=0.7,
                              label="reference path"))

    # paths
    if run.n:
        ax.plot(run.col("x_0"), run.col("y_0"), ":", color=TRACTOR_PATH_COLOR, lw=1.0, zorder=1)
        handles.append(Line2D([], [], color=TRACTOR_PATH_COLOR, ls=":", label="tractor path"))
    # over the later instants, so that the whole path stays visible; under q(0)
    ax.plot(xN, yN, "--", color=PATH_COLOR, lw=1.4, zorder=8.5)
    handles.append(Line2D([], [], color=PATH_COLOR, ls="--",
                          label=f"guidance point (trailer {run.n}) path"))

    # tractor reversals: where v_0 changes sign (counted as the library counts them)
    rev = reversal_rows(run)
    if run.n and len(rev):
        ax.plot(run.col("x_0")[rev], run.col("y_0")[rev], "D", ms=4.5, mfc="white",
                mec=TRACTOR_PATH_COLOR, mew=1.2, zorder=8.6, linestyle="none")
        handles.append(Line2D([], [], marker="D", ms=4.5, mfc="white", mec=TRACTOR_PATH_COLOR,
                              ls="none", label=f"tractor reversals ({len(rev)})"))

    # vehicle: later instants, the final one darker, then q(0) on top
    rows = snapshot_rows(run, snapshots)
    t = run.t
    for k, r in enumerate(rows):
        final = k == len(rows) - 1
        color = FINAL_COLOR if final else SNAPSHOT_COLOR
        draw_vehicle(ax, run, poses[r], color, fill_alpha=0.12 if not final else 0.18,
                     zorder=4 + 0.5 * k, lw=0.8)
        x0, y0 = poses[r, 0, 1], poses[r, 0, 2]
        th0 = poses[r, 0, 0]
        off = 1.1 * run.wheel_base
        ax.annotate(f"{t[r]:.4g} s", (x0 + off * math.cos(th0), y0 + off * math.sin(th0)),
                    fontsize=7, color=color, ha="center", va="center", zorder=9)
    draw_vehicle(ax, run, poses[0], INITIAL_COLOR, fill_alpha=0.35, zorder=10, lw=1.1)
    handles.append(Patch(facecolor=INITIAL_COLOR, alpha=0.6, edgecolor=INITIAL_COLOR,
                         label=r"initial configuration $q(0)$"))
    if rows:
        handles.append(Patch(facecolor="none", edgecolor=SNAPSHOT_COLOR,
                             label="later instants (time at the tractor)"))

    # limits: everything drawn, equal scale
    boxes = [vehicle_extent(run, poses[r]) for r in [0, *rows]]
    xs = [xN.min(), xN.max(), *(bx[0] for bx in boxes), *(bx[1] for bx in boxes)]
    ys = [yN.min(), yN.max(), *(bx[2] for bx in boxes), *(bx[3] for bx in boxes)]
    if run.n:
        xs += [run.col("x_0").min(), run.col("x_0").max()]
        ys += [run.col("y_0").min(), run.col("y_0").max()]
    if sp is not None:
        m = dock_mark(run, *sp)
        for part in m.values():
            xs += list(part[:, 0])
            ys += list(part[:, 1])
    else:
        xs += [run.col("x_r").min(), run.col("x_r").max()]
        ys += [run.col("y_r").min(), run.col("y_r").max()]
    pad = 0.05 * max(max(xs) - min(xs), max(ys) - min(ys), run.wheel_base)
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_title(_title(run), fontsize=10)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2,
              fontsize=8, frameon=False)
    _freeze_layout(fig)
    _exact_equal_scale(ax)
    return fig


def _exact_equal_scale(ax) -> None:
    """Widens the shorter axis range so that a metre is the same number of pixels on both axes
    (matplotlib's own 'datalim' adjustment tolerates 0.5 %)."""
    bb = ax.get_window_extent()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    ppm = min(bb.width / (x1 - x0), bb.height / (y1 - y0))  # pixels per metre
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    hx, hy = bb.width / ppm / 2, bb.height / ppm / 2
    ax.set_xlim(cx - hx, cx + hx)
    ax.set_ylim(cy - hy, cy + hy)


def _freeze_layout(fig: Figure) -> None:
    """Lays the figure out once and keeps that layout, so that the equal aspect is applied to the
    final axes box and ax.transData maps data to the very pixels of every saved file. The data
    artists stay out of the layout: they are inside the axes, and measuring thousands of points
    is most of the layout's cost."""
    for ax in fig.axes:
        for a in (*ax.lines, *ax.patches, *ax.collections, *ax.texts):
            a.set_in_layout(False)
    fig.get_layout_engine().execute(fig)
    fig.set_layout_engine("none")
    for ax in fig.axes:
        ax.apply_aspect()


def _limit_lines(ax, value: float | None, label: str) -> None:
    if value is None:
        return
    for v in (value, -value):
        ax.axhline(v, color=LIMIT_COLOR, ls="--", lw=0.9)
    ax.plot([], [], color=LIMIT_COLOR, ls="--", lw=0.9, label=label)


def _beta_colors(n: int) -> list:
    cmap = plt.get_cmap("tab10" if n <= 10 else "viridis")
    return [cmap(i if n <= 10 else i / max(1, n - 1)) for i in range(n)]


def _pull_up_intervals(run: Run) -> list[tuple[float, float]]:
    """[t_start, t_end] of each pull-up of the joint-limit guard (none without joint limits)."""
    if not run.mode:
        return []
    on = np.array([m == "pull_up" for m in run.mode])
    t = run.t
    edges = np.flatnonzero(np.diff(np.concatenate(([0], on.astype(int), [0]))))
    return [(float(t[a]), float(t[min(b, len(t) - 1)])) for a, b in zip(edges[::2], edges[1::2])]


def time_plots_figure(run: Run) -> Figure:
    """Time plots in a two-column grid sharing the time axis (Figs. 9, 11, 12-13). `run`: a Run,
    a run directory or a SimulationResult."""
    run = as_run(run)
    t = run.t
    panels = ["errors", "joints", "omega_0", "v_0", "wheels",
              "error_norm" if not run.tracking else "position_error"]
    if run.tracking:
        panels += ["omega_N", "v_N"]
    ncols = 2
    nrows = math.ceil(len(panels) / ncols)
    fig, axes = plt.subplots(nrows, ncols, sharex=True, dpi=DPI, layout="constrained",
                             figsize=(TIME_PLOT_WIDTH, TIME_PLOT_ROW_HEIGHT * nrows + 0.6))
    axes = np.atleast_1d(axes).ravel()
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    n = run.n
    for ax, p in zip(axes, panels):
        ax.set_label(p)  # panels are found by name (tests, callers that restyle one)
        if p == "errors":
            ax.plot(t, run.col("e_theta"), label=r"$e_\theta$ [rad]")
            ax.plot(t, run.col("e_x"), label=r"$e_x$ [m]")
            ax.plot(t, run.col("e_y"), label=r"$e_y$ [m]")
            ax.set_ylabel("posture errors")
        elif p == "joints":
            for i, c in enumerate(_beta_colors(n)):
                ax.plot(t, run.col(f"beta_{i + 1}"), color=c,
                        label=rf"$\beta_{{{i + 1}}}$" if n <= 6 else None)
            fold = run.summary.get("folding_angle")
            if fold is not None and math.isfinite(fold):
                for v in (fold, -fold):
                    ax.axhline(v, color="0.5", ls=":", lw=0.9)
                ax.plot([], [], color="0.5", ls=":", label="folding angle")
            limits = [v for v in run.summary.get("joint_limits", {}).get("limits", [])
                      if v is not None and math.isfinite(v)]
            if limits:
                for v in sorted(set(limits)):
                    for sign in (1, -1):
                        ax.axhline(sign * v, color="C3", ls="--", lw=0.9)
                ax.plot([], [], color="C3", ls="--", label=r"$\pm\beta_{i\max}$")
            if n > 6:
                ax.plot([], [], color=_beta_colors(n)[0], label=r"$\beta_1$")
                ax.plot([], [], color=_beta_colors(n)[-1], label=rf"$\beta_{{{n}}}$")
            ax.set_ylabel("joint angles [rad]")
        elif p == "omega_0":
            ax.plot(t, run.col("omega_0"), color="C0", label=r"$\omega_0$")
            _limit_lines(ax, run.limit("omega_0_max"), r"$\pm\omega_{0\max}$ (Eq. 41)")
            ax.set_ylabel(r"$\omega_0$ [rad/s]")
        elif p == "v_0":
            ax.plot(t, run.col("v_0"), color="C1", label=r"$v_0$")
            _limit_lines(ax, run.limit("v_0_max"), r"$\pm v_{0\max}$ (Eq. 41)")
            ax.set_ylabel(r"$v_0$ [m/s]")
        elif p == "wheels":
            ax.plot(t, run.col("omega_R"), color="C2", label=r"$\omega_R$")
            ax.plot(t, run.col("omega_L"), color="C4", label=r"$\omega_L$")
            _limit_lines(ax, run.limit("max_wheel_speed"), r"$\pm\omega_{w\max}$")
            ax.set_ylabel("wheel speeds [rad/s]")
        elif p == "error_norm":
            ax.semilogy(t, np.maximum(run.col("We_norm"), 1e-12), color="C3",
                        label=r"$\|W e\|$")
            bound = run.summary.get("convergence_bound")
            if bound:
                ax.axhline(bound, color="0.3", ls="--", lw=0.9, label=rf"$\delta$ = {bound:g}")
            ax.set_ylabel(r"$\|W e\|$")
        elif p == "position_error":
            ax.semilogy(t, np.maximum(np.hypot(run.col("e_x"), run.col("e_y")), 1e-12),
                        color="C3", label=r"$\|[e_x, e_y]\|$")
            bound = run.summary.get("convergence_bound")
            if bound:
                ax.axhline(bound, color="0.3", ls="--", lw=0.9, label=f"tolerance {bound:g} m")
            ax.set_ylabel("position error [m]")
        elif p == "omega_N":
            ax.plot(t, run.col("omega_N"), color="C0", label=rf"$\omega_{n}$")
            ax.plot(t, run.col("omega_Nr"), "k--", lw=1.0, label=rf"$\omega_{{{n}r}}$")
            ax.set_ylabel(rf"$\omega_{n}$ [rad/s]")
        elif p == "v_N":
            ax.plot(t, run.col("v_N"), color="C1", label=rf"$v_{n}$")
            ax.plot(t, run.col("v_Nr"), "k--", lw=1.0, label=rf"$v_{{{n}r}}$")
            ax.set_ylabel(rf"$v_{n}$ [m/s]")
        for k, (t0, t1) in enumerate(_pull_up_intervals(run)):
            ax.axvspan(t0, t1, color="0.85", lw=0, zorder=0,
                       label="pull-up" if k == 0 and p == "joints" else None)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=7, loc="upper right", ncol=3 if p == "errors" else 2,
                  framealpha=0.8)
        ax.set_xlim(t[0], t[-1])
    for ax in axes[: len(panels)][-ncols:]:
        ax.set_xlabel("t [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(_title(run, 120), fontsize=10)
    _freeze_layout(fig)
    return fig


def save(fig: Figure, stem: str, formats=("png", "svg"), dpi: float = DPI) -> list[str]:
    """Writes `fig` as stem.<format> for each format (rasters at `dpi`); returns the paths."""
    paths = []
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"format '{fmt}': must be one of {', '.join(FORMATS)}")
        path = f"{stem}.{fmt}"
        tmp = f"{path}.partial"  # renamed when complete: a reader never sees half a figure
        try:
            with plt.rc_context({"svg.hashsalt": "ntrailer"}):  # stable ids: same run, same SVG
                fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_metadata(fmt))
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.remove(tmp)
            raise
        paths.append(path)
    return paths


def _metadata(fmt: str) -> dict:
    # No creation dates: the same run gives the same files.
    if fmt == "svg":
        return {"Date": None}
    if fmt == "pdf":
        return {"CreationDate": None}
    return {}


def render_figures(run: Run, out_dir: str, formats=("png", "svg"),
                   snapshots: int = DEFAULT_SNAPSHOTS, dpi: float = DPI) -> list[str]:
    """Both figures of a run (a Run, a run directory or a SimulationResult) into out_dir;
    returns the paths written."""
    run = as_run(run)
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for stem, make in ((TASK_SPACE, lambda: task_space_figure(run, snapshots)),
                       (TIME_PLOTS, lambda: time_plots_figure(run))):
        fig = make()
        try:
            paths += save(fig, os.path.join(out_dir, stem), formats, dpi)
        finally:
            plt.close(fig)
    return paths
