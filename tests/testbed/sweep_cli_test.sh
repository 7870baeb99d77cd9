#!/usr/bin/env bash
# The `ntrailer sweep` command end to end: quiet output off a terminal, exit codes, refusal to
# replace an earlier sweep, SIGINT keeping the finished runs (incomplete, exit 130), --resume
# completing to the same bytes as an uninterrupted sweep.
set -euo pipefail
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cat > "$work/s.yaml" <<'YAML'
name: cli
base: e2a
draws: 300
seed: 4
grid:
  - {path: simulation.duration, values: [10.0]}
random:
  - {path: initial.theta, uniform: [-0.3, 0.3]}
YAML
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. SIGINT after a moment: finished runs kept, marked incomplete, exit 130.
"$bin" sweep "$work/s.yaml" -o "$work/a" -j 2 --checkpoint 0.2 2> "$work/err" > "$work/out" &
pid=$!
# Interrupt soon after the sweep has started (it writes sweep.yaml first).
for _ in $(seq 200); do [ -f "$work/a/sweep.yaml" ] && break; sleep 0.05; done
sleep 0.1
kill -INT "$pid"
set +e
wait "$pid"
rc=$?
set -e
[ "$rc" -eq 130 ] || fail "interrupted sweep exited $rc, expected 130"
grep -q '"complete": false' "$work/a/aggregate.json" || fail "aggregate not marked incomplete"
rows=$(($(wc -l < "$work/a/runs.csv") - 1))
# (0 rows is possible on a very busy machine; all 300 would mean the stop came too late)
[ "$rows" -ge 0 ] && [ "$rows" -lt 300 ] || fail "kept $rows rows"
head -1 "$work/a/runs.csv" | grep -q '^run,group,draw,seed' || fail "runs.csv has no header"
grep -q "continue with --resume" "$work/err" || fail "no resume hint on stderr"
[ ! -s "$work/out" ] || fail "stdout not empty after interruption"
# no temporary files left behind
! ls -A "$work/a" | grep -q partial || fail "temporary files left"

# 2. Without --force or --resume an earlier sweep is not touched.
cp "$work/a/runs.csv" "$work/runs.before"
set +e
"$bin" sweep "$work/s.yaml" -o "$work/a" -q 2> "$work/err2"
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "clobbering attempt exited $rc, expected 2"
grep -q "pass --resume to continue it or --force to replace it" "$work/err2" || fail "no hint"
cmp -s "$work/runs.before" "$work/a/runs.csv" || fail "runs.csv changed"

# 3. --resume completes; the bytes equal an uninterrupted sweep's; no progress bar off a TTY.
"$bin" sweep "$work/s.yaml" -o "$work/a" --resume -j 2 > "$work/out3" 2> "$work/err3"
grep -q '"complete": true' "$work/a/aggregate.json" || fail "resumed sweep incomplete"
grep -q "resumed" "$work/out3" || fail "no summary line"
[ ! -s "$work/err3" ] || fail "stderr not empty off a terminal: $(cat "$work/err3")"
"$bin" sweep "$work/s.yaml" -o "$work/b" -j 1 -q
cmp "$work/a/runs.csv" "$work/b/runs.csv" || fail "resumed runs.csv differs"
cmp "$work/a/aggregate.json" "$work/b/aggregate.json" || fail "resumed aggregate differs"
echo "sweep CLI: ok ($rows runs kept at SIGINT)"
