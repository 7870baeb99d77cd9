"""ntrailer: cascaded VFO control of non-standard N-trailer robots.

The compiled core (``ntrailer._ntrailer``) is re-exported here: vehicle parameters, kinematics
helpers, references, the controller step by step and ``simulate``. Pure-Python subpackages such
as ``ntrailer.plot`` need nothing compiled and import without it; touching a compiled name then
raises an ImportError that says how to build the module.

    >>> import ntrailer
    >>> run = ntrailer.simulate("e4")           # the paper's E4, as `ntrailer simulate e4`
    >>> run["x_N"], run.summary["rms_position_error"]
"""

try:
    from ._ntrailer import *  # noqa: F401,F403
    from ._ntrailer import __version__  # noqa: F401
except ImportError as _error:  # extension not built: keep the pure-Python subpackages usable
    _extension_error = _error

    def __getattr__(name):
        if name.startswith("__"):
            raise AttributeError(name)
        raise ImportError(
            f"ntrailer.{name} needs the compiled module ntrailer._ntrailer, which could not be "
            f"imported ({_extension_error}). Build it with `cmake --preset release && cmake "
            f"--build --preset release` and set PYTHONPATH=build/release/python, or install the "
            f"package with pip (see the README's Python section)."
        ) from _extension_error
else:
    from . import _ntrailer as _core
    from ._sweep import sweep  # noqa: F401  (the thread pool's sweep plus Dask and resume)

    __all__ = [n for n in dir(_core) if not n.startswith("_")]
    del _core
