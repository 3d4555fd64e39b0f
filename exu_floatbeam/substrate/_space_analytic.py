"""Space curves in closed form: a straight line, a circular helix, a planar substrate in the plane z = 0."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..errors import CurveError
from ._curve import Curve, _finite
from ._space_curve import SpaceCurve, vector3
from ._space_search import query_points


@dataclasses.dataclass(frozen=True, repr=False)
class SpaceLine(SpaceCurve):
    """The straight segment from ``start`` to ``end``, ``eta(s) = start + s u`` (arclength, ``u`` the unit direction).

    Parameters
    ----------
    start, end : (float, float, float)
        Distinct points.
    normal : (float, float, float), optional
        The frame's normal at the start (made orthogonal to u); default global e3 made orthogonal to u.
    twist_rate : float
        Rotation of the frame about u per unit length [rad] (0: a constant frame).
    """

    start: tuple = (0.0, 0.0, 0.0)
    end: tuple = (1.0, 0.0, 0.0)
    normal: tuple | None = None
    twist_rate: float = 0.0
    table_frame = False

    def __post_init__(self):
        object.__setattr__(self, "start", vector3("start", self.start))
        object.__setattr__(self, "end", vector3("end", self.end))
        length = float(np.linalg.norm(np.subtract(self.end, self.start)))
        if not length > 0.0:
            raise CurveError(f"start and end must differ, got {self.start} twice")
        object.__setattr__(self, "_direction", (np.array(self.end) - np.array(self.start)) / length)
        object.__setattr__(self, "_length", length)
        self._setup()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: self._length, doc="The segment's length.")

    def _eval(self, s):
        s = np.asarray(s, dtype=float)
        return (np.array(self.start) + s[:, None] * self._direction, np.tile(self._direction, (len(s), 1)),
                np.zeros((len(s), 3)))

    def _frame_normal(self, s, tangent):
        angle = self.twist_rate * np.asarray(s)
        n0 = self._start_normal
        return np.cos(angle)[:, None] * n0 + np.sin(angle)[:, None] * np.cross(self._direction, n0)

    def _arclength(self, s):
        return np.asarray(s, dtype=float)

    def closest(self, points):
        """Orthogonal projection onto the (extended) line (same contract as :meth:`SpaceCurve.closest`).

        Parameters
        ----------
        points : ndarray, shape (P, 3) or (3,)

        Returns
        -------
        ndarray of shape (P,), or float
        """
        p, shape = query_points(points)
        return ((p - np.array(self.start)) @ self._direction).reshape(shape)[()]

    def _parameters(self):
        return {"start": list(self.start), "end": list(self.end)}


@dataclasses.dataclass(frozen=True, repr=False)
class Helix(SpaceCurve):
    """A circular helix about the vertical axis through ``center``, parametrized by arclength.

    With ``c = pitch / (2 pi)``, ``L = sqrt(radius^2 + c^2)`` and ``eps = +1`` (right-handed; -1 left-handed)::

        eta(s) = center + (radius cos phi, radius sin phi, c s / L),   phi = start_angle + eps s / L,

    on ``s`` in ``[0, 2 pi L turns]``: curvature ``radius / L^2``, torsion ``eps c / L^2``, principal normal
    ``N = -(cos phi, sin phi, 0)`` toward the axis. The transported frame (``twist_rate = 0``) turns against
    the Frenet frame at the rate of the torsion; ``twist_rate = helix.torsion`` keeps ``D2`` on the principal
    normal (with the default start normal: toward the axis, the frame of a body wound around a cylinder).

    Parameters
    ----------
    radius : float
        > 0.
    pitch : float
        Rise per turn (finite; negative: descending, 0: a circle).
    turns : float
        Number of turns (> 0).
    center : (float, float, float)
        A point of the axis (the height of the start).
    start_angle : float
        Polar angle of the start [rad].
    left_handed : bool
        Turn clockwise seen from above.
    normal : (float, float, float), optional
        The frame's start normal; default the principal normal N (toward the axis).
    twist_rate : float
        Rotation of the frame about the tangent per unit length beyond the transport [rad].
    """

    radius: float = 1.0
    pitch: float = 1.0
    turns: float = 1.0
    center: tuple = (0.0, 0.0, 0.0)
    start_angle: float = 0.0
    left_handed: bool = False
    normal: tuple | None = None
    twist_rate: float = 0.0
    table_frame = False

    def __post_init__(self):
        for name in ("radius", "pitch", "turns", "start_angle"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if not self.radius > 0.0 or not self.turns > 0.0:
            raise CurveError(f"radius and turns must be > 0, got radius={self.radius}, turns={self.turns}")
        if not isinstance(self.left_handed, bool):
            raise CurveError(f"left_handed must be True or False, got {self.left_handed!r}")
        object.__setattr__(self, "center", vector3("center", self.center))
        c = self.pitch / (2.0 * math.pi)
        length = math.hypot(self.radius, c)
        object.__setattr__(self, "_rise", c)
        object.__setattr__(self, "_length", length)
        object.__setattr__(self, "_hand", -1.0 if self.left_handed else 1.0)
        self._setup()
        n_frenet = -np.array([math.cos(self.start_angle), math.sin(self.start_angle), 0.0])
        t0 = self._eval(np.array([0.0]))[1][0]
        binormal = np.cross(t0, n_frenet)
        n0 = self._start_normal
        object.__setattr__(self, "_frame_angle", math.atan2(n0 @ binormal, n0 @ n_frenet))

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: 2.0 * math.pi * self._length * self.turns, doc="The helix's length.")

    @property
    def curvature_value(self) -> float:
        """``radius / L^2``."""
        return self.radius / self._length ** 2

    @property
    def torsion(self) -> float:
        """``eps c / L^2``: the Frenet frame's rotation about the tangent per unit length."""
        return self._hand * self._rise / self._length ** 2

    def _default_normal(self, tangent):
        return -np.array([math.cos(self.start_angle), math.sin(self.start_angle), 0.0])

    def _phase(self, s):
        return self.start_angle + self._hand * np.asarray(s, dtype=float) / self._length

    def _eval(self, s):
        s = np.asarray(s, dtype=float)
        phi, r, c, L = self._phase(s), self.radius, self._rise, self._length
        cos, sin = np.cos(phi), np.sin(phi)
        e = self._hand
        x = np.column_stack([r * cos, r * sin, c * s / L]) + np.array(self.center)
        d1 = np.column_stack([-e * r * sin / L, e * r * cos / L, np.full(len(s), c / L)])
        d2 = np.column_stack([-r * cos / L ** 2, -r * sin / L ** 2, np.zeros(len(s))])
        return x, d1, d2

    def _frame_normal(self, s, tangent):
        phi = self._phase(s)
        n = -np.column_stack([np.cos(phi), np.sin(phi), np.zeros(len(phi))])
        b = np.cross(tangent, n)
        angle = self._frame_angle + (self.twist_rate - self.torsion) * np.asarray(s)
        return np.cos(angle)[:, None] * n + np.sin(angle)[:, None] * b

    def _arclength(self, s):
        return np.asarray(s, dtype=float)

    def closest(self, points):
        """Global closest point: Newton from the three nearest turns at the point's polar angle, and the end rays.

        Parameters
        ----------
        points : ndarray, shape (P, 3) or (3,)

        Returns
        -------
        ndarray of shape (P,), or float
        """
        p, shape = query_points(points)
        return helix_closest(self, p).reshape(shape)[()]

    def _parameters(self):
        return {"radius": self.radius, "pitch": self.pitch, "turns": self.turns, "center": list(self.center),
                "start_angle": self.start_angle, "left_handed": self.left_handed}


