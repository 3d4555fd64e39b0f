"""The floor plan holds (an AST walk of the package's imports), and its modules stay readable.

* no import cycle: the import graph of ``exu_floatbeam`` (every import, also those inside functions, but not those
  under ``if TYPE_CHECKING:``; a package's ``__init__`` is no node of its own: an import of a name it re-exports
  is an arrow to the module that defines the name) has no strongly connected component of more than one module;
* the layers (docs/architecture.md): the discrete model (``exu_floatbeam/model``) imports nothing above it (no
  Scenario, no engine, no solver, no matplotlib); only ``exudyn_model/`` imports exudyn, and it never imports the
  standalone engine; only the plotting modules and the command line import matplotlib; only ``kernels/`` and
  ``galerkin/`` import numba;
* a module above 500 lines is reported (a warning), above 800 it fails; no function is longer than 120 lines.
"""
import ast
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "exu_floatbeam"
MODULES = sorted(PACKAGE.rglob("*.py"))
WARN_LINES, MAX_LINES, MAX_FUNCTION_LINES = 500, 800, 120

# What the discrete model may import of the package: the layers below it (and itself).
MODEL_MAY_IMPORT = ("errors", "_validate", "_io", "substrate", "parameters", "model")


def _name(path: Path) -> str:
    parts = ["exu_floatbeam", *path.relative_to(PACKAGE).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


NAMES = {_name(p): p for p in MODULES}


def _is_package(name: str) -> bool:
    return NAMES[name].name == "__init__.py"


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            skip |= {id(n) for n in ast.walk(node) if n is not node.test}
    return skip


def _statements(path: Path, with_type_checking: bool = True):
    """``(module, imported names, line)`` of every import in ``path``, relative imports made absolute."""
    tree = ast.parse(path.read_text())
    skip = set() if with_type_checking else _type_checking_nodes(tree)
    name = _name(path)
    package = name if _is_package(name) else name.rsplit(".", 1)[0]
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, (), node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            yield module, tuple(a.name for a in node.names), node.lineno


def _imports(path: Path, with_type_checking: bool = True) -> set[str]:
    """Absolute names of everything ``path`` imports (modules and ``module.name``)."""
    names = set()
    for module, imported, _ in _statements(path, with_type_checking):
        names |= {module, *(f"{module}.{n}" for n in imported)}
    return names


def _defining_module(package: str, name: str, seen=()) -> str | None:
    """The module that ``package``'s ``__init__`` takes ``name`` from (None: the ``__init__`` defines it)."""
    if f"{package}.{name}" in NAMES:
        return _module_node(f"{package}.{name}", seen)
    for module, imported, _ in _statements(NAMES[package], with_type_checking=False):
        if name in imported and module in NAMES and module not in seen:
            return _module_node(module, seen + (package,), name)
    return None


def _module_node(module: str, seen=(), name: str | None = None) -> str | None:
    """The graph node of an import of ``module`` (and of its ``name``): a module, or what a package hands on."""
    if module not in NAMES:
        return None
    if not _is_package(module):
        return module
    return _defining_module(module, name, seen) if name else None


def import_graph() -> dict[str, dict[str, int]]:
    """Module -> {imported module: line} for every module of the package but the ``__init__`` files."""
    graph = {}
    for name, path in NAMES.items():
        if _is_package(name):
            continue
        edges = {}
        for module, imported, line in _statements(path, with_type_checking=False):
            if not module.startswith("exu_floatbeam"):
                continue
            targets = [_module_node(module, (), n) for n in imported] if imported else [_module_node(module)]
            for target in targets:
                if target and target != name:
                    edges.setdefault(target, line)
        graph[name] = edges
    return graph


def strongly_connected(graph: dict[str, dict]) -> list[list[str]]:
    """Tarjan's strongly connected components of more than one node."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10_000))
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def a_cycle(graph: dict[str, dict[str, int]], component: list[str]) -> list[str]:
    """One loop of imports inside ``component``, as ``a.py:line -> b`` steps (a breadth-first path back)."""
    start, members = component[0], set(component)
    previous, queue = {start: None}, [start]
    while queue:
        v = queue.pop(0)
        for w in graph[v]:
            if w == start:
                path = [v]
                while previous[path[-1]] is not None:
                    path.append(previous[path[-1]])
                path = path[::-1] + [start]
                return [f"{a}:{graph[a][b]} -> {b}" for a, b in zip(path[:-1], path[1:])]
            if w in members and w not in previous:
                previous[w] = v
                queue.append(w)
    return []


def test_the_graph_sees_the_package():
    graph = import_graph()
    assert "exu_floatbeam.scenario" in graph and "exu_floatbeam.exudyn_model.run" in graph
    assert "exu_floatbeam.model" not in graph      # a package's __init__ is no node
    # an import through a package's face is an arrow to the module behind it
    assert "exu_floatbeam.substrate._curve" in graph["exu_floatbeam.scenario"]
    assert strongly_connected({"a": {"b": 1}, "b": {"c": 2}, "c": {"a": 3}, "d": {"a": 4}}) == [["a", "b", "c"]]
    assert a_cycle({"a": {"b": 1}, "b": {"a": 7}}, ["a", "b"]) == ["a:1 -> b", "b:7 -> a"]


def test_no_import_cycles():
    graph = import_graph()
    cycles = strongly_connected(graph)
    report = "\n".join(f"cycle of {len(c)} modules: {', '.join(c)}\n    " + "\n    ".join(a_cycle(graph, c))
                       for c in cycles)
    assert not cycles, f"import cycles:\n{report}"


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_imports_respect_the_layers(path):
    names = _imports(path)
    parts = path.relative_to(PACKAGE).parts
    room = parts[0] if len(parts) > 1 else path.stem

    def uses(prefix):
        return sorted(n for n in names if n == prefix or n.startswith(prefix + "."))

    if room == "model":   # (an annotation's import under TYPE_CHECKING is no arrow)
        above = sorted(n for n in _imports(path, with_type_checking=False)
                       if n.startswith("exu_floatbeam.") and n.split(".")[1] not in MODEL_MAY_IMPORT)
        assert not above, f"the model imports a layer above it: {above}"
        assert not uses("scipy.integrate") and not uses("matplotlib"), uses("scipy.integrate") + uses("matplotlib")
    if room != "exudyn_model":
        assert not uses("exudyn"), f"{path.name} imports exudyn: {uses('exudyn')}"
    else:
        assert not uses("exu_floatbeam.galerkin"), "the Exudyn engine imports the standalone engine"
    if room != "cli" and not path.stem.startswith("plot"):
        assert not uses("matplotlib"), f"{path.name} imports matplotlib"
    if room not in ("kernels", "galerkin"):
        assert not uses("numba"), f"{path.name} imports numba outside kernels/ and galerkin/"


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(PACKAGE)) for p in MODULES])
def test_modules_and_functions_stay_readable(path):
    text = path.read_text()
    lines = len(text.splitlines())
    assert lines <= MAX_LINES, f"{path.name} has {lines} lines (at most {MAX_LINES})"
    if lines > WARN_LINES:
        warnings.warn(f"{path.relative_to(PACKAGE)} has {lines} lines, more than {WARN_LINES}: does it hold one "
                      f"concept?", UserWarning, stacklevel=1)
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            assert length <= MAX_FUNCTION_LINES, f"{path.name}:{node.lineno} {node.name} has {length} lines"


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
