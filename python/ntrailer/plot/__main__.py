"""python -m ntrailer.plot RUN_DIR [--no-animation | --no-figures] [--format png,svg] [-o OUT_DIR]

Renders a run directory's figures (task_space.*, time_plots.*) and animation.html.
Exit codes: 0 done, 2 the run directory lacks its files (one line on stderr) or bad usage.
"""

from __future__ import annotations

import argparse
import sys

from .figures import DEFAULT_SNAPSHOTS, DPI, FORMATS
from .run_data import RunDirError

EXIT_BAD_INPUT = 2


def _formats(text: str) -> list[str]:
    out = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in out if f not in FORMATS]
    if bad or not out:
        raise argparse.ArgumentTypeError(
            f"'{text}': formats are a comma-separated list of {', '.join(FORMATS)}")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m ntrailer.plot",
        description="Figures and an offline HTML animation of an ntrailer run directory.")
    ap.add_argument("run_dir", help="directory holding trajectory.csv and summary.json")
    ap.add_argument("-o", "--output", help="where to write (default: the run directory)")
    ap.add_argument("--format", type=_formats, default=["png", "svg"],
                    help="figure formats, comma-separated (default png,svg)")
    ap.add_argument("--no-animation", action="store_true", help="skip animation.html")
    ap.add_argument("--no-figures", action="store_true", help="only animation.html")
    ap.add_argument("--snapshots", type=int, default=DEFAULT_SNAPSHOTS,
                    help=f"later instants drawn on the task-space plot (default {DEFAULT_SNAPSHOTS})")
    ap.add_argument("--dpi", type=float, default=DPI,
                    help=f"resolution of raster figures (default {DPI:g})")
    ap.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return EXIT_BAD_INPUT if e.code else 0

    from .run_data import load_run  # after parsing: --help stays fast

    try:
        run = load_run(args.run_dir)
    except RunDirError as e:
        print(f"ntrailer plot: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from .figures import render_figures

    out = args.output or args.run_dir
    paths = [] if args.no_figures else render_figures(run, out, args.format, args.snapshots, args.dpi)
    if not args.no_animation:
        from .animation import write_animation

        paths.append(write_animation(run, out))
    if not args.quiet:
        for p in paths:
            print(f"  wrote {p}")
        if not args.no_animation:
            print(f"  open {paths[-1]} in a browser to play the maneuver (works offline)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
