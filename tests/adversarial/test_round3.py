"""Round three of hostile inputs: the files the tool wrote itself and reads back (a shard's runs.csv
and shard.json, a checkpoint's runs.csv and aggregate.json), the data files a sweep's fingerprint
must cover, the messages of the newer commands, Python sweeps fed a wrong client result, and JSON
written with surrogate pairs. Each case states its outcome as test_adversarial.py's do (exit 0,
or exit 2 with one line holding `key`); none is expected to fail.

Environment: NTRAILER_BIN (the CLI), PYTHONPATH with the ntrailer package (ctest sets both).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import threading

import pytest

from test_adversarial import (BIN, HAVE_MODULE, PYTHON, TIMEOUT, Case, _limits, fifo, good_run,
                              python_module, scenario, symlink, write, yaml_text)

pytestmark = pytest.mark.skipif(not (BIN and os.access(BIN, os.X_OK)),
                                reason="NTRAILER_BIN does not name the built ntrailer tool")

LONG = "d" * 5000  # an argument far past the 200 bytes a message quotes

SWEEP = {"base": "base.yaml", "draws": 2,
         "grid": [{"path": "simulation.duration", "values": [0.2, 0.3]}]}


# ---- shards and a checkpoint to damage, made once --------------------------------------------
_lock = threading.Lock()
_made: dict = {}


def _samples_base(folder: str) -> None:
    """A tracking base that reads a CSV of samples, and the sweep over it, in `folder`."""
    ts = [0.1 * k for k in range(41)]
    write(folder, "data/samples.csv", "t,x,y,theta\n" + "".join(
        f"{t:.1f},{0.1 * t:.4f},0.0,0.0\n" for t in ts))
    base = scenario(**{"controller.task": "tracking",
                       "reference": {"trajectory": {"type": "samples",
                                                    "file": "data/samples.csv"}},
                       "initial.x": 0.0, "initial.y": 0.0, "initial.theta": 0.0})
    for k in ("eta", "w", "delta"):
        base["controller"].pop(k)
    write(folder, "base.yaml", yaml_text(base))
    write(folder, "sw.yaml", json.dumps(SWEEP))


def made(tmp) -> str:
    """tmp/w: the sweep's folder with shards s0, s1 and a whole sweep `whole` (its
    aggregate.json marked incomplete, so that --resume reads it back)."""
    with _lock:
        if "dir" not in _made:
            d = os.path.join(os.path.dirname(tmp), "round3-sweeps")
            if not os.path.isfile(os.path.join(d, "whole", "aggregate.json")):
                shutil.rmtree(d, ignore_errors=True)
                _samples_base(d)
                for k in (0, 1):
                    subprocess.run([BIN, "sweep", "sw.yaml", "-o", f"s{k}", "--shard", f"{k}/2",
                                    "-q", "-j", "1"], cwd=d, check=True, timeout=120)
                subprocess.run([BIN, "sweep", "sw.yaml", "-o", "whole", "-q", "-j", "1"], cwd=d,
                               check=True, timeout=120)
                agg = os.path.join(d, "whole", "aggregate.json")
                with open(agg) as f:
                    text = f.read().replace('"complete": true', '"complete": false')
                with open(agg, "w") as f:
                    f.write(text)
            _made["dir"] = d
    out = os.path.join(tmp, "w")
    shutil.copytree(_made["dir"], out, symlinks=True)
    return out


def edit(path, fn) -> None:
    with open(path) as f:
        text = f.read()
    with open(path, "w") as f:
        f.write(fn(text))


def edit_json(path, **changes) -> None:
    with open(path) as f:
        j = json.load(f)
    j.update(changes)
    with open(path, "w") as f:
        json.dump(j, f)


def no_hash(w, shard="s0") -> None:
    """shard.json as 0.2.0 wrote it (no runs_csv_hash): the rows themselves are then checked."""
    p = os.path.join(w, shard, "shard.json")
    with open(p) as f:
        j = json.load(f)
    j.pop("runs_csv_hash", None)
    with open(p, "w") as f:
        json.dump(j, f)


def flip_success(text: str) -> str:
    """The first row's success cell turned to the other flag."""
    header = text.splitlines()[0].split(",")
    at = header.index("success")
    cell = text.splitlines()[1].split(",")[at]
    return row_cell("success", "0" if cell == "1" else "1")(text)


