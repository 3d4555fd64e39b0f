"""Deprecated: moved to :mod:`exu_floatbeam.model.feedback` and :mod:`exu_floatbeam.model.shape`."""

from ._moved import forward

__getattr__ = forward("exu_floatbeam.loads", "exu_floatbeam.model.feedback", {
    "TangentLineProjector": ("exu_floatbeam.model.shape", "TangentLineProjector"),
    "FrozenModalFeedback": ("exu_floatbeam.model.shape", "FrozenModalFeedback"),
})
