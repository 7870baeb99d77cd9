"""Hostile inputs through the real entry points: `ntrailer validate / simulate / sweep / plot`,
`python -m ntrailer.plot` and the compiled Python module. Each case states its outcome:

  exit 0                       accepted (and, for simulate, a complete run directory),
  exit 2 + one line + a key    refused as bad input, the line naming the key path or file,
  exit 1 + one line            an I/O failure,

and never a crash, a signal, a traceback, a hang (every case runs under a timeout and a memory
limit) or a half-written output directory. A case whose fix is still to come may be marked
xfail(strict=True) with its reason, so that the fix turns it into an unexpected pass until the
marker is removed; none is today.

Environment: NTRAILER_BIN (the CLI), PYTHONPATH with the ntrailer package (ctest sets both).
"""

from __future__ import annotations

import json
import os
import re
import resource
import stat
import subprocess
import sys
import threading
from dataclasses import dataclass, field
from typing import Callable

import pytest

BIN = os.environ.get("NTRAILER_BIN", "")
PYTHON = sys.executable
TIMEOUT = 20  # seconds per case; a hang is a failure
XFAIL_TIMEOUT = 3  # cases known to hang today fail faster
MEMORY_LIMIT = 3 << 30  # bytes of address space per case (not under ASan, which maps far more)
SANITIZED = os.environ.get("NTRAILER_SANITIZED") == "1"

pytestmark = pytest.mark.skipif(not (BIN and os.access(BIN, os.X_OK)),
                                reason="NTRAILER_BIN does not name the built ntrailer tool")

BASE = {
    "name": "adv",
    "vehicle": {"tractor": {"wheel_radius": 0.0293, "wheel_base": 0.15, "max_wheel_speed": 6.0},
                "trailers": [{"length": 0.229, "hitch_offset": -0.008}] * 3},
    "controller": {"task": "set_point", "k_a": 2.0, "k_p": 1.0, "eta": 0.6, "sigma": 1,
                   "epsilon": 0.01, "w": 0.0316227766016838, "delta": 0.02},
    "reference": {"set_point": {"theta": -3.141592653589793, "x": -0.4, "y": 0.0}},
    "initial": {"beta": [0.0, 0.0, 0.0], "theta": 1.5708, "x": 0.4, "y": -0.6},
    "simulation": {"duration": 0.5, "control_period": 0.01, "substeps": 10},
}


def scenario(**changes) -> dict:
    """BASE with dotted keys replaced: scenario(**{"simulation.duration": 1e300})."""
    s = json.loads(json.dumps(BASE))
    for dotted, value in changes.items():
        node, *path = s, *dotted.split(".")
        for k in path[:-1]:
            node = node.setdefault(k, {})
        node[path[-1]] = value
    return s


def tracking(trajectory: dict, **changes) -> dict:
    """BASE as a tracking task of `trajectory` (no set-point gains)."""
    s = scenario(**{"controller.task": "tracking", "reference": {"trajectory": trajectory}},
                 **changes)
    for k in ("eta", "w", "delta"):
        s["controller"].pop(k)
    return s


def yaml_text(s: dict) -> str:
    return json.dumps(s, indent=1) + "\n"  # JSON is YAML


@dataclass
class Case:
    id: str
    setup: Callable  # (tmp: str) -> argv after the binary (list of str), or a full command (tuple)
    exit: int | tuple  # expected exit code(s)
    key: str = ""  # a substring of the one stderr line (exit != 0)
    xfail: str = ""
    out: str = ""  # relative output directory whose consistency is checked afterwards
    check: Callable | None = None  # (tmp, result) -> None, extra assertions
    env: dict = field(default_factory=dict)
    preexec: Callable | None = None


def write(tmp, name, data) -> str:
    p = os.path.join(tmp, name)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
    return p


def scn_file(tmp, s=None, raw: bytes | str | None = None, name="s.yaml") -> str:
    return write(tmp, name, raw if raw is not None else yaml_text(s or scenario()))


def fifo(tmp, name) -> str:
    p = os.path.join(tmp, name)
    os.mkfifo(p)
    return p


def symlink(tmp, name, target) -> str:
    p = os.path.join(tmp, name)
    os.symlink(target, p)
    return p


def validate(make) -> Callable:
    return lambda tmp: ["validate", make(tmp)]


def simulate(make, *extra) -> Callable:
    return lambda tmp: ["simulate", make(tmp), "-o", os.path.join(tmp, "out"), "-q", *extra]


