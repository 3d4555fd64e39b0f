"""Deprecated: moved to :mod:`exu_floatbeam.model.modes` (every name warns and forwards)."""

from ._moved import forward

__getattr__ = forward("exu_floatbeam.modes", "exu_floatbeam.model.modes")
