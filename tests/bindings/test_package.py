"""The package around the module: the pure-Python part imports without the extension, the
stubs cover the module, and there is one version number."""
import ast
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import ntrailer as nt
import ntrailer._ntrailer as core


def test_version_is_the_cmake_projects(source_dir):
    text = (source_dir / "CMakeLists.txt").read_text()
    version = re.search(r"project\(ntrailer\s+VERSION\s+([0-9.]+)", text).group(1)
    assert nt.__version__ == core.__version__ == version


def test_top_level_reexports_the_module():
    public = {n for n in dir(core) if not n.startswith("_")}
    assert public <= set(dir(nt))
    assert set(nt.__all__) == public
    assert nt.simulate is core.simulate


def test_stubs_cover_every_public_name(source_dir):
    package = Path(nt.__file__).parent
    assert (package / "py.typed").exists()
    stub = ast.parse((package / "_ntrailer.pyi").read_text())
    names = set()
    for node in stub.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets)
    public = {n for n in dir(core) if not n.startswith("_")}
    assert public - names == set(), "names without a stub"
    for cls in ("Vehicle", "CascadedVfoController", "SimulationResult", "ControlOutput"):
        stub_cls = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == cls)
        members = {n.name for n in stub_cls.body if isinstance(n, ast.FunctionDef)}
        members |= {n.target.id for n in stub_cls.body if isinstance(n, ast.AnnAssign)}
        runtime = {n for n in dir(getattr(core, cls)) if not n.startswith("_")}
        assert runtime - members == set(), f"{cls}: members without a stub"


def test_every_public_callable_has_a_docstring():
    for name in dir(core):
        obj = getattr(core, name)
        if name.startswith("_") or not callable(obj):
            continue
        assert (obj.__doc__ or "").strip(), name


def test_pure_python_part_imports_without_the_extension(tmp_path, source_dir):
    # The source package alone (no compiled module), with a pure-Python subpackage as
    # ntrailer.plot is: importing works, touching a compiled name says how to build it.
    package = tmp_path / "ntrailer"
    shutil.copytree(source_dir / "python" / "ntrailer", package,
                    ignore=shutil.ignore_patterns("_ntrailer*.so", "__pycache__"))
    sub = package / "purepy_probe"
    sub.mkdir()
    (sub / "__init__.py").write_text("VALUE = 42\n")
    code = (
        "import ntrailer, ntrailer.purepy_probe\n"
        "assert ntrailer.purepy_probe.VALUE == 42\n"
        "try:\n"
        "    ntrailer.simulate\n"
        "except ImportError as e:\n"
        "    print(e)\n"
        "else:\n"
        "    raise SystemExit('no ImportError')\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert "ntrailer.simulate needs the compiled module ntrailer._ntrailer" in p.stdout
    assert "PYTHONPATH=build/release/python" in p.stdout


def test_build_tree_package_holds_every_source_file(source_dir):
    # The package next to the compiled module is python/ntrailer copied whole (subpackages and
    # their data files included), so that one PYTHONPATH serves both.
    package = Path(nt.__file__).parent
    if "site-packages" in str(package):
        pytest.skip("an installed package: setuptools chose its files")
    sources = source_dir / "python" / "ntrailer"
    wanted = {p.relative_to(sources) for p in sources.rglob("*")
              if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".so")}
    assert wanted, "no sources found"
    missing = [str(p) for p in wanted if not (package / p).is_file()]
    assert missing == []
    stale = [str(p) for p in wanted if (package / p).read_bytes() != (sources / p).read_bytes()]
    assert stale == []
