"""Figures and an offline HTML animation of an ntrailer run directory (trajectory.csv,
summary.json), with matplotlib; nothing compiled is imported.

    python -m ntrailer.plot RUN_DIR [--no-animation] [--format png,svg]

    from ntrailer.plot import load_run, render_figures, write_animation
    run = load_run("out/e4")
    render_figures(run, "out/e4", formats=("png", "svg"))
    write_animation(run, "out/e4")
"""

from .run_data import Run, RunDirError, as_run, load_run, run_from_result

__all__ = ["Run", "RunDirError", "as_run", "load_run", "run_from_result", "render_figures",
           "task_space_figure", "overlay_figures",
           "time_plots_figure", "write_animation", "animation_html"]


def __getattr__(name):
    # matplotlib is imported on first use only, so that reading a run stays light
    if name == "overlay_figures":
        from . import overlay
        return overlay.overlay_figures
    if name in ("render_figures", "task_space_figure", "time_plots_figure"):
        from . import figures
        return getattr(figures, name)
    if name in ("write_animation", "animation_html"):
        from . import animation
        return getattr(animation, name)
    raise AttributeError(name)
