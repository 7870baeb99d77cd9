"""The Python module against the library and against its own stubs:
- every public C++ type in include/ntrailer (outside detail) has a Python counterpart, or is on
  the commented allow-list below, which must not go stale;
- every key of every scenario under scenarios/, as the scenario writer emits it
  (json.loads(scenario_to_json(...))), has a Python attribute on the loaded Scenario;
- the .pyi stubs and the module name the same things, with the same parameter names."""
import ast
import inspect
import json
import re
import types
from pathlib import Path

import pytest

import ntrailer as nt
from ntrailer import _ntrailer as core

SOURCE = Path(__file__).resolve().parents[2]

# ---- public C++ types ----------------------------------------------------------------------------

# Public C++ types with no Python class of the same name, each with where Python has it instead
# or why it is not bound. A name here that gains a binding, or leaves the headers, fails the test.
NOT_BOUND = {
    # the writer of directories and the readers of self-written files: the CLI's and the
    # library's own plumbing; Python writes through write() and reads through Sweep/Run objects
    "BoundedLineReader": "internal: the bounded line reader of files read back",
    "DirectoryWriter": "internal: every command's directory writer (Python's write() uses it)",
    "DirectoryWriterOptions": "internal: DirectoryWriter's options",
    "EarlierResults": "internal: DirectoryWriter's options",
    "StagedFile": "internal: DirectoryWriter's staged file",
    "FileReadLog": "internal: the files a sweep's base reads (SweepPlan's fingerprint)",
    "SweepRunIdentity": "internal: what the plan says of a run (rows read back are checked)",
    "NmpcRefusal": "internal: the load-time budget check's result, raised as an error",
    # the planner (include/ntrailer/plan/, reference.plan): not bound in Python yet
    "PlanError": "ScenarioError (a scenario's reference.plan refusals)",
    "Footprint": "not bound yet (vehicle.*.footprint)",
    "OccupancyGrid": "not bound yet (reference.plan.map)",
    "PlannerParams": "not bound yet",
    "PlanRequest": "not bound yet",
    "PlanResult": "not bound yet",
    "PlanSpec": "not bound yet (reference.plan)",
    # errors: one Python error per kind of mistake (see common.cpp)
    "InvalidParameter": "ParameterError",
    "PathError": "ParameterError",
    "ConfigurationError": "ParameterError",
    "SweepError": "ScenarioError",
    "LifecycleError": "RuntimeError",
    "RunDirError": "ntrailer.plot (the plotting tools are pure Python)",
    # what a C++ ROS 2 / Nav2 adapter uses (integrations/ros2/, docs/ros2.md); tested in tests/path/
    "GoalCheck": "C++ adapter support: check_last_trailer_goal's result",
    "GoalTolerance": "C++ adapter support: the last trailer's goal check",
    "GoalYaw": "C++ adapter support: the last trailer's goal check",
    "ParameterName": "C++ adapter support: the parameters an adapter declares",
    "PathProjection": "C++ adapter support: PathFollower.update_plan's projection",
    "Transform2": "C++ adapter support: plans moved between a ROS node's frames",
    # compile-time and kernel-internal types
    "Constants": "compile-time constants of a Scalar type",
    "CheckResult": "the .check() static methods return None or the message",
    "Rk4Workspace": "rk4_step allocates its own per call",
    "NormalizedVelocity": "a step of propagate_from_tractor/last_trailer's kernel",
    "VfoOutput": "its fields are in ControlOutput",
    "SetPointSampler": "ReferenceSampler samples a SetPoint",
    "SteadyTurn": "the planner's steady-turn kernel; build_path exposes its result",
    "JointGuardFactor": "joint_guard_factor returns (factor, limiting_joint)",
    "JointGuardLaw": "JointGuardParams.mode, as its string ('scale' or 'filter')",
    "JointFilterParams": "JointGuardParams.filter_rate and filter_turn_length",
    "JointFilter": "runs inside JointLimitedController and the runs with mode filter",
    "FilteredCommand": "JointFilter's result; GuardReport.factor carries its progress",
    "GuardedCommand": "a step of JointLimitedController's guard",
    "ControllerInterface": "abstract; PathFollower carries all its methods",
    # the LQR and pure-pursuit comparators (compare/): run through controller.type
    "LqrController": "not bound yet: a run reaches it through controller.type",
    "PurePursuitController": "not bound yet: a run reaches it through controller.type",
    "DiscreteLinearization": "a kernel of LqrController's construction (linearize_rk4)",
    "RiccatiStep": "a kernel of LqrController's construction (riccati_step)",
    "JointIntegration": "a construction-time option of integrate_joint_reference",
    # observer arguments of the C++ loops; Python runs whole loops with simulate()
    "SimulationSample": "SimulationResult.trajectory",
    "TestbedSample": "SimulationResult.trajectory (the testbed columns)",
    "Random": "noise is seeded through TestbedParams.seed",
    "EstimatorHistory": "the estimators' internal ring of past instants",
    # the physics plant's C++ side; Python runs it through plant.model: mujoco and reads
    # PlantParams and the trajectory's plant columns
    "PlantModel": "PlantParams.model ('kinematic' or 'mujoco')",
    "PlantIntegrator": "PlantParams.integrator ('implicit' or 'euler')",
    "MujocoNames": "docs/physics.md lists the names a user MJCF file needs",
    "MujocoPlant": "SimulationResult.trajectory (the physics plant's columns)",
    "MujocoStepper": "simulate() with plant.model: mujoco",
    "KinematicStepper": "simulate() with the default plant",
    "PhysicsState": "SimulationResult.trajectory (the physics plant's columns)",
    "PhysicsModelInfo": "the run directory's model.xml",
    "EstimationMethod": "EstimatorParams.method gives its name as a str",
    "EulerJacobians": "a kernel of PostureEkf's prediction",
    "RandomStream": "noise is seeded through TestbedParams.seed",
    # reference kinds built from scenario files: reachable through load_scenario/simulate only
    "SplinePoint": "not bound yet (spline internals of the file-built references)",
    "SplineEnd": "not bound yet",
    "CubicSpline": "not bound yet",
    "UnicycleInputSample": "not bound yet (reference.trajectory type: unicycle)",
    "UnicycleInputSegment": "not bound yet",
    "UnicycleTrajectory": "not bound yet",
    "SampledTrajectory": "not bound yet (reference.trajectory type: sampled)",
    "PathTrajectory": "PathSegment.evaluate",
    # sweeps split for batch schedulers: the CLI's --shard and merge; Python splits into batches
    "SweepShard": "ntrailer.sweep(client=..., batch=...) (the CLI's sweep --shard K/M)",
    "SweepMergeReport": "the CLI's merge (Python assembles a Dask sweep's rows itself)",
    # run and sweep records: Python has them as dicts and arrays
    "TrajectoryTable": "SimulationResult.trajectory / columns",
    "RunSummary": "SimulationResult.summary",
    "PathRunSummary": "SimulationResult.summary['path']",
    "RunResult": "SimulationResult",
    "SummaryOptions": "Scenario.summary_options",
    "PathScenario": "Scenario.path",
    "SweepAxis": "SweepPlan.parameter_columns and the sweep dict",
    "SweepDraw": "SweepPlan.parameter_columns and the sweep dict",
    "SweepRow": "SweepResult.rows",
    "SweepOptions": "the keywords of sweep()",
    "SweepReport": "SweepResult.jobs / seconds / len()",
    "PlotOptions": "ntrailer.plot",
    "Plotter": "ntrailer.plot",
    # the one error type: each Python exception maps the kinds (ValueError for bad input,
    # OSError for I/O), see common.cpp
    "Error": "ScenarioError / ParameterError / OutputError by kind",
    "ErrorKind": "the Python exception class says the kind",
    # the run loop's ingredients: Python runs the one loop through simulate()
    "CascadeLoopController": "simulate() (the cascade in the run loop)",
    "GuardedCascadeLoopController": "simulate() with joint limits",
    "PathLoopController": "simulate() with controller.task: path",
    "ReferenceTracker": "a C++ template for embedding a controller in the loop",
    "LoopStep": "SimulationResult.trajectory",
    "RunStep": "SimulationResult.trajectory",
    "PathReport": "SimulationResult.trajectory (the path columns)",
    "ColumnInfo": "SimulationResult.summary['columns']",
    # the metrics table: Python has metric_table() and the rows' dicts (failure by its name)
    "MetricInfo": "metric_table()",
    "RunMetrics": "compare()'s dicts and SweepResult.rows",
    "Failure": "the rows' 'failure' as a str",
    "RunKind": "SimulationResult.summary['task']",
    "RunRecorder": "SimulationResult (what the recorder produces)",
    # the reference as the scenario gives it: Scenario.to_dict()['reference']
    "UnicycleSpec": "Scenario.to_dict()['reference']['trajectory']",
    "SamplesSpec": "Scenario.to_dict()['reference']['trajectory']",
    # the comparators' reference: sampled inside the run loop (controller.type), not bound yet
    "TimedReference": "simulate() with controller.type nmpc, lqr or pure_pursuit",
    # ntrailer compare: Python has compare(), whose rows are dicts
    "CompareOptions": "the keywords of compare()",
    "CompareRow": "compare()'s rows (dicts)",
    "CompareResult": "compare()'s rows",
    "KeptRun": "compare(out_dir=...) writes the kept runs",
    # the comparator controllers: Python runs them through simulate() and compare()
    "NmpcController": "simulate() with controller.type nmpc",
    "NmpcStep": "SimulationResult.summary['solver']",
    "LqrController": "simulate() with controller.type lqr",
    "PurePursuitController": "simulate() with controller.type pure_pursuit",
    "NmpcLoopController": "simulate() with controller.type nmpc",
    "ComparatorLoopController": "simulate() with controller.type lqr or pure_pursuit",
    "SolverRunSummary": "SimulationResult.summary['solver']",
    "DiscreteLinearization": "a kernel of LqrController's Riccati sweep",
    "RiccatiStep": "a kernel of LqrController's Riccati sweep",
    "JointIntegration": "a kernel of the comparators' reference joint angles",
}