def sweep_file(tmp, body: dict | str, name="sw.yaml") -> str:
    text = body if isinstance(body, (str, bytes)) else json.dumps(body)
    return write(tmp, name, text)


def sweep(body, *extra) -> Callable:
    return lambda tmp: ["sweep", sweep_file(tmp, body(tmp) if callable(body) else body), "-o",
                        os.path.join(tmp, "sw"), "-q", "-j", "1", *extra]


def small_sweep(**changes) -> dict:
    s = {"base": "e2a", "draws": 1, "grid": [{"path": "simulation.duration", "values": [0.2]}]}
    s.update(changes)
    return s


def deep_list(n: int) -> str:
    return "name: deep\nvehicle: " + "[" * n + "]" * n + "\n"


def block_nesting(n: int) -> str:
    return "vehicle:\n" + "".join(" " * (i + 1) + f"k{i}:\n" for i in range(n)) + " " * (n + 1) \
        + "v: 1\n"


def alias_bomb() -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]")
    return "\n".join(lines) + "\nname: *a9\n"


# ---- a run directory to damage for `plot` -------------------------------------------------------
_run_lock = threading.Lock()
_good_run: dict = {}


def good_run(tmp, name="run") -> str:
    """A copy of a real short run's trajectory.csv and summary.json in tmp/name."""
    with _run_lock:
        if "dir" not in _good_run:
            d = os.path.join(os.path.dirname(tmp), "adversarial-good-run")
            if not os.path.isfile(os.path.join(d, "summary.json")):
                subprocess.run([BIN, "simulate", scn_file(os.path.dirname(tmp), name="good.yaml"),
                                "-o", d, "-q", "-f"], check=True, timeout=60)
            _good_run["dir"] = d
    out = os.path.join(tmp, name)
    os.makedirs(out, exist_ok=True)
    for f in ("trajectory.csv", "summary.json"):
        with open(os.path.join(_good_run["dir"], f), "rb") as src:
            write(tmp, os.path.join(name, f), src.read())
    return out


def damaged_run(damage) -> Callable:
    def make(tmp):
        d = good_run(tmp)
        damage(d)
        return ["plot", d, "--format", "png", "--no-animation"]
    return make


def replace_with(path, make):
    os.remove(path)
    make(path)


def edit_csv(d, fn):
    p = os.path.join(d, "trajectory.csv")
    with open(p) as f:
        lines = f.read().splitlines(True)
    with open(p, "w") as f:
        f.write("".join(fn(lines)))


def set_first_cell(value):
    return lambda lines: [lines[0], value + lines[1][lines[1].index(","):]] + lines[2:]


# ---- consistency of an output directory ---------------------------------------------------------
def run_dir_consistent(d: str) -> None:
    if not os.path.exists(d):
        return
    names = set(os.listdir(d))
    assert not [n for n in names if ".partial" in n], f"temporary files left: {names}"
    files = {"trajectory.csv", "summary.json", "scenario.yaml"}
    present = files & names
    assert present in (set(), files), f"half-written directory: {sorted(names)}"
    if present:
        with open(os.path.join(d, "trajectory.csv")) as f:
            text = f.read()
        assert not re.search(r"(^|,)(-?nan|-?inf)(,|$)", text, re.M), "NaN or inf in the trajectory"


def no_output(tmp, r):
    assert not os.path.exists(os.path.join(tmp, "out")), "an output directory was left"


def complete_output(tmp, r):
    names = set(os.listdir(os.path.join(tmp, "out")))
    assert {"trajectory.csv", "summary.json", "scenario.yaml"} <= names


def as_nobody():
    if os.getuid() == 0:
        import pwd
        pw = pwd.getpwnam("nobody")
        os.setgid(pw.pw_gid)
        os.setuid(pw.pw_uid)


def nobody_can_run(tmp: str) -> bool:
    """Whether the CLI runs as `nobody` from `tmp`: not when a parent of the build tree or of the
    temporary folder is closed to other users (a clone under a 0700 mktemp folder)."""
    try:
        return subprocess.run([BIN, "--version"], stdin=subprocess.DEVNULL, capture_output=True,
                              preexec_fn=as_nobody, cwd=tmp, timeout=TIMEOUT).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def fsize_limit():
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def unwritable_dir(tmp) -> str:
    os.chmod(tmp, 0o755)
    d = os.path.join(tmp, "locked")
    os.makedirs(d)
    os.chmod(d, 0o555)
    return d


