"""Shared helpers: the CLI binary and the project's source tree, passed in by ctest."""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("NTRAILER_CLI")
    if not path:
        pytest.skip("NTRAILER_CLI not set (the CLI is not built)")
    return path


@pytest.fixture(scope="session")
def source_dir():
    return Path(os.environ.get("NTRAILER_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def run_cli(cli, *args):
    """Runs the CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def read_trajectory_csv(path):
    """trajectory.csv as (columns, float64 matrix, status names); Python's float() reads the
    shortest round-trip text back to the same double."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
        rows, status = [], []
        for line in f:
            fields = line.rstrip("\n").split(",")
            rows.append([float(x) for x in fields[:-1]])
            status.append(fields[-1])
    return header, np.array(rows, dtype=np.float64), status


def same_bits(a, b):
    """True when two float64 arrays are equal bit for bit (signed zeros and NaNs included)."""
    a = np.ascontiguousarray(a, dtype=np.float64)
    b = np.ascontiguousarray(b, dtype=np.float64)
    return a.shape == b.shape and a.tobytes() == b.tobytes()
