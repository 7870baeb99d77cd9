"""python -m ntrailer.plot RUN_DIR [--no-animation | --no-figures] [--format png,svg] [-o OUT_DIR]
python -m ntrailer.plot RUN_DIR1 RUN_DIR2 ... -o OUT_DIR [--format png,svg]

Renders a run directory's figures (task_space.*, time_plots.*) and animation.html; given several
run directories, their overlay figures (overlay_task_space.*, overlay_time_plots.*) into OUT_DIR,
each run labelled by its name.
Exit codes: 0 done; 2 bad input: the run directory lacks its files or holds files the plots cannot
use (binary, truncated, NaN, broken JSON...), or bad usage; 1 the output cannot be written. Every
error is one line on stderr, "error: <file>: <reason>".
"""

from __future__ import annotations

import argparse
import atexit
import math
import os
import shutil
import sys
import tempfile
import warnings

from .options import DEFAULT_SNAPSHOTS, DPI, FORMATS, MAX_DPI, MAX_SNAPSHOTS, MIN_DPI
from .run_data import RunDirError

EXIT_BAD_INPUT = 2
EXIT_FAILURE = 1


def _formats(text: str) -> list[str]:
    out = [f.strip().lower() for f in text.split(",") if f.strip()]
    bad = [f for f in out if f not in FORMATS]
    if bad or not out:
        raise argparse.ArgumentTypeError(
            f"'{text}': formats are a comma-separated list of {', '.join(FORMATS)}")
    return out


class _OneLineParser(argparse.ArgumentParser):
    """Usage errors as one line on stderr, "error: <what>", exit 2 (argparse prints the usage
    first, over several lines)."""

    def error(self, message):
        from .run_data import quote

        print(f"error: {quote(message, 500)}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _bounded(kind, lo, hi):
    """An argparse type: a finite `kind` number within [lo, hi], else a one-line usage error."""
    def parse(text: str):
        try:
            v = kind(text)
        except ValueError:
            v = None
        if v is None or not math.isfinite(v) or not lo <= v <= hi:
            raise argparse.ArgumentTypeError(
                f"must be a {'whole' if kind is int else 'finite'} number in [{lo}, {hi}] "
                f"(got '{text[:60]}')")
        return v
    return parse


def render(run, out: str, args) -> list[str]:
    """The figures and the animation asked for; returns the paths written."""
    from .figures import render_figures

    paths = [] if args.no_figures else render_figures(run, out, args.format, args.snapshots,
                                                      args.dpi)
    if not args.no_animation:
        from .animation import write_animation

        paths.append(write_animation(run, out))
    return paths


#: Arguments (run directories, the output) are quoted at most this long in a message.
MAX_QUOTED_ARGUMENT = 200


def _line(message, arguments) -> str:
    """`message` as one line: every argument longer than MAX_QUOTED_ARGUMENT shortened wherever it
    appears whole, control characters replaced, the whole cut at 900 characters."""
    from .run_data import quote

    text = str(message)
    for a in arguments:
        if isinstance(a, str) and len(a) > MAX_QUOTED_ARGUMENT:
            text = text.replace(a, f"{a[:MAX_QUOTED_ARGUMENT]}... ({len(a)} characters)")
    return quote(text, 900)


def _private_matplotlib_config() -> None:
    """matplotlib writes its cache under $HOME/.config (or MPLCONFIGDIR) and prints a note over
    several lines when it cannot: give it a private temporary directory when HOME is not
    writable, removed at exit."""
    if os.environ.get("MPLCONFIGDIR"):
        return
    home = os.environ.get("HOME") or os.path.expanduser("~")
    config = os.path.join(home, ".config", "matplotlib")
    probe = config if os.path.isdir(config) else home
    if home and os.path.isdir(probe) and os.access(probe, os.W_OK | os.X_OK):
        return
    private = tempfile.mkdtemp(prefix="ntrailer-matplotlib-")
    atexit.register(shutil.rmtree, private, True)
    os.environ["MPLCONFIGDIR"] = private


def main(argv: list[str] | None = None) -> int:
    _private_matplotlib_config()
    arguments = list(sys.argv[1:] if argv is None else argv)
    ap = _OneLineParser(
        prog="python -m ntrailer.plot",
        description="Figures and an offline HTML animation of an ntrailer run directory.")
    ap.add_argument("run_dir", nargs="+",
                    help="directory holding trajectory.csv and summary.json; several: overlay")
    ap.add_argument("-o", "--output",
                    help="where to write (default: the run directory; required for an overlay)")
    ap.add_argument("--format", type=_formats, default=["png", "svg"],
                    help="figure formats, comma-separated (default png,svg)")
    ap.add_argument("--no-animation", action="store_true", help="skip animation.html")
    ap.add_argument("--no-figures", action="store_true", help="only animation.html")
    ap.add_argument("--snapshots", type=_bounded(int, 0, MAX_SNAPSHOTS), default=DEFAULT_SNAPSHOTS,
                    help=f"later instants drawn on the task-space plot (default {DEFAULT_SNAPSHOTS})")
    ap.add_argument("--dpi", type=_bounded(float, MIN_DPI, MAX_DPI), default=DPI,
                    help=f"resolution of raster figures (default {DPI:g})")
    ap.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    # `ntrailer plot` renders into a staging folder it then commits: the folder to name instead.
    ap.add_argument("--shown-output", help=argparse.SUPPRESS)
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:
        return EXIT_BAD_INPUT if e.code else 0

    from .run_data import load_run, quote  # after parsing: --help stays fast

    if args.quiet:  # nothing but errors: no RuntimeWarning of numpy or matplotlib either
        warnings.simplefilter("ignore")

    overlay = len(args.run_dir) > 1
    if overlay and not args.output:
        print("error: -o/--output: required with more than one run directory (the overlay's "
              "figures go there)", file=sys.stderr)
        return EXIT_BAD_INPUT
    if overlay and args.no_figures:
        print("error: --no-figures: an overlay is figures only (no animation)", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        runs = [load_run(d) for d in args.run_dir]
        if overlay:
            from .overlay import check_overlay

            check_overlay(runs)
    except RunDirError as e:
        print(f"error: {_line(e, arguments)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    args.run_dir = args.run_dir[0] if not overlay else ", ".join(args.run_dir)
    out = args.output or args.run_dir
    if overlay:
        args.no_animation = True

    def shown(p):
        p = str(p)
        if args.shown_output and args.output and p.startswith(args.output):
            return args.shown_output + p[len(args.output):]
        return p

    try:
        if overlay:
            from .overlay import overlay_figures

            paths = overlay_figures(runs, out, args.format, args.dpi)
        else:
            paths = render(runs[0], out, args)
    except OSError as e:  # the output cannot be written: I/O, not bad input
        where = shown(e.filename if e.filename is not None else out)
        print(f"error: {_line(where, arguments)}: cannot be written: "
              f"{_line(e.strerror or e, arguments)}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as e:  # noqa: BLE001 - a bug of ours: still one line, and exit 1
        print(f"error: {_line(args.run_dir, arguments)}: cannot be plotted: "
              f"{type(e).__name__}: {_line(e, arguments)}", file=sys.stderr)
        return EXIT_FAILURE
    if not args.quiet:
        for p in paths:
            print(f"  wrote {_line(shown(p), arguments)}")
        if not args.no_animation:
            print(f"  open {_line(shown(paths[-1]), arguments)} in a browser to play the maneuver "
                  "(works offline)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
