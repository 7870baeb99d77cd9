"""Hostile input at the Python layer: one table per class of input, each entry a different way to
reach the same hazard. (a) Python values walked for a scenario or a sweep: self-reference and
nesting beyond ntrailer.MAX_NESTING, through every container kind and every entry point;
(b) objects of every bound class made by Cls.__new__(Cls) without __init__; (c) integers where
the bindings convert to C++ integers."""
import inspect
import math
import subprocess
import sys

import numpy as np
import pytest

import ntrailer as nt
from ntrailer import _ntrailer as core

DEPTH = nt.MAX_NESTING


# ---- (a) walks over Python values ---------------------------------------------------------------

def self_dict():
    d = {}
    d["vehicle"] = d
    return d, r"^scenario\.vehicle: refers to itself$"


def self_list_in_trailers():
    trailers = []
    trailers.append(trailers)
    return {"vehicle": {"trailers": trailers}}, r"^scenario\.vehicle\.trailers\[0\]: refers to itself$"


def cycle_through_tuple():
    inner = []
    outer = {"vehicle": {"trailers": (inner,)}}
    inner.append(outer)
    return outer, r"^scenario\.vehicle\.trailers\[0\]\[0\]: refers to itself$"


def long_cycle():
    a, b, c = {}, {}, {}
    a["x"], b["y"], c["z"] = b, c, a
    return {"summary": a}, r"^scenario\.summary\.x\.y\.z: refers to itself$"


def deep_lists():
    v = []
    for _ in range(50_000):
        v = [v]
    return {"vehicle": {"trailers": v}}, rf"^scenario\.vehicle\.trailers(\[0\])+: is nested more than {DEPTH} levels deep$"


def deep_dicts():
    v = {}
    for _ in range(50_000):
        v = {"k": v}
    return {"controller": v}, rf"^scenario\.controller(\.k)+: is nested more than {DEPTH} levels deep$"


def deep_mixed_tuples():
    v = 1.0
    for i in range(10_000):
        v = (v,) if i % 2 else {"t": v}
    return {"initial": v}, rf"^scenario\.initial.*: is nested more than {DEPTH} levels deep$"


HOSTILE_VALUES = [self_dict, self_list_in_trailers, cycle_through_tuple, long_cycle, deep_lists,
                  deep_dicts, deep_mixed_tuples]


def entry_simulate(value):
    nt.simulate(value)


def entry_load(value):
    nt.load_scenario(value)


ENTRIES = [entry_simulate, entry_load]


