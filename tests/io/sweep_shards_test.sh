#!/usr/bin/env bash
# `ntrailer sweep --shard K/M` + `ntrailer merge` give the unsharded runs.csv and aggregate.json
# byte for byte (shipped sweeps, a noisy testbed one among them, and M larger than the runs);
# merge refuses missing, duplicate, foreign and incomplete shards with exit 2 and one line naming
# them; `--run I` writes the run directory of row I with the row's numbers; aggregate.json gives
# grid values typed.
#   sweep_shards_test.sh NTRAILER_BINARY SOURCE_DIR
set -euo pipefail
bin="$1"
src="$2"
py=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_error() {  # expect_error EXIT "exact stderr line" command...
  local code="$1" msg="$2"; shift 2
  set +e
  "$@" > "$work/out" 2> "$work/err"
  local rc=$?
  set -e
  [ "$rc" -eq "$code" ] || fail "$* exited $rc, expected $code: $(cat "$work/err")"
  [ "$(cat "$work/err")" = "$msg" ] || fail "$*: stderr '$(cat "$work/err")', expected '$msg'"
}

# 1. Shards + merge = the unsharded bytes.
check_split() {  # check_split SWEEP_FILE M
  local sweep="$1" m="$2" name
  name="$(basename "$sweep" .yaml)-$m"
  "$bin" sweep "$sweep" -o "$work/$name/whole" -q -j 2
  local dirs=()
  for k in $(seq 0 $((m - 1))); do
    "$bin" sweep "$sweep" -o "$work/$name/s$k" -q -j 1 --shard "$k/$m"
    dirs+=("$work/$name/s$k")
  done
  # Given in reverse order: the merge sorts the rows by run.
  "$bin" merge -q -o "$work/$name/merged" $(printf '%s\n' "${dirs[@]}" | tac)
  cmp "$work/$name/whole/runs.csv" "$work/$name/merged/runs.csv" || fail "$name: runs.csv differs"
  cmp "$work/$name/whole/aggregate.json" "$work/$name/merged/aggregate.json" ||
    fail "$name: aggregate.json differs"
  cmp "$sweep" "$work/$name/merged/sweep.yaml" || fail "$name: sweep.yaml differs"
}
check_split "$src/scenarios/sweeps/fusion-weights-e3.yaml" 3
check_split "$src/scenarios/sweeps/bay-parking-testbed-seeds.yaml" 3
check_split "$src/scenarios/sweeps/bay-parking-testbed-seeds.yaml" 11  # 3 shards are empty

# The assignment: shard K holds the runs i with i mod M = K, in order.
runs="$(tail -n +2 "$work/fusion-weights-e3-3/s1/runs.csv" | cut -d, -f1 | tr '\n' ' ')"
[ "$runs" = "1 4 7 10 13 16 19 22 25 " ] || fail "shard 1/3 holds runs $runs"
grep -q '"complete": true' "$work/fusion-weights-e3-3/s1/shard.json" || fail "shard not complete"

# 2. Merge refuses what is not one sweep split once.
f3="$work/fusion-weights-e3-3"
expect_error 2 "merge: shards missing: 1 (of 0..2)" "$bin" merge -o "$work/m" "$f3/s0" "$f3/s2"
expect_error 2 "merge: shards given twice: shard 1 ($f3/s1, $f3/s1)" \
  "$bin" merge -o "$work/m" "$f3/s0" "$f3/s1" "$f3/s1" "$f3/s2"
bp="$work/bay-parking-testbed-seeds-3"
fp3="$($py -c 'import json,sys; print(json.load(open(sys.argv[1]))["fingerprint"])' "$f3/s0/shard.json")"
fpb="$($py -c 'import json,sys; print(json.load(open(sys.argv[1]))["fingerprint"])' "$bp/s1/shard.json")"
expect_error 2 "$bp/s1: is a shard of another sweep (fingerprint $fpb, $f3/s0 has $fp3)" \
  "$bin" merge -o "$work/m" "$f3/s0" "$bp/s1" "$f3/s2"
b11="$work/bay-parking-testbed-seeds-11"
expect_error 2 "$b11/s1: is shard 1/11, of another split than $bp/s0 (0/3)" \
  "$bin" merge -o "$work/m" "$bp/s0" "$b11/s1" "$bp/s2"
