"""The plotting functions take an in-memory SimulationResult as well as a run directory, and
draw the same thing from both: the data handed to the figures is compared, not the pixels."""
import numpy as np
import pytest

import ntrailer as nt
from ntrailer.plot import as_run, load_run, run_from_result
from ntrailer.plot.figures import plt, task_space_figure, time_plots_figure
from ntrailer.plot.overlay import overlay_time_plots_figure

# set-point, tracking, path with the joint guard's k_g and mode columns
CASES = ["e2a", "e4", "e2a-joint-limits"]


def _lines(fig):
    """Every line's data, axis by axis, in drawing order."""
    return [(ax.get_label(), np.asarray(line.get_xdata(), float),
             np.asarray(line.get_ydata(), float))
            for ax in fig.axes for line in ax.get_lines()]


@pytest.mark.parametrize("name", CASES)
def test_a_result_is_the_run_its_directory_holds(tmp_path, source_dir, name):
    result = nt.simulate(str(source_dir / "scenarios" / f"{name}.yaml"))
    result.write(str(tmp_path))
    from_dir, from_memory = load_run(str(tmp_path)), run_from_result(result)
    assert from_memory.columns == from_dir.columns
    assert np.array_equal(from_memory.data, from_dir.data)  # bit for bit: CSV is round-trip
    assert from_memory.status == from_dir.status
    assert from_memory.mode == from_dir.mode
    assert (len(from_memory.mode) > 0) == (name == "e2a-joint-limits")
    assert from_memory.summary == from_dir.summary
    assert from_memory.trailers == from_dir.trailers

    for make in (task_space_figure, time_plots_figure):
        a, b = make(result), make(str(tmp_path))
        try:
            la, lb = _lines(a), _lines(b)
            assert len(la) == len(lb) > 0
            for (na, xa, ya), (nb, xb, yb) in zip(la, lb):
                assert na == nb
                assert np.array_equal(xa, xb) and np.array_equal(ya, yb), na
            assert a._suptitle is None or a._suptitle.get_text() == b._suptitle.get_text()
        finally:
            plt.close(a)
            plt.close(b)


def test_overlay_takes_results_and_directories_alike(tmp_path):
    runs = [nt.simulate(n) for n in ("e1a", "e1b")]
    runs[1].write(str(tmp_path))
    fig = overlay_time_plots_figure([runs[0], str(tmp_path)])
    try:
        error = next(ax for ax in fig.axes if ax.get_label() == "error")
        labels = [line.get_label() for line in error.get_lines()]
        assert labels[:2] == ["e1a", "e1b"]
        assert np.array_equal(error.get_lines()[1].get_xdata(), runs[1]["t"])
    finally:
        plt.close(fig)


def test_something_else_is_refused_with_its_type():
    with pytest.raises(TypeError, match="cannot plot a int: give a run directory, a Run or a "
                                        "SimulationResult"):
        as_run(42)
