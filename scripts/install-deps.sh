#!/usr/bin/env bash
# Installs, with apt-get, what building and testing ntrailer needs on Debian 12 and that is not
# already installed. Idempotent: a machine that has everything is left untouched.
#
#   scripts/install-deps.sh            # build + test dependencies
#   scripts/install-deps.sh --dry-run  # list what would be installed
set -euo pipefail

packages=(
  # build
  build-essential cmake ninja-build pkg-config git
  # C++ libraries
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # Python module, plots and their tests (Debian's /usr/bin/python3)
  python3 python3-dev python3-numpy python3-matplotlib python3-pytest pybind11-dev
  # tree hygiene
  clang-format
  # guarantees: libFuzzer targets (clang), memcheck of the CLI
  clang libclang-rt-14-dev valgrind
)

dry_run=0
for arg in "$@"; do
  case "$arg" in
    --dry-run) dry_run=1 ;;
    -h | --help)
      sed -n '2,7p' "$0"
      exit 0
      ;;
    *)
      echo "install-deps.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps.sh: missing: ${missing[*]}"
[ "$dry_run" -eq 1 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps.sh: installed ${#missing[@]} packages"
