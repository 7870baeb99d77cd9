#!/usr/bin/env bash
# The comparison study (docs/comparison.md): VFO against NMPC, LQR and pure pursuit on the study's
# scenarios (scenarios/compare/: N = 1, 3, 5 x backward parking, parking with joint limits, E4's
# eight backward, a path with a cusp), all with the paper's sensing and common noise seeds, through
# `ntrailer compare`; then docs/comparison.md from its outputs (scripts/comparison_report.py) and
# the overlay figures under docs/figures/comparison/. Runs outside ctest; the release build first
# (cmake --preset release && cmake --build build/release --target ntrailer_cli).
#
#   scripts/comparison-study.sh [--seeds K] [--nmpc-seeds K] [--nmpc-period S] [--jobs J]
#                               [--nmpc-processes P] [--no-figures] [--docs FILE]
#                               [--smoke | --vfo-only] [--without-nmpc] OUT
#
#   --seeds K        noise seeds of VFO, LQR and pure pursuit (default 100)
#   --nmpc-seeds K   noise seeds of NMPC (default 20; the first K of the others': paired)
#   --nmpc-period S  NMPC's control period [s] (default 0.04: the longest the paper's 25 Hz camera
#                    allows, docs/comparison.md says why); any period other than the paper's
#                    0.01 also runs VFO at it, as its own rows (vfo@<S in ms>ms)
#   --nmpc-processes P  NMPC's scenarios in up to P `ntrailer compare` processes at once, one
#                    scenario each (default: the number of cores). Ipopt solves one at a time per
#                    process, so NMPC's --jobs buys nothing; processes do
#   --smoke          the CI-size study: two N = 1 scenarios cut to 4 s, all four controllers at
#                    NMPC's period, 1 seed, no figures, the page written to OUT/comparison.md
#   --vfo-only       VFO alone through `ntrailer sweep` (one sweep of K seeds per scenario), for
#                    a build without `ntrailer compare`; no CPU times
#   --without-nmpc   the full study but NMPC (VFO, LQR, pure pursuit, and VFO at NMPC's period):
#                    minutes instead of NMPC's hour and more of one core (Ipopt solves one at a
#                    time per process); the page says the NMPC rows are missing
#   OUT              the compare runs, meta.json and (smoke) the page
# Exit 77 when this build has no `ntrailer compare`.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
bin=${NTRAILER_BIN:-$src/build/release/bin/ntrailer}
python=/usr/bin/python3
seeds=100
nmpc_seeds=20
nmpc_period=0.04
nmpc_processes=$(nproc)
jobs=()
figures=1
smoke=0
vfo_only=0
nmpc=1
docs=
out=
usage() { sed -n '8,29p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds=$2; shift 2 ;;
    --nmpc-seeds) nmpc_seeds=$2; shift 2 ;;
    --nmpc-period) nmpc_period=$2; shift 2 ;;
    --jobs) jobs=(--jobs "$2"); shift 2 ;;
    --nmpc-processes) nmpc_processes=$2; shift 2 ;;
    --no-figures) figures=0; shift ;;
    --docs) docs=$2; shift 2 ;;
    --smoke) smoke=1; shift ;;
    --vfo-only) vfo_only=1; shift ;;
    --without-nmpc) nmpc=0; shift ;;
    -h|--help) usage ;;
    -*) echo "comparison-study.sh: unknown option $1" >&2; exit 2 ;;
    *) [ -z "$out" ] || { echo "comparison-study.sh: one OUT only (got $out and $1)" >&2; exit 2; }
       out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "comparison-study.sh: OUT is required" >&2; exit 2; }