# Public free functions and where Python has them (a maintained list: free functions are not
# parsed from the headers).
FUNCTIONS = {
    "wrap_to_pi": "wrap_to_pi", "joint_matrix": "joint_matrix",
    "inverse_joint_matrix": "inverse_joint_matrix",
    "propagate_from_tractor": "propagate_from_tractor",
    "propagate_from_last_trailer": "propagate_from_last_trailer",
    "state_derivative": "state_derivative", "rk4_step": "rk4_step",
    "segment_poses": "segment_poses", "wheel_speeds": "wheel_speeds",
    "tractor_velocity": "tractor_velocity", "scale_command": "scale_command",
    "unicycle_velocity": "unicycle_velocity", "posture_error": "posture_error",
    "weighted_error_norm": "weighted_error_norm", "joint_guard_factor": "joint_guard_factor",
    "predicted_last_trailer_velocity": "predicted_last_trailer_velocity",
    "build_path": "build_path", "load_scenario": "load_scenario",
    "load_scenario_file": "load_scenario", "parse_scenario": "parse_scenario",
    "scenario_to_yaml": "scenario_to_yaml", "scenario_to_json": "scenario_to_json",
    "builtin_scenarios": "builtin_scenarios", "run_scenario": "simulate",
    "write_run": "SimulationResult.write",
    "write_trajectory_csv": "SimulationResult.trajectory_csv",
    "summary_json": "SimulationResult.summary_json",
    "parse_sweep": "load_sweep", "load_sweep_file": "load_sweep", "run_sweep": "sweep",
    "run_sweep_run": "sweep", "sweep_scenario": "SweepPlan.scenario",
    "sweep_csv_header": "SweepResult.runs_csv", "sweep_csv_row": "SweepResult.runs_csv",
    "sweep_aggregate_json": "SweepResult.aggregate_json",
    "run_comparison": "compare", "write_comparison": "compare",
    "metric_table": "metric_table", "success_rule": "success_rule",
    "check_actuators": "ActuatorParams.check", "check_path_limits": "PathLimits.check",
    "check_path_follower": "PathFollowerParams.check", "check_controller": "ControllerParams.check",
}

