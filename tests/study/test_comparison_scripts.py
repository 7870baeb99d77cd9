"""The comparison study's scripts on fixture data: the report generator (scripts/
comparison_report.py) and the tuning scorer (scripts/comparison_tune.py). The study itself runs
in comparison_study_smoke.sh; these check the arithmetic and the refusals without a compare run.
"""

import csv
import json
import math
import pathlib
import subprocess
import sys

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(SOURCE / "scripts"))

import comparison_report as report  # noqa: E402
import comparison_tune as tune  # noqa: E402

PY = "/usr/bin/python3"


def write_csv(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)


def test_quantile_interpolates_between_order_statistics():
    # [1, 2, 3, 4]: h = 3 q; q = 0.5 -> between the 2nd and 3rd: 2.5; q = 0.95 -> 3 + 0.85 = 3.85
    assert report.quantile([4, 1, 3, 2], 0.5) == pytest.approx(2.5)
    assert report.quantile([4, 1, 3, 2], 0.95) == pytest.approx(3.85)
    assert report.quantile([], 0.5) is None


def row(sc, ctl, seed, success=1, conv="5", rms="0.001", sat="0.1", **extra):
    r = {"scenario": sc, "controller": ctl, "seed": seed, "success": success,
         "convergence_time": conv, "rms_position_error": rms, "max_position_error": "0.004",
         "max_abs_beta": "0.5", "joint_limit_violations": "0", "saturation_fraction": sat,
         "omega_0_variation": "2.0", "status": "", "reason": ""}
    r.update(extra)
    return r


def test_aggregate_counts_success_and_keeps_failed_runs_out_of_the_errors():
    # Three seeds, one failed with a huge error: success 2/3; the error mean over the two
    # successful runs only, (1 + 3) / 2 = 2 mm; saturation over all three, (0.1 + 0.2 + 0.6) / 3.
    rows = [row("n1-eight", "vfo", 0, rms="0.001", sat="0.1"),
            row("n1-eight", "vfo", 1, rms="0.003", sat="0.2"),
            row("n1-eight", "vfo", 2, success=0, conv="", rms="0.9", sat="0.6")]
    a = report.aggregate(rows, "")[("n1-eight", "vfo")]
    assert a["runs"] == 3 and a["success"] == pytest.approx(2 / 3)
    assert a["rms_mean"] == pytest.approx(0.002)
    assert a["saturation"] == pytest.approx(0.3)
    assert a["conv_p50"] == pytest.approx(5.0)


def test_refused_rows_and_suffixes_become_their_own_entries():
    rows = [row("n1-parking", "lqr", 0, status="refused", reason="set-point: Brockett"),
            row("n1-parking", "vfo", 0)]
    agg = report.aggregate(rows, "@40ms")
    assert agg[("n1-parking", "lqr@40ms")]["refused"]
    assert agg[("n1-parking", "lqr@40ms")]["refusal"] == "set-point: Brockett"
    assert not agg[("n1-parking", "vfo@40ms")]["refused"]


def test_step_times_read_lists_and_nested_maps_in_seconds_or_microseconds():
    t = report.step_times({"runs": [{"scenario": "a", "controller": "vfo", "p50": 1e-5,
                                     "p99": 2e-5, "max": 3e-5}],
                           "b": {"nmpc": {"p50_us": 4000, "p99_us": 9000, "max_us": 12000}}})
    assert t[("a", "vfo")] == {"p50": 1e-5, "p99": 2e-5, "max": 3e-5}
    assert t[("b", "nmpc")]["p99"] == pytest.approx(9e-3)


def make_study(tmp_path, nan=False):
    fast = tmp_path / "fast"
    rows = [row("n1-eight", c, s, rms=str(0.001 * (1 + s) * (2 if c == "lqr" else 1)))
            for c in ("vfo", "lqr") for s in range(2)]
    rows += [row("n1-parking", "vfo", s) for s in range(2)]
    rows += [row("n1-parking", "lqr", s, status="refused", reason="no set-point") for s in range(2)]
    if nan:
        rows[0]["convergence_time"] = "nan"
    write_csv(fast / "comparison.csv", rows)
    (fast / "timing.json").write_text(json.dumps(
        {"n1-eight": {"vfo": {"p50": 2e-6, "p99": 5e-6, "max": 1e-5},
                      "lqr": {"p50": 1e-5, "p99": 2e-5, "max": 4e-5}},
         "n1-parking": {"vfo": {"p50": 1e-6, "p99": 3e-6, "max": 8e-6}}}))
    meta = tmp_path / "meta.json"
    meta.write_text(json.dumps({"fields": {"mode": "smoke"}}))
    template = tmp_path / "t.md"
    template.write_text("# T\n\n{{mode}}\n\n## Results\n\n{{results}}\n\n## CPU\n\n{{cpu_table}}\n"
                        "\n## Wins\n\n{{verdicts}}\n")
    return fast, meta, template


