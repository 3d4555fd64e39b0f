"""The layering of the package holds (an AST walk of its imports), and its modules stay readable.

* the discrete model (``exu_floatbeam/model``) imports no solver (the standalone one, scipy.integrate,
  Exudyn), no compiled kernels and no matplotlib;
* only the kernels (``exu_floatbeam/kernels``) and the standalone solver's step loops import numba;
* only the Exudyn subpackage imports exudyn, and it never imports the standalone solver;
* only the plotting module (and the command line, which picks the backend) imports matplotlib;
* no module is longer than 450 lines, no function longer than 90.
"""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "exu_floatbeam"
MODULES = sorted(PACKAGE.rglob("*.py"))


def _imports(path: Path) -> set[str]:
    """Absolute names of everything ``path`` imports (relative imports resolved)."""
    tree = ast.parse(path.read_text())
    package = ["exu_floatbeam", *path.relative_to(PACKAGE).parts[:-1]]
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else []))
            else:
                base = node.module
            names.add(base)
            names |= {f"{base}.{a.name}" for a in node.names}
    return names


def _role(path: Path) -> str:
    parts = path.relative_to(PACKAGE).parts
    return parts[0] if len(parts) > 1 else path.stem


def test_the_walk_sees_the_layers():
    roles = {_role(p) for p in MODULES}
    assert {"model", "exudyn_model", "substrate", "galerkin", "kernels", "plotting", "scenario"} <= roles
    assert "exu_floatbeam.model.body" in _imports(PACKAGE / "model" / "system.py")


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_imports_respect_the_layers(path):
    names = _imports(path)
    role = _role(path)

    def uses(prefix):
        return sorted(n for n in names if n == prefix or n.startswith(prefix + "."))

    if role == "model":
        assert not uses("exu_floatbeam.galerkin") and not uses("scipy.integrate"), uses("exu_floatbeam.galerkin")
        assert not uses("exu_floatbeam.exudyn_model") and not uses("exudyn") and not uses("matplotlib")
        assert not uses("exu_floatbeam.kernels"), f"{path.name} imports the kernels: {uses('exu_floatbeam.kernels')}"
    if role not in ("kernels", "galerkin"):
        assert not uses("numba"), f"{path.name} imports numba"
    if role != "exudyn_model":
        assert not uses("exudyn"), f"{path.name} imports exudyn: {uses('exudyn')}"
    else:
        assert not uses("exu_floatbeam.galerkin"), "the Exudyn engine imports the standalone solver"
    if role not in ("plotting", "cli") and not path.stem.startswith("plot"):
        assert not uses("matplotlib"), f"{path.name} imports matplotlib"


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_modules_and_functions_stay_readable(path):
    text = path.read_text()
    assert len(text.splitlines()) <= 450, f"{path.name} has {len(text.splitlines())} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            assert length <= 90, f"{path.name}:{node.lineno} {node.name} has {length} lines"


def test_importing_the_plotting_module_keeps_the_users_backend():
    code = ("import matplotlib; matplotlib.use('svg'); import exu_floatbeam.plotting, exu_floatbeam.paper; "
            "print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().lower() == "svg"


def test_importing_the_package_does_not_import_exudyn_or_matplotlib():
    code = ("import sys, exu_floatbeam, exu_floatbeam.galerkin; "
            "print(sorted(m for m in ('exudyn', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