def concurrent_forced_runs(tmp, r):
    """Twenty pairs of `simulate --force` started together into one directory."""
    a = scn_file(tmp, scenario(name="alpha"), name="a.yaml")
    b = scn_file(tmp, scenario(name="beta", **{"simulation.duration": 0.3}), name="b.yaml")
    out = os.path.join(tmp, "race")
    for _ in range(20):
        procs = [subprocess.Popen([BIN, "simulate", s, "-o", out, "-q", "-f"],
                                  stderr=subprocess.PIPE) for s in (a, b)]
        for p in procs:
            assert p.wait(timeout=60) == 0, p.stderr.read()
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        with open(os.path.join(out, "trajectory.csv")) as f:
            rows = f.read().count("\n") - 1
        with open(os.path.join(out, "scenario.yaml")) as f:
            assert summary["name"] in f.read()
        assert rows == summary["samples"], f"{summary['name']}'s summary beside another trajectory"


PY_WRAPPER = """import sys
import ntrailer as nt
try:
{body}
except (ValueError, OSError) as e:  # ScenarioError, OutputError: the library's one-line message
    print(e, file=sys.stderr)
    raise SystemExit(2)
except (TypeError, UnicodeError, RecursionError) as e:  # refused by the binding layer
    print(type(e).__name__, file=sys.stderr)
    raise SystemExit(2)
"""


def python_module(body: str) -> Callable:
    """A Python process running `body` against the compiled module: a clean exception is exit 2
    with one line, a crash is a signal."""
    indented = "".join("    " + ln + "\n" for ln in body.strip("\n").split("\n"))
    return lambda tmp: (PYTHON, "-c", PY_WRAPPER.format(body=indented.replace("TMP", tmp)))


def _module_available() -> bool:
    r = subprocess.run([PYTHON, "-c", "import ntrailer._ntrailer"], capture_output=True,
                       timeout=60)
    return r.returncode == 0


HAVE_MODULE = _module_available() if BIN else False
SURROGATE = b"\xed\xa0\x80"

