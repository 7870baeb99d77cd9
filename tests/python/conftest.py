"""Fixtures for the figure tests: run directories made by ctest's plot_runs_setup (or, when run
by hand, by the ntrailer binary in NTRAILER_BIN into a temporary directory)."""

import os
import subprocess

import pytest

from ntrailer.plot.run_data import load_run

PAPER_SCENARIOS = ["e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"]
HERE = os.path.dirname(os.path.abspath(__file__))
EXTRA_SCENARIOS = [os.path.join(HERE, "..", "data", f) for f in ("n1-tracking.yaml", "n20-set-point.yaml")]


def ntrailer_bin() -> str:
    path = os.environ.get("NTRAILER_BIN")
    if not path or not os.access(path, os.X_OK):
        pytest.fail("NTRAILER_BIN must name the built ntrailer tool (ctest sets it)")
    return path


@pytest.fixture(scope="session")
def runs_dir(tmp_path_factory) -> str:
    d = os.environ.get("NTRAILER_PLOT_RUNS")
    if d and os.path.isfile(os.path.join(d, "e4", "summary.json")):
        return d
    d = str(tmp_path_factory.mktemp("runs"))
    for s in PAPER_SCENARIOS + EXTRA_SCENARIOS:
        name = os.path.splitext(os.path.basename(s))[0]
        subprocess.run([ntrailer_bin(), "simulate", s, "-o", os.path.join(d, name), "-q"],
                       check=True)
    return d


_cache = {}


@pytest.fixture(scope="session")
def load(runs_dir):
    """load(name) -> Run, read once per session."""
    def get(name):
        if name not in _cache:
            _cache[name] = load_run(os.path.join(runs_dir, name))
        return _cache[name]
    return get
