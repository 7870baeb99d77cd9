"""ntrailer.sweep against `ntrailer sweep`: the same runs.csv and aggregate.json bytes, for a file
and for the same sweep given as a dict; the rows as typed numpy columns; the thread count does
not change a number."""
import json
import os
import shutil

import numpy as np
import pytest

import ntrailer as nt
from conftest import run_cli

# A small sweep of a short built-in scenario: 2 grid points x 2 draws, one random parameter.
SMALL = """\
name: small
base: e1a
draws: 2
seed: 3
grid:
  - path: simulation.duration
    values: [0.5]
  - path: "vehicle.trailers[*].hitch_offset"
    values: [0.03, 0.05]
random:
  - path: initial.theta
    uniform: [-0.1, 0.1]
"""


@pytest.fixture
def sweep_file(tmp_path):
    p = tmp_path / "small.yaml"
    p.write_text(SMALL)
    return p


def cli_outputs(cli, sweep_file, out):
    code, _, err = run_cli(cli, "sweep", sweep_file, "-o", out, "-q", "-j", "2")
    assert code == 0, err
    return (out / "runs.csv").read_bytes(), (out / "aggregate.json").read_bytes()


def test_write_gives_the_cli_bytes(cli, sweep_file, tmp_path):
    csv, agg = cli_outputs(cli, sweep_file, tmp_path / "cli")
    result = nt.sweep(sweep_file, jobs=2)
    result.write(tmp_path / "py")
    assert (tmp_path / "py" / "runs.csv").read_bytes() == csv
    assert (tmp_path / "py" / "aggregate.json").read_bytes() == agg
    assert (tmp_path / "py" / "sweep.yaml").read_text() == SMALL
    assert result.runs_csv.encode() == csv and result.aggregate_json.encode() == agg


def test_the_thread_count_changes_no_byte(sweep_file):
    one, two = nt.sweep(str(sweep_file), jobs=1), nt.sweep(sweep_file, jobs=2)
    assert one.runs_csv == two.runs_csv and one.jobs == 1 and two.jobs == 2


def test_rows_are_runs_csv_as_typed_columns(sweep_file):
    r = nt.sweep(sweep_file)
    header = r.runs_csv.splitlines()[0].split(",")
    assert list(r.rows) == header
    assert len(r) == r.plan.total_runs == 4
    assert r.rows["run"].dtype == np.int64 and list(r.rows["run"]) == [0, 1, 2, 3]
    assert r.rows["seed"].dtype == np.uint64
    assert r.rows["vehicle.trailers[*].hitch_offset"].dtype == np.float64
    assert r.rows["success"].dtype == np.float64  # a metric, whatever its values
    assert r.rows["error"].dtype == object and list(r.rows["error"]) == [""] * 4
    # Each number is the CSV cell read back exactly.
    cells = r.runs_csv.splitlines()[1].split(",")
    assert r.rows["final_error_norm"][0] == float(cells[header.index("final_error_norm")])
    assert r.aggregate == json.loads(r.aggregate_json)
    assert r.aggregate["runs_finished"] == 4 and r.plan.name == "small"
    assert r.plan.parameter_columns == header[4:7]


def test_a_dict_sweep_resolves_a_relative_base_against_the_current_directory(tmp_path,
                                                                           monkeypatch):
    base = tmp_path / "scenarios"
    base.mkdir()
    (base / "e1a.yaml").write_text(nt.builtin_scenarios()[0].yaml)
    monkeypatch.chdir(tmp_path)
    sweep = {"name": "from-dict", "base": "scenarios/e1a.yaml", "draws": 1,
             "grid": [{"path": "simulation.duration", "values": [0.2, 0.3]}]}
    r = nt.sweep(sweep)
    assert len(r) == 2 and list(r.rows["simulation.duration"]) == [0.2, 0.3]
    monkeypatch.chdir(base)
    with pytest.raises(nt.ScenarioError, match="scenarios/e1a.yaml"):
        nt.sweep(sweep)


def test_a_dict_sweep_runs_the_numbers_of_the_same_file(sweep_file):
    import yaml
    as_dict = yaml.safe_load(SMALL)
    by_file, by_dict = nt.sweep(sweep_file), nt.sweep(as_dict)
    # Only the fingerprint (a hash of the sweep's own text) may differ.
    assert by_file.runs_csv == by_dict.runs_csv


def test_write_refuses_to_replace_an_earlier_sweep(sweep_file, tmp_path):
    r = nt.sweep(sweep_file)
    r.write(tmp_path / "out")
    with pytest.raises(nt.OutputError, match="earlier sweep"):
        r.write(tmp_path / "out")
    r.write(tmp_path / "out", force=True)


def test_progress_is_reported_and_errors_in_it_stop_the_sweep(sweep_file):
    seen = []
    nt.sweep(sweep_file, progress=lambda done, total, s: seen.append((done, total)))
    assert seen and seen[-1] == (4, 4)

    def fail(done, total, seconds):
        raise RuntimeError("stop here")
    with pytest.raises(RuntimeError, match="stop here"):
        nt.sweep(sweep_file, progress=fail)


