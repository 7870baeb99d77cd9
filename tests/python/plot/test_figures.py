"""The figures of every paper scenario (and a 20-trailer vehicle): files, sizes, dimensions, and
pixels that show the vehicle, the reference, the path and the limits where the data puts them.

Pixel positions come from the figure's own data-to-display transform after it was saved
(dpi = figures.DPI, no tight bounding box, so display pixels are PNG pixels)."""

import os
import xml.etree.ElementTree as ET

import matplotlib.image as mpimg
import numpy as np
import pytest

from ntrailer.plot import figures
from ntrailer.plot.geometry import place, segment_templates

from plot_runs import PAPER_SCENARIOS

ALL_RUNS = PAPER_SCENARIOS + ["n1-tracking", "n20-set-point"]
#: Runs also saved as SVG (every run as PNG): one set-point, one tracking; SVG costs as much again.
SVG_RUNS = {"e2a", "e4"}

# Colour classes (RGB in 0..1), loose enough for antialiasing and the alpha fills.
def magenta(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 0.6) & (b > 0.6) & (r - g > 0.2) & (b - g > 0.2) & (np.abs(r - b) < 0.15)


def green(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (g > 0.45) & (g - r > 0.25) & (g - b > 0.25)


def blue(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (b > 0.55) & (b - r > 0.35) & (b - g > 0.2)


def red(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 0.6) & (r - g > 0.35) & (r - b > 0.35)


def c0_blue(img):  # matplotlib's C0, #1f77b4
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (b > 0.5) & (b - r > 0.3) & (g > 0.3) & (g < 0.65)


class Rendered:
    """A run's two figures, saved as PNG and SVG, kept open to read their transforms."""

    def __init__(self, run, out_dir, formats):
        self.run = run
        self.task = figures.task_space_figure(run)
        self.time = figures.time_plots_figure(run)
        self.task_paths = figures.save(self.task, os.path.join(out_dir, figures.TASK_SPACE), formats)
        self.time_paths = figures.save(self.time, os.path.join(out_dir, figures.TIME_PLOTS), formats)
        self.task_img = mpimg.imread(self.task_paths[0])[..., :3]
        self.time_img = mpimg.imread(self.time_paths[0])[..., :3]

    @staticmethod
    def pixels(fig, ax, xy):
        """Data points (k, 2) -> (k, 2) integer [column, row] of the saved PNG."""
        d = ax.transData.transform(np.asarray(xy, dtype=float))
        height = fig.get_size_inches()[1] * fig.dpi
        return np.column_stack((d[:, 0], height - d[:, 1])).round().astype(int)

    @staticmethod
    def axes_box(fig, ax):
        """[c0, c1, r0, r1] of an axes' area in the PNG."""
        bb = ax.get_window_extent()
        height = fig.get_size_inches()[1] * fig.dpi
        return [int(bb.x0), int(np.ceil(bb.x1)), int(height - bb.y1), int(np.ceil(height - bb.y0))]


_rendered = {}


@pytest.fixture(params=ALL_RUNS)
def rendered(request, load, tmp_path_factory):
    name = request.param
    if name not in _rendered:
        formats = ("png", "svg") if name in SVG_RUNS else ("png",)
        _rendered[name] = Rendered(load(name), str(tmp_path_factory.mktemp(name)), formats)
    return _rendered[name]


def near(mask, px, radius):
    """Whether `mask` holds a pixel within `radius` (a square window) of each point."""
    h, w = mask.shape
    out = []
    for c, r in px:
        c0, c1, r0, r1 = max(0, c - radius), min(w, c + radius + 1), max(0, r - radius), min(h, r + radius + 1)
        out.append(bool(mask[r0:r1, c0:c1].any()) if c1 > c0 and r1 > r0 else False)
    return np.array(out)


def mask_bbox(mask, box):
    c0, c1, r0, r1 = box
    sub = mask[r0:r1, c0:c1]
    rows, cols = np.nonzero(sub)
    assert rows.size, "no pixel of the colour in the axes"
    return cols.min() + c0, cols.max() + c0, rows.min() + r0, rows.max() + r0


def vehicle_points(run, poses):
    """World points of the drawn vehicle outline at one instant."""
    return np.vstack([place(s["points"], poses[i])
                      for i, shapes in enumerate(segment_templates(run)) for s in shapes])


# ---- files ----------------------------------------------------------------------------------


def test_files_exist_with_plausible_sizes(rendered):
    for path in rendered.task_paths + rendered.time_paths:
        assert os.path.isfile(path)
        size = os.path.getsize(path)
        assert 20_000 < size < 3_000_000, f"{path}: {size} bytes"


def test_png_dimensions_follow_the_figure_size(rendered):
    w, h = figures.TASK_SPACE_SIZE
    assert rendered.task_img.shape[:2] == (round(h * figures.DPI), round(w * figures.DPI))
    panels = 8 if rendered.run.tracking else 6
    rows = panels // 2
    expect_h = round((figures.TIME_PLOT_ROW_HEIGHT * rows + 0.6) * figures.DPI)
    assert rendered.time_img.shape[:2] == (expect_h, round(figures.TIME_PLOT_WIDTH * figures.DPI))


def test_svg_is_a_drawing(rendered):
    if rendered.run.name not in SVG_RUNS:
        pytest.skip("saved as PNG only")
    for path in (rendered.task_paths[1], rendered.time_paths[1]):
        root = ET.parse(path).getroot()
        assert root.tag.endswith("svg")
        assert root.get("width", "").endswith("pt")
        assert sum(1 for e in root.iter() if e.tag.endswith("path")) > 50


# ---- task space -----------------------------------------------------------------------------


def test_initial_configuration_is_magenta_where_q0_puts_it(rendered):
    run, fig = rendered.run, rendered.task
    ax = fig.axes[0]
    assert ax.get_label() == "task_space"
    poses0 = run.postures()[0]
    mask = magenta(rendered.task_img)
    # every segment's axle midpoint of q(0) is drawn in magenta
    axles = rendered.pixels(fig, ax, poses0[:, 1:3])
    assert near(mask, axles, 3).all(), "a segment of q(0) lacks magenta at its axle"
    # and magenta appears nowhere else in the axes than on the vehicle at q(0)
    pts = rendered.pixels(fig, ax, vehicle_points(run, poses0))
    c0, c1, r0, r1 = mask_bbox(mask, rendered.axes_box(fig, ax))
    tol = 4
    assert c0 >= pts[:, 0].min() - tol and c1 <= pts[:, 0].max() + tol
    assert r0 >= pts[:, 1].min() - tol and r1 <= pts[:, 1].max() + tol


def test_reference_is_green_where_the_data_puts_it(rendered):
    run, fig = rendered.run, rendered.task
    ax = fig.axes[0]
    mask = green(rendered.task_img)
    box = rendered.axes_box(fig, ax)
    c0, c1, r0, r1 = mask_bbox(mask, box)
    if run.set_point is not None:
        th, x, y = run.set_point
        centre = rendered.pixels(fig, ax, [[x, y]])
        assert near(mask, centre, 3).all(), "no green dock mark at the reference posture"
        m = figures.dock_mark(run, th, x, y)
        pts = rendered.pixels(fig, ax, np.vstack([m["bar"], m["arrow"]]))
        tol = 12  # the arrow head and the line caps reach a little beyond the points
    else:
        ref = np.column_stack((run.col("x_r"), run.col("y_r")))
        sample = ref[np.linspace(0, len(ref) - 1, 40).astype(int)]
        hits = near(mask, rendered.pixels(fig, ax, sample), 4)
        assert hits.mean() >= 0.8, f"green found at {hits.mean():.0%} of the reference samples"
        pts = rendered.pixels(fig, ax, ref)
        tol = 5
    assert c0 >= pts[:, 0].min() - tol and c1 <= pts[:, 0].max() + tol
    assert r0 >= pts[:, 1].min() - tol and r1 <= pts[:, 1].max() + tol


def test_guidance_path_is_blue_along_the_last_trailer(rendered):
    run, fig = rendered.run, rendered.task
    ax = fig.axes[0]
    xy = np.column_stack((run.col("x_N"), run.col("y_N")))
    travel = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))))
    # evenly along the path, leaving out what q(0) and the dock mark, drawn on top, cover
    sample = xy[np.searchsorted(travel, np.linspace(0.0, 1.0, 40) * travel[-1]).clip(0, len(xy) - 1)]
    axles0 = run.postures()[0][:, 1:3]
    if run.set_point is not None:
        axles0 = np.vstack((axles0, [run.set_point[1:]]))
    clear = np.min(np.hypot(*(sample[:, None, :] - axles0[None, :, :]).transpose(2, 0, 1)), axis=1)
    sample = sample[clear > 1.5 * run.wheel_base]
    if len(sample) == 0:
        assert travel[-1] < 2 * run.wheel_base * run.n  # it never left the initial vehicle
        return
    hits = near(blue(rendered.task_img), rendered.pixels(fig, ax, sample), 4)
    assert hits.mean() >= 0.8, f"blue found at {hits.mean():.0%} of the path samples"


