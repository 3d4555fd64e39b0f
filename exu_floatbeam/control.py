"""Deprecated: moved to :mod:`exu_floatbeam.model.control` (every name warns and forwards)."""

from ._moved import forward

__getattr__ = forward("exu_floatbeam.control", "exu_floatbeam.model.control")