def helix_closest(helix: Helix, p: np.ndarray) -> np.ndarray:
    """Closest-point parameters on the extended helix of points (P, 3) (see :meth:`Helix.closest`)."""
    rel = p - np.array(helix.center)
    L, c, e = helix._length, helix._rise, helix._hand
    polar = np.arctan2(rel[:, 1], rel[:, 0])
    base = e * (polar - helix.start_angle)                                  # s / L on a turn, modulo 2 pi
    turn = np.round((rel[:, 2] / c - base) / (2.0 * math.pi)) if c != 0.0 else np.zeros(len(p))
    best = np.full(len(p), np.inf)
    s_best = np.zeros(len(p))
    for k in (-1.0, 0.0, 1.0):
        s = L * (base + 2.0 * math.pi * (turn + k))
        for _ in range(6):
            x, d1, d2 = helix._eval(s)
            r = x - p
            s = s - np.sum(r * d1, axis=1) / (1.0 + np.sum(r * d2, axis=1))
        s = np.clip(s, helix.s_start, helix.s_end)
        distance = np.linalg.norm(helix._eval(s)[0] - p, axis=1)
        better = distance < best
        best, s_best = np.where(better, distance, best), np.where(better, s, s_best)
    t = helix._table
    for end in (0, 1):
        tau = np.fmax((p - t.end_position[end]) @ t.end_direction[end], 0.0)
        distance = np.linalg.norm(p - t.end_position[end] - tau[:, None] * t.end_direction[end], axis=1)
        better = (distance < best) & (tau > 0.0)
        best, s_best = np.where(better, distance, best), np.where(better, t.end_s[end] + tau * t.end_rate[end], s_best)
    return s_best


