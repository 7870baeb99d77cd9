"""Several runs on one figure, each in its own colour and labelled by its name: the paper's
Figs. 9 and 11 style, where the A, B and C variants of an experiment share one task-space plot
and one set of time plots.

    overlay_task_space.<fmt>  the guidance-point paths, each run's reference and final vehicle,
                              the initial configurations in magenta
    overlay_time_plots.<fmt>  ||W e|| (or the position error for tracking), the joint angles,
                              omega_0 and v_0 of every run against time

Every run must have the same number of trailers (one vehicle, several tasks); the caller checks
that with check_overlay, which raises RunDirError naming the run that differs.
"""

from __future__ import annotations

import math
import os

import numpy as np

from .figures import (DPI, INITIAL_COLOR, LIMIT_COLOR, TASK_SPACE_SIZE, TIME_PLOT_ROW_HEIGHT,
                      TIME_PLOT_WIDTH, _exact_equal_scale, _freeze_layout, draw_dock_mark,
                      draw_vehicle, plt, save)
from .geometry import vehicle_extent
from .run_data import Run, RunDirError, as_run, printable, quote

OVERLAY_TASK_SPACE = "overlay_task_space"
OVERLAY_TIME_PLOTS = "overlay_time_plots"
#: One colour per run, in the order given (matplotlib's default cycle, without the paper's
#: reference green and initial magenta).
RUN_COLORS = ("#1f77b4", "#ff7f0e", "#d62728", "#9467bd", "#8c564b", "#17becf", "#7f7f7f",
              "#bcbd22")
MAX_RUNS = len(RUN_COLORS)


def _label(run: Run) -> str:
    return printable(run.name).replace("$", r"\$")


def check_overlay(runs: list[Run]) -> None:
    """Raises RunDirError unless 2..MAX_RUNS runs with the same number of trailers are given."""
    if len(runs) < 2:
        raise RunDirError(f"an overlay needs at least 2 runs (got {len(runs)})")
    if len(runs) > MAX_RUNS:
        raise RunDirError(f"an overlay draws at most {MAX_RUNS} runs (got {len(runs)})")
    first = runs[0]
    for r in runs[1:]:
        if r.n != first.n:
            raise RunDirError(f"{quote(r.directory, 240)}: has {r.n} trailer{'' if r.n == 1 else 's'}, "
                              f"{quote(first.directory, 240)} has {first.n}: overlaid runs must "
                              "have the same number of trailers")


def overlay_task_space_figure(runs) -> "plt.Figure":
    """The guidance-point path of every run in its colour, its reference (dock mark or dashed
    path) and its final vehicle, and the initial configurations in magenta; equal axes."""
    runs = [as_run(r) for r in runs]
    check_overlay(runs)
    fig = plt.figure(figsize=TASK_SPACE_SIZE, dpi=DPI, layout="constrained")
    ax = fig.add_subplot(1, 1, 1, label="overlay_task_space")
    xs: list[float] = []
    ys: list[float] = []
    initial_drawn: list[np.ndarray] = []
    for k, run in enumerate(runs):
        color = RUN_COLORS[k]
        poses = run.postures()
        xN, yN = run.col("x_N"), run.col("y_N")
        ax.plot(xN, yN, "-", color=color, lw=1.4, zorder=5, label=_label(run))
        sp = run.set_point
        if sp is not None:
            m = draw_dock_mark(ax, run, sp, color, 6)
            for part in m.values():
                xs.extend(part[:, 0])
                ys.extend(part[:, 1])
        else:
            ax.plot(run.col("x_r"), run.col("y_r"), "--", color=color, lw=2.4, alpha=0.45,
                    zorder=4)
            xs.extend([run.col("x_r").min(), run.col("x_r").max()])
            ys.extend([run.col("y_r").min(), run.col("y_r").max()])
        draw_vehicle(ax, run, poses[-1], color, fill_alpha=0.15, zorder=7, lw=0.9)
        # The initial configuration once when the runs share it (as E1A-C and E2A-C do).
        if not any(p.shape == poses[0].shape and np.allclose(p, poses[0])
                   for p in initial_drawn):
            draw_vehicle(ax, run, poses[0], INITIAL_COLOR, fill_alpha=0.35, zorder=10, lw=1.1)
            initial_drawn.append(poses[0])
        for r in (0, len(run) - 1):
            b = vehicle_extent(run, poses[r])
            xs.extend([b[0], b[1]])
            ys.extend([b[2], b[3]])
        xs.extend([xN.min(), xN.max()])
        ys.extend([yN.min(), yN.max()])
    ax.plot([], [], color=INITIAL_COLOR, lw=6, alpha=0.5, label=r"initial configuration $q(0)$")
    wheel_base = max(r.wheel_base for r in runs)
    pad = 0.05 * max(max(xs) - min(xs), max(ys) - min(ys), wheel_base)
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    ax.set_ylim(min(ys) - pad, max(ys) + pad)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_title(_overlay_title(runs), fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=min(4, len(runs) + 1),
              fontsize=8, frameon=False)
    _freeze_layout(fig)
    _exact_equal_scale(ax)
    return fig