TYPE = re.compile(r"^(?:template\s*<[^>]*>\s*)?(?:struct|class|enum class)\s+([A-Z]\w*)\b(?!\s*;)",
                  re.M)


def public_cpp_types():
    names = set()
    for header in sorted((SOURCE / "include" / "ntrailer").rglob("*.hpp")):
        text = header.read_text()
        # Drop namespace detail { ... } blocks (each closes with "}  // namespace detail").
        text = re.sub(r"namespace detail \{.*?\}\s*// namespace detail", "", text, flags=re.S)
        names.update(TYPE.findall(text))
    return names


def resolve(dotted):
    obj = core
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def test_every_public_cpp_type_has_a_python_counterpart():
    types_ = public_cpp_types()
    assert {"Vehicle", "PathFollower", "TestbedParams", "SweepPlan"} <= types_  # the parse works
    missing = sorted(n for n in types_ - NOT_BOUND.keys() if not hasattr(core, n))
    assert missing == [], f"public C++ types without a Python counterpart: {missing}"
    stale = sorted(n for n in NOT_BOUND if n not in types_ or hasattr(core, n))
    assert stale == [], f"allow-list entries that are bound or gone: {stale}"


def test_every_listed_cpp_function_has_its_python_counterpart():
    headers = "".join(h.read_text() for h in (SOURCE / "include" / "ntrailer").rglob("*.hpp"))
    for cpp, py in FUNCTIONS.items():
        assert re.search(rf"\b{cpp}\(", headers), f"{cpp}: no longer in the headers"
        resolve(py)


