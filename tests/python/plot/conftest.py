"""Fixtures for the figure tests: run directories made by ctest's plot_runs_setup (or, when run
by hand, by the ntrailer binary in NTRAILER_BIN into a temporary directory)."""

import os
import subprocess

import pytest

from ntrailer.plot.run_data import load_run
from plot_runs import EXTRA_SCENARIOS, PAPER_SCENARIOS, ntrailer_bin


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