CASES = [
    # -- scenario files that are not files ---------------------------------------------------------
    Case("scenario-directory", validate(lambda t: t), 2, "directory"),
    Case("scenario-fifo", validate(lambda t: fifo(t, "f.yaml")), 2, "FIFO"),
    Case("scenario-dev-zero", validate(lambda t: "/dev/zero"), 2, "/dev/zero"),
    Case("scenario-dev-null", validate(lambda t: "/dev/null"), 2, "/dev/null"),
    Case("scenario-symlink-loop", validate(lambda t: symlink(t, "loop.yaml", "loop.yaml")), 2,
         "loop.yaml"),
    Case("scenario-missing", validate(lambda t: os.path.join(t, "none.yaml")), 2, "none.yaml"),
    Case("scenario-2MB", validate(lambda t: scn_file(t, raw="#" * (2 << 20) + "\n")), 2, "bytes"),
    Case("scenario-sparse-100GB",
         validate(lambda t: (lambda p: (os.truncate(p, 100 << 30), p)[1])(scn_file(t))), 2,
         "bytes"),
    Case("scenario-empty", validate(lambda t: scn_file(t, raw="")), 2, "s.yaml"),
    Case("scenario-only-comment", validate(lambda t: scn_file(t, raw="# nothing\n")), 2, "s.yaml"),
    Case("scenario-top-level-list", validate(lambda t: scn_file(t, raw="- 1\n- 2\n")), 2, ""),
    Case("scenario-scalar", validate(lambda t: scn_file(t, raw="42\n")), 2, ""),
    Case("scenario-long-path", validate(lambda t: os.path.join(t, "x" * 5000 + ".yaml")), 2, ""),
    # -- files named inside a scenario -------------------------------------------------------------
    Case("samples-file-dev-zero", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "file": "/dev/zero", "smoothing": 1.0}))), 2,
         "reference.trajectory.file"),
    Case("samples-file-fifo", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "file": fifo(t, "s.csv"), "smoothing": 1.0}))), 2,
         "reference.trajectory.file"),
    Case("samples-file-directory", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "file": t, "smoothing": 1.0}))), 2,
         "reference.trajectory.file"),
    Case("samples-file-missing", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "file": "nope.csv", "smoothing": 1.0}))), 2,
         "reference.trajectory.file"),
    Case("samples-file-10MB-cell", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "smoothing": 1.0,
            "file": write(t, "big.csv", "t,x,y\n0,0,0\n1," + "9" * (10 << 20) + "x,0\n")}))),
         2, "big.csv:3.x: must be a finite number"),
    Case("samples-file-nan", validate(lambda t: scn_file(t, tracking({
            "type": "samples", "smoothing": 1.0,
            "file": write(t, "nan.csv", "t,x,y\n0,0,0\n1,nan,0\n2,1,1\n")}))), 2,
         "nan.csv:3.x: must be a finite number"),
    Case("unicycle-file-binary", validate(lambda t: scn_file(t, tracking(trajectory={
            "type": "unicycle", "start": {"theta": 0, "x": 0, "y": 0},
            "file": write(t, "in.csv", bytes(range(256)))}, **{"controller.sigma": -1}))), 2,
         "reference.trajectory"),
    Case("waypoints-file-dev-zero", validate(lambda t: scn_file(t, scenario(**{
        "controller.task": "path", "reference": {"path": {"file": "/dev/zero"}}}))), 2,
         "reference.path"),
    # -- numbers: validate must agree with simulate ------------------------------------------------
    Case("duration-1e300", simulate(lambda t: scn_file(t, scenario(**{
        "simulation.duration": 1e300}))), 2, "simulation.duration", check=no_output),
    Case("duration-inf", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"duration": 0.5', '"duration": .inf'))), 2, "simulation.duration"),
    Case("duration-nan", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"duration": 0.5', '"duration": .nan'))), 2, "simulation.duration"),
    Case("duration-below-period", simulate(lambda t: scn_file(t, scenario(**{
        "simulation.duration": 1e-6}))), 2, "simulation.duration"),
    Case("period-1e-300", simulate(lambda t: scn_file(t, scenario(**{
        "simulation.control_period": 1e-300}))), 2, "simulation", check=no_output),
    Case("period-negative", validate(lambda t: scn_file(t, scenario(**{
        "simulation.control_period": -0.01}))), 2, "simulation.control_period"),
    Case("substeps-1e300", validate(lambda t: scn_file(t, scenario(**{
        "simulation.substeps": 1e300}))), 2, "simulation.substeps"),
    Case("substeps-fraction", validate(lambda t: scn_file(t, scenario(**{
        "simulation.substeps": 2.5}))), 2, "simulation.substeps"),
    Case("substeps-negative", validate(lambda t: scn_file(t, scenario(**{
        "simulation.substeps": -1}))), 2, "simulation.substeps"),
    Case("k_a-1e400", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"k_a": 2.0', '"k_a": 1e400'))), 2, "controller.k_a"),
    Case("k_a-inf-yaml", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"k_a": 2.0', '"k_a": -.Inf'))), 2, "controller.k_a"),
    Case("k_a-hex", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"k_a": 2.0', '"k_a": 0x2'))), (0, 2), ""),
    Case("k_a-900KB-digits", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"k_a": 2.0', '"k_a": "' + "9" * 900_000 + 'x"'))), 2, "controller.k_a"),
    Case("trailers-1001", validate(lambda t: scn_file(t, scenario(**{
        "vehicle.trailers": [{"length": 0.2, "hitch_offset": 0.01}] * 1001,
        "initial.beta": [0.0] * 1001}))), 2, "vehicle.trailers"),
    Case("beta-length-mismatch", validate(lambda t: scn_file(t, scenario(**{
        "initial.beta": [0.0]}))), 2, "initial.beta"),
    Case("wheel-radius-1e300", simulate(lambda t: scn_file(t, scenario(**{
        "vehicle.tractor.wheel_radius": 1e300}))), (0, 2), "vehicle.tractor", out="out"),
    Case("hitch-offset-1e-300", simulate(lambda t: scn_file(t, scenario(**{
        "vehicle.trailers": [{"length": 0.229, "hitch_offset": 1e-300}] * 3}))), (0, 2),
         "vehicle.trailers", out="out"),
    Case("length-1e300", simulate(lambda t: scn_file(t, scenario(**{
        "vehicle.trailers": [{"length": 1e300, "hitch_offset": -0.008}] * 3}))), (0, 2),
         "vehicle.trailers", out="out"),
    Case("initial-x-1e300", simulate(lambda t: scn_file(t, scenario(**{
        "initial.x": 1e300}))), (0, 2), "initial", out="out"),
    Case("k_p-1e300", simulate(lambda t: scn_file(t, scenario(**{
        "controller.k_p": 1e300}))), (0, 2), "controller", out="out"),
    Case("speed-factor-near-dbl-max", simulate(lambda t: scn_file(t, scenario(**{
        "actuators": {"speed_factor": 1.7e308}}))), 2, "actuators.speed_factor",
         check=no_output),
    Case("path-500km", validate(lambda t: scn_file(t, scenario(**{
        "controller.task": "path", "controller.eta": 0.8,
        "reference": {"path": {"waypoints": [[0, 0, 0], [500000, 0]]}},
        "simulation.duration": 1.0}))), 2, "reference.path"),
    # -- text --------------------------------------------------------------------------------------
    Case("name-surrogate-validate", validate(lambda t: scn_file(t, raw=yaml_text(scenario(
        name="SURR")).encode().replace(b"SURR", SURROGATE))), 2, "name"),
    Case("name-surrogate-simulate", simulate(lambda t: scn_file(t, raw=yaml_text(scenario(
        name="SURR")).encode().replace(b"SURR", SURROGATE))), 2, "name", check=no_output),
    Case("nul-byte", validate(lambda t: scn_file(t, raw=b"name: a\x00b\n")), 2, "binary"),
    Case("byte-ff", validate(lambda t: scn_file(t, raw=b"name: a\xffb\n")), 2, "UTF-8"),
    Case("overlong-slash", validate(lambda t: scn_file(t, raw=b"name: a\xc0\xafb\n")), 2,
         "UTF-8"),
    Case("above-10ffff", validate(lambda t: scn_file(t, raw=b"name: \xf4\x90\x80\x80\n")), 2,
         "UTF-8"),
    Case("truncated-utf8", validate(lambda t: scn_file(t, raw=b"name: \xe2\x82")), 2, "UTF-8"),
    Case("c1-in-unknown-key", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"name": "adv"', '"name": "adv", "k\\u009b31m\\u0085": 1'))), 2, "is not a known key"),
    Case("escape-newline-in-key", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"name": "adv"', '"name": "adv", "k\\u001b[2J\\nx\\r": 1'))), 2, "is not a known key"),
    Case("bidi-override-in-key", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"name": "adv"', '"name": "adv", "k\\u202ex\\u2028": 1'))), 2, "is not a known key"),
    Case("bom", validate(lambda t: scn_file(t, raw=b"\xef\xbb\xbf" + yaml_text(
        scenario()).encode())), 0),
    Case("crlf", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        "\n", "\r\n"))), 0),
    Case("long-unknown-key", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"name": "adv"', '"name": "adv", "' + "k" * 100_000 + '": 1'))), 2,
         # YAML 1.2 caps implicit keys at 1024 characters: the parser refuses, on one line.
         "not valid YAML"),
    Case("long-key-path-nested", validate(lambda t: scn_file(t, scenario(**{
        "controller": dict(BASE["controller"], **{"x" * 20000: {"y" * 20000: 1}})}))), 2,
         "not valid YAML"),
    Case("name-html", simulate(lambda t: scn_file(t, scenario(
        name="<!--<script></script>\u2028\u2029&"))), 0, check=complete_output, out="out"),
    Case("name-c1-and-controls", simulate(lambda t: scn_file(t, scenario(
        name="a\u0085b\u009b\u0007"))), (0, 2), "name", out="out"),
    Case("description-900KB", validate(lambda t: scn_file(t, scenario(
        description="d" * 900_000))), (0, 2), ""),
    # -- YAML structure ----------------------------------------------------------------------------
    Case("deep-flow-list", validate(lambda t: scn_file(t, raw=deep_list(100_000))), 2, ""),
    Case("deep-block-mapping", validate(lambda t: scn_file(t, raw=block_nesting(300))), 2, ""),
    Case("alias-bomb", validate(lambda t: scn_file(t, raw=alias_bomb())), 2, ""),
    Case("merge-key", validate(lambda t: scn_file(t, raw="base: &b {k_a: 2}\ncontroller:\n  <<: *b\n")),
         2, ""),
    Case("duplicate-key", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"name": "adv"', '"name": "adv", "name": "again"'))), 2, "name: is given twice"),
    Case("tag-binary", validate(lambda t: scn_file(t, raw="name: !!binary aGVsbG8=\n")), 2, ""),
    Case("tag-custom", validate(lambda t: scn_file(t, raw="name: !evil x\n")), 2, ""),
    Case("json-nan", validate(lambda t: scn_file(t, raw=yaml_text(scenario()).replace(
        '"k_p": 1.0', '"k_p": NaN'))), 2, "controller.k_p"),
    Case("undefined-alias", validate(lambda t: scn_file(t, raw="name: *nothing\n")), 2, ""),
    Case("unterminated-quote", validate(lambda t: scn_file(t, raw='name: "abc\n')), 2, ""),
    # -- sweeps ------------------------------------------------------------------------------------
    Case("sweep-integer-1e300", sweep(small_sweep(random=[
        {"path": "simulation.substeps", "integer": [1, 1e300]}])), 2, "integer"),
    Case("sweep-seed-integer-1e300", sweep(small_sweep(random=[
        {"path": "seed", "integer": [0, 1e300]}])), 2, "integer"),
    Case("sweep-index-huge", sweep(small_sweep(grid=[
        {"path": "vehicle.trailers[99999999999999999999999].length", "values": [0.2]}])), 2,
         "vehicle.trailers"),
    Case("sweep-draws-1e300", sweep(small_sweep(draws=1e300)), 2, "draws"),
    Case("sweep-draws-negative", sweep(small_sweep(draws=-1)), 2, "draws"),
    Case("sweep-draws-fraction", sweep(small_sweep(draws=2.5)), 2, "draws"),
    Case("sweep-seed-1e300", sweep(small_sweep(seed=1e300)), 2, "seed"),
    Case("sweep-seed-negative", sweep(small_sweep(seed=-1)), 2, "seed"),
    Case("sweep-uniform-nan", sweep(small_sweep(grid=[], random=[
        {"path": "initial.theta", "uniform": [float("nan"), 1]}]).__str__().replace(
        "nan", ".nan").replace("'", '"')), 2, ""),
    Case("sweep-normal-negative-std", sweep(small_sweep(random=[
        {"path": "initial.theta", "normal": [0, -1]}])), 2, "normal"),
    Case("sweep-grid-empty-values", sweep(small_sweep(grid=[
        {"path": "controller.k_a", "values": []}])), 2, "grid"),
    Case("sweep-grid-unknown-key", sweep(small_sweep(grid=[
        {"path": "controller.nope", "values": [1]}])), 2, "controller.nope"),
    Case("sweep-grid-1e9-runs", sweep(small_sweep(grid=[
        {"path": "controller.k_a", "values": list(range(1, 1001))},
        {"path": "controller.k_p", "values": list(range(1, 1001))},
        {"path": "controller.eta", "values": [0.1 * i for i in range(1, 1001)]}])), 2, ""),
    Case("sweep-draws-huge", sweep(small_sweep(draws=10_000_000)), 2, "draws"),
    Case("sweep-file-dev-zero", lambda t: ["sweep", "/dev/zero", "-o", os.path.join(t, "sw")], 2,
         "/dev/zero"),
    Case("sweep-file-fifo", lambda t: ["sweep", fifo(t, "sw.yaml"), "-o", os.path.join(t, "sw")],
         2, "FIFO"),
    Case("sweep-file-directory", lambda t: ["sweep", t, "-o", os.path.join(t, "sw")], 2,
         "directory"),
    Case("sweep-file-nul", sweep("base: e2a\x00\n"), 2, ""),
    Case("sweep-file-invalid-utf8", sweep(b"base: e2a\nname: \xff\n"), 2, "not UTF-8"),
    Case("sweep-file-surrogate", sweep(b"base: e2a\nname: \xed\xa0\x80\n"), 2, "not UTF-8"),
    Case("sweep-base-dev-zero", sweep(small_sweep(base="/dev/zero")), 2, "base"),
    Case("sweep-base-fifo", sweep(lambda t: small_sweep(base=fifo(t, "b.yaml"))), 2, "base"),
    Case("sweep-base-directory", sweep(lambda t: small_sweep(base=t)), 2, "base"),
    Case("sweep-base-sparse", sweep(lambda t: small_sweep(base=(lambda p: (
        os.truncate(p, 10 << 30), p)[1])(scn_file(t, name="b.yaml")))), 2, "base"),
    Case("sweep-checkpoint-nan", sweep(small_sweep(), "--checkpoint", "nan"), 2, "--checkpoint"),
    Case("sweep-checkpoint-inf", sweep(small_sweep(), "--checkpoint", "inf"), 2, "--checkpoint"),
    Case("sweep-checkpoint-1e300", sweep(small_sweep(), "--checkpoint", "1e300"), 2,
         "--checkpoint"),
    Case("sweep-jobs-1e9", sweep(small_sweep(), "-j", "1000000000"), 2, "--jobs"),
    Case("sweep-force-and-resume", sweep(small_sweep(), "--force", "--resume"), 2,
         "exclude each other"),
    Case("sweep-output-is-file", lambda t: ["sweep", sweep_file(t, small_sweep()), "-o",
                                            write(t, "f", "x"), "-q"], 1, ""),
    Case("sweep-ok", sweep(small_sweep()), 0),
    # -- outputs -----------------------------------------------------------------------------------
    Case("output-is-file", lambda t: ["simulate", scn_file(t), "-o", write(t, "f", "x"), "-q"], 1,
         "cannot be created"),
    Case("output-below-file", lambda t: ["simulate", scn_file(t), "-o",
                                         os.path.join(write(t, "f", "x"), "run"), "-q"], 1,
         "cannot be created"),
    Case("output-dev-null", lambda t: ["simulate", scn_file(t), "-o", "/dev/null", "-q"], 1, ""),
    Case("output-name-too-long", lambda t: ["simulate", scn_file(t), "-o",
                                            os.path.join(t, "x" * 5000), "-q"], 1, ""),
    Case("output-symlink-loop", lambda t: ["simulate", scn_file(t), "-o",
                                           symlink(t, "o", "o"), "-q"], 1, ""),
    Case("output-unwritable", lambda t: ["simulate", "e2c", "-o",
                                         os.path.join(unwritable_dir(t), "run"), "-q"], 1,
         "Permission denied", preexec=as_nobody),
    Case("output-file-size-limit", simulate(lambda t: scn_file(t)), 1, "File too large",
         preexec=fsize_limit, check=no_output),
    Case("output-earlier-run", lambda t: (subprocess.run([BIN, "simulate", scn_file(t), "-o",
                                                          os.path.join(t, "out"), "-q"]),
                                          ["simulate", scn_file(t), "-o", os.path.join(t, "out"),
                                           "-q"])[1], 2, "pass --force", out="out"),
    Case("output-summary-is-directory", lambda t: (os.makedirs(os.path.join(
        t, "out", "summary.json")), ["simulate", scn_file(t), "-o", os.path.join(t, "out"), "-q",
                                     "-f"])[1], 1, "summary.json"),
    Case("output-concurrent-force", lambda t: ["validate", "e1a"], 0,
         check=concurrent_forced_runs),
    # -- plot --------------------------------------------------------------------------------------
    Case("plot-binary-csv", damaged_run(lambda d: write(d, "trajectory.csv", os.urandom(5000))), 2,
         "trajectory.csv"),
    Case("plot-truncated-csv", damaged_run(lambda d: edit_csv(
        d, lambda ls: ["".join(ls)[:3001]])), 2, "trajectory.csv"),
    Case("plot-nan-csv", damaged_run(lambda d: edit_csv(d, set_first_cell("nan"))), 2,
         "trajectory.csv"),
    Case("plot-inf-csv", damaged_run(lambda d: edit_csv(d, set_first_cell("inf"))), 2,
         "trajectory.csv"),
    Case("plot-csv-dev-zero", damaged_run(lambda d: replace_with(
        os.path.join(d, "trajectory.csv"), lambda p: os.symlink("/dev/zero", p))), 2,
         "trajectory.csv"),
    Case("plot-csv-fifo", damaged_run(lambda d: replace_with(
        os.path.join(d, "trajectory.csv"), os.mkfifo)), 2, "trajectory.csv"),
    Case("plot-json-broken", damaged_run(lambda d: write(d, "summary.json", "{")), 2,
         "summary.json"),
    Case("plot-json-deep", damaged_run(lambda d: write(d, "summary.json", "[" * 200000)), 2,
         "summary.json"),
    Case("plot-json-array", damaged_run(lambda d: write(d, "summary.json", "[1]")), 2,
         "summary.json"),
    Case("plot-json-name-html", damaged_run(lambda d: write(d, "summary.json", json.dumps(dict(
        json.load(open(os.path.join(d, "summary.json"))), name="</script><!--")))), 0),
    Case("plot-run-dir-is-file", lambda t: ["plot", write(t, "f", "x")], 2, "not a run directory"),
    Case("plot-python-dpi-nan", lambda t: (PYTHON, "-m", "ntrailer.plot", good_run(t), "--dpi",
                                           "nan"), 2, "--dpi"),
    Case("plot-python-nul-csv", lambda t: (PYTHON, "-m", "ntrailer.plot", (lambda d: (write(
        d, "trajectory.csv", b"t,status\n0\x00,ok\n"), d)[1])(good_run(t))), 2, "binary"),
]

if HAVE_MODULE:
    CASES += [
        Case("py-self-referencing-dict", python_module(
            "d = nt.load_scenario('e1a').to_dict(); d['controller']['me'] = d\n"
            "nt.load_scenario(d)"), 2),
        Case("py-deep-list", python_module(
            "x = []\nfor _ in range(50000):\n    x = [x]\n"
            "d = nt.load_scenario('e1a').to_dict(); d['initial']['beta'] = x\n"
            "nt.load_scenario(d)"), 2),
        Case("py-vehicle-new", python_module(
            "v = nt.Vehicle.__new__(nt.Vehicle)\nprint(v.trailer_count)"), 2),
        Case("py-parse-surrogate-str", python_module("nt.parse_scenario('name: a\\ud800')"), 2),
        Case("py-load-dev-zero", python_module("nt.load_scenario('/dev/zero')"), 2, "/dev/zero"),
        Case("py-load-directory", python_module("nt.load_scenario('TMP')"), 2, "directory"),
        Case("py-load-fifo", python_module(
            "import os\nos.mkfifo('TMP/f.yaml')\nnt.load_scenario('TMP/f.yaml')"), 2, "FIFO"),
        Case("py-parse-nul", python_module("nt.parse_scenario('name: a\\x00')"), 2, "binary"),
        Case("py-parse-deep-yaml", python_module("nt.parse_scenario('a: ' + '[' * 100000)"), 2,
             ""),
        Case("py-load-dict-nan", python_module(
            "d = nt.load_scenario('e1a').to_dict(); d['controller']['k_a'] = float('nan')\n"
            "nt.load_scenario(d)"), 2, "controller.k_a"),
        Case("py-load-dict-huge-int", python_module(
            "d = nt.load_scenario('e1a').to_dict(); d['simulation']['substeps'] = 10**400\n"
            "nt.load_scenario(d)"), 2, "simulation.substeps"),
        Case("py-load-dict-bytes-key", python_module(
            "d = nt.load_scenario('e1a').to_dict(); d[b'\\xff'] = 1\nnt.load_scenario(d)"), 2,
             ""),
    ]


def _limits(case: Case):
    def preexec():
        if not SANITIZED:
            resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if case.preexec:
            case.preexec()
    return preexec


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id, marks=[pytest.mark.xfail(
    reason=c.xfail, strict=True)] if c.xfail else []) for c in CASES])
def test_hostile_input(case: Case, tmp_path):
    tmp = str(tmp_path)
    built = case.setup(tmp)
    cmd = list(built) if isinstance(built, tuple) else [BIN, *built]
    env = dict(os.environ, **case.env)
    if case.preexec is as_nobody and os.getuid() == 0 and not nobody_can_run(tmp):
        pytest.skip("user nobody cannot run the CLI here (a parent folder is closed to others)")
    try:
        r = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, env=env,
                           timeout=XFAIL_TIMEOUT if case.xfail else TIMEOUT,
                           preexec_fn=_limits(case), cwd=tmp)
    except subprocess.TimeoutExpired:
        pytest.fail(f"hang: no answer within the timeout ({case.id})")
    finally:
        for root, dirs, _ in os.walk(tmp):  # let pytest remove what a case locked
            for d in dirs:
                with_mode = os.path.join(root, d)
                if not os.path.islink(with_mode):
                    os.chmod(with_mode, 0o755)
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode >= 0, f"killed by signal {-r.returncode}: {err[-500:]}"
    assert "Traceback" not in err, err[-3000:]
    expected = case.exit if isinstance(case.exit, tuple) else (case.exit,)
    assert r.returncode in expected, f"exit {r.returncode}, expected {case.exit}: {err[-1000:]}"
    if r.returncode != 0:
        lines = err.splitlines()
        assert len(lines) == 1, f"{len(lines)} lines on stderr: {err[:2000]}"
        line = lines[0]
        assert len(line) < 1000, f"a {len(line)}-character message"
        assert not re.search("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e]", line), line
        assert case.key in line, line
    if case.out:
        run_dir_consistent(os.path.join(tmp, case.out))
    if case.check:
        case.check(tmp, r)


def test_at_least_80_cases():
    assert len(CASES) >= 80
    assert len({c.id for c in CASES}) == len(CASES)