expect_error 2 "$work: holds no shard (no shard.json; written by ntrailer sweep --shard)" \
  "$bin" merge -o "$work/m" "$work"
# A shard that lost a row.
cp -r "$f3/s2" "$work/short"
sed -i '$d' "$work/short/runs.csv"
expect_error 2 "$work/short/runs.csv: holds 8 runs, shard 2/3 has 9" \
  "$bin" merge -o "$work/m" "$f3/s0" "$f3/s1" "$work/short"
# An earlier result is not replaced without --force.
expect_error 2 "ntrailer: $f3/merged: holds the results of an earlier sweep; pass --force to replace it" \
  "$bin" merge -o "$f3/merged" "$f3/s0" "$f3/s1" "$f3/s2"
"$bin" merge -q --force -o "$f3/merged" "$f3/s0" "$f3/s1" "$f3/s2"
[ ! -e "$work/m" ] || fail "a refused merge wrote $work/m"

# Bad --shard values: exit 2, one line.
for bad in 3/3 1 -1/2 a/b 0/0 1/2/3; do
  expect_error 2 "--shard: must be K/M with integers 0 <= K < M <= 1000000 (got '$bad')" \
    "$bin" sweep "$src/scenarios/sweeps/fusion-weights-e3.yaml" -o "$work/bad" --shard "$bad"
done

# 3. --run I: the run directory of row I, the numbers of its row; `ntrailer simulate` of its
# scenario.yaml writes the same trajectory.
sweep="$src/scenarios/sweeps/fusion-weights-e3.yaml"
"$bin" sweep "$sweep" --run 13 -o "$work/r13" -q
for f in trajectory.csv summary.json scenario.yaml; do
  [ -s "$work/r13/$f" ] || fail "--run 13 wrote no $f"
done
"$bin" simulate "$work/r13/scenario.yaml" -o "$work/r13-again" -q
cmp "$work/r13/trajectory.csv" "$work/r13-again/trajectory.csv" || fail "--run: trajectory differs"
$py - "$f3/whole/runs.csv" "$work/r13/summary.json" <<'PY' || fail "--run 13: numbers differ from row 13"
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
row, s = rows[13], json.load(open(sys.argv[2]))
assert row["run"] == "13"
# Every metric the row shares with the summary, read back exactly.
for key in ("final_error_norm", "max_abs_omega_0", "omega_0_variation", "saturation_fraction",
            "convergence_time", "rms_estimation_position_error", "rms_omega_0_feedback_error"):
    assert float(row[key]) == float(s[key]), (key, row[key], s[key])
assert float(row["max_abs_beta"]) == max(s["max_abs_beta"])
assert int(row["tractor_reversals"]) == s["tractor_reversals"]
assert (row["converged"] == "1") == s["converged"]
assert json.loads(open(sys.argv[2]).read())["scenario"]["seed"] == int(row["seed"])
PY
expect_error 2 "--run: must be a run index in [0, 27] of fusion-weights-e3 (got 28)" \
  "$bin" sweep "$sweep" --run 28 -o "$work/r28"
expect_error 2 "--run: names one run and excludes --shard and --resume" \
  "$bin" sweep "$sweep" --run 2 --shard 0/2 -o "$work/r2"

# 4. Typed grid values in aggregate.json: numbers, booleans, strings.
cat > "$work/typed.yaml" <<'YAML'
name: typed
base: e1a
draws: 1
grid:
  - {path: simulation.duration, values: [0.2]}
  - {path: actuators.enabled, values: [false, true]}
  - {path: name, values: ["a,b"]}
YAML
"$bin" sweep "$work/typed.yaml" -o "$work/typed" -q
$py - "$work/typed/aggregate.json" <<'PY' || fail "aggregate.json: grid values not typed"
import json, sys
groups = json.load(open(sys.argv[1]))["groups"]
p = [g["parameters"] for g in groups]
assert p == [{"simulation.duration": 0.2, "actuators.enabled": False, "name": "a,b"},
             {"simulation.duration": 0.2, "actuators.enabled": True, "name": "a,b"}], p
PY
echo "sweep shards: all checks passed"
