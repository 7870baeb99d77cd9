"""Run directories the plots cannot use: every one is refused with one line, "error: <file>:
<reason>", and exit 2 (1 when the output cannot be written), never a traceback, a hang or a
half-written figure. One table per file; each row is a class of damage, applied to a copy of a
real run (e1a)."""

import json
import os
import shutil
import stat
import subprocess

import pytest

from ntrailer.plot.__main__ import main
from ntrailer.plot.run_data import RunDirError, load_run

from plot_runs import ntrailer_bin

CSV = "trajectory.csv"
JSON = "summary.json"


@pytest.fixture
def run_copy(tmp_path, runs_dir):
    """A fresh copy of the e1a run directory."""
    d = tmp_path / "run"
    d.mkdir()
    for f in (CSV, JSON):
        shutil.copy(os.path.join(runs_dir, "e1a", f), d / f)
    return d


def _csv_lines(d):
    return (d / CSV).read_text().splitlines(keepends=True)


def _set_cell(d, row, col_name, value):
    lines = _csv_lines(d)
    header = lines[0].rstrip("\n").split(",")
    cells = lines[row].rstrip("\n").split(",")
    cells[header.index(col_name)] = value
    lines[row] = ",".join(cells) + "\n"
    (d / CSV).write_text("".join(lines))


def _edit_json(d, edit):
    s = json.loads((d / JSON).read_text())
    edit(s)
    (d / JSON).write_text(json.dumps(s))


def _replace(d, name, target):
    os.remove(d / name)
    target(d / name)


# (id, damage(d), file named, words of the reason)
CSV_DAMAGE = [
    ("binary", lambda d: (d / CSV).write_bytes(bytes(range(256)) * 40), CSV, "is binary"),
    ("invalid-utf8", lambda d: (d / CSV).write_bytes(b"t,x\xff\n1,2\n"), CSV, "not UTF-8"),
    ("surrogate", lambda d: (d / CSV).write_bytes((d / CSV).read_bytes() + b"\xed\xa0\x80\n"),
     CSV, "not UTF-8"),
    ("truncated-mid-row", lambda d: (d / CSV).write_bytes((d / CSV).read_bytes()[:5000]), CSV,
     "truncated"),
    ("truncated-mid-header", lambda d: (d / CSV).write_bytes((d / CSV).read_bytes()[:7]), CSV,
     "truncated"),
    ("empty", lambda d: (d / CSV).write_bytes(b""), CSV, "is empty"),
    ("header-only", lambda d: (d / CSV).write_text(_csv_lines(d)[0]), CSV, "holds no rows"),
    ("nan-cell", lambda d: _set_cell(d, 5, "x_N", "nan"), CSV, "line 6: x_N is not a finite"),
    ("inf-cell", lambda d: _set_cell(d, 2, "beta_1", "-inf"), CSV, "line 3: beta_1 is not a fi"),
    ("overflowing-cell", lambda d: _set_cell(d, 3, "t", "1e999"), CSV, "line 4: t is not a fi"),
    ("word-cell", lambda d: _set_cell(d, 4, "v_0", "fast"), CSV, "malformed row"),
    ("10MB-cell", lambda d: _set_cell(d, 4, "v_0", "9" * (10 << 20)), CSV, "line 5"),
    ("10MB-word", lambda d: _set_cell(d, 4, "v_0", "x" * (10 << 20)), CSV, "malformed row"),
    ("extra-cell", lambda d: _set_cell(d, 2, "t", "0,0"), CSV, "line 3: has"),
    ("missing-cell", lambda d: (d / CSV).write_text(
        "".join(_csv_lines(d)[:3]) + "0,1\n"), CSV, "line 4: has 2 cells"),
    ("blank-line", lambda d: (d / CSV).write_text(
        "".join(_csv_lines(d)[:3]) + "\n" + "".join(_csv_lines(d)[3:])), CSV, "line 4: has 1"),
    ("unknown-status", lambda d: _set_cell(d, 2, "status", "exploded\x1b[31m"), CSV,
     "status must be one of"),
    ("no-status-column", lambda d: (d / CSV).write_text("t,x\n0,1\n"), CSV, "not an ntrailer"),
    ("missing-column", lambda d: (d / CSV).write_text(
        "".join(ln.replace("beta_1,", "b1,", 1) for ln in _csv_lines(d))), CSV,
     "lacks the column 'beta_1'"),
    ("duplicate-column", lambda d: (d / CSV).write_text(
        "".join([_csv_lines(d)[0].replace("x_r,", "x_N,", 1)] + _csv_lines(d)[1:])), CSV,
     "must be unique"),
    ("time-goes-back", lambda d: _set_cell(d, 3, "t", "-5"), CSV, "line 4: t must increase"),
    ("directory", lambda d: _replace(d, CSV, os.mkdir), CSV, "is a directory, not a file"),
    ("fifo", lambda d: _replace(d, CSV, os.mkfifo), CSV, "is a FIFO, not a file"),
    ("dev-zero", lambda d: _replace(d, CSV, lambda p: os.symlink("/dev/zero", p)), CSV,
     "is a character device"),
    ("symlink-loop", lambda d: _replace(d, CSV, lambda p: os.symlink(p, p)), CSV, "cannot be read"),
    ("sparse-3GiB", lambda d: os.truncate(d / CSV, 3 << 30), CSV, "is larger than"),
]

