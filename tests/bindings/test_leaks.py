"""10,000 constructions leak nothing: neither the C++ heap (glibc's mallinfo2, which sees every
operator new) nor Python's allocator (tracemalloc) grows, and no object outlives its last
reference (weakref) or gains references from being used (refcount)."""
import ctypes
import gc
import os
import sys
import tracemalloc
import weakref

import numpy as np
import pytest

import ntrailer as nt

ITERATIONS = 10_000
# A Vehicle with 50 trailers holds 800 bytes of C++ heap; a controller copies it, so leaking any
# of them 10,000 times would grow the heap by megabytes. The slack covers allocator noise.
HEAP_SLACK = 256 * 1024
PY_SLACK = 256 * 1024


class _Mallinfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
        "fordblks", "keepcost")]


_libc = ctypes.CDLL(None)
_libc.mallinfo2.restype = _Mallinfo2
# Under AddressSanitizer malloc is ASan's, and glibc's statistics see none of it.
SANITIZED = bool(os.environ.get("NTRAILER_SANITIZED"))


def heap_in_use():
    gc.collect()
    info = _libc.mallinfo2()
    return info.uordblks + info.hblkhd


def python_in_use():
    gc.collect()
    return tracemalloc.get_traced_memory()[0]


def growth(body, iterations=ITERATIONS, warmup=200):
    for _ in range(warmup):
        body()
    tracemalloc.start()
    try:
        heap0, py0 = heap_in_use(), python_in_use()
        for _ in range(iterations):
            body()
        return heap_in_use() - heap0, python_in_use() - py0
    finally:
        tracemalloc.stop()


TRACTOR = nt.TractorParams(max_wheel_speed=10.0)
TRAILERS = [nt.TrailerParams(0.229, 0.048)] * 50
BETA = np.zeros(50)


def construct_and_step():
    v = nt.Vehicle(TRACTOR, TRAILERS)
    ctl = nt.CascadedVfoController(v, nt.ControllerParams(task=nt.Task.tracking))
    ref = nt.ReferenceSampler(nt.LissajousTrajectory(), -1.0)
    out = ctl.step(ref.sample(0.0), nt.Posture(0.0, 0.1, 0.2), BETA)
    assert out.status is nt.ControlStatus.ok
    out.command, out.error, out.wheels, v.lengths, nt.segment_poses(v, np.zeros(53))


def failed_construction():
    with pytest.raises(nt.ParameterError):
        nt.Vehicle(TRACTOR, TRAILERS + [nt.TrailerParams(hitch_offset=0.0)])
    with pytest.raises(nt.ParameterError):
        nt.CascadedVfoController(nt.Vehicle(TRACTOR, TRAILERS), nt.ControllerParams(k_p=-1.0))


SMALL_RUN = {**nt.load_scenario("e4").to_dict(), "simulation": {"duration": 0.05}}


def small_simulation():
    run = nt.simulate(SMALL_RUN)
    assert len(run["x_N"]) == 6 and run.summary["samples"] == 6


def bad_scenario():
    with pytest.raises(nt.ScenarioError):
        nt.simulate({**SMALL_RUN, "simulation": {"duration": -1.0}})


@pytest.mark.parametrize("body,iterations", [
    (construct_and_step, ITERATIONS),
    (failed_construction, ITERATIONS),
    (small_simulation, 1_000),
    (bad_scenario, 1_000),
])
def test_constructions_leak_nothing(body, iterations):
    arguments = (TRACTOR, TRAILERS, BETA, SMALL_RUN)
    references = [sys.getrefcount(o) for o in arguments]
    heap, py = growth(body, iterations)
    print(f"{body.__name__}: {iterations} iterations, C++ heap {heap:+d} B, Python {py:+d} B")
    if not SANITIZED:
        assert heap < HEAP_SLACK
    assert py < PY_SLACK
    # Using an object as an argument leaves it no extra reference.
    assert [sys.getrefcount(o) for o in arguments] == references


@pytest.mark.skipif(SANITIZED, reason="glibc's heap statistics do not see ASan's allocator")
def test_the_leak_check_sees_a_leak():
    # The measurement itself must be able to fail: keeping every vehicle alive is a "leak".
    kept = []
    heap, _ = growth(lambda: kept.append(nt.Vehicle(TRACTOR, TRAILERS)), 2_000, warmup=10)
    assert heap > 2_000 * 50 * 16


def test_objects_die_with_their_last_reference():
    v = nt.Vehicle(TRACTOR, TRAILERS)
    ctl = nt.CascadedVfoController(v, nt.ControllerParams())
    run = nt.simulate(SMALL_RUN)
    column = run["x_N"]
    refs = [weakref.ref(o) for o in (v, ctl, run)]
    del v, ctl, run
    gc.collect()
    assert [r() for r in refs] == [None, None, None]
    # a column outlives its result: it owns its data
    assert column[0] == SMALL_RUN["initial"]["x"]