def row_cell(column: str, value: str, line: int = 1):
    """runs.csv with the cell `column` of data line `line` replaced by `value`."""
    def fn(text):
        lines = text.splitlines(True)
        header = lines[0].rstrip("\n").split(",")
        cells = lines[line].rstrip("\n").split(",")
        cells[header.index(column)] = value
        lines[line] = ",".join(cells) + "\n"
        return "".join(lines)
    return fn


def merge(damage, *dirs) -> callable:
    def make(tmp):
        w = make_w = made(tmp)
        damage(make_w)
        return ["merge", *[os.path.join(w, d) for d in (dirs or ("s0", "s1"))], "-o",
                os.path.join(w, "merged"), "-q"]
    return make


def shard_row(column, value):
    def damage(w):
        no_hash(w)
        edit(os.path.join(w, "s0", "runs.csv"), row_cell(column, value))
    return damage


def resume(damage) -> callable:
    def make(tmp):
        w = made(tmp)
        damage(w)
        return ["sweep", os.path.join(w, "sw.yaml"), "-o", os.path.join(w, "whole"), "--resume",
                "-q", "-j", "1"]
    return make


def whole_row(column, value, line=1):
    return lambda w: edit(os.path.join(w, "whole", "runs.csv"), row_cell(column, value, line))


def replace(path_in_w, make_new):
    def damage(w):
        p = os.path.join(w, path_in_w)
        os.remove(p)
        make_new(os.path.dirname(p), os.path.basename(p))
    return damage


def to_fifo(d, name):
    fifo(d, name)


def to_dev_zero(d, name):
    symlink(d, name, "/dev/zero")


def to_text(text):
    return lambda d, name: write(d, name, text)


def append(path_in_w, text):
    def damage(w):
        with open(os.path.join(w, path_in_w), "a") as f:
            f.write(text)
    return damage


def duplicate_first_row(w):
    edit(os.path.join(w, "whole", "runs.csv"),
         lambda t: "".join(t.splitlines(True)[:2] + t.splitlines(True)[1:]))


def merged_same_as_whole(tmp, r):
    w = os.path.join(tmp, "w")
    for f in ("runs.csv",):
        with open(os.path.join(w, "merged", f)) as a, open(os.path.join(w, "whole", f)) as b:
            assert a.read() == b.read(), f"merged {f} differs from the unsharded sweep's"


def no_merge_output(tmp, r):
    assert not os.path.exists(os.path.join(tmp, "w", "merged")), "merge wrote despite refusing"


def reshard_after_edit(w):
    """The samples edited, then shard 1 run again: the two shards saw two versions."""
    append("data/samples.csv", "# edited\n")(w)
    subprocess.run([BIN, "sweep", "sw.yaml", "-o", "s1", "--shard", "1/2", "-q", "-j", "1", "-f"],
                   cwd=w, check=True, timeout=120)


def not_force_hint(tmp, r):
    assert b"--force to start over" not in r.stderr and b"pass --force" not in r.stderr, r.stderr


def quiet_plot(tmp, r):
    assert r.stdout == b"" and r.stderr == b"", (r.stdout, r.stderr)


def surrogate_scenario(name_escape: str) -> callable:
    def make(tmp):
        text = json.dumps(scenario(name="NAME")).replace('"NAME"', f'"{name_escape}"')
        return ["validate", write(tmp, "s.json", text)]
    return make


