"""Where the figure tests find their runs and the ntrailer tool (ctest sets both variables)."""

import os

import pytest

PAPER_SCENARIOS = ["e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"]
HERE = os.path.dirname(os.path.abspath(__file__))
EXTRA_SCENARIOS = [os.path.join(HERE, "..", "..", "data", f)
                   for f in ("n1-tracking.yaml", "n20-set-point.yaml")]


def ntrailer_bin() -> str:
    path = os.environ.get("NTRAILER_BIN")
    if not path or not os.access(path, os.X_OK):
        # only outside ctest (which always sets it), e.g. a bare `pytest tests/python`
        pytest.skip("NTRAILER_BIN does not name the built ntrailer tool")
    return path
