#!/usr/bin/env bash
# Remakes the README's figures, docs/figures/<scenario>/{task_space,time_plots}.png, from the
# paper's E2 (A, B, C) and E4, and E2A with joint limits, with the release build (cmake --preset
# release && cmake --build --preset release first). Smaller than `ntrailer plot` makes them
# (80 dpi) to keep the repository light. Then the overlays of the paper's Figs. 9 and 11,
# docs/figures/overlay-e1/ and overlay-e2/ (A, B and C on one plot), through `ntrailer plot`.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/bin/ntrailer
python=/usr/bin/python3
runs=$(mktemp -d)
trap 'rm -rf "$runs"' EXIT
for scenario in e2a e2b e2c e4 scenarios/e2a-joint-limits.yaml; do
  s=$(basename "$scenario" .yaml)
  "$bin" simulate "$scenario" -o "$runs/$s" -q
  PYTHONPATH=python MPLBACKEND=Agg "$python" -m ntrailer.plot "$runs/$s" -o "docs/figures/$s" \
    --format png --no-animation --dpi 80 -q
done
for exp in e1 e2; do
  for v in a b c; do "$bin" simulate "$exp$v" -o "$runs/$exp$v" -q --force; done
  "$bin" plot "$runs/${exp}a" "$runs/${exp}b" "$runs/${exp}c" -o "docs/figures/overlay-$exp" \
    --format png --dpi 80 -q
done
ls -l docs/figures/*/*.png