# ---- scenario keys ---------------------------------------------------------------------------

# scenarios/maps holds map_server files and planned scenarios (reference.plan), which the
# Python module does not bind yet.
SCENARIOS = sorted(p for p in (SOURCE / "scenarios").rglob("*.yaml")
                   if not {"sweeps", "maps"} & set(p.relative_to(SOURCE / "scenarios").parts))

# Keys the writer emits whose Python home has another name or another place, by key path with
# indices replaced by []. Values: an attribute path on the Scenario.
KEY_HOMES = {
    "vehicle.tractor": "tractor",
    "vehicle.trailers": "trailers",
    "controller.lengths": "model_lengths",
    "controller.hitch_offsets": "model_hitch_offsets",
    "controller.wheel_radius": "model_wheel_radius",
    "controller.wheel_base": "model_wheel_base",
    "controller.joint_guard": "joint_guard",
    "controller.type": "comparator.type",
    "controller.path_dwell": "comparator.path_dwell",
    "controller.nmpc": "comparator.nmpc",
    "controller.lqr": "comparator.lqr",
    "controller.pure_pursuit": "comparator.pure_pursuit",
    "initial.beta": "initial_beta",
    "initial.theta": "initial_posture.theta",
    "initial.x": "initial_posture.x",
    "initial.y": "initial_posture.y",
    "seed": "testbed.seed",
    "sensors": "testbed",
    "sensors.vision.period": "testbed.vision.period_steps",
    "sensors.vision.rate": "testbed.vision.period_steps",
    "sensors.vision.dropout": "testbed.vision.dropout_probability",
    "sensors.joint_encoders.offsets": "testbed.joint_offsets",
    "estimation": "testbed.estimator",
    "estimation.odometry": "testbed.estimator.source",
    "estimation.method": "testbed.estimator.method",
    "actuators": "testbed.actuators",
    "actuators.speed_factor.right": "testbed.actuators.right_speed_factor",
    "actuators.speed_factor.left": "testbed.actuators.left_speed_factor",
    "summary": "summary_options",
    "reference.set_point": "reference.posture",
    "reference.trajectory": "reference",
    "reference.path.limits": "path[1].limits",
    "reference.path.settle_timeout": "path[0].settle_timeout",
    "reference.path.waypoints": "path[1].waypoints",
}
# Keys with no Python attribute, deliberately: the writer's own bookkeeping or a reference kind
# that is not bound (UnicycleTrajectory, SampledTrajectory: see NOT_BOUND).
KEYS_WITHOUT_ATTRIBUTE = {
    "reference.trajectory.type",  # the variant's alternative is the Python class
    "reference.trajectory.start", "reference.trajectory.inputs", "reference.trajectory.segments",
    "reference.trajectory.blend", "reference.trajectory.file", "reference.trajectory.smoothing",
    "reference.trajectory.samples",  # a sampled reference, written inline (not bound)
    "reference.path.file",  # read at load time; the waypoints are written inline
}


