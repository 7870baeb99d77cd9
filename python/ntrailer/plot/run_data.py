"""Reading a run directory: ``trajectory.csv`` and ``summary.json`` as written by
``ntrailer simulate`` (columns listed in include/ntrailer/io/run.hpp).

Angles are continuous (not wrapped) as the library logs them; lengths in m, time in s.
"""

from __future__ import annotations

import json
import math
import os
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


def _require(path: str) -> None:
    if not os.path.isfile(path):
        raise RunDirError(f"{path}: missing (run `ntrailer simulate SCENARIO -o DIR` first)")


def load_run(directory: str) -> Run:
    """Reads a run directory. Raises RunDirError naming the file when one is missing or bad."""
    if not os.path.isdir(directory):
        raise RunDirError(f"{directory}: not a run directory (no such directory)")
    csv_path = os.path.join(directory, TRAJECTORY_FILE)
    json_path = os.path.join(directory, SUMMARY_FILE)
    _require(csv_path)
    _require(json_path)
    try:
        with open(json_path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        raise RunDirError(f"{json_path}: cannot be read: {e}") from None
    try:
        with open(csv_path, encoding="utf-8") as f:
            header = f.readline().strip().split(",")
            lines = f.read().splitlines()
    except OSError as e:
        raise RunDirError(f"{csv_path}: cannot be read: {e}") from None
    # The text columns come last: status, then mode when the vehicle has joint limits.
    text = ["status", "mode"] if header[-2:] == ["status", "mode"] else ["status"]
    if not header or header[-len(text):] != text or "t" not in header:
        raise RunDirError(f"{csv_path}: not an ntrailer trajectory (header lacks t or status)")
    columns = header[:-len(text)]
    if not lines:
        raise RunDirError(f"{csv_path}: holds no rows")
    try:
        cells = [ln.rsplit(",", len(text))[1:] for ln in lines]
        status = [c[0] for c in cells]
        mode = [c[1] for c in cells] if len(text) == 2 else []
        data = np.loadtxt(lines, delimiter=",", usecols=range(len(columns)), ndmin=2)
    except (IndexError, ValueError) as e:
        raise RunDirError(f"{csv_path}: malformed row: {e}") from None
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise RunDirError(f"{csv_path}: rows do not match the header's {len(columns)} columns")

    try:
        vehicle = summary.get("scenario", summary)["vehicle"]
        tractor = vehicle["tractor"]
        trailers = [Trailer(float(t["length"]), float(t["hitch_offset"]))
                    for t in vehicle["trailers"]]
        wheel_radius = float(tractor["wheel_radius"])
        wheel_base = float(tractor["wheel_base"])
    except (KeyError, TypeError, ValueError) as e:
        raise RunDirError(f"{json_path}: lacks the vehicle parameters ({e})") from None
    return Run(directory, summary, columns, data, status, wheel_radius, wheel_base, trailers,
               mode)
