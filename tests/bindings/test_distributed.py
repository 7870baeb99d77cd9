"""ntrailer.sweep on a Dask cluster: a distributed.LocalCluster of 2 worker processes gives the
bytes of `ntrailer sweep` for any batch size and completion order, on a noisy testbed sweep and
with a resume directory; a worker killed mid-sweep is replaced and the bytes do not change."""
import json
import os
import signal
import time

import pytest

import ntrailer as nt
from conftest import run_cli

distributed = pytest.importorskip("distributed")

# 2 grid points x 12 draws of a short E1a: 24 runs, each a few milliseconds.
SMALL = """\
name: dask-small
base: e1a
draws: 12
seed: 11
grid:
  - path: simulation.duration
    values: [0.4]
  - path: "vehicle.trailers[*].hitch_offset"
    values: [0.03, 0.05]
random:
  - path: initial.theta
    uniform: [-0.2, 0.2]
"""


@pytest.fixture(scope="module")
def client():
    # Worker processes are spawned: they import ntrailer through the PYTHONPATH ctest sets.
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    try:
        c.wait_for_workers(2, timeout=60)
        yield c
    finally:
        c.close()
        cluster.close()


@pytest.fixture
def sweep_file(tmp_path):
    p = tmp_path / "dask-small.yaml"
    p.write_text(SMALL)
    return p


def cli_outputs(cli, sweep_file, out):
    code, _, err = run_cli(cli, "sweep", sweep_file, "-o", out, "-q", "-j", "2")
    assert code == 0, err
    return (out / "runs.csv").read_bytes(), (out / "aggregate.json").read_bytes()


@pytest.mark.parametrize("batch", [1, 5, None])
def test_a_local_cluster_gives_the_cli_bytes_for_any_batch(client, cli, sweep_file, tmp_path,
                                                           batch):
    csv, agg = cli_outputs(cli, sweep_file, tmp_path / "cli")
    r = nt.sweep(sweep_file, client, batch=batch, progress=False)
    assert r.runs_csv.encode() == csv and r.aggregate_json.encode() == agg
    assert r.jobs == 2 and len(r) == 24
    r.write(tmp_path / "py")
    assert (tmp_path / "py" / "runs.csv").read_bytes() == csv


def test_a_noisy_testbed_sweep_gives_the_cli_bytes(client, cli, source_dir, tmp_path):
    """Camera noise, the estimator and drive lag over 7 fusion weights x 4 noise seeds."""
    sweep_file = source_dir / "scenarios" / "sweeps" / "fusion-weights-e3.yaml"
    csv, agg = cli_outputs(cli, sweep_file, tmp_path / "cli")
    r = nt.sweep(sweep_file, client=client, batch=3, progress=False)
    assert r.runs_csv.encode() == csv and r.aggregate_json.encode() == agg
    assert len(set(r.rows["seed"].tolist())) == 4  # the seeds are the draws' own


def test_a_dict_sweep_runs_on_the_workers(client, sweep_file):
    import yaml
    by_dict = nt.sweep(yaml.safe_load(SMALL), client, batch=7, progress=False)
    assert by_dict.runs_csv == nt.sweep(sweep_file, progress=False).runs_csv


def test_a_resume_directory_is_shared_with_the_thread_pool(client, sweep_file, tmp_path):
    d = tmp_path / "resume"
    whole = nt.sweep(sweep_file, progress=False)
    # Half the rows kept by an interrupted run, then the cluster finishes the rest.
    stop = {"at": 12}

    def interrupt(done, total, seconds):
        if done >= stop["at"]:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        nt.sweep(sweep_file, batch=4, resume_dir=d, progress=interrupt)
    kept = len((d / "runs.csv").read_text().splitlines()) - 1
    assert kept == 12 and json.loads((d / "aggregate.json").read_text())["complete"] is False
    seen = []
    r = nt.sweep(sweep_file, client, batch=5, resume_dir=d,
                 progress=lambda done, total, s: seen.append(done))
    assert r.resumed == 12 and seen[-1] == 24 and min(seen) > 12
    assert r.runs_csv == whole.runs_csv and r.aggregate_json == whole.aggregate_json
    assert (d / "aggregate.json").read_text() == whole.aggregate_json


def test_a_worker_killed_mid_sweep_changes_no_byte(client, tmp_path):
    """SIGKILL one worker process (by its pid) once the first batches are in: Dask runs its
    batch again on the worker the nanny starts in its place, and the rows are the same."""
    text = SMALL.replace("draws: 12", "draws: 60").replace("[0.4]", "[1.0]")
    sweep_file = tmp_path / "kill.yaml"
    sweep_file.write_text(text)
    expected = nt.sweep(sweep_file, progress=False)
    before = client.run(os.getpid)
    victim = sorted(before.values())[0]
    killed = []

    def kill_once(done, total, seconds):
        if not killed and done >= 8:
            os.kill(victim, signal.SIGKILL)
            killed.append(done)
    r = nt.sweep(sweep_file, client, batch=4, progress=kill_once)
    print(f"killed worker pid {victim} after {killed} of 120 runs")
    assert killed and killed[0] < 120, "the kill came after the sweep"
    assert r.runs_csv == expected.runs_csv and r.aggregate_json == expected.aggregate_json
    # The nanny replaced the killed worker: the victim's pid is gone from the cluster.
    deadline = time.monotonic() + 60
    client.wait_for_workers(2, timeout=60)
    while victim in client.run(os.getpid).values() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert victim not in client.run(os.getpid).values()
