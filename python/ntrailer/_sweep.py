"""ntrailer.sweep: a sweep on the local thread pool, in batches with a resume directory, or on a
Dask cluster (a ``distributed.Client``), with the same runs.csv and aggregate.json bytes whatever
ran it.

Each batch is a list of run indices; a Dask task parses the sweep again on its worker (once per
worker and sweep), runs the batch in C++ with the GIL released, and returns the rows as runs.csv
lines, which read back to the same numbers. The client sorts the rows by run and builds the
result with the library's own writers, so neither the number of workers, the batch size nor the
order in which batches finish changes a byte. A worker that dies mid-batch loses only that batch,
which Dask runs again elsewhere; the batch's runs are pure functions of the sweep and their index.
"""
import math
import os
import sys
import time

from . import _ntrailer as _core

#: Seconds between checkpoints of the finished rows into resume_dir (as `ntrailer sweep`).
CHECKPOINT_SECONDS = 10.0
#: Default batch size for a Dask client: about this many tasks per worker thread (enough to
#: balance the load and to lose little when a worker dies), within [MIN_BATCH, MAX_BATCH] runs.
TASKS_PER_THREAD = 8
MIN_BATCH = 20
MAX_BATCH = 10000
#: Default batch size without a client (only with resume_dir): a checkpoint's worth of work.
LOCAL_BATCH = 500

# Plans parsed on this process, by fingerprint: a worker parses each sweep once.
_plans = {}
_MAX_PLANS = 8


def _run_batch(text, source, directory, fingerprint, runs):
    """A Dask task: the runs.csv lines of `runs`, computed on this worker with the GIL
    released."""
    plan = _plans.get(fingerprint)
    if plan is None:
        plan = _core._sweep_plan(text, source, directory)
        if plan.fingerprint != fingerprint:
            raise _core.ScenarioError(
                f"{source}: reads as another sweep on this worker (fingerprint "
                f"{plan.fingerprint}, the client's is {fingerprint}): the base scenario differs")
        if len(_plans) >= _MAX_PLANS:
            _plans.pop(next(iter(_plans)))
        _plans[fingerprint] = plan
    return _core._sweep_batch(plan, list(runs), 1)


def _check_batch(batch):
    if batch is None:
        return None
    if isinstance(batch, bool) or not isinstance(batch, int) or not 1 <= batch <= 10**6:
        raise ValueError(f"batch: must be an integer in [1, 1000000] (got {batch!r})")
    return batch


class _Progress:
    """progress=True: a tqdm bar on a terminal, nothing otherwise; a callable is called as
    callable(done, total, seconds)."""

    def __init__(self, progress, total, start, done):
        self.call = progress if callable(progress) and not isinstance(progress, bool) else None
        self.bar = None
        if progress is True and sys.stderr.isatty():
            try:
                from tqdm import tqdm
                self.bar = tqdm(total=total, initial=done, unit="run", file=sys.stderr)
            except ImportError:  # pragma: no cover - python3-tqdm is a runtime dependency
                self.bar = None
        self.total, self.start, self.done = total, start, done

    def update(self, n):
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
        if self.call is not None:
            self.call(self.done, self.total, time.monotonic() - self.start)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _local_progress(progress):
    if progress is True:
        if not sys.stderr.isatty():
            return False
        state = {}

        def bar(done, total, seconds):
            if "bar" not in state:
                from tqdm import tqdm
                state["bar"] = tqdm(total=total, unit="run", file=sys.stderr)
            state["bar"].update(done - state["bar"].n)
            if done == total:
                state["bar"].close()
        return bar
    return progress


def _threads(client):
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # a client without workers yet
        return 1