for k in "seeds=$seeds" "nmpc-seeds=$nmpc_seeds" "nmpc-processes=$nmpc_processes"; do
  [[ ${k#*=} =~ ^[1-9][0-9]*$ ]] || { echo "comparison-study.sh: --${k%%=*}: must be a positive integer (got ${k#*=})" >&2; exit 2; }
done
[[ $nmpc_period =~ ^0?\.[0-9]+$|^[1-9][0-9]*(\.[0-9]+)?$ ]] && "$python" -c "import sys; sys.exit(not float('$nmpc_period') > 0)" ||
  { echo "comparison-study.sh: --nmpc-period: must be a number > 0 [s] (got $nmpc_period)" >&2; exit 2; }
[ "$smoke" = 0 ] || [ "$vfo_only" = 0 ] ||
  { echo "comparison-study.sh: --smoke and --vfo-only exclude each other" >&2; exit 2; }
[ "$nmpc" = 1 ] || { [ "$smoke" = 0 ] && [ "$vfo_only" = 0 ]; } ||
  { echo "comparison-study.sh: --without-nmpc applies to the full study only" >&2; exit 2; }
if [ "$vfo_only" = 0 ] && ! "$bin" --help 2> /dev/null | grep -qE "^ +compare( |$)"; then
  echo "comparison-study.sh: $bin has no compare command" >&2
  exit 77
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)

if [ "$smoke" = 1 ]; then
  seeds=1 nmpc_seeds=1 figures=0
  mkdir -p "$out/scenarios"
  for s in n1-parking n1-eight; do
    sed -E 's/^simulation: \{duration: [0-9.]+,/simulation: {duration: 4.0,/' \
      "scenarios/compare/$s.yaml" > "$out/scenarios/$s.yaml"
  done
  scenarios=("$out"/scenarios/*.yaml)
  docs=${docs:-$out/comparison.md}
else
  scenarios=(scenarios/compare/n*.yaml)
  docs=${docs:-docs/comparison.md}
fi

# The same scenarios at another control period (the plant's substeps per period unchanged).
period_ms=$("$python" -c "print(f'{1000 * float(\"$nmpc_period\"):g}')")
slow=0
if [ "$nmpc_period" != 0.01 ] && [ "$period_ms" != 10 ]; then
  slow=1
  mkdir -p "$out/scenarios-${period_ms}ms"
  for f in "${scenarios[@]}"; do
    sed -E "s/control_period: [0-9.]+/control_period: $nmpc_period/" "$f" \
      > "$out/scenarios-${period_ms}ms/$(basename "$f")"
  done
  nmpc_scenarios=("$out/scenarios-${period_ms}ms"/*.yaml)
else
  nmpc_scenarios=("${scenarios[@]}")
fi

timings=()
run_compare() {  # run_compare NAME CONTROLLERS SEEDS SCENARIO...
  local name=$1 ctl=$2 k=$3 start
  shift 3
  start=$(date +%s)
  "$bin" compare -o "$out/$name" --controllers "$ctl" --seeds "$k" "${jobs[@]}" --no-figures \
    --force "$@"
  timings+=("$name=$(( $(date +%s) - start ))")
  echo "compare $name ($ctl, $k seeds): $(( $(date +%s) - start )) s" >&2
}

run_compare_each() {  # run_compare_each NAME CONTROLLERS SEEDS SCENARIO...: one process per
  # scenario, $nmpc_processes at a time, the last (the largest N) first, each into NAME/<scenario>
  local name=$1 ctl=$2 k=$3 start f n i
  shift 3
  start=$(date +%s)
  rm -rf "${out:?}/$name"
  mkdir -p "$out/$name"
  for ((i = $#; i >= 1; i--)); do
    f=${!i}
    n=$(basename "$f" .yaml)
    while [ "$(jobs -rp | wc -l)" -ge "$nmpc_processes" ]; do wait -n || true; done
    { "$bin" compare -o "$out/$name/$n" --controllers "$ctl" --seeds "$k" --no-figures --force \
        "$f" 2> "$out/$name/$n.err" || echo "exit $?" > "$out/$name/$n.failed"; } &
  done
  wait
  if compgen -G "$out/$name/*.failed" > /dev/null; then
    for f in "$out/$name"/*.failed; do
      echo "comparison-study.sh: compare of $(basename "$f" .failed) failed ($(cat "$f")):" >&2
      cat "${f%.failed}.err" >&2
    done
    exit 1
  fi
  timings+=("$name=$(( $(date +%s) - start ))")
  echo "compare $name ($ctl, $k seeds, $nmpc_processes processes): $(( $(date +%s) - start )) s" >&2
}

run_sweeps() {  # run_sweeps NAME SUFFIX SCENARIO...: one sweep of $seeds draws per scenario
  local name=$1 suffix=$2 f n start
  shift 2
  start=$(date +%s)
  mkdir -p "$out/sweeps-$name"
  for f in "$@"; do
    n=$(basename "$f" .yaml)
    printf 'name: %s\nbase: %s\ndraws: %s\nseed: 0\n' "$n" "$(realpath "$f")" "$seeds" \
      > "$out/sweeps-$name/$n.yaml"
    "$bin" sweep "$out/sweeps-$name/$n.yaml" -o "$out/$name/$n" --force --quiet "${jobs[@]}"
    runs+=("$out/$name/$n$suffix")
  done
  timings+=("$name=$(( $(date +%s) - start ))")
  echo "sweeps $name ($seeds seeds): $(( $(date +%s) - start )) s" >&2
}

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
runs=()
if [ "$vfo_only" = 1 ]; then
  run_sweeps vfo "" "${scenarios[@]}"
  [ "$slow" = 0 ] || run_sweeps "vfo-${period_ms}ms" "=@${period_ms}ms" "${nmpc_scenarios[@]}"
elif [ "$smoke" = 1 ]; then
  run_compare all vfo,nmpc,lqr,pure_pursuit 1 "${nmpc_scenarios[@]}"
  runs=("$out/all")
else
  run_compare fast vfo,lqr,pure_pursuit "$seeds" "${scenarios[@]}"
  runs=("$out/fast")
  if [ "$slow" = 1 ]; then
    if [ "$nmpc" = 1 ]; then
      run_compare_each nmpc nmpc "$nmpc_seeds" "${nmpc_scenarios[@]}"
      for f in "${nmpc_scenarios[@]}"; do runs+=("$out/nmpc/$(basename "$f" .yaml)=@${period_ms}ms"); done
    fi
    run_compare "vfo-${period_ms}ms" vfo "$seeds" "${nmpc_scenarios[@]}"
    runs+=("$out/vfo-${period_ms}ms=@${period_ms}ms")
  elif [ "$nmpc" = 1 ]; then
    run_compare_each nmpc nmpc "$nmpc_seeds" "${scenarios[@]}"
    for f in "${scenarios[@]}"; do runs+=("$out/nmpc/$(basename "$f" .yaml)"); done
  fi
fi
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

# Overlay figures: seed 1 of each controller on three N = 3 scenarios (80 dpi, small files).
figs=()
if [ "$figures" = 1 ]; then
  figdir=docs/figures/comparison
  mkdir -p "$figdir"
  for s in n3-parking-joint-limits n3-eight n3-bay-path; do
    dirs=()
    for ctl in vfo nmpc lqr pure_pursuit; do
      [ "$ctl" = nmpc ] && [ "$nmpc" = 0 ] && continue
      f=scenarios/compare/$s.yaml
      [ "$ctl" = nmpc ] && [ "$slow" = 1 ] && f=$out/scenarios-${period_ms}ms/$s.yaml
      mkdir -p "$out/figure-runs"
      if [ "$ctl" = vfo ]; then
        sed -E "s/^name: .*/name: $ctl/" "$f" > "$out/figure-runs/$s-$ctl.yaml"
      else
        sed -E "s/^name: .*/name: $ctl/; s/^controller:$/controller:\n  type: $ctl/" "$f" \
          > "$out/figure-runs/$s-$ctl.yaml"
      fi
      if "$bin" simulate "$out/figure-runs/$s-$ctl.yaml" -o "$out/figure-runs/$s-$ctl" -q \
        --force 2> "$out/figure-runs/$s-$ctl.err"; then
        dirs+=("$out/figure-runs/$s-$ctl")
      fi
    done
    rm -rf "${figdir:?}/$s"
    "$bin" plot "${dirs[@]}" -o "$figdir/$s" --format png --dpi 80 --no-animation -q
    figs+=("$s")
  done
fi

commit=$(git rev-parse --short HEAD 2> /dev/null || echo unknown)
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
MODE=$([ "$smoke" = 1 ] && echo smoke || { [ "$vfo_only" = 1 ] && echo VFO-only || { [ "$nmpc" = 0 ] && echo without-NMPC || echo full; }; }) SEEDS=$seeds NMPC_SEEDS=$nmpc_seeds \
NMPC_PERIOD=$nmpc_period SLOW=$slow CPU="$cpu" CORES=$(nproc) COMMIT=$commit \
LOAD_BEFORE="$load_before" LOAD_AFTER="$load_after" TIMINGS="${timings[*]}" \
FIGS="${figs[*]:-}" SCENARIOS="${scenarios[*]}" "$python" - "$out/meta.json" << 'EOF'
import json, os, pathlib, sys, datetime
e = os.environ
period_ms = f"{1000 * float(e['NMPC_PERIOD']):g}"
nmpc_label = f"nmpc@{period_ms}ms" if e["SLOW"] == "1" else "nmpc"
scen = [os.path.basename(s)[:-5] for s in e["SCENARIOS"].split()]
walls = dict(x.split("=") for x in e["TIMINGS"].split())
slow_rows = f" (rows vfo@{period_ms}ms)"
if e["MODE"] == "smoke":
    periods = f"every controller at {period_ms} ms"
elif e["MODE"] == "VFO-only":
    periods = "VFO at 10 ms" + (f", and at {period_ms} ms{slow_rows}" if e["SLOW"] == "1" else "")
elif e["MODE"] == "without-NMPC":
    periods = f"vfo, lqr and pure_pursuit at 10 ms; VFO again at {period_ms} ms, NMPC's period{slow_rows}"
else:
    periods = "vfo, lqr and pure_pursuit at 10 ms; " + (
        f"NMPC at {period_ms} ms, and VFO again at {period_ms} ms{slow_rows}"
        if e["SLOW"] == "1" else "NMPC at 10 ms")
figs = e["FIGS"].split()
figure_md = "\n\n".join(
    f"![{s}: {f.stem.replace('_', ' ')}](figures/comparison/{s}/{f.name})"
    for s in figs for f in sorted(pathlib.Path("docs/figures/comparison", s).glob("*.png"))
) if figs else "(no figures in this run)"
notes = {
    "full": "",
    "smoke": f"**The CI-size run** (`--smoke`): two N = 1 scenarios cut to 4 s, every controller "
             f"at {period_ms} ms, one seed; the numbers check the pipeline, not the controllers.",
    "without-NMPC": "**Without NMPC** (`--without-nmpc`): VFO, LQR and pure pursuit over every "
                    "seed, VFO again at NMPC's period; the NMPC rows and its CPU times come from "
                    "the full study (`scripts/comparison-study.sh OUT`), not in this run.",
    "VFO-only": "**VFO alone** (`--vfo-only`: `ntrailer sweep`, no `ntrailer compare` in this "
                "build): the comparators' rows and the CPU times come with the full study.",
}
fields = {
    "status_note": notes[e["MODE"]],
    "mode": e["MODE"],
    "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    "machine": f"{e['CPU']}, {e['CORES']} cores (shared), load average {e['LOAD_BEFORE']} before and {e['LOAD_AFTER']} after",
    "commit": e["COMMIT"],
    "seeds_line": f"{e['SEEDS']} noise seeds per scenario for VFO, LQR and pure pursuit; " + (
        "no NMPC runs" if e["MODE"] == "without-NMPC" else
        f"{e['NMPC_SEEDS']} for NMPC (the first {e['NMPC_SEEDS']} of the same seeds: paired runs)"),
    "nmpc_label": nmpc_label,
    "periods": periods,
    "scenarios": ", ".join(f"`{s}`" for s in scen),
    "wall_times": ", ".join(f"{k} {v} s" for k, v in walls.items()),
    "figures": figure_md,
}
json.dump({"fields": fields}, open(sys.argv[1], "w"), indent=2, sort_keys=True)
EOF
"$python" scripts/comparison_report.py --meta "$out/meta.json" \
  --template scripts/comparison-template.md -o "$docs" "${runs[@]}"
echo "wrote $docs" >&2
