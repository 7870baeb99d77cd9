"""Python's runs equal the CLI's bit for bit: every trajectory.csv column of every paper
scenario, summary.json's text, and the same scenario given as a file, a dict or a user loop."""
import json

import numpy as np
import pytest

import ntrailer as nt
from conftest import read_trajectory_csv, run_cli, same_bits

BUILTINS = [b.name for b in nt.builtin_scenarios()]


def test_builtins_are_the_papers_experiments():
    paper = ["e1a", "e1b", "e1c", "e2a", "e2b", "e2c", "e3", "e4"]
    # perfect sensing (the reference regression), then the same runs with the paper's sensing,
    # then E4 on the physics plant (docs/physics.md)
    assert BUILTINS == paper + [name + "-paper" for name in paper] + ["e4-physics"]


@pytest.mark.parametrize("name", BUILTINS)
def test_trajectory_and_summary_equal_the_cli(cli, tmp_path, name):
    code, _, err = run_cli(cli, "simulate", name, "-o", tmp_path, "-q")
    assert code == 0, err
    columns, values, status = read_trajectory_csv(tmp_path / "trajectory.csv")

    run = nt.simulate(name)
    assert run.columns == columns
    assert len(run) == values.shape[0]
    for j, c in enumerate(columns[:-1]):
        assert same_bits(run[c], values[:, j]), f"{name}: column {c} differs"
    assert [nt.ControlStatus(s).name for s in run["status"]] == status
    assert run.trajectory_csv() == (tmp_path / "trajectory.csv").read_text()
    assert run.summary_json == (tmp_path / "summary.json").read_text()
    assert run.summary == json.loads((tmp_path / "summary.json").read_text())


def test_file_dict_and_builtin_give_the_same_run(source_dir):
    by_name = nt.simulate("e2b")
    by_path = nt.simulate(source_dir / "scenarios" / "e2b.yaml")
    as_dict = nt.load_scenario("e2b").to_dict()
    by_dict = nt.simulate(as_dict)
    for c in by_name.columns:
        assert same_bits(by_path[c], by_name[c]), c
        assert same_bits(by_dict[c], by_name[c]), c
    assert by_dict.summary == by_name.summary


def test_a_changed_dict_changes_the_run():
    d = nt.load_scenario("e4").to_dict()
    d["simulation"]["duration"] = 5.0
    base = nt.simulate(d)
    d["controller"]["k_a"] = 4.0
    other = nt.simulate(d)
    assert len(base) == len(other) == 501
    assert not np.array_equal(base["omega_0"], other["omega_0"])


@pytest.mark.parametrize("name", ["e1a", "e4"])
def test_a_python_loop_around_the_controller_reproduces_simulate(name):
    # The simulator's loop (simulation.hpp) written with the step-by-step API: sample the
    # reference, step the controller on the true state, hold u_0 over T_p with `substeps` RK4
    # steps (none after the last instant). Same calls, same order, hence the same bits.
    d = nt.load_scenario(name).to_dict()
    d["simulation"]["duration"] = 8.0
    sc = nt.load_scenario(d)
    run = nt.simulate(sc)

    plant = sc.vehicle()
    ctl = nt.CascadedVfoController(sc.controller_model(), sc.controller)
    ref = nt.ReferenceSampler(sc.reference, sc.controller.sigma)
    sim = sc.simulation
    h = sim.control_period / sim.substeps
    q = sc.initial_state()
    n = sc.trailer_count
    xs, omegas, statuses = [], [], []
    for k in range(sim.periods + 1):
        out = ctl.step_state(ref.sample(k * sim.control_period), q)
        xs.append(q[n + 1])
        omegas.append(out.command[0])
        statuses.append(int(out.status))
        if k < sim.periods:
            q = nt.rk4_step(plant, q, out.command, h, sim.substeps)
    assert same_bits(np.array(xs), run["x_N"])
    assert same_bits(np.array(omegas), run["omega_0"])
    assert statuses == list(run["status"])
    assert same_bits(q, np.array(run.summary["final_state"]))
