#!/usr/bin/env bash
# The comparison study's fair tuning (docs/comparison.md): runs every grid of
# scenarios/compare/tuning/sweeps/ (8 points x 2 noise seeds on the N = 3 training scenarios
# train-parking, train-ellipse, train-path) with `ntrailer sweep`, scores each controller's grid
# points with scripts/comparison_tune.py and writes OUT/tuning.md and OUT/tuned.json. With
# --apply, the chosen parameters are written into the study's scenarios (scenarios/compare/*.yaml,
# the training scenarios excluded). Release build first (cmake --preset release && cmake --build
# build/release --target ntrailer_cli).
#
#   scripts/comparison-tune.sh [--controllers vfo,nmpc,lqr,pure_pursuit] [--jobs J] [--apply] OUT
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${NTRAILER_BIN:-build/release/bin/ntrailer}
python=/usr/bin/python3
controllers=vfo,nmpc,lqr,pure_pursuit
jobs=()
apply=0
out=
while [ $# -gt 0 ]; do
  case "$1" in
    --controllers) controllers=$2; shift 2 ;;
    --jobs) jobs=(--jobs "$2"); shift 2 ;;
    --apply) apply=1; shift ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    -*) echo "comparison-tune.sh: unknown option $1" >&2; exit 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "comparison-tune.sh: OUT is required" >&2; exit 2; }
mkdir -p "$out"
for ctl in ${controllers//,/ }; do
  for sweep in scenarios/compare/tuning/sweeps/"$ctl"-*.yaml; do
    [ -e "$sweep" ] || { echo "comparison-tune.sh: no grid for controller $ctl" >&2; exit 2; }
    name=$(basename "$sweep" .yaml)
    start=$(date +%s)
    "$bin" sweep "$sweep" -o "$out/$name" --force --quiet "${jobs[@]}"
    echo "$name: $(( $(date +%s) - start )) s"
  done
done
files=()
if [ "$apply" = 1 ]; then files=(--apply scenarios/compare/*.yaml); fi
"$python" scripts/comparison_tune.py "$out" "${files[@]}"
