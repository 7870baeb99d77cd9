#!/usr/bin/env bash
# A real batch scheduler: a one-node Slurm (Debian's slurm-wlm with munge) started on localhost
# under a temporary folder, a job array of 4 shards (`ntrailer sweep --shard
# $SLURM_ARRAY_TASK_ID/4`) and a merge job that depends on it, waited for with a timeout; the
# merged runs.csv and aggregate.json must be the bytes of the unsharded sweep. The daemons this
# test starts are stopped by their pids on every exit. If they cannot start, the test fails and
# says why (it never passes without a scheduler).
#   slurm_shards_test.sh NTRAILER_BINARY
set -euo pipefail
bin="$(realpath "$1")"
shards=4
wait_seconds=60

fail() {
  echo "FAIL: $*" >&2
  for log in "${work:-/nonexistent}"/log/*.log; do
    [ -s "$log" ] && { echo "--- $log (last lines)" >&2; tail -n 15 "$log" >&2; }
  done
  exit 1
}
for tool in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$tool" > /dev/null ||
    fail "$tool: not installed (scripts/install-deps.sh --test installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || fail "needs root: slurmd runs jobs as their user and is started as root here"

work="$(mktemp -d /tmp/ntrailer-slurm.XXXXXX)"
# munged wants its socket's folders searchable by everyone, its key private.
chmod 711 "$work"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2> /dev/null || true
  done
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -m 700 "$work/munge" "$work/log" "$work/state" "$work/spool" "$work/run"
mkdir -m 711 "$work/socket"

# munge: its own key, socket, pid, log and seed files.
head -c 1024 /dev/urandom > "$work/munge/munge.key"
chmod 400 "$work/munge/munge.key"
socket="$work/socket/munge.socket"
munged --foreground --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/munge.seed" > /dev/null 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.05; done
[ -S "$socket" ] || fail "munged did not start (no socket $socket)"

# Two free ports on the loopback, away from Slurm's defaults.
read -r ctld_port slurmd_port < <(/usr/bin/python3 - <<'PY'
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in socks])
PY
)
host="$(hostname -s)"
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=ntrailer-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -f "$SLURM_CONF" > "$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/log/slurmd.out" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 100); do
  state="$(sinfo -h -o %T 2> /dev/null || true)"
  [ "$state" = "idle" ] && break
  sleep 0.1
done
[ "$state" = "idle" ] || fail "the Slurm node did not become idle within 10 s (sinfo: '${state}')"

# A small sweep: 2 grid points x 9 draws of a short E1a.
cat > "$work/sweep.yaml" <<'YAML'
name: slurm-small
base: e1a
draws: 9
seed: 5
grid:
  - path: simulation.duration
    values: [0.5]
  - path: "vehicle.trailers[*].hitch_offset"
    values: [0.03, 0.05]
random:
  - path: initial.theta
    uniform: [-0.2, 0.2]
YAML
"$bin" sweep "$work/sweep.yaml" -o "$work/whole" -q -j 2

# The job array (one shard per task) and the merge that waits for all of it: the docs' recipe.
cat > "$work/shard.sh" <<JOB
#!/bin/bash
exec "$bin" sweep "$work/sweep.yaml" -o "$work/out/shard-\$SLURM_ARRAY_TASK_ID" -q -j 1 \\
  --shard "\$SLURM_ARRAY_TASK_ID/$shards"
JOB
cat > "$work/merge.sh" <<JOB
#!/bin/bash
exec "$bin" merge -q -o "$work/out/merged" "$work"/out/shard-*
JOB
mkdir "$work/out"
array="$(sbatch --parsable --array=0-$((shards - 1)) --job-name=shards \
  --output="$work/log/shard-%a.log" "$work/shard.sh")" || fail "sbatch of the array was refused"
merge="$(sbatch --parsable --dependency="afterok:$array" --job-name=merge \
  --output="$work/log/merge.log" "$work/merge.sh")" || fail "sbatch of the merge was refused"
echo "submitted array $array ($shards tasks) and merge $merge"
deadline=$((SECONDS + wait_seconds))
while [ -n "$(squeue -h -j "$array,$merge" -o %i 2> /dev/null)" ]; do
  [ "$SECONDS" -lt "$deadline" ] || fail "jobs still queued after ${wait_seconds} s: $(squeue -h)"
  sleep 0.2
done
for k in $(seq 0 $((shards - 1))); do
  grep -q '"complete": true' "$work/out/shard-$k/shard.json" 2> /dev/null ||
    fail "shard $k did not finish: $(cat "$work/log/shard-$k.log" 2> /dev/null)"
done
[ -f "$work/out/merged/runs.csv" ] || fail "the merge job wrote nothing: $(cat "$work/log/merge.log")"
cmp "$work/whole/runs.csv" "$work/out/merged/runs.csv" || fail "runs.csv differs from the unsharded sweep"
cmp "$work/whole/aggregate.json" "$work/out/merged/aggregate.json" ||
  fail "aggregate.json differs from the unsharded sweep"
echo "slurm: $shards shards and the merge give the unsharded bytes (18 runs)"
