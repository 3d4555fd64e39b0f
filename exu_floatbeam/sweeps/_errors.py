"""Errors of the sweep subpackage; all derive from :class:`exu_floatbeam.errors.FloatBeamError`."""

from __future__ import annotations

import importlib
from types import ModuleType

from ..errors import FloatBeamError


class SweepFileError(FloatBeamError, ValueError):
    """A result file cannot be used for this sweep (another base, engine or columns; locked; unreadable)."""


class SweepInterrupted(FloatBeamError, RuntimeError):
    """The executor broke (e.g. a user's ProcessPoolExecutor lost a worker); the rows on disk are kept."""


class OptimizationError(FloatBeamError, RuntimeError):
    """An optimisation cannot go on: a run failed and no ``failed_value`` was given."""


class MissingDependencyError(FloatBeamError, ImportError):
    """An optional package that this feature needs is not installed."""


def require(module: str, feature: str, install: str) -> ModuleType:
    """Import ``module`` or raise MissingDependencyError naming ``feature`` and how to install it.

    Parameters
    ----------
    module : str
        E.g. ``"pyarrow"``.
    feature : str
        What needs it, e.g. ``"SweepResult.to_parquet"``.
    install : str
        E.g. ``"pip install pyarrow"``.

    Returns
    -------
    module
    """
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise MissingDependencyError(f"{feature} needs {module}, which is not installed ({err}); {install}") from err