def _overlay_title(runs: list[Run]) -> str:
    labels = sorted({r.task_label for r in runs})
    what = labels[0] if len(labels) == 1 else "; ".join(labels)
    return printable(f"{', '.join(r.name for r in runs)} ({what})").replace("$", r"\$")


def overlay_time_plots_figure(runs) -> "plt.Figure":
    """||W e|| (set-point) or the position error (tracking and paths), the joint angles, omega_0
    and v_0 of every run against time, one colour per run."""
    runs = [as_run(r) for r in runs]
    check_overlay(runs)
    panels = ["error", "joints", "omega_0", "v_0"]
    fig, axes = plt.subplots(2, 2, sharex=True, dpi=DPI, layout="constrained",
                             figsize=(TIME_PLOT_WIDTH, TIME_PLOT_ROW_HEIGHT * 2 + 0.8))
    axes = np.atleast_1d(axes).ravel()
    set_point = all(r.set_point is not None for r in runs)
    styles = ("-", "--", ":", "-.")
    t_end = max(float(r.t[-1]) for r in runs)
    for ax, p in zip(axes, panels):
        ax.set_label(p)
        for k, run in enumerate(runs):
            color, t, name = RUN_COLORS[k], run.t, _label(run)
            if p == "error":
                e = run.col("We_norm") if set_point else np.hypot(run.col("e_x"), run.col("e_y"))
                ax.semilogy(t, np.maximum(e, 1e-12), color=color, label=name)
            elif p == "joints":
                for i in range(run.n):
                    ax.plot(t, run.col(f"beta_{i + 1}"), color=color, ls=styles[i % len(styles)],
                            lw=1.0, label=name if i == 0 else None)
            else:
                ax.plot(t, run.col(p), color=color, label=name)
        if p == "error":
            ax.set_ylabel(r"$\|W e\|$" if set_point else "position error [m]")
        elif p == "joints":
            ax.set_ylabel(r"joint angles $\beta_i$ [rad]")
            if runs[0].n > 1:
                for i in range(min(runs[0].n, len(styles))):
                    ax.plot([], [], color="0.3", ls=styles[i], lw=1.0,
                            label=rf"$\beta_{{{i + 1}}}$")
        elif p == "omega_0":
            ax.set_ylabel(r"$\omega_0$ [rad/s]")
            _shared_limit(ax, [r.limit("omega_0_max") for r in runs], r"$\pm\omega_{0\max}$")
        else:
            ax.set_ylabel(r"$v_0$ [m/s]")
            _shared_limit(ax, [r.limit("v_0_max") for r in runs], r"$\pm v_{0\max}$")
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(fontsize=7, loc="upper right", ncol=2, framealpha=0.8)
        ax.set_xlim(0, t_end)
    for ax in axes[-2:]:
        ax.set_xlabel("t [s]")
    fig.suptitle(_overlay_title(runs), fontsize=10)
    _freeze_layout(fig)
    return fig


def _shared_limit(ax, limits, label: str) -> None:
    """The limit lines when every run has the same finite limit."""
    if limits and all(v is not None and math.isfinite(v) for v in limits) \
            and len(set(limits)) == 1:
        for sign in (1, -1):
            ax.axhline(sign * limits[0], color=LIMIT_COLOR, ls="--", lw=0.9,
                       label=label if sign > 0 else None)


def overlay_figures(runs, out_dir: str, formats=("png", "svg"), dpi: float = DPI) -> list[str]:
    """Both overlay figures of `runs` (run directories, Runs or SimulationResults) into out_dir;
    returns the paths written."""
    runs = [as_run(r) for r in runs]
    check_overlay(runs)
    os.makedirs(out_dir, exist_ok=True)
    paths: list[str] = []
    for stem, make in ((OVERLAY_TASK_SPACE, overlay_task_space_figure),
                       (OVERLAY_TIME_PLOTS, overlay_time_plots_figure)):
        fig = make(runs)
        try:
            paths += save(fig, os.path.join(out_dir, stem), formats, dpi)
        finally:
            plt.close(fig)
    return paths
