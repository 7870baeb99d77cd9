"""The vehicle drawn to scale: each segment's outline in its own frame, shared by the figures and
the HTML animation (which receives these templates and only moves them).

Segment frame: origin at the axle midpoint P_i, x along theta_i (forward), y to the left.
Known to scale from the run: the wheel base b (wheels at y = +-b/2), the wheel radius r (a wheel
is drawn 2r long), the trailer lengths L_i (drawbar from P_i to the hitch point
H_i = P_i + L_i [cos theta_i, sin theta_i]) and the hitch offsets L_hi (the preceding segment's bar
from its axle to H_i, H_i = P_{i-1} - L_hi [cos theta_{i-1}, sin theta_{i-1}]). The run does not
know the bodies' size, so they are drawn in fixed proportion to b (the constants below), and
every trailer is drawn with the tractor's wheel track b.
"""

from __future__ import annotations

import math

import numpy as np

from .run_data import Run

#: Tractor body, front and rear edge from the axle [multiples of b].
TRACTOR_FRONT = 0.75
TRACTOR_REAR = 0.35
#: Half width of every body [multiples of b]; wheels sit at +-b/2 outside it.
BODY_HALF_WIDTH = 0.38
#: Trailer body half length [multiples of b], at most TRAILER_BODY_MAX_FRACTION L_i.
TRAILER_BODY_HALF_LENGTH = 0.30
TRAILER_BODY_MAX_FRACTION = 0.40
#: Wheel width [multiples of b]; its length is the wheel diameter 2r.
WHEEL_WIDTH = 0.12
#: Hitch point marker radius [multiples of b].
HITCH_RADIUS = 0.055


def _rect(x0: float, x1: float, y0: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def segment_templates(run: Run) -> list[list[dict]]:
    """Shapes of segments 0 (tractor) .. N (last trailer) in their own frames.

    Each shape is {"role": body|front|wheel|bar|hitch|guidance, "kind": polygon|line|circle,
    "points": [[x, y], ...]} (a circle: one centre point and "radius")."""
    b, r, n = run.wheel_base, run.wheel_radius, run.n
    ww = WHEEL_WIDTH * b
    wheels = [
        {"role": "wheel", "kind": "polygon", "points": _rect(-r, r, s * b / 2 - ww / 2, s * b / 2 + ww / 2)}
        for s in (1.0, -1.0)
    ]
    hw = BODY_HALF_WIDTH * b
    out: list[list[dict]] = []
    for i in range(n + 1):
        shapes: list[dict] = []
        if i == 0:
            shapes.append({"role": "body", "kind": "polygon",
                           "points": _rect(-TRACTOR_REAR * b, TRACTOR_FRONT * b, -hw, hw)})
            tip = (TRACTOR_FRONT - 0.08) * b
            shapes.append({"role": "front", "kind": "polygon",
                           "points": [[tip, 0.0], [tip - 0.28 * b, 0.16 * b],
                                      [tip - 0.28 * b, -0.16 * b]]})
        else:
            L = run.trailers[i - 1].length
            hl = min(TRAILER_BODY_HALF_LENGTH * b, TRAILER_BODY_MAX_FRACTION * L)
            shapes.append({"role": "body", "kind": "polygon", "points": _rect(-hl, hl, -hw, hw)})
        shapes.extend(wheels)
        if i >= 1:  # drawbar of trailer i to its hitch point H_i
            L = run.trailers[i - 1].length
            shapes.append({"role": "bar", "kind": "line", "points": [[0.0, 0.0], [L, 0.0]]})
            shapes.append({"role": "hitch", "kind": "circle", "points": [[L, 0.0]],
                           "radius": HITCH_RADIUS * b})
        if i < n:  # this segment's bar from its axle to the next trailer's hitch point
            Lh = run.trailers[i].hitch_offset
            shapes.append({"role": "bar", "kind": "line", "points": [[0.0, 0.0], [-Lh, 0.0]]})
        if i == n:
            shapes.append({"role": "guidance", "kind": "circle", "points": [[0.0, 0.0]],
                           "radius": 0.6 * HITCH_RADIUS * b})
        out.append(shapes)
    return out


def place(points, pose) -> np.ndarray:
    """Local points (k, 2) moved to the world by a pose [theta, x, y]."""
    th, x, y = pose
    c, s = math.cos(th), math.sin(th)
    p = np.asarray(points, dtype=float)
    return np.column_stack((x + c * p[:, 0] - s * p[:, 1], y + s * p[:, 0] + c * p[:, 1]))


def hitch_points(run: Run, poses: np.ndarray) -> np.ndarray:
    """H_1..H_N (N, 2) for one instant's postures (N + 1, 3)."""
    return np.array([place([[run.trailers[i - 1].length, 0.0]], poses[i])[0]
                     for i in range(1, run.n + 1)])


def vehicle_extent(run: Run, poses: np.ndarray) -> tuple[float, float, float, float]:
    """Bounding box (xmin, xmax, ymin, ymax) of the drawn vehicle at one instant."""
    pts = np.vstack([place(s["points"], poses[i])
                     for i, shapes in enumerate(segment_templates(run)) for s in shapes])
    return pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max()