def test_tractor_reversals_are_marked_as_the_summary_counts_them(rendered):
    run = rendered.run
    rows = figures.reversal_rows(run)
    assert len(rows) == run.summary["tractor_reversals"]
    v0 = run.col("v_0")
    for r in rows:  # each is the first instant of motion the other way
        assert abs(v0[r]) > figures.REVERSAL_SPEED_THRESHOLD
    markers = [ln for ln in rendered.task.axes[0].get_lines() if ln.get_marker() == "D"]
    if len(rows):
        assert len(markers) == 1
        np.testing.assert_array_equal(markers[0].get_xdata(), run.col("x_0")[rows])
    else:
        assert not markers


def test_axes_have_equal_scale(rendered):
    ax = rendered.task.axes[0]
    (x0, y0), (x1, y1) = ax.transData.transform([[0.0, 0.0], [1.0, 1.0]])
    assert abs((x1 - x0) - (y1 - y0)) < 1e-6 * abs(x1 - x0)
    assert ax.get_xlabel() == "x [m]" and ax.get_ylabel() == "y [m]"


# ---- time plots -----------------------------------------------------------------------------


def _panel(fig, name):
    for ax in fig.axes:
        if ax.get_label() == name:
            return ax
    raise AssertionError(f"no panel {name}")