CASES = [
    # -- shard rows read back strictly and checked against the plan (shard.json without its
    #    runs.csv hash, as 0.2.0 wrote it, so that the rows themselves are read)
    Case("merge-row-group-not-the-plans", merge(shard_row("group", "1")), 2,
         "group: must be 0", check=no_merge_output),
    Case("merge-row-draw-not-the-plans", merge(shard_row("draw", "1")), 2, "draw: must be 0"),
    Case("merge-row-seed-not-the-plans", merge(shard_row("seed", "5")), 2, "seed: must be"),
    Case("merge-row-value-not-the-plans", merge(shard_row("simulation.duration", "0.25")), 2,
         "simulation.duration: must be '0.2'"),
    Case("merge-row-nan", merge(shard_row("final_error_norm", "nan")), 2,
         "final_error_norm: must be a finite number"),
    Case("merge-row-trailing-garbage", merge(shard_row("final_error_norm", "1.01garbage")), 2,
         "final_error_norm: must be a finite number"),
    Case("merge-row-run-out-of-range", merge(shard_row("run", "99")), 2, "run: must be"),
    Case("merge-row-success-contradicts", merge(lambda w: (no_hash(w), edit(
        os.path.join(w, "s0", "runs.csv"), lambda t: flip_success(t)))), 2, "success: must be"),
    Case("merge-row-flag-two", merge(shard_row("folded", "2")), 2, "folded: must be 0 or 1"),
    Case("merge-row-metric-in-invalid-row", merge(shard_row("error", "boom")), 2,
         "must be empty in the row of an invalid run"),
    Case("merge-row-optional-garbage", merge(shard_row("rms_position_error", "x")), 2,
         "rms_position_error: must be a finite number or empty"),
    Case("merge-row-leading-zero-run", merge(shard_row("run", "00")), 2, "run: must be"),
    Case("merge-runs-csv-edited", merge(lambda w: edit(
        os.path.join(w, "s0", "runs.csv"), row_cell("final_error_norm", "0.5"))), 2,
         "is not the runs.csv its shard wrote"),
    Case("merge-runs-csv-fifo", merge(replace("s0/runs.csv", to_fifo)), 2, "FIFO"),
    Case("merge-runs-csv-dev-zero", merge(lambda w: (no_hash(w), replace(
        "s0/runs.csv", to_dev_zero)(w))), 2, "character device"),
    Case("merge-runs-csv-blank-line", merge(lambda w: (no_hash(w), append(
        "s0/runs.csv", "\n")(w))), 2, "empty line"),
    Case("merge-runs-csv-open-quote", merge(lambda w: (no_hash(w), append(
        "s0/runs.csv", '"\n')(w))), 2, "quoted field"),
    # -- shard.json: bounded, typed, the shard count checked against the directories given
    Case("merge-shards-1e18-integer", merge(lambda w: edit_json(
        os.path.join(w, "s0", "shard.json"), shards=10 ** 18)), 2,
         "shard.json: shards: must be an integer in [1, 1000000]"),
    Case("merge-shards-1e18-float", merge(lambda w: edit_json(
        os.path.join(w, "s0", "shard.json"), shards=1e18)), 2, "shards: must be an integer"),
    Case("merge-shards-more-than-directories", merge(lambda w: [edit_json(
        os.path.join(w, s, "shard.json"), shards=1000000) for s in ("s0", "s1")]), 2,
         "shards missing"),
    Case("merge-complete-not-boolean", merge(lambda w: edit_json(
        os.path.join(w, "s0", "shard.json"), complete="yes")), 2,
         "complete: must be true or false"),
    Case("merge-fingerprint-not-string", merge(lambda w: edit_json(
        os.path.join(w, "s0", "shard.json"), fingerprint=5)), 2, "fingerprint: must be a string"),
    Case("merge-runs-total-not-the-plans", merge(lambda w: edit_json(
        os.path.join(w, "s0", "shard.json"), runs_total=8, runs_in_shard=4, runs_finished=4)), 2,
         "runs_total: must be 4"),
    Case("merge-shard-json-garbage", merge(replace("s0/shard.json", to_text("{garbage"))), 2,
         "not valid JSON; run that shard again", check=not_force_hint),
    Case("merge-shard-json-array", merge(replace("s0/shard.json", to_text("[1]"))), 2,
         "not a JSON object"),
    Case("merge-shard-json-fifo", merge(replace("s0/shard.json", to_fifo)), 2, "FIFO"),
    Case("merge-shard-json-dev-zero", merge(replace("s0/shard.json", to_dev_zero)), 2,
         "character device"),
    Case("merge-shard-json-huge", merge(replace("s0/shard.json", to_text(" " * (2 << 20)))), 2,
         "larger than"),
    Case("merge-sweep-yaml-fifo", merge(replace("s0/sweep.yaml", to_fifo)), 2, "FIFO"),
    # -- the fingerprint covers the data files
    Case("merge-samples-edited-between-shards", merge(reshard_after_edit), 2,
         "samples.csv changed between them"),
    Case("merge-samples-edited-after-shards", merge(lambda w: (edit_json(
        os.path.join(w, "s0", "shard.json"), directory=w), append("data/samples.csv",
                                                                  "# edited\n")(w))), 2,
         "samples.csv changed"),
    Case("merge-untouched-same-bytes", merge(lambda w: None), 0, check=merged_same_as_whole),
    Case("merge-shard-json-reformatted-same-bytes", merge(lambda w: [edit(
        os.path.join(w, s, "shard.json"), lambda t: json.dumps(json.loads(t), indent=7))
        for s in ("s0", "s1")]), 0, check=merged_same_as_whole),
    # -- a checkpoint read back by --resume
    Case("resume-row-nan", resume(whole_row("max_abs_beta", "nan")), 2,
         "max_abs_beta: must be a finite number"),
    Case("resume-row-garbage", resume(whole_row("final_e_x", "1.01garbage")), 2, "final_e_x"),
    Case("resume-row-group", resume(whole_row("group", "1")), 2, "group: must be 0"),
    Case("resume-row-seed", resume(whole_row("seed", "7")), 2, "seed: must be"),
    Case("resume-row-twice", resume(duplicate_first_row), 2, "is given twice"),
    Case("resume-row-short", resume(append("whole/runs.csv", "1,0,1\n")), 2, "fields, expected"),
    Case("resume-header-changed", resume(lambda w: edit(
        os.path.join(w, "whole", "runs.csv"), lambda t: t.replace("run,", "rn,", 1))), 2,
         "runs.csv:1:"),
    Case("resume-aggregate-fifo", resume(replace("whole/aggregate.json", to_fifo)), 1,
         "aggregate.json: is a FIFO; cannot be replaced"),
    # --resume writes into the directory it reads: the writer refuses a FIFO or a link in a result
    # file's place before the reader would, as an output that cannot be written (exit 1).
    Case("resume-aggregate-dev-zero", resume(replace("whole/aggregate.json", to_dev_zero)), 1,
         "aggregate.json: is a symbolic link; cannot be replaced"),
    Case("resume-runs-csv-fifo", resume(replace("whole/runs.csv", to_fifo)), 1,
         "runs.csv: is a FIFO; cannot be replaced"),
    Case("resume-runs-csv-dev-zero", resume(replace("whole/runs.csv", to_dev_zero)), 1,
         "runs.csv: is a symbolic link; cannot be replaced"),
    Case("resume-aggregate-garbage", resume(replace("whole/aggregate.json", to_text("nul"))), 2,
         "aggregate.json: is not valid JSON"),
    Case("resume-aggregate-fingerprint-number", resume(lambda w: edit_json(
        os.path.join(w, "whole", "aggregate.json"), fingerprint=12)), 2,
         "fingerprint: must be a string (got 12)"),
    Case("resume-samples-edited", resume(append("data/samples.csv", "# edited\n")), 2,
         "samples.csv changed"),
    Case("resume-untouched", resume(lambda w: None), 0),
    Case("resume-shard-json-garbage", lambda t: (lambda w: (
        replace("s0/shard.json", to_text("{"))(w),
        ["sweep", os.path.join(w, "sw.yaml"), "-o", os.path.join(w, "s0"), "--shard", "0/2",
         "--resume", "-q"])[1])(made(t)), 2, "shard.json: is not valid JSON"),
    Case("resume-shard-samples-edited", lambda t: (lambda w: (
        append("data/samples.csv", "# e\n")(w),
        ["sweep", os.path.join(w, "sw.yaml"), "-o", os.path.join(w, "s0"), "--shard", "0/2",
         "--resume", "-q"])[1])(made(t)), 2, "samples.csv changed"),
    # -- one line, arguments shortened to 200 bytes, on every command
    Case("show-name-newline", lambda t: ["show", "a\nb"], 2, "no built-in scenario 'a?b'"),
    Case("show-name-5000-bytes", lambda t: ["show", LONG], 2, "(5000 bytes)"),
    Case("new-from-newline", lambda t: ["new", os.path.join(t, "x.yaml"), "--from", "e\n1a"], 2,
         ""),
    Case("new-file-5000-bytes", lambda t: ["new", LONG + "/x.yaml", "--from", "e1a"], (1, 2),
         "bytes): cannot be "),
    Case("new-from-5000-bytes", lambda t: ["new", os.path.join(t, "x.yaml"), "--from", LONG], 2,
         ""),
    Case("plot-dir-newline", lambda t: ["plot", os.path.join(t, "a\nb")], 2, "a?b"),
    Case("plot-dir-5000-bytes", lambda t: ["plot", LONG], 2, ""),
    Case("merge-dir-5000-bytes", lambda t: ["merge", LONG, "-o", os.path.join(t, "m")], 2, ""),
    Case("merge-dir-newline", lambda t: ["merge", "a\nb", "-o", os.path.join(t, "m")], 2, "a?b"),
    Case("sweep-output-5000-bytes", lambda t: ["sweep", write(t, "sw.yaml", json.dumps(
        {"base": "e2a", "grid": [{"path": "simulation.duration", "values": [0.1]}]})), "-o",
        os.path.join(t, LONG), "-q"], (1, 2), ""),
    Case("sweep-file-5000-bytes", lambda t: ["sweep", LONG, "-o", os.path.join(t, "o")], 2, ""),
    Case("compare-5000-bytes", lambda t: ["compare", LONG, "-o", os.path.join(t, "c")], 2, ""),
    Case("validate-5000-bytes", lambda t: ["validate", LONG + ".yaml"], 2, ""),
    # -- plot -q prints nothing, also where HOME is not writable (matplotlib's config note)
    Case("plot-quiet-home-unwritable", lambda t: ["plot", good_run(t), "-q", "--format", "png",
                                                  "--no-animation"], 0, check=quiet_plot,
         env={"HOME": "/proc/nonexistent", "MPLCONFIGDIR": ""}),
    # -- a surrogate pair is a character; a lone surrogate is still refused
    Case("json-surrogate-pair-name", surrogate_scenario("tractor \\ud83d\\ude9c"), 0),
    Case("json-surrogate-pair-upper-hex", surrogate_scenario("\\uD83D\\uDE9C"), 0),
    Case("json-lone-high-surrogate", surrogate_scenario("a\\ud83d"), 2, "invalid unicode"),
    Case("json-lone-low-surrogate", surrogate_scenario("a\\ude9c b"), 2, "invalid unicode"),
    Case("json-reversed-pair", surrogate_scenario("\\ude9c\\ud83d"), 2, "invalid unicode"),
]