def test_report_fills_every_field_and_says_who_wins(tmp_path):
    fast, meta, template = make_study(tmp_path)
    out = tmp_path / "page.md"
    assert report.main([str(fast), "--meta", str(meta), "--template", str(template),
                        "-o", str(out)]) == 0
    text = out.read_text()
    assert "{{" not in text and "nan" not in text.lower()
    assert "### N = 1" in text
    # n1-eight: VFO's mean RMS (1 + 2) / 2 = 1.5 mm, LQR's twice that: 3 mm.
    assert "- `n1-eight`: VFO wins on RMS error against lqr (1.5 vs 3 mm)." in text
    assert "- `n1-parking`: lqr refuses the task." in text
    assert "| lqr | refused: no set-point |" in text
    # CPU, as written in timing.json (s) times 1e6: VFO's p50 of 2 and 1 us over its two
    # scenarios (median 1.5, range 1 to 2), worst p99 5, worst max 10; LQR's one scenario.
    assert "| vfo | 2 | 1.5 | 1 to 2 | 5 | 10 |" in text
    assert "| lqr | 1 | 10 | 10 | 20 | 40 |" in text


def test_report_refuses_a_template_field_without_a_value(tmp_path):
    fast, meta, template = make_study(tmp_path)
    template.write_text("{{nothing}}\n")
    with pytest.raises(SystemExit, match=r"no value for \{\{nothing\}\}"):
        report.main([str(fast), "--meta", str(meta), "--template", str(template),
                     "-o", str(tmp_path / "p.md")])


def test_report_never_writes_nan(tmp_path):
    # A non-finite cell in comparison.csv is treated as missing: the table shows '-'.
    fast, meta, template = make_study(tmp_path, nan=True)
    out = tmp_path / "page.md"
    report.main([str(fast), "--meta", str(meta), "--template", str(template), "-o", str(out)])
    assert "nan" not in out.read_text().lower()


def sweep_rows(values, outcomes):
    """runs.csv rows as `ntrailer sweep` writes them: grid columns between seed and success."""
    rows = []
    run = 0
    for g, (v, outs) in enumerate(zip(values, outcomes)):
        for d, (ok, fig, sat) in enumerate(outs):
            rows.append({"run": run, "group": g, "draw": d, "seed": 7 + d,
                         "controller.type": "lqr", "controller.lqr.q_position": v,
                         "success": ok, "converged": ok, "convergence_time": fig,
                         "rms_position_error": fig, "saturation_fraction": sat, "error": ""})
            run += 1
    return rows


def test_tuning_score_is_success_then_geometric_mean_then_saturation(tmp_path):
    # Point 0: 3/4 successes. Points 1 and 2: 4/4; errors (1, 4) and (2, 2) on the two scenarios
    # have the same geometric mean, 2, so saturation decides: point 2 (0.1) over point 1 (0.3).
    values = ["10", "20", "40"]
    write_csv(tmp_path / "lqr-ellipse" / "runs.csv", sweep_rows(values, [
        [(1, "0.1", "0"), (0, "", "0")], [(1, "1", "0.3"), (1, "1", "0.3")],
        [(1, "2", "0.1"), (1, "2", "0.1")]]))
    write_csv(tmp_path / "lqr-path" / "runs.csv", sweep_rows(values, [
        [(1, "0.1", "0"), (1, "0.1", "0")], [(1, "4", "0.3"), (1, "4", "0.3")],
        [(1, "2", "0.1"), (1, "2", "0.1")]]))
    res = tune.score_controller(tmp_path, "lqr")
    assert [p["successes"] for p in res["table"]] == [3, 4, 4]
    assert res["table"][1]["geomean"] == pytest.approx(2.0)
    assert res["table"][2]["geomean"] == pytest.approx(2.0)
    assert res["best"]["group"] == 2
    assert tune.tuned_values(res) == {"q_position": 40}