JSON_DAMAGE = [
    ("not-json", lambda d: (d / JSON).write_text("{oops"), JSON, "is not valid JSON"),
    ("truncated", lambda d: (d / JSON).write_bytes((d / JSON).read_bytes()[:100]), JSON,
     "is not valid JSON"),
    ("binary", lambda d: (d / JSON).write_bytes(b"\x00\x01\x02"), JSON, "is binary"),
    ("invalid-utf8", lambda d: (d / JSON).write_bytes(b'{"name": "\xc0\xaf"}'), JSON,
     "not UTF-8"),
    ("array", lambda d: (d / JSON).write_text("[]"), JSON, "must hold a JSON object"),
    ("null", lambda d: (d / JSON).write_text("null"), JSON, "must hold a JSON object"),
    ("NaN-literal", lambda d: (d / JSON).write_text(
        (d / JSON).read_text().replace('"sigma": 1.0', '"sigma": NaN', 1)), JSON,
     "NaN is not a number JSON allows"),
    ("1e999", lambda d: (d / JSON).write_text(
        (d / JSON).read_text().replace('"sigma": 1.0', '"sigma": 1e999', 1)), JSON,
     "out of range"),
    ("deep-nesting", lambda d: (d / JSON).write_text("[" * 100000 + "]" * 100000), JSON,
     "nested too deeply"),
    ("5000-digit-int", lambda d: _edit_json(d, lambda s: s.update(trailers=None)) or
     (d / JSON).write_text((d / JSON).read_text().replace('"trailers": null', '"trailers": ' +
                                                           "9" * 5000)), JSON, "not valid JSON"),
    ("name-number", lambda d: _edit_json(d, lambda s: s.update(name=5)), JSON, "name: must be"),
    ("task-unknown", lambda d: _edit_json(d, lambda s: s.update(task="<b>")), JSON, "task:"),
    ("folding-string", lambda d: _edit_json(d, lambda s: s.update(folding_angle="x")), JSON,
     "folding_angle: must be a finite number"),
    ("bound-object", lambda d: _edit_json(d, lambda s: s.update(convergence_bound={})), JSON,
     "convergence_bound"),
    ("limit-string", lambda d: _edit_json(d, lambda s: s.update(omega_0_max="1")), JSON,
     "omega_0_max"),
    ("reversals-negative", lambda d: _edit_json(d, lambda s: s.update(tractor_reversals=-1)),
     JSON, "tractor_reversals"),
    ("set-point-partial", lambda d: _edit_json(
        d, lambda s: s["scenario"].update(reference={"set_point": {"x": 1}})), JSON,
     "scenario.reference.set_point"),
    ("no-vehicle", lambda d: _edit_json(d, lambda s: s["scenario"].pop("vehicle")), JSON,
     "lacks the vehicle parameters"),
    ("wheel-radius-zero", lambda d: _edit_json(
        d, lambda s: s["scenario"]["vehicle"]["tractor"].update(wheel_radius=0)), JSON,
     "must be > 0"),
    ("trailer-length-string", lambda d: _edit_json(
        d, lambda s: s["scenario"]["vehicle"]["trailers"][0].update(length="1")), JSON,
     "finite numbers"),
    ("more-trailers-than-columns", lambda d: _edit_json(
        d, lambda s: s["scenario"]["vehicle"]["trailers"].extend(
            s["scenario"]["vehicle"]["trailers"] * 3)), CSV,
     "lacks the column"),
    ("directory", lambda d: _replace(d, JSON, os.mkdir), JSON, "is a directory"),
    ("fifo", lambda d: _replace(d, JSON, os.mkfifo), JSON, "is a FIFO"),
]