def leaf_paths(value, prefix=""):
    if isinstance(value, dict):
        for k, v in value.items():
            yield from leaf_paths(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(value, list) and value and isinstance(value[0], dict):
        for i, v in enumerate(value):
            yield from leaf_paths(v, f"{prefix}[{i}]")
    else:
        yield prefix


def lookup(sc, key):
    """The Python value behind a scenario key path, or raises LookupError naming the key."""
    if re.sub(r"\[\d+\]", "", key) in KEYS_WITHOUT_ATTRIBUTE:
        return None
    parts = [(m.group(1), m.group(2)) for m in re.finditer(r"(\w+)(?:\[(\d+)\])?", key)]
    names = [name for name, _ in parts]
    steps = parts
    # The longest prefix with a home decides where the rest is looked up.
    for n in range(len(parts), 0, -1):
        home = KEY_HOMES.get(".".join(names[:n]))
        if home is not None:
            steps = [(h, None) for h in home.split(".")]
            steps[-1] = (steps[-1][0], parts[n - 1][1])
            steps += parts[n:]
            break
    obj = sc
    for name, index in steps:
        sub = re.fullmatch(r"(\w+)\[(\d+)\]", name)  # a home such as path[1]
        if sub:
            name = sub.group(1)
        if isinstance(obj, dict):
            if name not in obj:
                raise LookupError(key)
            obj = obj[name]
        else:
            if not hasattr(obj, name):
                raise LookupError(key)
            obj = getattr(obj, name)
        if sub:
            obj = obj[int(sub.group(2))]
        if index is not None:
            obj = obj[int(index)]
    return obj


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(SOURCE / "scenarios")))
def test_every_scenario_key_from_the_writer_has_a_python_attribute(path):
    sc = nt.load_scenario(str(path))
    keys = list(leaf_paths(json.loads(nt.scenario_to_json(sc))))
    # The writer emits the complete scenario (every key the schema knows, defaults included).
    for required in ("vehicle.tractor.wheel_radius", "controller.k_a", "simulation.duration"):
        assert required in keys, f"{required}: not emitted by scenario_to_json"
    missing = []
    for key in keys:
        try:
            lookup(sc, key)
        except (LookupError, AttributeError, IndexError, TypeError):
            missing.append(key)
    assert missing == [], f"scenario keys without a Python attribute: {missing}"


# ---- stubs --------------------------------------------------------------------------------------

STUB = ast.parse((Path(nt.__file__).parent / "_ntrailer.pyi").read_text())


def stub_names(body):
    names = {}
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.setdefault(node.name, []).append(node)
        elif isinstance(node, ast.AnnAssign):
            names.setdefault(node.target.id, []).append(node)
        elif isinstance(node, ast.Assign):
            for t in node.targets:
                names.setdefault(t.id, []).append(node)
    return names