def test_tuning_apply_replaces_the_block_and_keeps_other_keys(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("controller:\n  task: tracking\n  k_a: 2.0\n  k_p: 1.0\n"
                 "  lqr: {q_position: 20, r_v: 1}\n")
    tune.apply(f, {"vfo": {"k_p": 2.0, "k_a": 1.0}, "lqr": {"q_position": 40.0}})
    assert f.read_text() == ("controller:\n  task: tracking\n  k_a: 1.0\n  k_p: 2.0\n"
                             "  lqr: {q_position: 40.0, r_v: 1}\n")


def test_tuning_apply_opens_a_block_where_there_is_none_and_refuses_a_file_without_controller(
        tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("name: s\ncontroller:\n  k_a: 2.0\n  k_p: 1.0\n")
    tune.apply(f, {"nmpc": {"q_position": 10}})
    assert f.read_text() == "name: s\ncontroller:\n  nmpc: {q_position: 10}\n  k_a: 2.0\n  k_p: 1.0\n"
    g = tmp_path / "g.yaml"
    g.write_text("name: g\n")
    with pytest.raises(SystemExit, match=r"no controller section to set controller.nmpc in"):
        tune.apply(g, {"nmpc": {"q_position": 10}})


def test_tuning_keeps_a_condition_of_the_grid_out_of_the_tuned_block():
    res = {"best": {"values": {"simulation.control_period": "0.04",
                               "controller.nmpc.q_position": "30.0",
                               "controller.nmpc.r_omega|controller.nmpc.r_v": "0.03"}}}
    assert tune.tuned_values(res) == {"q_position": 30.0, "r_omega": 0.03, "r_v": 0.03}


@pytest.mark.parametrize("args, message", [
    (["--seeds", "0", "o"], "comparison-study.sh: --seeds: must be a positive integer (got 0)"),
    (["--nmpc-seeds", "x", "o"],
     "comparison-study.sh: --nmpc-seeds: must be a positive integer (got x)"),
    (["--nmpc-period", "-1", "o"],
     "comparison-study.sh: --nmpc-period: must be a number > 0 [s] (got -1)"),
    (["--bogus", "o"], "comparison-study.sh: unknown option --bogus"),
    (["--smoke", "--without-nmpc", "o"],
     "comparison-study.sh: --without-nmpc applies to the full study only"),
    ([], "comparison-study.sh: OUT is required"),
    (["a", "b"], "comparison-study.sh: one OUT only (got a and b)"),
])
def test_study_script_refuses_bad_options(args, message):
    p = subprocess.run(["bash", str(SOURCE / "scripts" / "comparison-study.sh"), *args],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert p.stderr.strip() == message


def test_a_sweep_directory_reads_as_the_vfo_rows_of_its_scenario(tmp_path):
    # `ntrailer sweep` writes runs.csv without scenario and controller columns: the directory's
    # name is the scenario, the controller VFO; 1 of 2 draws succeeded.
    d = tmp_path / "n3-eight"
    write_csv(d / "runs.csv", [
        {"run": 0, "seed": 5, "success": 1, "convergence_time": 2, "rms_position_error": 0.001,
         "saturation_fraction": 0.1, "error": ""},
        {"run": 1, "seed": 6, "success": 0, "convergence_time": "", "rms_position_error": 0.5,
         "saturation_fraction": 0.3, "error": ""}])
    rows, timing, suffix = report.read_runs(str(d))
    a = report.aggregate(rows, suffix)[("n3-eight", "vfo")]
    assert a["runs"] == 2 and a["success"] == pytest.approx(0.5)
    assert a["rms_mean"] == pytest.approx(0.001)
    assert timing == {}


def test_compare_columns_refused_reason_and_rms_error_are_read():
    # ntrailer compare writes the refusal's reason into `refused` (empty for a run) and the
    # errors as rms_error / max_error [m]: 2 mm and 5 mm read as such.
    rows = [{"scenario": "n1-parking", "controller": "lqr", "seed_index": 0, "seed": 1,
             "refused": "lqr cannot hold a set-point (Brockett)", "success": "", "rms_error": ""},
            {"scenario": "n1-eight", "controller": "lqr", "seed_index": 0, "seed": 1,
             "refused": "", "success": "1", "rms_error": "0.002", "max_error": "0.005",
             "saturation_fraction": "0"}]
    agg = report.aggregate(rows, "")
    assert agg[("n1-parking", "lqr")]["refused"]
    assert agg[("n1-parking", "lqr")]["refusal"] == "lqr cannot hold a set-point (Brockett)"
    ran = agg[("n1-eight", "lqr")]
    assert not ran["refused"] and ran["success"] == 1
    assert ran["rms_mean"] == pytest.approx(0.002) and ran["max_err"] == pytest.approx(0.005)


def test_a_paths_axis_sets_every_key_it_names(tmp_path):
    # runs.csv names an axis of `paths: [a, b]` as `a|b`; the chosen value goes to both keys,
    # and the report's table shows the axis as `a = b`, not as two cells.
    rows = [{"run": 0, "group": 0, "draw": 0, "seed": 1, "controller.lqr.r_omega|controller.lqr.r_v": "0.3",
             "success": 1, "rms_position_error": 0.01, "saturation_fraction": 0, "error": ""}]
    write_csv(tmp_path / "lqr-path" / "runs.csv", rows)
    res = tune.score_controller(tmp_path, "lqr")
    assert tune.tuned_values(res) == {"r_omega": 0.3, "r_v": 0.3}
    tune.write_report(tmp_path, {"lqr": res})
    assert "| controller.lqr.r_omega = controller.lqr.r_v | successes |" in (
        tmp_path / "tuning.md").read_text()
