#!/usr/bin/env bash
# Rewrites the sweep reference data (tests/regression/data/sweeps/*) with the CLI of a build:
# after a change that is meant to change the sweeps' numbers or files (estimator defaults, the
# aggregate's format), rerun it and review the diff before committing it.
#
#   tests/regression/regenerate-sweeps.sh build/release
#
# Whole sweeps give runs.csv and aggregate.json; the large ones (NAME.firstN.runs.csv) keep the
# header and the first N rows of the whole sweep's runs.csv, which is what
# tests/io/test_sweep_regression.cpp compares. Every sweep is run on all cores; the bytes do
# not depend on it.
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: $0 BUILD_DIR" >&2
  exit 2
fi
bin="$1/bin/ntrailer"
[ -x "$bin" ] || { echo "$0: $bin: not found or not executable (build the ntrailer_cli target)" >&2; exit 2; }
here="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$here/../.." && pwd)"
data="$here/data/sweeps"
sweeps="$source_dir/scenarios/sweeps"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for f in "$data"/*.runs.csv; do
  file="$(basename "$f" .runs.csv)"  # NAME or NAME.firstN
  name="${file%%.*}"
  [ -f "$sweeps/$name.yaml" ] || { echo "$0: $sweeps/$name.yaml: no such sweep for $f" >&2; exit 1; }
  out="$work/$name"
  if [ ! -d "$out" ]; then
    echo "sweep $name" >&2
    "$bin" sweep "$sweeps/$name.yaml" -o "$out" -q
  fi
  case "$file" in
    *.first*)
      rows="${file##*.first}"
      head -n "$((rows + 1))" "$out/runs.csv" > "$f"
      ;;
    *)
      cp "$out/runs.csv" "$f"
      cp "$out/aggregate.json" "$data/$name.aggregate.json"
      ;;
  esac
done
echo "rewrote $(ls "$data" | wc -l) files in $data" >&2
