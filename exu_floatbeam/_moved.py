"""Module-level ``__getattr__`` for the modules that moved into :mod:`exu_floatbeam.model` (deprecated paths)."""

from __future__ import annotations

import importlib
import warnings

from .errors import FloatBeamDeprecationWarning


def forward(old: str, new: str, renamed: dict | None = None):
    """A module ``__getattr__`` that warns and returns the attribute of module ``new``.

    Parameters
    ----------
    old, new : str
        Full module names (the deprecated one and its replacement).
    renamed : dict, optional
        Old attribute name -> (new module, new attribute name).

    Returns
    -------
    callable
    """
    renamed = renamed or {}

    def __getattr__(name: str):
        if name.startswith("__"):
            raise AttributeError(name)
        module, attribute = renamed.get(name, (new, name))
        target = importlib.import_module(module)
        if not hasattr(target, attribute):
            raise AttributeError(f"module {old!r} has no attribute {name!r}")
        warnings.warn(f"{old}.{name} is deprecated; use {module}.{attribute}", FloatBeamDeprecationWarning,
                      stacklevel=2)
        return getattr(target, attribute)

    return __getattr__
