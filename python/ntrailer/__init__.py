"""ntrailer: cascaded VFO control of non-standard N-trailer robots.

Pure-Python helpers live in subpackages; ``ntrailer.plot`` renders a run directory
(trajectory.csv, summary.json) as figures and an offline HTML animation.
"""