def sweep(sweep, client=None, *, jobs=None, batch=None, resume_dir=None, progress=True):
    """Runs a sweep (a sweep file path or a dict in the sweep schema) and returns a SweepResult
    whose runs.csv and aggregate.json are the bytes of `ntrailer sweep FILE -o DIR`.

    client: None runs on the local thread pool (`jobs` threads, None: all cores); a
        ``distributed.Client`` submits batches of run indices as tasks to its workers, each run
        in C++ with the GIL released. The workers need the ntrailer module importable and, for
        a base scenario or data file named by path, the same files at the same paths.
    batch: runs per task (default: about 8 tasks per worker thread, 20..10000 runs each; without
        a client, 500 runs between checkpoints when resume_dir is given).
    resume_dir: a directory for the finished rows (runs.csv, aggregate.json, sweep.yaml, as
        `ntrailer sweep -o DIR` writes them, so either can resume the other); rows it already
        holds for this sweep are not run again, and it is checkpointed every
        CHECKPOINT_SECONDS, when the sweep stops on an error or Ctrl-C, and at the end.
    progress: True for a progress bar on a terminal (silent otherwise), False for none, or a
        callable(done, total, seconds).
    """
    if not (progress is None or isinstance(progress, bool) or callable(progress)):
        raise TypeError("progress: must be a bool or a callable(done, total, seconds)")
    batch = _check_batch(batch)
    if client is None and resume_dir is None:
        return _core.sweep(sweep, jobs=jobs, progress=_local_progress(progress))
    if client is not None and jobs is not None:
        raise ValueError("jobs: applies to the local thread pool only; a Dask client runs one "
                         "run per worker thread")
    start = time.monotonic()
    plan, text, source, directory = _core._sweep_source(sweep)
    total = plan.total_runs
    lines = list(_core._sweep_kept(plan, resume_dir)) if resume_dir is not None else []
    resumed = len(lines)
    kept = {int(line.split(",", 1)[0]) for line in lines}
    todo = [i for i in range(total) if i not in kept]
    if client is not None:
        threads = _threads(client)
        size = batch or min(MAX_BATCH, max(MIN_BATCH,
                                           math.ceil(len(todo) / (TASKS_PER_THREAD * threads))))
    else:
        threads = jobs or os.cpu_count() or 1
        size = batch or LOCAL_BATCH
    batches = [todo[i:i + size] for i in range(0, len(todo), size)]
    bar = _Progress(progress, total, start, resumed)
    last = time.monotonic()
    complete = False

    def checkpoint(done):
        _core._sweep_checkpoint(plan, text, lines, resume_dir, done)

    def checked(k, result):
        """Batch k's rows, or SweepError (a ValueError) when they are not exactly its runs as the
        plan gives them: then nothing of the result reaches `lines`, nor resume_dir."""
        nonlocal wrong_result
        try:
            return _core._sweep_check_batch(plan, batches[k], result,
                                            f"batch {k} (runs {batches[k][0]}..{batches[k][-1]})")
        except BaseException:
            wrong_result = True
            raise

    wrong_result = False
    try:
        if client is None:
            for k, b in enumerate(batches):
                lines.extend(checked(k, _core._sweep_batch(plan, b, threads)))
                bar.update(len(b))
                if resume_dir is not None and time.monotonic() - last >= CHECKPOINT_SECONDS:
                    checkpoint(False)
                    last = time.monotonic()
        else:
            from distributed import as_completed
            futures = [client.submit(_run_batch, text, source, directory, plan.fingerprint, b,
                                     pure=False) for b in batches]
            index = {id(f): k for k, f in enumerate(futures)}
            finished = set()
            try:
                for future in as_completed(futures):
                    k = index.get(id(future))
                    if k is None or k in finished:
                        wrong_result = True
                        raise _core.ScenarioError(
                            "client: returned a batch that was not submitted or twice "
                            f"(batch {k}); resume_dir keeps its last checkpoint")
                    finished.add(k)
                    rows = checked(k, future.result())
                    lines.extend(rows)
                    bar.update(len(rows))
                    if resume_dir is not None and time.monotonic() - last >= CHECKPOINT_SECONDS:
                        checkpoint(False)
                        last = time.monotonic()
                if len(finished) != len(batches):
                    wrong_result = True
                    raise _core.ScenarioError(
                        f"client: returned {len(finished)} of {len(batches)} batches; "
                        "resume_dir keeps its last checkpoint")
            finally:
                client.cancel([f for f in futures if not f.done()])
        complete = True
    finally:
        bar.close()
        # A wrong result from a worker or the client leaves resume_dir at its last checkpoint
        # (every row in it checked); any other stop (Ctrl-C, a lost cluster) keeps what is done.
        if resume_dir is not None and not wrong_result:
            checkpoint(complete)
    if client is not None:
        threads = _threads(client)
    return _core._sweep_result(plan, text, lines, max(threads, 1), time.monotonic() - start,
                               resumed)