# Stub-only helpers (type aliases) that the module has no object for.
STUB_ONLY = {"ArrayLike", "Vector", "ScenarioLike", "TaskLike", "Reference", "SweepLike"}


def test_the_stub_and_the_module_name_the_same_things():
    in_stub = set(stub_names(STUB.body)) - STUB_ONLY
    in_module = {n for n in dir(core) if not n.startswith("_")} | {"__version__"}
    assert in_module - in_stub == set(), "in the module, not in the stub"
    assert in_stub - in_module == set(), "in the stub, not in the module"


def pybind_parameter_names(obj):
    """Parameter names of each overload, from pybind11's signature lines in the docstring."""
    doc = obj.__doc__ or ""
    name = obj.__name__
    out = []
    for m in re.finditer(rf"^(?:\d+\. )?{re.escape(name)}\((.*?)\) ->", doc, re.M):
        params = []
        depth, current = 0, ""
        for ch in m.group(1) + ",":
            if ch in "([{":
                depth += 1
            elif ch in ")]}":
                depth -= 1
            if ch == "," and depth == 0:
                p = current.strip().split(":")[0].split("=")[0].strip()
                if p and p not in ("self", "*"):
                    params.append(p)
                current = ""
            else:
                current += ch
        out.append(params)
    return out


def stub_parameter_names(fn):
    a = fn.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    return [n for n in names if n != "self"]


def members(cls_node):
    return stub_names(cls_node.body)


def check_callable(where, runtime, stub_defs):
    """Asserts every overload's parameter names appear in the stub; returns how many it checked."""
    runtime_sigs = pybind_parameter_names(runtime)
    if not runtime_sigs:
        return 0
    stub_sigs = [stub_parameter_names(d) for d in stub_defs if isinstance(d, ast.FunctionDef)]
    for sig in runtime_sigs:
        assert sig in stub_sigs, f"{where}: the module takes {sig}, the stub {stub_sigs}"
    return len(runtime_sigs)


def test_stub_members_and_parameter_names_match_the_module():
    names = stub_names(STUB.body)
    checked = 0
    for name in dir(core):
        if name.startswith("_"):
            continue
        obj = getattr(core, name)
        (node,) = names[name][:1]
        if isinstance(obj, types.BuiltinFunctionType):
            checked += check_callable(name, obj, names[name])
        elif inspect.isclass(obj) and type(obj).__name__ == "pybind11_type":
            stub_members = members(node)
            runtime = {n for n, v in vars(obj).items() if not n.startswith("_")}
            assert runtime - set(stub_members) == set(), f"{name}: members without a stub"
            assert set(stub_members) - runtime - {"__init__"} - {
                n for n in stub_members if n.startswith("__")} == set(), \
                f"{name}: stub members the class lacks"
            for member, defs in stub_members.items():
                attr = vars(obj).get(member)
                if attr is None or not callable(attr) or isinstance(attr, property):
                    continue
                if member == "__init__" and "No constructor defined" in (attr.__doc__ or ""):
                    continue
                checked += check_callable(f"{name}.{member}", getattr(obj, member), defs)
    assert checked > 100, f"only {checked} signatures compared: the docstring parse broke"


def test_the_key_lookup_finds_real_keys_and_refuses_others():
    # The lookup itself, checked on the keys of a file (a subset of what the writer emits).
    sc = nt.load_scenario(str(SOURCE / "scenarios" / "e2a-joint-limits.yaml"))
    assert lookup(sc, "vehicle.trailers[2].joint_limit") == sc.trailers[2].joint_limit
    assert lookup(sc, "initial.theta") == sc.initial_posture.theta
    assert lookup(sc, "controller.k_a") == sc.controller.k_a
    for bogus in ("controller.no_such_key", "vehicle.tractor.wheels", "nothing",
                  "vehicle.trailers[0].hitch"):
        with pytest.raises(LookupError):
            lookup(sc, bogus)
