#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time over the committed seed corpus (read-only) plus a
# scratch corpus, and fails on any finding (libFuzzer's exit code). Prints the executions done.
#   fuzz/run-fuzzer.sh BINARY SEED_DIR WORK_DIR SECONDS
set -euo pipefail
binary=$1 seeds=$2 work=$3 seconds=$4
mkdir -p "$work/corpus" "$work/artifacts"
log="$work/fuzz.log"
status=0
"$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
  -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" "$seeds" \
  >"$log" 2>&1 || status=$?
grep -E '^(stat::number_of_executed_units|Done )' "$log" || true
if [ "$status" -ne 0 ]; then
  tail -n 60 "$log"
  echo "run-fuzzer.sh: $(basename "$binary") found a problem; reproducer in $work/artifacts/" >&2
fi
exit "$status"