@dataclasses.dataclass(frozen=True, repr=False)
class EmbeddedPlanarCurve(SpaceCurve):
    """A planar substrate (:class:`~exu_floatbeam.substrate.Curve`) in the plane z = 0.

    ``eta(s) = (eta1(s), eta2(s), 0)``; the frame is the planar tangent frame,
    ``[T, D2, D3] = [(cos theta_eta, sin theta_eta, 0), (-sin theta_eta, cos theta_eta, 0), e3]``: the
    rotation-minimizing frame of a plane curve (it turns about e3 only), so on it the spatial model meets the
    planar one. The closest point of a point is the planar closest point of its (x, y).

    Parameters
    ----------
    curve : Curve
        The planar substrate.
    """

    curve: Curve = None
    normal = None
    twist_rate = 0.0
    table_frame = False

    def __post_init__(self):
        if not isinstance(self.curve, Curve):
            raise CurveError(f"curve must be a planar Curve, got {type(self.curve).__name__}")
        self._setup()

    s_start = property(lambda self: self.curve.s_start, doc="The planar curve's.")
    s_end = property(lambda self: self.curve.s_end, doc="The planar curve's.")
    breakpoints = property(lambda self: self.curve.breakpoints, doc="The planar curve's.")

    def _setup(self):
        _, d1, _ = self._eval(np.array([self.s_start]))
        object.__setattr__(self, "_start_normal", np.array([-d1[0, 1], d1[0, 0], 0.0]) / np.linalg.norm(d1[0]))
        from ._space_search import build_table
        object.__setattr__(self, "_table", build_table(self, None))

    def _eval(self, s):
        z, dz, ddz = self.curve.evaluate_complex(np.asarray(s, dtype=float))
        zero = np.zeros(len(z))
        return (np.column_stack([z.real, z.imag, zero]), np.column_stack([dz.real, dz.imag, zero]),
                np.column_stack([ddz.real, ddz.imag, zero]))

    def _frame_normal(self, s, tangent):
        return np.column_stack([-tangent[:, 1], tangent[:, 0], np.zeros(len(tangent))])

    def closest(self, points):
        """The planar curve's closest point of each point's (x, y).

        Parameters
        ----------
        points : ndarray, shape (P, 3) or (3,)

        Returns
        -------
        ndarray of shape (P,), or float
        """
        p, shape = query_points(points)
        return np.asarray(self.curve.closest(p[:, :2])).reshape(shape)[()]

    def to_dict(self) -> dict:
        """``{'type': 'EmbeddedPlanarCurve', 'curve': the planar curve's dict}``.

        Returns
        -------
        dict
        """
        return {"type": type(self).__name__, "curve": self.curve.to_dict()}

    def _parameters(self):
        return {"curve": self.curve.to_dict()}
