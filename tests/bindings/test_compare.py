"""ntrailer.compare against `ntrailer compare`: the same comparison.csv bytes, refusals as rows,
the controller list checked with the CLI's messages, a sweep over controller.type."""
import pytest

import ntrailer as nt
from conftest import run_cli


def short(task="tracking", seed=None):
    """A 1 s scenario (tracking a circle, or parking at a set-point), with camera noise when a
    seed is given."""
    d = nt.load_scenario("e4" if task == "tracking" else "e2a").to_dict()
    d["name"] = f"short-{task}"
    d["simulation"]["duration"] = 1.0
    d["simulation"]["substeps"] = 2
    if "settling_time" in d["summary"]:
        del d["summary"]["settling_time"]
    if seed is not None:
        d["seed"] = seed
        d["sensors"]["vision"].update(enabled=True, position_noise=0.003)
    return d


def test_rows_match_the_command(cli, tmp_path):
    scenarios = [short("tracking", seed=5), short("set_point")]
    for s in scenarios:
        (tmp_path / f"{s['name']}.yaml").write_text(nt.load_scenario(s).to_yaml())
    rows = nt.compare(scenarios, controllers=["vfo", "lqr"], seeds=2, out_dir=tmp_path / "py")
    code, _, err = run_cli(cli, "compare", "-o", tmp_path / "cli", "--no-figures", "--seeds", 2,
                           "--controllers", "vfo,lqr", *(tmp_path / f"{s['name']}.yaml"
                                                         for s in scenarios))
    assert code == 0, err
    assert (tmp_path / "py" / "comparison.csv").read_bytes() == \
        (tmp_path / "cli" / "comparison.csv").read_bytes()
    # 2 seeds x 2 controllers for the noisy scenario, 1 x 2 for the noiseless one.
    assert len(rows) == 6
    assert [r["controller"] for r in rows[:2]] == [nt.ControllerType.vfo, nt.ControllerType.vfo]
    refused = [r for r in rows if r["scenario"] == "short-set_point" and r["controller"] == nt.ControllerType.lqr]
    assert refused[0]["refused"].startswith("controller.type: lqr cannot do the set-point task")
    assert rows[0]["refused"] is None and rows[0]["seed"] == 5
    assert rows[0]["seed"] == rows[2]["seed"]  # common random numbers: vfo and lqr, seed 0


def test_the_controller_list_and_the_seeds_are_checked():
    s = [short("set_point")]
    with pytest.raises(nt.ScenarioError,
                       match=r"^controllers: must name each controller once \(got 'vfo' twice\)$"):
        nt.compare(s, controllers=["vfo", "vfo"])
    with pytest.raises(nt.ScenarioError, match=r"^controllers: must name at least one controller"):
        nt.compare(s, controllers=[])
    with pytest.raises(nt.ScenarioError, match=r"^controllers: must name vfo, nmpc, lqr or "
                       r"pure_pursuit; did you mean 'nmpc'\? \(got 'nmcp'\)$"):
        nt.compare(s, controllers=["nmcp"])
    assert len(nt.compare(s, controllers=[nt.ControllerType.vfo])) == 1
    with pytest.raises(ValueError, match="seeds"):
        nt.compare(s, seeds=0)
    with pytest.raises(TypeError):
        nt.compare(s, seeds=1.5)


def test_scenario_exposes_the_comparator_fields():
    d = short("tracking")
    d["controller"]["type"] = "lqr"
    d["controller"]["lqr"] = {"q_position": 3.0}
    sc = nt.load_scenario(d)
    assert sc.comparator.type == nt.ControllerType.lqr
    assert sc.comparator.lqr.q_position == 3.0
    assert sc.comparator.nmpc.hessian == nt.NmpcHessian.exact
    assert sc.to_dict()["controller"]["type"] == "lqr"
    assert sc.to_dict()["controller"]["lqr"]["q_position"] == 3.0


def test_a_sweep_varies_the_controller_type_and_its_blocks():
    plan = nt.load_sweep({
        "name": "types", "base": "e4",
        "grid": [{"path": "controller.type", "values": ["vfo", "lqr"]},
                 {"path": "controller.lqr.q_position", "values": [5, 50]}]})
    types = [plan.scenario(i).comparator.type for i in range(plan.total_runs)]
    assert types == [nt.ControllerType.vfo] * 2 + [nt.ControllerType.lqr] * 2
    assert [plan.scenario(i).comparator.lqr.q_position for i in range(4)] == [5, 50, 5, 50]


def test_rows_carry_the_metrics_table_and_the_failure_reason(tmp_path):
    names = [m["name"] for m in nt.metric_table()]
    assert names[:2] == ["success", "failure"] and "rms_position_error" in names
    assert "rms_error" not in names and "max_error" not in names
    rows = nt.compare([short("tracking"), short("set_point")], controllers=["vfo", "lqr"],
                      out_dir=tmp_path / "out")
    header = (tmp_path / "out" / "comparison.csv").read_text().splitlines()[0].split(",")
    assert header[5:] == names
    for r in rows:
        assert set(names) <= set(r)
        if r["refused"] is None:
            # the rule's verdict and its reason agree: a reason exactly when not a success
            assert (r["failure"] is None) == r["success"]
            assert r["failure"] is None or r["failure"] in {
                "folded", "limit_violated", "solver_failure", "budget_exceeded",
                "goal_not_reached", "not_converged", "tracking_error"}
        else:
            assert r["success"] is False and r["failure"] is None
    assert "tracking" in nt.success_rule()
