"""Space curves: the substrates of the spatial model, with their orientation targets and closest points.

A space curve is ``eta(s)`` in global coordinates on ``[s_start, s_end]`` (s not necessarily arclength),
continued beyond its ends along its end tangents like the planar curves (:mod:`exu_floatbeam.substrate`).
Besides positions and derivatives it carries the orientation target of the spatial controller: the frame
``[T, D2, D3]`` (:meth:`SpaceCurve.rotation`), by default the rotation-minimizing (parallel-transport) frame
from a start normal, turned about the tangent by a user's ``twist_rate``, with its rotation per unit s
(:meth:`SpaceCurve.angular_rate`, global). Closest points are global minimizers on the extended curve,
vectorized over points (:meth:`SpaceCurve.project`).

* :class:`SpaceLine`: a segment (closed-form frame and projection);
* :class:`Helix`: a circular helix about a vertical axis (closed-form frame; Newton from the nearest turns);
* :class:`SpaceSpline`: a natural cubic spline through points, ``SpaceSpline.from_csv`` (three columns);
* :class:`CylinderCurve`: a curve on a cylinder given on its unrolled surface, optionally with the surface
  normal as the frame's normal (pipe climbing);
* :class:`EmbeddedPlanarCurve`: a planar substrate in the plane z = 0 (the planar model as a special case).
"""

from ..errors import CurveError
from ._space_analytic import EmbeddedPlanarCurve, Helix, SpaceLine
from ._space_curve import SpaceCurve, SpaceFrame
from ._space_spline import CylinderCurve, SpaceSpline

__all__ = ["SpaceCurve", "SpaceFrame", "SpaceLine", "Helix", "SpaceSpline", "CylinderCurve", "EmbeddedPlanarCurve",
           "space_curve_from_dict"]

_TYPES = {c.__name__: c for c in (SpaceLine, Helix, SpaceSpline, CylinderCurve, EmbeddedPlanarCurve)}


def space_curve_from_dict(d) -> SpaceCurve:
    """Rebuild a space curve from :meth:`SpaceCurve.to_dict` output.

    Parameters
    ----------
    d : dict
        ``{'type': name, **constructor arguments}``; name one of SpaceLine, Helix, SpaceSpline, CylinderCurve,
        EmbeddedPlanarCurve (whose planar ``curve`` and ``chart`` entries are planar curve dicts).

    Returns
    -------
    SpaceCurve
    """
    from . import curve_from_dict

    if not isinstance(d, dict) or "type" not in d:
        raise CurveError(f"d must be a dict with a 'type' key, got {d!r}")
    kind = d["type"]
    if kind not in _TYPES:
        raise CurveError(f"unknown space curve type {kind!r}, expected one of {sorted(_TYPES)}")
    args = {key: v for key, v in d.items() if key != "type"}
    for key in ("curve", "chart"):
        if isinstance(args.get(key), dict):
            args[key] = curve_from_dict(args[key])
    for key in ("start", "end", "center", "normal"):
        if isinstance(args.get(key), list):
            args[key] = tuple(args[key])
    try:
        return _TYPES[kind](**args)
    except TypeError as err:
        raise CurveError(f"bad arguments for {kind}: {err}") from err