if HAVE_MODULE:
    CASES += [
        Case("py-compare-controllers-none", python_module(
            "nt.compare('e1a', controllers=[None])"), 2, ""),
        Case("py-compare-controllers-string", python_module(
            "nt.compare('e1a', controllers='nope')"), 2, "(got 'nope')"),
        Case("py-million-trailers", python_module(
            "d = nt.load_scenario('e1a').to_dict()\n"
            "d['vehicle']['trailers'] = d['vehicle']['trailers'] * 1000000\n"
            "nt.load_scenario(d)"), 2, "vehicle.trailers: must list at most 1000 trailers"),
        Case("py-huge-string-dict", python_module(
            "d = nt.load_scenario('e1a').to_dict(); d['description'] = 'x' * 50000000\n"
            "nt.load_scenario(d)"), 2, "larger than 1048576 bytes"),
        Case("py-surrogate-pair-json", python_module(
            "import json\nd = nt.load_scenario('e1a').to_dict(); d['name'] = 'tractor \\U0001F69C'\n"
            "assert nt.parse_scenario(json.dumps(d)).name == d['name']"), 0),
        Case("py-lone-surrogate-json", python_module(
            "nt.parse_scenario('{\"name\": \"a\\\\ud83d\"}')"), 2, "invalid unicode"),
    ]


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in CASES])
def test_round3(case: Case, tmp_path):
    tmp = str(tmp_path)
    built = case.setup(tmp)
    cmd = list(built) if isinstance(built, tuple) else [BIN, *built]
    env = dict(os.environ, **case.env)
    env = {k: v for k, v in env.items() if v != ""}
    try:
        r = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, env=env,
                           timeout=TIMEOUT, preexec_fn=_limits(case), cwd=tmp)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hang: no answer within the timeout ({case.id})")
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode >= 0, f"killed by signal {-r.returncode}: {err[-500:]}"
    assert "Traceback" not in err and "json.exception" not in err, err[-3000:]
    expected = case.exit if isinstance(case.exit, tuple) else (case.exit,)
    assert r.returncode in expected, f"exit {r.returncode}, expected {case.exit}: {err[-1000:]}"
    if r.returncode != 0:
        lines = err.splitlines()
        assert len(lines) == 1, f"{len(lines)} lines on stderr: {err[:2000]}"
        line = lines[0]
        assert len(line.encode()) < 1000, f"a {len(line)}-character message"
        assert LONG not in line, "a 5000-byte argument echoed whole"
        assert not re.search("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e]", line), line
        assert case.key in line, line
    if case.check:
        case.check(tmp, r)