def test_panels_match_the_task(rendered):
    labels = {ax.get_label() for ax in rendered.time.axes if ax.get_visible()}
    expected = {"errors", "joints", "omega_0", "v_0", "wheels"}
    if rendered.run.tracking:
        expected |= {"omega_N", "v_N", "position_error"}
    else:
        expected |= {"error_norm"}
    assert labels == expected


def test_omega_0_limits_are_red_lines_at_eq41(rendered):
    run, fig = rendered.run, rendered.time
    ax = _panel(fig, "omega_0")
    wmax = run.limit("omega_0_max")
    assert wmax is not None
    # Eq. 41: omega_0,max = 2 r / b omega_w,max
    assert wmax == pytest.approx(2 * run.wheel_radius / run.wheel_base * run.limit("max_wheel_speed"))
    mask = red(rendered.time_img)
    t = run.t
    ts = np.linspace(t[0], t[-1], 60)
    for v in (wmax, -wmax):
        px = rendered.pixels(fig, ax, np.column_stack((ts, np.full_like(ts, v))))
        assert near(mask, px, 1).mean() > 0.4, f"no dashed red line at omega_0 = {v:g}"


def test_omega_0_curve_follows_the_data(rendered):
    run, fig = rendered.run, rendered.time
    ax = _panel(fig, "omega_0")
    rows = np.linspace(0, len(run) - 1, 50).astype(int)
    px = rendered.pixels(fig, ax, np.column_stack((run.t[rows], run.col("omega_0")[rows])))
    hits = near(c0_blue(rendered.time_img), px, 2)
    assert hits.mean() >= 0.9


def test_tracking_shows_last_trailer_velocities_against_the_reference(rendered):
    run, fig = rendered.run, rendered.time
    if not run.tracking:
        pytest.skip("set-point run")
    for name, col, ref in (("omega_N", "omega_N", "omega_Nr"), ("v_N", "v_N", "v_Nr")):
        ax = _panel(fig, name)
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        ref_line = [ln for ln in lines.values() if ln.get_linestyle() == "--"]
        assert ref_line, f"{name}: no dashed reference line"
        np.testing.assert_array_equal(ref_line[0].get_ydata(), run.col(ref))
        assert any(np.array_equal(ln.get_ydata(), run.col(col)) for ln in lines.values())


def test_render_figures_writes_every_format(load, tmp_path):
    paths = figures.render_figures(load("e1b"), str(tmp_path), formats=("png", "pdf"))
    names = sorted(os.path.basename(p) for p in paths)
    assert names == ["task_space.pdf", "task_space.png", "time_plots.pdf", "time_plots.png"]
    with open(tmp_path / "task_space.pdf", "rb") as f:
        assert f.read(5) == b"%PDF-"
    with pytest.raises(ValueError, match="format 'gif'"):
        figures.render_figures(load("e1b"), str(tmp_path), formats=("gif",))


def test_joint_limited_run_shades_the_pull_ups_and_draws_the_limits(tmp_path):
    # A run with joint limits ends its CSV rows in "status,mode": the loader keeps the modes, and
    # every time panel shades each pull-up once, from its first row to the release instant (the
    # row after its last); the joints panel draws +-beta_max.
    import subprocess

    import matplotlib.pyplot as plt
    from ntrailer.plot.figures import time_plots_figure
    from ntrailer.plot.run_data import load_run
    from plot_runs import HERE, ntrailer_bin
    scenario = os.path.join(HERE, "..", "..", "..", "scenarios", "e2a-joint-limits.yaml")
    subprocess.run([ntrailer_bin(), "simulate", scenario, "-o", str(tmp_path / "jl"), "-q"],
                   check=True)
    run = load_run(str(tmp_path / "jl"))
    assert len(run.mode) == len(run) and run.columns[-1] == "k_g"
    pull = np.array([m == "pull_up" for m in run.mode])
    assert run.summary["joint_limits"]["pull_ups"] == 1 and pull.any()
    first, last = np.flatnonzero(pull)[[0, -1]]
    fig = time_plots_figure(run)
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        spans = [p for p in ax.patches if p.get_facecolor()[:3] == pytest.approx((0.85,) * 3)]
        assert len(spans) == 1, ax.get_label()
        xs = spans[0].get_xy()[:, 0]
        assert xs.min() == pytest.approx(run.t[first])
        assert xs.max() == pytest.approx(run.t[last + 1])
    joints = next(ax for ax in fig.axes if ax.get_label() == "joints")
    levels = {round(float(ln.get_ydata()[0]), 9) for ln in joints.lines
              if ln.get_linestyle() == "--" and len(ln.get_ydata())}
    assert {0.6, -0.6} <= levels
    assert "pull-up" in [t.get_text() for t in joints.get_legend().get_texts()]
    plt.close(fig)