@pytest.mark.parametrize("make", HOSTILE_VALUES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("entry", ENTRIES, ids=lambda f: f.__name__)
def test_hostile_scenario_values_raise_one_line_scenario_errors(make, entry):
    value, message = make()
    with pytest.raises(nt.ScenarioError, match=message) as e:
        entry(value)
    assert isinstance(e.value, ValueError) and "\n" not in str(e.value)


@pytest.mark.parametrize("make", HOSTILE_VALUES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("entry", [nt.sweep, nt.load_sweep], ids=["sweep", "load_sweep"])
def test_hostile_sweep_values_raise_scenario_errors(make, entry):
    value, message = make()
    with pytest.raises(nt.ScenarioError, match=message.replace("scenario", "sweep", 1)):
        entry(value)


def test_nesting_within_the_limit_reaches_the_parser():
    # Well within both limits (the walk's and the loader's own kMaxScenarioDepth): the walk passes
    # the value on and the parser names the bad key.
    v = 0.0
    for _ in range(8):
        v = [v]
    with pytest.raises(nt.ScenarioError, match=r"^vehicle\.trailers") as e:
        nt.simulate({"vehicle": {"tractor": {"wheel_radius": 0.03, "wheel_base": 0.15},
                                 "trailers": v}})
    assert "levels deep" not in str(e.value)


def test_shared_but_acyclic_values_are_not_cycles():
    shared = {"length": 0.229, "hitch_offset": 0.048}
    sc = {"vehicle": {"tractor": {"wheel_radius": 0.0293, "wheel_base": 0.15},
                      "trailers": [shared, shared]}}
    with pytest.raises(nt.ScenarioError) as e:
        nt.simulate(sc)
    assert "refers to itself" not in str(e.value)


@pytest.mark.parametrize("value,message", [
    ({1: "x"}, r"^scenario: keys must be strings \(got 1\)$"),
    ({"vehicle": object()}, r"^scenario\.vehicle: cannot be given as a object"),
    ({"vehicle": {"trailers": [{1.5, 2.5}]}}, r"^scenario\.vehicle\.trailers\[0\]: cannot be given as a set"),
])
def test_values_json_cannot_carry_are_refused_with_the_path(value, message):
    with pytest.raises(nt.ScenarioError, match=message):
        nt.simulate(value)


def test_the_interpreter_survives_a_deep_value_in_a_fresh_process():
    # A crash (the old unbounded recursion) would show as a signal, not as an exit status of 0.
    code = ("import ntrailer as nt\nv = []\nfor _ in range(200000): v = [v]\n"
            "try:\n    nt.simulate({'vehicle': v})\nexcept nt.ScenarioError as e:\n    print('ok')\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "ok", p.stderr


# ---- (b) objects made without __init__ ------------------------------------------------------------

def bound_classes():
    out = []
    for name in dir(core):
        obj = getattr(core, name)
        if inspect.isclass(obj) and type(obj).__name__ == "pybind11_type":
            out.append(obj)
    return out


def test_every_bound_class_is_found():
    names = {c.__name__ for c in bound_classes()}
    assert {"Vehicle", "Scenario", "SweepResult", "PathFollower", "TestbedParams"} <= names


@pytest.mark.parametrize("cls", bound_classes(), ids=lambda c: c.__name__)
def test_uninitialised_objects_raise(cls):
    """Every property and every method callable without arguments refuses an object made by
    __new__; none may read uninitialised memory (which would return garbage or crash)."""
    obj = cls.__new__(cls)
    tried = 0
    for name, attr in inspect.getmembers(cls):
        if name.startswith("__") and not (
                name in ("__repr__", "__len__", "__iter__", "__getstate__") and name in cls.__dict__):
            continue
        if isinstance(attr, property):
            call = lambda a=attr: a.fget(obj)  # noqa: E731
        elif callable(attr) and not isinstance(inspect.getattr_static(cls, name), staticmethod):
            call = lambda n=name: getattr(obj, n)()  # noqa: E731
        else:
            continue
        try:
            call()
        except TypeError as e:
            if "never initialised" in str(e):
                tried += 1
                continue
            if "incompatible function arguments" in str(e):  # needs arguments: not callable bare
                continue
            raise
        raise AssertionError(f"{cls.__name__}.{name} accepted an uninitialised object")
    assert tried > 0, f"{cls.__name__}: nothing to try"


@pytest.mark.parametrize("use", [
    lambda v: nt.CascadedVfoController(v, nt.ControllerParams()),
    lambda v: nt.propagate_from_tractor(v, np.zeros(1), np.zeros(2)),
    lambda v: nt.segment_poses(v, np.zeros(4)),
    lambda v: nt.PathFollower(v, nt.PathFollowerParams()),
    lambda v: nt.JointLimitedController(v, nt.ControllerParams()),
], ids=["controller", "propagate", "segment_poses", "path_follower", "guard"])
def test_uninitialised_objects_are_refused_as_arguments(use):
    with pytest.raises(TypeError, match="Vehicle: this object was never initialised"):
        use(nt.Vehicle.__new__(nt.Vehicle))


def test_uninitialised_objects_inside_containers_are_refused():
    with pytest.raises(TypeError, match="TrailerParams: this object was never initialised"):
        nt.Vehicle(nt.TractorParams(), [nt.TrailerParams(), nt.TrailerParams.__new__(nt.TrailerParams)])


def test_pickling_still_goes_through_new_and_setstate():
    import pickle
    v = nt.Vehicle(nt.TractorParams(), [nt.TrailerParams(), nt.TrailerParams(0.2, -0.03)])
    w = pickle.loads(pickle.dumps(v))
    assert np.array_equal(w.hitch_offsets, v.hitch_offsets)


def test_views_into_other_objects_are_usable():
    p = nt.ControllerParams(task="tracking")
    assert p.vfo.task is nt.Task.tracking


# ---- (c) integers ----------------------------------------------------------------------------------

@pytest.mark.parametrize("jobs,error,message", [
    (1.5, TypeError, r"^jobs: must be an int \(got float\)$"),
    (2.0, TypeError, r"^jobs: must be an int \(got float\)$"),
    (True, TypeError, r"^jobs: must be an int \(got bool\)$"),
    (0, ValueError, r"^jobs: must be an integer in \[1, 4096\] \(got 0\)$"),
    (-3, ValueError, r"^jobs: must be an integer in \[1, 4096\] \(got -3\)$"),
    (2**70, ValueError, r"^jobs: must be an integer in \[1, 4096\] \(got 1180591620717411303424\)$"),
    (np.float64(2), TypeError, r"^jobs: must be an int"),
])
def test_sweep_jobs_are_checked_integers(jobs, error, message):
    with pytest.raises(error, match=message):
        nt.sweep({"base": "e1a"}, jobs=jobs)


@pytest.mark.parametrize("value", [2**70, -2**70, 4, -1, True, 1.0, math.nan])
@pytest.mark.parametrize("convert", [
    lambda v: nt.ControllerParams(task=v),
    lambda v: nt.VfoParams(task=v),
], ids=["ControllerParams", "VfoParams"])
def test_enum_arguments_refuse_what_is_not_a_member(value, convert):
    with pytest.raises(TypeError, match="incompatible"):
        convert(value)
    # No Python error may be left pending behind the TypeError (an OverflowError from a huge int
    # once was, and surfaced at the next unrelated call).
    assert nt.wrap_to_pi(0.5) == 0.5


@pytest.mark.parametrize("value,error,message", [
    (2**70, ValueError, r"must be an integer in \[.*\] \(got 1180591620717411303424\)$"),
    (-2**70, ValueError, r"must be an integer in \[.*\] \(got -1180591620717411303424\)$"),
    (1.0, TypeError, r"must be an int \(got float\)$"),
    (True, TypeError, r"must be an int \(got bool\)$"),
    (np.float64(1), TypeError, r"must be an int \(got float64\)$"),
])
def test_integer_arguments_refuse_floats_bools_and_overflow(value, error, message):
    v = nt.Vehicle(nt.TractorParams(), [nt.TrailerParams()])
    with pytest.raises(error, match=r"^i: " + message):
        v.trailer(value)
    with pytest.raises(error, match=r"^steps: " + message):
        nt.rk4_step(v, np.zeros(4), np.zeros(2), 0.01, value)


def test_integer_arguments_in_range_work():
    v = nt.Vehicle(nt.TractorParams(), [nt.TrailerParams(0.2, 0.05)])
    assert v.trailer(0).length == 0.2
    with pytest.raises(IndexError, match=r"^i: must be in \[0, 1\) \(got 1\)$"):
        v.trailer(1)
    with pytest.raises(ValueError, match=r"^steps: must be an integer in \[1, "):
        nt.rk4_step(v, np.zeros(4), np.zeros(2), 0.01, 0)
    assert np.array_equal(nt.rk4_step(v, np.zeros(4), np.zeros(2), 0.01, 3), np.zeros(4))


@pytest.mark.parametrize("value", [2.0, 2.5, np.float64(2), 2**70, -2**70, "2"])
@pytest.mark.parametrize("cls,field", [
    (nt.VisionParams, "period_steps"), (nt.JointEncoderParams, "bits"),
    (nt.WheelEncoderParams, "pulses_per_revolution"), (nt.TestbedParams, "seed"),
])
def test_integer_fields_refuse_floats_and_overflow(cls, field, value):
    obj = cls()
    before = getattr(obj, field)
    with pytest.raises(TypeError):
        setattr(obj, field, value)
    assert getattr(obj, field) == before
