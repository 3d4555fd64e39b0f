"""Deprecated: moved to :mod:`exu_floatbeam.model.body` (every name warns and forwards)."""

from ._moved import forward

__getattr__ = forward("exu_floatbeam.body", "exu_floatbeam.model.body")
