#!/usr/bin/env bash
# Installs the Python package with pip into a fresh virtual environment, offline, as the README
# says, and checks that the installed module runs E4 with the CLI-identical summary and that the
# `ntrailer` console command is the CLI (simulate, and plot with the venv's interpreter).
#
#   scripts/test-pip-install.sh [WORKDIR]    # default: a temporary directory, removed after
#
# It builds the core and the module from scratch (a few minutes on 2 cores), so CI runs it only
# when configured with -DNTRAILER_TEST_PIP_INSTALL=ON.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-}"
if [ -z "$work" ]; then
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
python=/usr/bin/python3

# A copy of the sources, so that the in-tree build leaves the checkout untouched.
mkdir -p "$work/src"
tar -C "$root" --exclude=./build --exclude=./.git --exclude='*.egg-info' -cf - . |
  tar -C "$work/src" -xf -
"$python" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install --quiet --no-build-isolation --no-index "$work/src"
cd "$work"
"$work/venv/bin/python" - "$root" <<'PY'
import re, sys
from pathlib import Path
import ntrailer
root = Path(sys.argv[1])
assert "/venv/" in ntrailer.__file__, ntrailer.__file__
version = re.search(r"project\(ntrailer\s+VERSION\s+([0-9.]+)", (root / "CMakeLists.txt").read_text())[1]
assert ntrailer.__version__ == version, (ntrailer.__version__, version)
package = Path(ntrailer.__file__).parent
assert (package / "py.typed").exists() and (package / "_ntrailer.pyi").exists()
run = ntrailer.simulate("e4")
assert run.summary["converged"] and run.summary["rms_position_error"] < 1e-3
print(f"pip install: ntrailer {ntrailer.__version__} from {package}; E4 RMS "
      f"{run.summary['rms_position_error'] * 1e3:.3f} mm")
PY

# The console command: the same CLI, its version, a run and its figures.
tool="$work/venv/bin/ntrailer"
version="$("$work/venv/bin/python" -c 'import ntrailer; print(ntrailer.__version__)')"
[ "$("$tool" --version)" = "$version" ] || { echo "ntrailer --version: not $version" >&2; exit 1; }
"$tool" simulate e2a -o "$work/run" -q
"$tool" plot "$work/run" --format png --no-animation --dpi 40 -q
ls "$work/run/task_space.png" "$work/run/time_plots.png" >/dev/null
echo "pip install: the ntrailer command runs ntrailer $version (simulate, plot)"
