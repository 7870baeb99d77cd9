"""The `ntrailer` console command of a pip install: runs the command-line tool built with the
module and shipped inside the package (ntrailer/_bin/ntrailer), so that `ntrailer ...` after
`pip install` is the same CLI as a CMake build's. `ntrailer plot` renders with this interpreter
and this package."""

from __future__ import annotations

import os
import sys
from pathlib import Path

BINARY = Path(__file__).resolve().parent / "_bin" / "ntrailer"


def main() -> int:
    if not os.access(BINARY, os.X_OK):
        print(f"ntrailer: {BINARY}: the command-line tool is not installed with this package",
              file=sys.stderr)
        return 1
    env = dict(os.environ)
    env.setdefault("NTRAILER_PYTHON", sys.executable)
    site = str(BINARY.parent.parent.parent)  # the directory that holds the package
    env["PYTHONPATH"] = site + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    os.execve(str(BINARY), [str(BINARY), *sys.argv[1:]], env)
    return 1  # not reached: execve replaces the process or raises OSError


if __name__ == "__main__":
    sys.exit(main())