def test_batches_with_a_resume_directory_give_the_cli_bytes_and_resume(cli, sweep_file, tmp_path):
    """Without a client, resume_dir runs the sweep in batches on the thread pool and keeps the
    rows where `ntrailer sweep -o DIR` keeps them: a restart runs only the missing runs."""
    csv, agg = cli_outputs(cli, sweep_file, tmp_path / "cli")
    d = tmp_path / "resume"
    first = nt.sweep(sweep_file, batch=1, resume_dir=d, progress=False)
    assert first.runs_csv.encode() == csv and first.aggregate_json.encode() == agg
    assert first.resumed == 0
    assert (d / "runs.csv").read_bytes() == csv and (d / "aggregate.json").read_bytes() == agg
    # Keep the header and runs 0 and 2 only (as a checkpoint of an interrupted sweep could), and
    # mark it incomplete: the restart runs 1 and 3 and gives the same bytes.
    lines = csv.decode().splitlines(keepends=True)
    (d / "runs.csv").write_text(lines[0] + lines[1] + lines[3])
    (d / "aggregate.json").write_text(agg.decode().replace('"complete": true', '"complete": false'))
    seen = []
    again = nt.sweep(sweep_file, batch=1, resume_dir=d,
                     progress=lambda done, total, s: seen.append(done))
    assert again.resumed == 2 and seen == [3, 4]
    assert again.runs_csv.encode() == csv and (d / "aggregate.json").read_bytes() == agg
    # The CLI resumes what Python kept, and finds nothing left to run.
    code, out, err = run_cli(cli, "sweep", sweep_file, "-o", d, "--resume")
    assert code == 0 and "(4 resumed)" in out, err


def test_an_interrupted_batched_sweep_keeps_its_rows(sweep_file, tmp_path):
    d = tmp_path / "resume"

    def stop_after_two(done, total, seconds):
        if done == 2:
            raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        nt.sweep(sweep_file, batch=1, resume_dir=d, progress=stop_after_two)
    assert len((d / "runs.csv").read_text().splitlines()) == 1 + 2
    assert json.loads((d / "aggregate.json").read_text())["complete"] is False
    whole = nt.sweep(sweep_file, progress=False)
    again = nt.sweep(sweep_file, resume_dir=d, progress=False)
    assert again.resumed == 2 and again.runs_csv == whole.runs_csv
    assert again.aggregate_json == whole.aggregate_json


def test_a_resume_directory_of_another_sweep_is_refused(sweep_file, tmp_path):
    nt.sweep(sweep_file, resume_dir=tmp_path / "d", progress=False)
    other = tmp_path / "other.yaml"
    other.write_text(SMALL.replace("seed: 3", "seed: 4"))
    with pytest.raises(nt.ScenarioError, match=r"d: holds a different sweep \(its file or base "
                                               r"scenario changed\); pass --force to start over$"):
        nt.sweep(other, resume_dir=tmp_path / "d")


def test_client_is_the_second_positional_argument_and_batch_is_checked(sweep_file):
    import inspect
    params = list(inspect.signature(nt.sweep).parameters)
    assert params[:2] == ["sweep", "client"]
    assert nt.sweep(sweep_file, None).runs_csv == nt.sweep(sweep_file, client=None).runs_csv
    for bad in (0, -1, 2.5, True, 10**7):
        with pytest.raises(ValueError, match=r"^batch: must be an integer in \[1, 1000000\] "
                                             rf"\(got {bad!r}\)$"):
            nt.sweep(sweep_file, batch=bad)
    with pytest.raises(TypeError, match="^progress: must be a bool or a callable"):
        nt.sweep(sweep_file, progress=3)


def test_progress_true_is_silent_off_a_terminal(sweep_file, capfd):
    nt.sweep(sweep_file)  # progress=True by default
    nt.sweep(sweep_file, batch=2, resume_dir=None)
    assert capfd.readouterr().err == ""


def test_bad_sweeps_raise_scenario_errors(tmp_path):
    with pytest.raises(nt.ScenarioError, match="base: is required"):
        nt.sweep({"name": "x"})
    with pytest.raises(nt.ScenarioError, match="does not exist"):
        nt.sweep(tmp_path / "missing.yaml")
    with pytest.raises(TypeError, match="sweep: must be a sweep file path or a dict"):
        nt.sweep(3)


def test_a_shipped_sweep_of_a_path_on_the_testbed_gives_the_cli_bytes(cli, tmp_path):
    """The path with a cusp, camera noise, the estimator, drive lag and joint limits, swept over
    noise seeds: the module and the CLI write the same files."""
    source = os.environ["NTRAILER_SOURCE_DIR"]
    sweep_file = os.path.join(source, "scenarios", "sweeps", "bay-parking-testbed-seeds.yaml")
    csv, agg = cli_outputs(cli, sweep_file, tmp_path / "cli")
    result = nt.sweep(sweep_file, jobs=2)
    result.write(tmp_path / "py")
    assert (tmp_path / "py" / "runs.csv").read_bytes() == csv
    assert (tmp_path / "py" / "aggregate.json").read_bytes() == agg
    rows = result.rows
    assert len(rows["run"]) == 8 and len(set(rows["seed"].tolist())) == 8
    assert all(e == "" for e in rows["error"])
    assert np.isfinite(rows["final_error_norm"]).all() and (rows["max_abs_beta"] < 0.45).all()
