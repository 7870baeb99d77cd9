"""Reading a run directory: ``trajectory.csv`` and ``summary.json`` as written by
``ntrailer simulate`` (columns listed in include/ntrailer/io/run.hpp).

Angles are continuous (not wrapped) as the library logs them; lengths in m, time in s.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from dataclasses import dataclass, field

import numpy as np

TRAJECTORY_FILE = "trajectory.csv"
SUMMARY_FILE = "summary.json"


class RunDirError(Exception):
    """A run directory that lacks its files or holds unreadable ones."""


@dataclass(frozen=True)
class Trailer:
    length: float  #: L_i [m], hitch point to the trailer's axle midpoint
    hitch_offset: float  #: L_hi [m], > 0 behind the preceding axle, < 0 in front of it


@dataclass
class Run:
    """One run: the table by column name, the summary and the vehicle parameters."""

    directory: str
    summary: dict
    columns: list[str]
    data: np.ndarray  #: rows x columns (without status)
    status: list[str]
    wheel_radius: float  #: r [m]
    wheel_base: float  #: b [m]
    trailers: list[Trailer] = field(default_factory=list)
    #: the joint-limit guard's mode per row (task, guarded, pull_up, resumed); empty without limits
    mode: list[str] = field(default_factory=list)

    # ---- shape -------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return str(self.summary.get("name", os.path.basename(self.directory)))

    @property
    def scenario(self) -> dict:
        """The resolved scenario summary.json holds (the top level for runs of 0.1.0)."""
        return self.summary.get("scenario", self.summary)

    @property
    def n(self) -> int:
        """Number of trailers N."""
        return len(self.trailers)

    @property
    def tracking(self) -> bool:
        return self.summary.get("task") == "tracking"

    @property
    def sigma(self) -> float:
        return float(self.summary.get("sigma", 1.0))

    @property
    def task_label(self) -> str:
        """What ran, in words: 'set-point, backward', 'trajectory tracking, forward' or, for a
        path (whose segments change direction at each cusp), 'waypoint path, 1 cusp, starts
        forward'."""
        task = self.summary.get("task")
        direction = "backward" if self.sigma < 0 else "forward"
        if task == "path":
            segments = self.summary.get("path", {}).get("segments")
            if isinstance(segments, int) and not isinstance(segments, bool) and segments >= 1:
                cusps = segments - 1
                return f"waypoint path, {cusps} cusp{'' if cusps == 1 else 's'}, starts {direction}"
            return f"waypoint path, starts {direction}"
        if task == "tracking":
            return f"trajectory tracking, {direction}"
        return f"set-point, {direction}"

    def __len__(self) -> int:
        return self.data.shape[0]

    def col(self, name: str) -> np.ndarray:
        """A column by name (a view)."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"{self.directory}/{TRAJECTORY_FILE}: no column '{name}'") from None

    @property
    def t(self) -> np.ndarray:
        return self.col("t")

    # ---- limits (Eq. 41); None where the run has no wheel-speed limit --------------------------
    def limit(self, key: str) -> float | None:
        v = self.summary.get(key)
        return float(v) if v is not None and math.isfinite(float(v)) else None

    # ---- postures ----------------------------------------------------------------------------
    def postures(self) -> np.ndarray:
        """Postures of every segment: array (rows, N + 1, 3) of [theta_i, x_i, y_i], segment 0 the
        tractor, segment N the last trailer (the guidance segment)."""
        n = self.n
        out = np.empty((len(self), n + 1, 3))
        for i in range(n):
            out[:, i, 0] = self.col(f"theta_{i}")
            out[:, i, 1] = self.col(f"x_{i}")
            out[:, i, 2] = self.col(f"y_{i}")
        out[:, n, 0] = self.col("theta_N")
        out[:, n, 1] = self.col("x_N")
        out[:, n, 2] = self.col("y_N")
        return out

    # ---- reference ---------------------------------------------------------------------------
    @property
    def set_point(self) -> tuple[float, float, float] | None:
        """(theta_r, x_r, y_r) of a set-point task, else None."""
        sp = self.scenario.get("reference", {}).get("set_point")
        if sp is None:
            return None
        return float(sp["theta"]), float(sp["x"]), float(sp["y"])


#: Size caps of the two files (a run's CSV holds at most ~5e7 values, see kMaxTrajectoryValues).
MAX_TRAJECTORY_BYTES = 2 << 30
MAX_SUMMARY_BYTES = 64 << 20
#: Longest value quoted in a message.
MAX_QUOTED = 60
STATUS_NAMES = ("ok", "goal_reached", "invalid_input", "numerical_failure")
MODE_NAMES = ("task", "guarded", "pull_up", "resumed")
#: Columns every run has (the postures theta_i, x_i, y_i and beta_1..beta_N are added per N).
CORE_COLUMNS = ("t", "theta_N", "x_N", "y_N", "omega_0", "v_0", "e_theta", "e_x", "e_y",
                "theta_r", "x_r", "y_r", "omega_Nr", "v_Nr", "omega_N", "v_N", "omega_R",
                "omega_L", "We_norm")
_UNPRINTABLE = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069"
                          "\ud800-\udfff]")


def printable(text: str, keep: str = "") -> str:
    """`text` with every control character (C0, DEL, C1), line or paragraph separator,
    bidirectional override and lone surrogate replaced by '?', except those in `keep`."""
    return _UNPRINTABLE.sub(lambda m: m.group() if m.group() in keep else "?", text)


def quote(value, max_len: int = MAX_QUOTED) -> str:
    """`value` as one printable line for a message, shortened past `max_len` characters."""
    text = str(value)
    if len(text) > max_len:
        text = f"{text[:max_len]}... ({len(text)} characters)"
    return printable(text)


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return name
    return "not a regular file"


def read_bounded(path: str, max_bytes: int) -> bytes:
    """The bytes of the regular file `path`, at most `max_bytes` of them. Refuses directories,
    FIFOs, devices and sockets without blocking or reading them, and reads at most one byte past
    the cap (the rules of the library's read_bounded_file)."""
    shown = quote(path, 240)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise RunDirError(f"{shown}: missing (run `ntrailer simulate SCENARIO -o DIR` first)") \
            from None
    except OSError as e:
        raise RunDirError(f"{shown}: cannot be read: {quote(e.strerror)}") from None
    if not stat.S_ISREG(st.st_mode):
        raise RunDirError(f"{shown}: is {_kind(st.st_mode)}, not a file")
    if st.st_size > max_bytes:  # a sparse file would otherwise be read as zeros up to the cap
        raise RunDirError(f"{shown}: is larger than {max_bytes} bytes")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as e:
        raise RunDirError(f"{shown}: cannot be opened: {quote(e.strerror)}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise RunDirError(f"{shown}: is {_kind(st.st_mode)}, not a file")
        chunks, size = [], 0
        while size <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as e:
        raise RunDirError(f"{shown}: cannot be read: {quote(e.strerror)}") from None
    finally:
        os.close(fd)
    if size > max_bytes:
        raise RunDirError(f"{shown}: is larger than {max_bytes} bytes")
    return b"".join(chunks)


def _text(path: str, data: bytes) -> str:
    """`data` as text: no NUL byte, strict UTF-8 (no surrogates, no overlongs)."""
    nul = data.find(b"\0")
    if nul >= 0:
        raise RunDirError(f"{quote(path, 240)}: is binary (a NUL byte at offset {nul})")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise RunDirError(f"{quote(path, 240)}: is not UTF-8 text (byte offset {e.start})") \
            from None


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ValueError(f"a number out of range ({quote(text)})")
    return v


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


def _read_summary(path: str) -> dict:
    text = _text(path, read_bounded(path, MAX_SUMMARY_BYTES))
    try:
        summary = json.loads(text, parse_constant=_no_constant, parse_float=_finite_float)
    except RecursionError:
        raise RunDirError(f"{path}: is nested too deeply") from None
    except ValueError as e:
        raise RunDirError(f"{path}: is not valid JSON: {quote(e, 200)}") from None
    if not isinstance(summary, dict):
        raise RunDirError(f"{path}: must hold a JSON object (got {type(summary).__name__})")
    return summary


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_summary(path: str, s: dict) -> None:
    """The keys the plots read, by type: a wrong one is named instead of failing in a figure."""
    def bad(key: str, rule: str, got) -> RunDirError:
        return RunDirError(f"{path}: {key}: {rule} (got {quote(json.dumps(got))})")

    for key in ("name", "description"):
        if key in s and not isinstance(s[key], str):
            raise bad(key, "must be a string", s[key])
    if "task" in s and s["task"] not in ("tracking", "set_point", "path"):
        raise bad("task", "must be tracking, set_point or path", s["task"])
    for key in ("sigma", "folding_angle", "convergence_bound", "convergence_time",
                "omega_0_max", "v_0_max", "max_wheel_speed", "duration"):
        if s.get(key) is not None and not _number(s[key]):
            raise bad(key, "must be a finite number or null", s[key])
    for key in ("converged", "folded"):
        if key in s and not isinstance(s[key], bool):
            raise bad(key, "must be true or false", s[key])
    if "tractor_reversals" in s and not (isinstance(s["tractor_reversals"], int)
                                         and not isinstance(s["tractor_reversals"], bool)
                                         and s["tractor_reversals"] >= 0):
        raise bad("tractor_reversals", "must be a whole number >= 0", s["tractor_reversals"])
    if "max_abs_beta" in s and not (isinstance(s["max_abs_beta"], list)
                                    and all(_number(v) for v in s["max_abs_beta"])):
        raise bad("max_abs_beta", "must be a list of finite numbers", s["max_abs_beta"])
    jl = s.get("joint_limits", {})
    if not isinstance(jl, dict) or not isinstance(jl.get("limits", []), list) or not all(
            v is None or _number(v) for v in jl.get("limits", [])):
        raise bad("joint_limits", "must be an object whose limits are numbers or null", jl)
    scenario = s.get("scenario", s)
    if not isinstance(scenario, dict):
        raise bad("scenario", "must be an object", scenario)
    ref = scenario.get("reference", {})
    if not isinstance(ref, dict):
        raise bad("scenario.reference", "must be an object", ref)
    sp = ref.get("set_point")
    if sp is not None and not (isinstance(sp, dict)
                               and all(_number(sp.get(k)) for k in ("theta", "x", "y"))):
        raise bad("scenario.reference.set_point", "must hold finite theta, x and y", sp)


def _vehicle(path: str, s: dict) -> tuple[float, float, list[Trailer]]:
    try:
        vehicle = s.get("scenario", s)["vehicle"]
        tractor = vehicle["tractor"]
        values = [tractor["wheel_radius"], tractor["wheel_base"]]
        trailers = vehicle["trailers"]
        if not isinstance(trailers, list):
            raise TypeError("vehicle.trailers is not a list")
        for t in trailers:
            values += [t["length"], t["hitch_offset"]]
    except (KeyError, TypeError, IndexError) as e:
        raise RunDirError(f"{path}: lacks the vehicle parameters ({quote(e)})") from None
    if not all(_number(v) for v in values):
        raise RunDirError(f"{path}: vehicle: lengths must be finite numbers")
    if not (values[0] > 0 and values[1] > 0):
        raise RunDirError(f"{path}: vehicle.tractor: wheel_radius and wheel_base must be > 0")
    return (float(values[0]), float(values[1]),
            [Trailer(float(t["length"]), float(t["hitch_offset"])) for t in trailers])


def _read_trajectory(path: str, n: int):
    """(columns, data, status, mode) of trajectory.csv, every cell checked."""
    return _parse_trajectory(path, _text(path, read_bounded(path, MAX_TRAJECTORY_BYTES)), n)


def _parse_trajectory(path: str, text: str, n: int):
    """(columns, data, status, mode) of trajectory.csv's text; `path` names it in messages."""
    if not text.endswith("\n"):
        raise RunDirError(f"{path}: is truncated (its last line has no end)" if text
                          else f"{path}: is empty")
    lines = text[:-1].split("\n")
    header = lines[0].rstrip("\r").split(",")
    # The text columns come last: status, then mode when the vehicle has joint limits.
    text_cols = ["status", "mode"] if header[-2:] == ["status", "mode"] else ["status"]
    if header[-len(text_cols):] != text_cols or "t" not in header:
        raise RunDirError(f"{path}: not an ntrailer trajectory (header lacks t or status)")
    columns = header[:-len(text_cols)]
    if len(set(header)) != len(header) or "" in header:
        raise RunDirError(f"{path}: line 1: column names must be unique and non-empty")
    need = list(CORE_COLUMNS) + [f"beta_{i}" for i in range(1, n + 1)] + [
        f"{c}_{i}" for i in range(n) for c in ("theta", "x", "y")]
    missing = [c for c in need if c not in columns]
    if missing:
        raise RunDirError(f"{path}: line 1: lacks the column '{quote(missing[0])}' "
                          f"(summary.json gives {n} trailers)")
    rows = lines[1:]
    if not rows:
        raise RunDirError(f"{path}: holds no rows")
    cells = len(header)
    for i, ln in enumerate(rows):
        if ln.count(",") != cells - 1:
            raise RunDirError(f"{path}: line {i + 2}: has {ln.count(',') + 1} cells; the header "
                              f"has {cells}")
    split = [ln.rstrip("\r").rsplit(",", len(text_cols)) for ln in rows]
    status = [c[1] for c in split]
    mode = [c[2] for c in split] if len(text_cols) == 2 else []
    for names, values, what in ((STATUS_NAMES, status, "status"), (MODE_NAMES, mode, "mode")):
        for i, v in enumerate(values):
            if v not in names:
                raise RunDirError(f"{path}: line {i + 2}: {what} must be one of "
                                  f"{', '.join(names)} (got '{quote(v)}')")
    try:
        data = np.loadtxt([c[0] for c in split], delimiter=",", ndmin=2, dtype=float,
                          comments=None)
    except ValueError as e:
        raise RunDirError(f"{path}: malformed row: {quote(e, 200)}") from None
    if data.shape != (len(rows), len(columns)):
        raise RunDirError(f"{path}: rows do not match the header's {len(columns)} columns")
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = (int(k) for k in np.argwhere(bad)[0])
        raise RunDirError(f"{path}: line {r + 2}: {columns[c]} is not a finite number "
                          f"(got {data[r, c]!r})")
    t = data[:, columns.index("t")]
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        r = int(np.argmax(~(np.diff(t) > 0))) + 1
        raise RunDirError(f"{path}: line {r + 2}: t must increase from row to row")
    return columns, data, status, mode


def load_run(directory: str) -> Run:
    """Reads a run directory. Raises RunDirError, one line naming the file and the reason, for
    anything the plots could not use: a missing, unreadable, oversized, binary or non-UTF-8
    file, JSON that is broken or has wrong types, a CSV row that is truncated, not a number,
    NaN or infinite, or that does not match the header and the vehicle."""
    if not os.path.isdir(directory):
        raise RunDirError(f"{quote(directory, 240)}: not a run directory (no such directory)")
    csv_path = os.path.join(directory, TRAJECTORY_FILE)
    json_path = os.path.join(directory, SUMMARY_FILE)
    for path in (csv_path, json_path):  # the CSV is named first when both are missing
        if not os.path.lexists(path):
            raise RunDirError(f"{quote(path, 240)}: missing (run `ntrailer simulate SCENARIO -o "
                              "DIR` first)")
    summary = _read_summary(json_path)
    _check_summary(json_path, summary)
    wheel_radius, wheel_base, trailers = _vehicle(json_path, summary)
    columns, data, status, mode = _read_trajectory(csv_path, len(trailers))
    return Run(directory, summary, columns, data, status, wheel_radius, wheel_base, trailers,
               mode)


def run_from_result(result, label: str | None = None) -> Run:
    """A Run from an in-memory ntrailer.SimulationResult (what ntrailer.simulate returns): the
    same table, status, mode and summary as the run directory it would write, without writing
    one. `label` stands for the directory in messages (default: the run's name)."""
    summary = result.summary
    label = label or f"<{summary.get('name', 'run')}>"
    _check_summary(label, summary)
    wheel_radius, wheel_base, trailers = _vehicle(label, summary)
    # The text the run directory would hold, read by the same checks: the same numbers (the
    # CSV's numbers round-trip), statuses and guard modes as load_run gives for it.
    columns, data, status, mode = _parse_trajectory(label, result.trajectory_csv(),
                                                    len(trailers))
    return Run(label, summary, columns, data, status, wheel_radius, wheel_base, trailers, mode)


def as_run(source) -> Run:
    """A Run from whatever the plotting functions are given: a Run, a run directory (str or
    os.PathLike) or an in-memory SimulationResult."""
    if isinstance(source, Run):
        return source
    if isinstance(source, (str, os.PathLike)):
        return load_run(os.fspath(source))
    if hasattr(source, "summary") and hasattr(source, "columns"):
        return run_from_result(source)
    raise TypeError(f"cannot plot a {type(source).__name__}: give a run directory, a Run or a "
                    "SimulationResult")
