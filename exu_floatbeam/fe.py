"""Deprecated: moved to :mod:`exu_floatbeam.model.fe` (every name warns and forwards)."""

from ._moved import forward

__getattr__ = forward("exu_floatbeam.fe", "exu_floatbeam.model.fe")