# ---- Python sweeps: a client's wrong result never reaches the resume directory ----------------
class _WrongClient:
    """A real Dask client whose tasks compute other runs than submitted: `mode` "first" runs
    batch 0 for every batch (batch 0 returned twice), "short" drops each batch's last run."""

    def __init__(self, client, mode):
        self.client, self.mode, self.first = client, mode, None

    def nthreads(self):
        return self.client.nthreads()

    def cancel(self, futures):
        return self.client.cancel(futures)

    def submit(self, fn, *args, **kwargs):
        args = list(args)
        if self.first is None:
            self.first = args[-1]
        args[-1] = self.first if self.mode == "first" else args[-1][:-1]
        return self.client.submit(fn, *args, **kwargs)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    if not HAVE_MODULE:
        pytest.skip("the compiled module is not built")
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                       dashboard_address=None)
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


@pytest.mark.parametrize("mode", ["first", "short"])
def test_python_sweep_wrong_client_result(dask_client, mode, tmp_path):
    import ntrailer as nt

    sweep = {"base": "e2a", "draws": 3,
             "grid": [{"path": "simulation.duration", "values": [0.1, 0.2]}]}
    resume = tmp_path / "r"
    # A checkpoint from an earlier, interrupted sweep: the rows of runs 0 and 1.
    plan = nt.load_sweep(sweep)
    good = nt._ntrailer._sweep_batch(plan, [0, 1], 1)
    nt._ntrailer._sweep_checkpoint(plan, nt._ntrailer._sweep_source(sweep)[1], good, str(resume),
                                   False)
    before = {p.name: p.read_bytes() for p in resume.iterdir()}
    with pytest.raises(ValueError) as e:
        nt.sweep(sweep, _WrongClient(dask_client, mode), batch=2, resume_dir=str(resume),
                 progress=False)
    assert "batch" in str(e.value) and "\n" not in str(e.value), str(e.value)
    after = {p.name: p.read_bytes() for p in resume.iterdir()}
    assert after == before, "the resume directory changed after a wrong client result"
    # The same directory resumes with an honest client to the bytes of a plain sweep.
    result = nt.sweep(sweep, dask_client, batch=2, resume_dir=str(resume), progress=False)
    assert result.resumed == 2
    assert result.runs_csv == nt.sweep(sweep, jobs=1, progress=False).runs_csv


def test_python_checkpoint_refuses_wrong_rows(tmp_path):
    if not HAVE_MODULE:
        pytest.skip("the compiled module is not built")
    import ntrailer as nt

    sweep = {"base": "e2a", "draws": 2,
             "grid": [{"path": "simulation.duration", "values": [0.1]}]}
    plan = nt.load_sweep(sweep)
    text = nt._ntrailer._sweep_source(sweep)[1]
    rows = nt._ntrailer._sweep_batch(plan, [0, 1], 1)
    d = tmp_path / "r"
    for bad, key in ((rows + rows[:1], "given twice"),
                     ([rows[0].replace(",0.1,", ",0.15,", 1)], "simulation.duration"),
                     ([rows[0] + "x"], "")):
        with pytest.raises(ValueError, match=key):
            nt._ntrailer._sweep_checkpoint(plan, text, bad, str(d), False)
        assert not d.exists(), "a refused checkpoint wrote"
    with pytest.raises(ValueError, match="must be 1"):
        nt._ntrailer._sweep_check_batch(plan, [1], rows[:1], "batch 0")


def test_at_least_60_cases():
    assert len(CASES) >= 60
    assert len({c.id for c in CASES}) == len(CASES)
