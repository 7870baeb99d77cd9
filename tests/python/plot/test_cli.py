"""`ntrailer plot` and `simulate --plot` through the built tool, and `python -m ntrailer.plot`."""

import os
import shutil
import subprocess

import pytest

from ntrailer.plot.__main__ import main
from ntrailer.plot.run_data import RunDirError, load_run

from plot_runs import ntrailer_bin


def run_tool(*args):
    return subprocess.run([ntrailer_bin(), *args], capture_output=True, text=True, timeout=120)


def test_plot_of_a_missing_directory_is_one_line_and_exit_2(tmp_path):
    r = run_tool("plot", str(tmp_path / "nowhere"))
    assert r.returncode == 2
    assert r.stderr == f"ntrailer: {tmp_path / 'nowhere'}: not a run directory (no such directory)\n"


def test_plot_of_a_directory_without_the_csv_names_it(tmp_path, runs_dir):
    shutil.copy(os.path.join(runs_dir, "e1a", "summary.json"), tmp_path)
    r = run_tool("plot", str(tmp_path))
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1
    assert "trajectory.csv: missing" in r.stderr
    assert not list(tmp_path.glob("*.png"))


def test_plot_rejects_an_unknown_format(tmp_path):
    r = run_tool("plot", str(tmp_path), "--format", "png,gif")
    assert r.returncode == 2
    assert "gif" in r.stderr


def test_plot_png_only_without_animation(tmp_path, runs_dir):
    for f in ("trajectory.csv", "summary.json"):
        shutil.copy(os.path.join(runs_dir, "e1b", f), tmp_path)
    r = run_tool("plot", str(tmp_path), "--no-animation", "--format", "png")
    assert r.returncode == 0, r.stderr
    made = sorted(p.name for p in tmp_path.iterdir())
    assert made == ["summary.json", "task_space.png", "time_plots.png", "trajectory.csv"]
    assert f"wrote {tmp_path}/task_space.png" in r.stdout


def test_simulate_plot_makes_everything_in_one_go(tmp_path):
    out = tmp_path / "e3"
    r = run_tool("simulate", "e3", "-o", str(out), "--plot")
    assert r.returncode == 0, r.stderr
    for f in ("trajectory.csv", "summary.json", "task_space.png", "task_space.svg",
              "time_plots.png", "time_plots.svg", "animation.html"):
        assert (out / f).is_file(), f
    # the closing lines say where the figures and the animation are
    assert r.stdout.rstrip().splitlines()[-1].startswith(f"  open {out}/animation.html")


def test_module_main_exit_codes(tmp_path, capsys):
    assert main([str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trajectory.csv: missing" in err
    assert main([str(tmp_path), "--format", "tiff"]) == 2
    with pytest.raises(RunDirError, match="summary.json: missing"):
        (tmp_path / "trajectory.csv").write_text("t,status\n0,ok\n")
        load_run(str(tmp_path))
