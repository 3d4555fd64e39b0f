"""Shared test helpers."""
import importlib
import importlib.util
import sys
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")   # the package never chooses a backend; the tests draw into files only

ROOT = Path(__file__).resolve().parents[1]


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
