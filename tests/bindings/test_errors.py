"""Errors map to the right Python exception with exactly the CLI's message."""
import json
import math

import numpy as np
import pytest

import ntrailer as nt
from conftest import run_cli

# (edit applied to the e2a scenario dict, expected message): one per kind of rule.
BAD_EDITS = [
    (lambda d: d["vehicle"]["trailers"][1].update(hitch_offset=0.0),
     "vehicle.trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)"),
    (lambda d: d["vehicle"]["tractor"].update(wheel_radius=-0.01),
     "vehicle.tractor.wheel_radius: must be a finite number > 0 (got -0.01)"),
    (lambda d: d["controller"].update(eta=1.5),
     "controller.eta: must lie in (0, k_p) (Eq. 32) (got 1.5)"),
    (lambda d: d["controller"].update(sigma=0.5),
     "controller.sigma: must be -1 (backward) or +1 (forward) (got 0.5)"),
    (lambda d: d["controller"].update(k_pp=1.0),
     "controller.k_pp: is not a known key; did you mean 'k_p'? (got 'k_pp')"),
    (lambda d: d["initial"].update(beta=[0.0, 0.0]),
     "initial.beta: must list one joint angle per trailer (3) (got 2 values)"),
    (lambda d: d["simulation"].update(duration=1.005),
     "simulation.duration: must be an integer multiple of control_period (got 1.005)"),
    (lambda d: d["controller"].update(task="parking"),
     "controller.task: must be set_point, tracking or path (got 'parking')"),
    (lambda d: d.pop("reference"), "reference: is required (got nothing)"),
]


def bad_dict(edit):
    d = nt.load_scenario("e2a").to_dict()
    edit(d)
    return d


@pytest.mark.parametrize("edit,message", BAD_EDITS)
def test_scenario_errors_match_the_cli(cli, tmp_path, edit, message):
    d = bad_dict(edit)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    code, _, err = run_cli(cli, "simulate", path, "-o", tmp_path / "out")
    assert code == 2
    assert err.strip() == message
    for given in (d, path, str(path)):
        with pytest.raises(nt.ScenarioError) as info:
            nt.simulate(given)
        assert str(info.value) == message
    with pytest.raises(nt.ScenarioError) as info:
        nt.load_scenario(d)
    assert str(info.value) == message


def test_file_level_errors_match_the_cli(cli, tmp_path):
    missing = tmp_path / "missing.yaml"
    broken = tmp_path / "broken.yaml"
    broken.write_text("vehicle: [1, 2\n")
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    for path in (missing, broken, empty):
        code, _, err = run_cli(cli, "validate", path)
        assert code == 2
        with pytest.raises(nt.ScenarioError) as info:
            nt.load_scenario(path)
        assert str(info.value) == err.strip()
    assert str(info.value) == f"{empty}: is empty; expected a scenario mapping"


def test_non_finite_values_in_a_dict_are_reported_like_yaml_ones():
    d = nt.load_scenario("e4").to_dict()
    d["controller"]["k_a"] = math.inf
    with pytest.raises(nt.ScenarioError, match=r"^controller\.k_a: must be a finite number \(got \.inf\)$"):
        nt.simulate(d)
    d["controller"]["k_a"] = np.float64("nan")
    with pytest.raises(nt.ScenarioError, match=r"^controller\.k_a: must be a finite number \(got \.nan\)$"):
        nt.simulate(d)


def test_numpy_values_in_a_dict_are_accepted():
    d = nt.load_scenario("e4").to_dict()
    d["simulation"]["duration"] = 1.0
    plain = nt.simulate(d)
    d["initial"]["beta"] = np.zeros(3)
    d["controller"]["k_a"] = np.float32(2.0)
    assert np.array_equal(nt.simulate(d)["x_N"], plain["x_N"])


def test_exception_classes():
    assert issubclass(nt.ScenarioError, ValueError)
    assert issubclass(nt.ParameterError, ValueError)
    assert not issubclass(nt.ScenarioError, nt.ParameterError)
    assert issubclass(nt.OutputError, OSError)
    assert nt.ScenarioError.__module__ == "ntrailer"


def test_parameter_errors():
    t = nt.TractorParams()
    with pytest.raises(nt.ParameterError) as info:
        nt.Vehicle(t, [nt.TrailerParams(), nt.TrailerParams(hitch_offset=0.0)])
    assert str(info.value) == (
        "trailers[1].hitch_offset: must be non-zero for a non-standard N-trailer (got 0)")
    assert nt.Vehicle.check(t, [nt.TrailerParams(), nt.TrailerParams(hitch_offset=0.0)]) == str(info.value)
    assert nt.Vehicle.check(t, [nt.TrailerParams()]) is None
    with pytest.raises(nt.ParameterError, match=r"^trailers: must list at least 1 trailer \(got 0\)$"):
        nt.Vehicle(t, [])
    with pytest.raises(nt.ParameterError, match=r"^tractor\.max_wheel_speed: must be > 0 \(got -1\)$"):
        nt.Vehicle(nt.TractorParams(max_wheel_speed=-1.0), [nt.TrailerParams()])
    v = nt.Vehicle(t, [nt.TrailerParams()])
    with pytest.raises(nt.ParameterError) as info:
        nt.CascadedVfoController(v, nt.ControllerParams(k_a=0.0))
    assert str(info.value) == "controller.k_a: must be a finite number > 0 (got 0)"
    assert nt.ControllerParams.check(nt.ControllerParams(k_a=0.0)) == str(info.value)
    assert nt.ControllerParams.check(nt.ControllerParams()) is None
    with pytest.raises(nt.ParameterError,
                       match=r"^controller\.epsilon: must not exceed delta for the set-point task"):
        nt.CascadedVfoController(v, nt.ControllerParams(epsilon=0.05, delta=0.02))


def test_wrong_sizes_and_types():
    v = nt.Vehicle(nt.TractorParams(), [nt.TrailerParams()] * 3)
    ctl = nt.CascadedVfoController(v, nt.ControllerParams())
    ref = nt.ReferenceSample.set_point(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"^beta: must have 3 entries \(got 2\)$"):
        ctl.step(ref, nt.Posture(0.0, 1.0, 1.0), [0.0, 0.0])
    with pytest.raises(ValueError, match=r"^q: must have 6 entries \(got 5\)$"):
        nt.state_derivative(v, np.zeros(5), [1.0, 0.1])
    with pytest.raises(ValueError, match=r"^posture: must have 3 entries"):
        ctl.step(ref, [0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(TypeError, match="scenario: must be a dict, a built-in name, a path or a Scenario"):
        nt.simulate(42)
    with pytest.raises(TypeError):
        nt.ControllerParams(task="parking")


def test_output_errors(tmp_path):
    run = nt.simulate({**nt.load_scenario("e4").to_dict(), "simulation": {"duration": 0.1}})
    run.write(tmp_path)
    assert (tmp_path / "trajectory.csv").read_text() == run.trajectory_csv()
    with pytest.raises(nt.OutputError, match="holds the files of an earlier run"):
        run.write(tmp_path)
    run.write(tmp_path, overwrite=True)