def _check_one_line(err, file, reason):
    lines = err.splitlines()
    assert len(lines) == 1, err[:2000]
    assert lines[0].startswith(f"error: {file}: "), lines[0][:300]
    assert reason in lines[0], lines[0][:300]
    assert len(lines[0]) < 800
    assert all(c >= " " and not "\x7f" <= c <= "\x9f" for c in lines[0])


@pytest.mark.parametrize("case", CSV_DAMAGE + JSON_DAMAGE,
                         ids=[f"csv-{c[0]}" for c in CSV_DAMAGE] +
                             [f"json-{c[0]}" for c in JSON_DAMAGE])
def test_damaged_run_is_one_line_and_exit_2(run_copy, capsys, case):
    _, damage, file, reason = case
    damage(run_copy)
    assert main([str(run_copy), "--format", "png"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    _check_one_line(captured.err, run_copy / file, reason)
    assert not [p for p in os.listdir(run_copy) if p.endswith((".png", ".html", ".partial"))]


def test_load_run_raises_only_run_dir_error(run_copy):
    _set_cell(run_copy, 7, "e_x", "nan")
    with pytest.raises(RunDirError, match=r"line 8: e_x is not a finite number \(got nan\)"):
        load_run(str(run_copy))


def test_crlf_and_an_untouched_copy_still_plot(run_copy, capsys):
    # Not damage: line ends from another system, and the run itself.
    (run_copy / CSV).write_bytes((run_copy / CSV).read_bytes().replace(b"\n", b"\r\n"))
    run = load_run(str(run_copy))
    assert len(run) > 10 and run.status[0] == "ok"
    assert main([str(run_copy), "--format", "png", "--no-animation", "-q"]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("option", [["--dpi", "nan"], ["--dpi", "1e9"], ["--dpi", "inf"],
                                    ["--snapshots", "-1"], ["--snapshots", "1e9"],
                                    ["--snapshots", "99999999999999999999"]])
def test_numeric_options_are_bounded(run_copy, capsys, option):
    assert main([str(run_copy), *option]) == 2
    err = capsys.readouterr().err
    assert "must be a" in err and "number in" in err
    assert not [p for p in os.listdir(run_copy) if p.endswith((".png", ".svg"))]


def test_unwritable_output_is_one_line_and_exit_1(run_copy, tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert main([str(run_copy), "-o", str(tmp_path / "file" / "out"), "--format", "png"]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and "cannot be written" in err


@pytest.mark.parametrize("case", [c for c in CSV_DAMAGE if c[0] in
                                  ("binary", "truncated-mid-row", "nan-cell", "fifo")] +
                         [c for c in JSON_DAMAGE if c[0] in ("not-json", "deep-nesting")],
                         ids=lambda c: c[0])
def test_ntrailer_plot_cli_is_one_line_and_exit_2(run_copy, case):
    """The same through `ntrailer plot` (the C++ shell, then the renderer)."""
    _, damage, file, reason = case
    damage(run_copy)
    r = subprocess.run([ntrailer_bin(), "plot", str(run_copy)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2, r.stderr[-2000:]
    assert "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr[-2000:]
    assert file in lines[0]
    mode = os.stat(run_copy).st_mode
    assert stat.S_ISDIR(mode)
