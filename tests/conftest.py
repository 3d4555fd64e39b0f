"""Shared test helpers."""
import importlib
import importlib.util
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")   # the package never chooses a backend; the tests draw into files only

ROOT = Path(__file__).resolve().parents[1]
SLOW_LIST = Path(__file__).with_name("slow_tests.txt")


def _slow_ids() -> set[str]:
    """The lines of tests/slow_tests.txt: node ids of tests (of a second or more, or sharing a costly fixture
    with one) that carry no marker in their file; a test function's name stands for all its parameters, a file
    for all its tests."""
    lines = (line.strip() for line in SLOW_LIST.read_text().splitlines())
    return {line for line in lines if line and not line.startswith("#")}


def pytest_collection_modifyitems(config, items):
    """Mark the tests of tests/slow_tests.txt slow (``make test-fast`` runs ``-m "not slow"``).

    When the whole suite is collected, a line that names no test is an error: a renamed slow test must not turn
    fast unnoticed.
    """
    slow = _slow_ids()
    seen = set()
    for item in items:
        node = item.nodeid
        # an entry is a test, a test function with all its parameters, or a whole file
        entries = {node, node.split("[", 1)[0], node.split("::", 1)[0]} & slow
        if entries:
            item.add_marker(pytest.mark.slow)
            seen |= entries
    whole = not config.args or [Path(a).resolve() for a in config.args] == [ROOT / "tests"]
    collected_files = {item.nodeid.split("::", 1)[0] for item in items}
    # an entry is stale when its file is gone, or when its file was collected without it; a file skipped as a
    # whole (an optional extra that is not installed, e.g. PyElastica) yields no items and is not stale
    stale = sorted(entry for entry in slow - seen
                   if not (ROOT / entry.split("::", 1)[0]).is_file()
                   or entry.split("::", 1)[0] in collected_files)
    if whole and stale and not config.getoption("keyword") and not config.getoption("markexpr", default=""):
        raise pytest.UsageError(f"tests/slow_tests.txt names tests that do not exist (renamed or removed?): "
                                f"{stale[:5]}{' ...' if len(stale) > 5 else ''}")


@pytest.fixture
def load_script():
    """Import a script of the repository: ``load_script("validation", "modes_table")`` imports the package
    module ``validation.modes_table``; ``load_script("examples", "towed_payload")`` loads the example file."""
    def load(folder: str, name: str):
        if folder == "validation":
            return importlib.import_module(f"validation.{name}")
        path = ROOT / folder / f"{name}.py"
        spec = importlib.util.spec_from_file_location(f"{folder}_{name}", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # frozen dataclasses with postponed annotations look themselves up here
        spec.loader.exec_module(module)
        return module
    return load
