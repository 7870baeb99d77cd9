#!/usr/bin/python3
"""The cost of running one sweep three ways on the same cores, side by side in one run:

  thread pool   ntrailer.sweep(FILE, jobs=W)              (as `ntrailer sweep -j W`)
  LocalCluster  ntrailer.sweep(FILE, client)              W worker processes, 1 thread each
  shards        W at a time of `ntrailer sweep --shard K/M -j 1`, then `ntrailer merge`

and the per-task overhead of the Dask scheduler (no-op tasks), from which docs/distributed.md
projects larger sweeps. Every way must give the same runs.csv and aggregate.json bytes (checked).

    PYTHONPATH=build/release/python bench/sweep_distributed.py --cli build/release/bin/ntrailer
    ... --runs 2000   # a shorter run of the same sweep (scenarios/sweeps/e2-throughput.yaml)
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import ntrailer as nt
from ntrailer import _sweep

SOURCE = Path(__file__).resolve().parents[1]


def load_average():
    return os.getloadavg()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", required=True, help="the ntrailer binary")
    ap.add_argument("--runs", type=int, default=10000, help="draws of the E2A sweep")
    ap.add_argument("--workers", type=int, default=2, help="threads / worker processes")
    ap.add_argument("--shards", type=int, default=4)
    ap.add_argument("--noop-tasks", type=int, default=2000)
    args = ap.parse_args()
    from distributed import Client, LocalCluster

    text = (SOURCE / "scenarios" / "sweeps" / "e2-throughput.yaml").read_text()
    text = text.replace("draws: 10000", f"draws: {args.runs}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sweep_file = tmp / "e2-throughput.yaml"
        sweep_file.write_text(text)
        rows = []
        print(f"load average before: {load_average():.2f}", file=sys.stderr)

        t, cpu = time.monotonic(), time.process_time()
        pool = nt.sweep(sweep_file, jobs=args.workers, progress=False)
        cpu_per_run = (time.process_time() - cpu) / args.runs
        rows.append(("thread pool", time.monotonic() - t, f"jobs={args.workers}"))

        t = time.monotonic()
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster)
        client.wait_for_workers(args.workers)
        startup = time.monotonic() - t
        t = time.monotonic()
        dask = nt.sweep(sweep_file, client, progress=False)
        dask_s = time.monotonic() - t
        size = min(_sweep.MAX_BATCH,
                   max(_sweep.MIN_BATCH, -(-args.runs // (_sweep.TASKS_PER_THREAD * args.workers))))
        tasks = -(-args.runs // size)
        rows.append(("LocalCluster", dask_s,
                     f"{args.workers} processes, {tasks} tasks, +{startup:.1f} s start-up"))

        # Per-task overhead: no-op tasks through the same client, one at a time per thread.
        n = args.noop_tasks
        t = time.monotonic()
        futures = client.map(lambda i: i, range(n), pure=False)
        client.gather(futures)
        per_task = (time.monotonic() - t) / n
        client.close()
        cluster.close()

        t = time.monotonic()
        procs, dirs = [], []
        for k in range(args.shards):
            d = tmp / f"shard-{k}"
            dirs.append(str(d))
            procs.append([args.cli, "sweep", str(sweep_file), "-o", str(d), "-q", "-j", "1",
                          "--shard", f"{k}/{args.shards}"])
        running = []
        for cmd in procs:  # at most `workers` at a time, as a scheduler with that many cores
            while len(running) >= args.workers:
                running = [p for p in running if p.poll() is None]
                time.sleep(0.01)
            running.append(subprocess.Popen(cmd))
        for p in running:
            assert p.wait() == 0
        subprocess.run([args.cli, "merge", "-q", "-o", str(tmp / "merged"), *dirs], check=True)
        rows.append(("shards + merge", time.monotonic() - t,
                     f"{args.shards} shards, {args.workers} at a time"))

        merged = (tmp / "merged" / "runs.csv").read_text()
        same = (pool.runs_csv == dask.runs_csv == merged and pool.aggregate_json ==
                dask.aggregate_json == (tmp / "merged" / "aggregate.json").read_text())
        load_after = load_average()

    base = rows[0][1]
    print(f"| way | wall [s] | runs/s | vs thread pool | notes |")
    print(f"|---|---:|---:|---:|---|")
    for name, s, notes in rows:
        print(f"| {name} | {s:.1f} | {args.runs / s:.0f} | {100 * (s / base - 1):+.1f} % "
              f"| {notes} |")
    print()
    print(f"runs: {args.runs}; cores used: {args.workers}; per-run cost "
          f"{base * args.workers / args.runs * 1e3:.2f} ms of wall x cores, "
          f"{cpu_per_run * 1e3:.2f} ms of CPU time (thread pool; the CPU time does not count "
          f"the time other processes hold the cores)")
    print(f"Dask per-task overhead (no-op tasks, {n}): {per_task * 1e3:.2f} ms")
    print(f"same bytes on every way: {same}; load average after: {load_after:.2f}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
