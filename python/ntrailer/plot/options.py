"""The renderer's options and their defaults and bounds, apart from the figures so that the
command line parses them, and refuses a damaged run, before matplotlib is imported."""

#: Resolution of the raster figures [dpi], and the range `--dpi` accepts (a 1e6-dpi raster
#: would need terabytes).
DPI = 150
MIN_DPI, MAX_DPI = 10.0, 1200.0
#: Later instants drawn on the task-space plot (besides the initial one), and the most allowed.
DEFAULT_SNAPSHOTS = 5
MAX_SNAPSHOTS = 100
#: Figure formats.
FORMATS = ("png", "svg", "pdf")
