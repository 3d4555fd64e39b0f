"""Planar substrate curves and their closest-point projection.

A substrate is a planar curve eta(s) = eta1(s) E1 + eta2(s) E2 in global
coordinates, with parameter s on [s_start, s_end] (not necessarily arclength).
Beyond its ends the curve continues along its end tangent, linearly in s
(DESIGN.md, erratum E9)::

    eta(s) = eta(s_end) + (s - s_end) eta'(s_end),   s > s_end,

and likewise before s_start. The tangent angle theta_eta (tan theta_eta =
eta2'/eta1') is kept continuous in s, and its rate is the exact (erratum E7)::

    d theta_eta / ds = (eta1' eta2'' - eta2' eta1'') / |eta'|^2.

The closest point s_bar(p) = argmin_s |p - eta(s)| (paper, Sec. 4) is the
global minimizer over the extended curve, s in all of R. Lengths are in the
units of the curve's coordinates (nondimensional in the paper).
"""

from ..errors import CurveError
from ._analytic import CircularArc, PaperPath, StraightLine
from ._curve import Curve, CurveFrame, CurvePoint, ScalarOps
from ._spline import SplineCurve

__all__ = ["CurvePoint", "CurveFrame", "Curve", "ScalarOps", "PaperPath", "StraightLine", "CircularArc",
           "SplineCurve", "curve_from_dict"]

_CURVE_TYPES = {c.__name__: c for c in (PaperPath, StraightLine, CircularArc, SplineCurve)}


def curve_from_dict(d):
    """Rebuild a curve from `Curve.to_dict` output.

    Parameters
    ----------
    d : dict
        ``{'type': name, **constructor arguments}``; name is one of PaperPath,
        StraightLine, CircularArc, SplineCurve.

    Returns
    -------
    Curve
    """
    if not isinstance(d, dict) or "type" not in d:
        raise CurveError(f"d must be a dict with a 'type' key, got {d!r}")
    kind = d["type"]
    if kind not in _CURVE_TYPES:
        raise CurveError(f"unknown curve type {kind!r}, expected one of {sorted(_CURVE_TYPES)}")
    try:
        return _CURVE_TYPES[kind](**{key: v for key, v in d.items() if key != "type"})
    except TypeError as err:
        raise CurveError(f"bad arguments for {kind}: {err}") from err
