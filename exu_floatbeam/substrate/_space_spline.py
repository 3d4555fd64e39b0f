"""Space curves through user points (natural cubic spline, also from CSV) and curves on a cylinder."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from .._validate import finite_float
from ..errors import CurveError
from ._curve import Curve
from ._space_curve import SpaceCurve, vector3


def _validate_points(points, name="points", labels=None) -> np.ndarray:
    """Check points, shape (N, 3); ``labels`` name the rows in messages."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a real array of shape (N, 3): {err}") from err
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise CurveError(f"{name} must have shape (N, 3), got shape {arr.shape}")
    labels = labels or [f"row {i}" for i in range(len(arr))]
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if len(bad):
        raise CurveError(f"{name} contains NaN or inf values ({', '.join(labels[i] for i in bad[:5])})")
    if len(np.unique(arr, axis=0)) < 2:
        raise CurveError(f"{name} must contain at least two distinct points, got {len(arr)}")
    repeated = np.flatnonzero(np.all(arr[1:] == arr[:-1], axis=1))
    if len(repeated):
        pairs = "; ".join(f"{labels[i]} and {labels[i + 1]}" for i in repeated[:5])
        raise CurveError(f"{name} has repeated consecutive points ({pairs}); remove the duplicates")
    return arr


@dataclasses.dataclass(frozen=True, repr=False)
class SpaceSpline(SpaceCurve):
    """C2 interpolating cubic spline through points in space.

    A natural cubic spline (``scipy.interpolate.CubicSpline``) of the three coordinates over the cumulative
    chord length (s in [0, total chord length]); through two points it is the straight segment. The frame is
    the transported one (:class:`SpaceCurve`), computed on the curve's sample table.

    Parameters
    ----------
    points : array_like, shape (N, 3)
        N >= 2, at least two distinct, no repeated consecutive points.
    normal : (float, float, float), optional
        The frame's start normal; default global e3 made orthogonal to the start tangent.
    twist_rate : float
        Rotation of the frame about the tangent per unit arclength beyond the transport [rad].
    """

    points: tuple = ()
    normal: tuple | None = None
    twist_rate: float = 0.0

    def __post_init__(self):
        arr = _validate_points(self.points)
        object.__setattr__(self, "points", tuple(map(tuple, arr.tolist())))
        chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(arr, axis=0), axis=1))])
        object.__setattr__(self, "_spline", CubicSpline(chord, arr, axis=0, bc_type="natural"))
        self._setup()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: float(self._spline.x[-1]), doc="Total chord length.")

    def _nodes(self):
        return self._spline.x

    def _eval(self, s):
        s = np.asarray(s, dtype=float)
        sp = self._spline
        return sp(s), sp(s, 1), sp(s, 2)

    def _parameters(self):
        return {"points": [list(p) for p in self.points]}

    @classmethod
    def from_csv(cls, path, *, header: bool | None = None, normal=None, twist_rate: float = 0.0) -> SpaceSpline:
        """Read the points from a text file of three numeric columns x, y, z, one point per line.

        Columns separated by commas, semicolons, tabs or spaces; blank lines and lines starting with ``#`` are
        ignored; a first data line whose fields are all non-numeric is a header (``x,y,z``).

        Parameters
        ----------
        path : str or os.PathLike
        header : bool, optional
            True: the first data line is a header; False: none; None (default): decide by the rule above.
        normal : (float, float, float), optional
        twist_rate : float
            As for the constructor.

        Returns
        -------
        SpaceSpline
        """
        path = Path(path)
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as err:
            raise CurveError(f"cannot read curve file '{path}': {err}") from err
        if header not in (None, True, False):
            raise CurveError(f"header must be True, False or None, got {header!r}")
        rows, labels, first = [], [], True
        for number, line in enumerate(lines, start=1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            fields = [f for f in re.split(r"[,;\s]+", text) if f]
            numeric = [_is_number(f) for f in fields]
            if first and (header is True or (header is None and not any(numeric))):
                first = False
                continue
            first = False
            if not all(numeric):
                raise CurveError(f"line {number} of '{path}' is not numeric: {text!r} (a header is accepted only as "
                                 f"the first line, with no numeric field)")
            if len(fields) != 3:
                raise CurveError(f"line {number} of '{path}' has {len(fields)} columns, expected 3 (x, y, z)")
            rows.append([float(f) for f in fields])
            labels.append(f"line {number}")
        if not rows:
            raise CurveError(f"curve file '{path}' contains no data rows")
        return cls(points=_validate_points(rows, name=f"curve file '{path}'", labels=labels), normal=normal,
                   twist_rate=twist_rate)

    def __repr__(self) -> str:
        return f"SpaceSpline(<{len(self.points)} points>, s_end={self.s_end:.6g})"


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


@dataclasses.dataclass(frozen=True, repr=False)
class CylinderCurve(SpaceCurve):
    """A curve on the cylinder of ``radius`` about the vertical axis through ``center`` (pipe climbing).

    The curve is given on the unrolled cylinder by a planar curve ``chart`` (x: the arclength around the
    circumference, y: the height)::

        eta(s) = center + (radius cos(x(s)/radius), radius sin(x(s)/radius), y(s)),

    so a straight chart is a helix, a spline chart any path on the pipe. With ``surface_frame=True`` the
    frame's normal is the cylinder's inward normal ``-(cos, sin, 0)`` (the Darboux frame: a body lying on the
    pipe), else the transported frame of :class:`SpaceCurve` with ``normal`` and ``twist_rate``.

    Parameters
    ----------
    radius : float
        > 0.
    chart : Curve
        The planar curve on the unrolled cylinder (x around, y up).
    center : (float, float, float)
        A point of the axis.
    surface_frame : bool
        The frame's normal on the surface normal (default True).
    normal : (float, float, float), optional
    twist_rate : float
        The transported frame's (``surface_frame=False``).
    """

    radius: float = 1.0
    chart: Curve = None
    center: tuple = (0.0, 0.0, 0.0)
    surface_frame: bool = True
    normal: tuple | None = None
    twist_rate: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "radius", finite_float("radius", self.radius, CurveError))
        if not self.radius > 0.0:
            raise CurveError(f"radius must be > 0, got {self.radius}")
        if not isinstance(self.chart, Curve):
            raise CurveError(f"chart must be a planar Curve (x around the cylinder, y up), got "
                             f"{type(self.chart).__name__}")
        if not isinstance(self.surface_frame, bool):
            raise CurveError(f"surface_frame must be True or False, got {self.surface_frame!r}")
        if self.surface_frame and (self.normal is not None or self.twist_rate != 0.0):
            raise CurveError("surface_frame=True sets the frame's normal; give normal and twist_rate only with "
                             "surface_frame=False")
        object.__setattr__(self, "center", vector3("center", self.center))
        object.__setattr__(self, "table_frame", not self.surface_frame)
        self._setup()

    s_start = property(lambda self: self.chart.s_start, doc="The chart's.")
    s_end = property(lambda self: self.chart.s_end, doc="The chart's.")
    breakpoints = property(lambda self: self.chart.breakpoints, doc="The chart's.")

    def _nodes(self):
        return self.chart._nodes()

    def _eval(self, s):
        z, dz, ddz = self.chart.evaluate_complex(np.asarray(s, dtype=float))
        r = self.radius
        phi = z.real / r
        cos, sin = np.cos(phi), np.sin(phi)
        x1, x2 = dz.real, ddz.real
        position = np.column_stack([r * cos, r * sin, z.imag]) + np.array(self.center)
        d1 = np.column_stack([-sin * x1, cos * x1, dz.imag])
        d2 = np.column_stack([-cos * x1 * x1 / r - sin * x2, -sin * x1 * x1 / r + cos * x2, ddz.imag])
        return position, d1, d2

    def _inward(self, s):
        phi = self.chart.evaluate_complex(np.asarray(s, dtype=float))[0].real / self.radius
        return -np.column_stack([np.cos(phi), np.sin(phi), np.zeros(len(phi))])

    def _default_normal(self, tangent):
        if self.surface_frame:
            return self._inward(np.array([self.s_start]))[0]
        return super()._default_normal(tangent)

    def _frame_normal(self, s, tangent):
        if self.surface_frame:
            return self._inward(s)
        return super()._frame_normal(s, tangent)

    def _roll_rate(self, s):
        if not self.surface_frame:
            return super()._roll_rate(s)
        z, dz, _ = self.chart.evaluate_complex(np.asarray(s, dtype=float))
        phi = z.real / self.radius
        _, d1, _ = self._eval(s)
        speed = np.linalg.norm(d1, axis=1)
        tangent = d1 / speed[:, None]
        inward = -np.column_stack([np.cos(phi), np.sin(phi), np.zeros(len(phi))])
        d_inward = np.column_stack([np.sin(phi), -np.cos(phi), np.zeros(len(phi))]) * (dz.real / self.radius)[:, None]
        return np.sum(d_inward * np.cross(tangent, inward), axis=1) / speed     # D2' . D3 per unit arclength

    def to_dict(self) -> dict:
        """``{'type': 'CylinderCurve', radius, chart (its dict), center, surface_frame, normal, twist_rate}``.

        Returns
        -------
        dict
        """
        return {"type": type(self).__name__, "radius": self.radius, "chart": self.chart.to_dict(),
                "center": list(self.center), "surface_frame": self.surface_frame,
                "normal": None if self.normal is None else list(self.normal), "twist_rate": self.twist_rate}

    def _parameters(self):
        return {"radius": self.radius, "chart": self.chart.to_dict(), "center": list(self.center),
                "surface_frame": self.surface_frame}
