#!/usr/bin/env bash
# Installs, with apt-get, what ntrailer needs on Debian 12 and that is not already installed.
# Idempotent: a machine that has everything is left untouched.
#
#   scripts/install-deps.sh            # build and run: library, CLI, Python module, figures
#   scripts/install-deps.sh --test     # also what the whole test suite needs (what CI runs)
#   scripts/install-deps.sh --dry-run  # list what would be installed (with or without --test)
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config git
  # C++ libraries
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  # the NMPC comparator's solver (Ipopt with MUMPS)
  coinor-libipopt-dev
  # the planner's Reeds-Shepp distance (OMPL)
  libompl-dev
  # Python module and figures (Debian's /usr/bin/python3)
  python3 python3-dev python3-numpy python3-matplotlib pybind11-dev
  # `pip install .` into a venv, offline (README, Python)
  python3-venv python3-setuptools python3-wheel
  # sweeps on a Dask cluster, with a progress bar
  python3-distributed python3-tqdm
  # the physics plant (plant.model: mujoco), optional at build time
  libmujoco-dev
)

test_packages=(
  # C++ tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # Python tests
  python3-pytest
  # tree hygiene
  clang-format
  # browser test of animation.html: Debian's Chromium, driven by playwright-core from npm
  chromium nodejs
  # microcontroller build (Cortex-M4F) and its emulator
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm
  # guarantees: libFuzzer targets (clang), memcheck of the CLI
  clang libclang-rt-14-dev valgrind
  # a one-node batch scheduler for the sharded-sweep test
  slurm-wlm munge
  # the documentation tests: the site (mkdocs, offline), the API reference, the notebook
  mkdocs mkdocs-material python3-pymdownx doxygen jupyter-nbconvert python3-ipykernel
  python3-nbformat
)

dry_run=0
with_tests=0
for arg in "$@"; do
  case "$arg" in
    --dry-run) dry_run=1 ;;
    --test) with_tests=1 ;;
    -h | --help)
      sed -n '2,8p' "$0"
      exit 0
      ;;
    *)
      echo "install-deps.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done

if [ "$with_tests" -eq 1 ]; then packages+=("${test_packages[@]}"); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages present"
else
  echo "install-deps.sh: missing: ${missing[*]}"
  if [ "$dry_run" -eq 0 ]; then
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
    echo "install-deps.sh: installed ${#missing[@]} packages"
  fi
fi

[ "$with_tests" -eq 1 ] || exit 0

# The browser test's node modules, exactly as tests/browser/package-lock.json pins them.
# playwright-core drives /usr/bin/chromium and never downloads a browser of its own.
browser_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
if [ ! -d "$browser_dir/node_modules/playwright-core" ]; then
  echo "install-deps.sh: npm ci in tests/browser"
  [ "$dry_run" -eq 1 ] && exit 0
  if ! command -v npm >/dev/null 2>&1; then
    $sudo apt-get install -y -qq --no-install-recommends npm
  fi
  (cd "$browser_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi
