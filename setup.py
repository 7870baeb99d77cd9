"""Builds the Python package `ntrailer` with the project's own CMake build (offline).

    /usr/bin/python3 -m venv --system-site-packages V
    V/bin/pip install --no-build-isolation --no-index .

The version is the one of `project(VERSION ...)` in CMakeLists.txt. Metadata is in
pyproject.toml; this file adds the version and the CMake-driven extension, and ships the
command-line tool inside the package (ntrailer/_bin/ntrailer) for the `ntrailer` console
script.
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    match = re.search(r"project\(\s*ntrailer\s+VERSION\s+([0-9]+(?:\.[0-9]+)*)", text)
    if not match:
        raise RuntimeError("CMakeLists.txt: no project(ntrailer VERSION ...)")
    return match.group(1)


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """Configures the project with only the Python module on, builds the `_ntrailer` target
    and copies the module to where setuptools packs it."""

    def build_extension(self, ext):
        build_dir = Path(self.build_temp).resolve() / "cmake"
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build_dir),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython_EXECUTABLE={sys.executable}",
            "-DNTRAILER_BUILD_PYTHON=ON",
            "-DNTRAILER_BUILD_APPS=ON",
            "-DNTRAILER_BUILD_TESTS=OFF",
            "-DNTRAILER_BUILD_EXAMPLES=OFF",
            "-DNTRAILER_BUILD_BENCHMARKS=OFF",
        ]
        if shutil.which("ninja") and not (build_dir / "CMakeCache.txt").exists():
            configure += ["-G", "Ninja"]
        subprocess.run(configure, check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "_ntrailer",
                        "ntrailer_cli", "--parallel", jobs], check=True)
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = build_dir / "python" / "ntrailer" / f"_ntrailer{suffix}"
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, target)
        # The command-line tool, run by the `ntrailer` console script (ntrailer/_cli.py).
        tool = target.parent / "_bin" / "ntrailer"
        tool.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(build_dir / "bin" / "ntrailer", tool)


setup(
    version=project_version(),
    ext_modules=[CMakeExtension("ntrailer._ntrailer")],
    cmdclass={"build_ext": CMakeBuild},
)
