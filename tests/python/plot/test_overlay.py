"""`ntrailer plot DIR1 DIR2 ... -o FIGDIR`: the overlay figures of several runs (the paper's
Figs. 9 and 11), labelled by run name; and titles that say what ran."""

import os
import subprocess

import numpy as np

from ntrailer.plot.figures import _title, plt
from ntrailer.plot.overlay import overlay_task_space_figure, overlay_time_plots_figure

from plot_runs import ntrailer_bin


def run_tool(*args, cwd=None):
    return subprocess.run([ntrailer_bin(), *map(str, args)], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def test_overlay_of_three_runs_writes_both_figures(tmp_path, runs_dir):
    dirs = [os.path.join(runs_dir, n) for n in ("e1a", "e1b", "e1c")]
    out = tmp_path / "fig"
    r = run_tool("plot", *dirs, "-o", out, "--format", "png", "--dpi", "40")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["overlay_task_space.png",
                                                      "overlay_time_plots.png"]
    for p in out.iterdir():
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # no animation and nothing written into the run directories
    assert not any(os.path.exists(os.path.join(d, "overlay_task_space.png")) for d in dirs)


def test_overlay_labels_each_run_by_name_with_its_own_path(load):
    runs = [load(n) for n in ("e2a", "e2b", "e2c")]
    fig = overlay_task_space_figure(runs)
    try:
        ax = fig.axes[0]
        labelled = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
        names = [ln.get_label() for ln in labelled]
        assert names[:3] == ["e2a", "e2b", "e2c"]
        for ln, run in zip(labelled, runs):
            assert np.array_equal(ln.get_xdata(), run.col("x_N"))
            assert np.array_equal(ln.get_ydata(), run.col("y_N"))
        # three colours, one per run
        assert len({ln.get_color() for ln in labelled[:3]}) == 3
        assert ax.get_title() == "e2a, e2b, e2c (set-point, backward)"
    finally:
        plt.close(fig)
    fig = overlay_time_plots_figure(runs)
    try:
        joints = next(ax for ax in fig.axes if ax.get_label() == "joints")
        # N = 3 joint angles per run, drawn in the run's colour
        assert len([ln for ln in joints.get_lines() if len(ln.get_xdata())]) == 9
    finally:
        plt.close(fig)


def test_overlay_refuses_mixed_trailer_counts(tmp_path, runs_dir):
    a, b = os.path.join(runs_dir, "e1a"), os.path.join(runs_dir, "n1-tracking")
    r = run_tool("plot", a, b, "-o", tmp_path / "fig")
    assert r.returncode == 2
    assert r.stderr == (f"error: {b}: has 1 trailer, {a} has 3: overlaid runs must have the same "
                        "number of trailers\n")
    assert not (tmp_path / "fig").exists()


def test_overlay_needs_an_output_directory(runs_dir):
    r = run_tool("plot", os.path.join(runs_dir, "e1a"), os.path.join(runs_dir, "e1b"))
    assert r.returncode == 2
    assert r.stderr == ("ntrailer: -o/--output: required with more than one run directory (the "
                        "overlay's figures go there)\n")


def test_overlay_names_a_missing_run_directory(tmp_path, runs_dir):
    r = run_tool("plot", os.path.join(runs_dir, "e1a"), tmp_path / "gone", "-o", tmp_path / "f")
    assert r.returncode == 2
    assert r.stderr == f"ntrailer: {tmp_path / 'gone'}: not a run directory (no such directory)\n"


def test_plot_passes_dpi_and_snapshots_to_the_renderer(tmp_path, runs_dir):
    out = tmp_path / "low"
    r = run_tool("plot", os.path.join(runs_dir, "e1a"), "-o", out, "--dpi", "20", "--snapshots",
                 "0", "--format", "png", "--no-animation", "-q")
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    assert sorted(p.name for p in out.iterdir()) == ["task_space.png", "time_plots.png"]
    # 7 x 7 in at 20 dpi: 140 px wide (PNG header: width at bytes 16-19)
    assert int.from_bytes((out / "task_space.png").read_bytes()[16:20], "big") == 140
    bad = run_tool("plot", os.path.join(runs_dir, "e1a"), "--dpi", "5")
    assert bad.returncode == 2
    assert bad.stderr == "ntrailer: --dpi: must be a finite number in [10, 1200] (got '5')\n"


def test_titles_say_what_ran(load, tmp_path):
    assert _title(load("e1a"), 1000).startswith("e1a (set-point, forward): forward perpendicular")
    assert _title(load("e4"), 1000).startswith("e4 (trajectory tracking, backward): ")
    # A copy made with `ntrailer new` carries its own name and a description marked as derived.
    r = run_tool("new", "my-parking.yaml", "--from", "e2a", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = run_tool("simulate", "my-parking.yaml", "-o", "run", "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    from ntrailer.plot.run_data import load_run

    title = _title(load_run(str(tmp_path / "run")), 1000)
    assert title == ("my-parking (set-point, backward): derived from e2a: backward perpendicular "
                     "parking, L_h = +0.048 m, reference (0, -0.7, 0)")


def test_a_path_run_is_labelled_a_path_not_a_set_point(tmp_path):
    scenario = os.path.join(os.path.dirname(__file__), "..", "..", "..", "scenarios",
                            "bay-parking.yaml")
    r = run_tool("simulate", scenario, "-o", tmp_path / "run", "-q")
    assert r.returncode == 0, r.stderr
    from ntrailer.plot.animation import animation_data
    from ntrailer.plot.run_data import load_run

    run = load_run(str(tmp_path / "run"))
    # bay-parking: 2 segments, so 1 cusp; its first segment drives forward (sigma = 1)
    assert run.task_label == "waypoint path, 1 cusp, starts forward"
    assert _title(run, 1000).startswith("bay-parking (waypoint path, 1 cusp, starts forward): ")
    info = animation_data(run, max_frames=50)["info"]
    assert info["task_label"] == "waypoint path, 1 cusp, starts forward"
