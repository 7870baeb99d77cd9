#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time over the committed seed corpus (read-only) plus a
# scratch corpus, and fails on any finding (libFuzzer's exit code). Prints the executions done.
#   fuzz/run-fuzzer.sh BINARY SEED_DIR WORK_DIR SECONDS
# The run is reproducible: it starts from the committed corpus alone (the scratch corpus is
# emptied) with the mutation seed NTRAILER_FUZZ_SEED (default 1), so two runs of the same build
# execute the same inputs in the same order and differ only in how far the time budget reaches.
# For an exploratory campaign set another seed and a longer budget, e.g.
#   NTRAILER_FUZZ_SEED=$RANDOM fuzz/run-fuzzer.sh build/release/fuzz/fuzz_scenario_loader \
#     fuzz/corpus/scenario /tmp/fuzz-campaign 3600
# and commit any reproducer it writes to the seed corpus once the defect is fixed.
set -euo pipefail
binary=$1 seeds=$2 work=$3 seconds=$4
seed=${NTRAILER_FUZZ_SEED:-1}
rm -rf "$work/corpus"
mkdir -p "$work/corpus" "$work/artifacts"
echo "run-fuzzer.sh: $(basename "$binary") seed $seed for ${seconds} s"
log="$work/fuzz.log"
status=0
"$binary" -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
  -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" "$seeds" \
  >"$log" 2>&1 || status=$?
grep -E '^(stat::number_of_executed_units|Done )' "$log" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$log"
  echo "run-fuzzer.sh: $(basename "$binary") found a problem; reproducer in $work/artifacts/" >&2
fi
exit "$status"
