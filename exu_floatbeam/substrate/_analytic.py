"""Curves in closed form: the paper's path, a straight line, a circular arc."""

import dataclasses
import functools
import math

import numpy as np

from ..errors import CurveError
from ._curve import Curve, _finite, _vector2
from ._search import _TWO_PI, _query_points

_THIRDS = np.array([0.0, 2.0, 4.0]) * math.pi / 3.0  # phases of the three real roots of a cubic


@dataclasses.dataclass(frozen=True)
class PaperPath(Curve):
    """The paper's substrate (Sec. 5, erratum E9): a parabolic arch, then a straight line.

    eta(s) = (s, coefficient (s - kink)^2) for s <= kink, (s, 0) for s > kink,
    on [0, s_end]. The tangent is continuous; the curvature jumps at s = kink.

    Parameters
    ----------
    s_end : float
        End of the domain, > kink.
    kink : float
        Start of the straight part, 0 < kink < s_end.
    coefficient : float
        Parabola coefficient (finite).
    """

    s_end: float = 15.0
    kink: float = 10.0
    coefficient: float = 0.1

    def __post_init__(self):
        for name in ("s_end", "kink", "coefficient"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if not 0.0 < self.kink < self.s_end:
            raise CurveError(f"kink must satisfy 0 < kink < s_end={self.s_end}, got {self.kink}")
        self._build_table()

    s_start = property(lambda self: 0.0, doc="0.")
    breakpoints = property(lambda self: (self.kink,), doc="(kink,).")

    def _eval(self, s):
        u = np.minimum(s - self.kink, 0.0)  # s - kink on the arch, 0 on the line
        cu = self.coefficient * u
        return (s + 1j * (cu * u), 1.0 + 2j * cu,
                np.where(s <= self.kink, 2j * self.coefficient, 0j))

    def _parameters(self):
        return {"s_end": self.s_end, "kink": self.kink, "coefficient": self.coefficient}

    def closest(self, points):
        """Global closest point in closed form (same contract as :meth:`Curve.closest`).

        On the arch, ``u = s - kink`` solves the depressed cubic
        ``u^3 + P u + Q = 0``, ``P = (1 - 2 c p2) / (2 c^2)``, ``Q = (kink - p1) / (2 c^2)``
        (Cardano's stable form for one real root, the trigonometric one for
        three), polished by one Newton step and clipped to the arch; the
        straight part (with its extension) and the ray before s = 0 are
        projected directly; the nearest of the five candidates wins.

        Parameters
        ----------
        points : ndarray, shape (P, 2) or (2,)

        Returns
        -------
        ndarray of shape (P,), or float
        """
        p, shape = _query_points(points)
        try:
            return self._closest_foot(p)[0].reshape(shape)[()]
        except FloatingPointError:  # coefficient 0 or so small that 1 / (2 c^2) overflows
            return super().closest(points)

    def project(self, points):
        """See :meth:`Curve.project` (here with the closed-form closest points)."""
        p, shape = _query_points(points)
        try:
            s, foot = self._closest_foot(p)[:2]
        except FloatingPointError:
            return super().project(points)
        s = np.atleast_1d(s.reshape(shape))  # as Curve.project: one point gives shapes (1,) and (1, 2)
        return s, foot.reshape(s.shape + (2,))

    def project_derivative(self, points):
        """See :meth:`Curve.project_derivative` (here with the closed-form closest points)."""
        p = np.asarray(points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2:
            return super().project_derivative(points)
        try:
            s, foot, slope = self._closest_foot(p)
        except FloatingPointError:
            return super().project_derivative(points)
        return s, foot, np.column_stack([np.ones_like(slope), slope])

    def _closest_foot(self, p):
        """(s_bar, foot, eta2'(s_bar)) for points (P, 2); FloatingPointError where the closed form does not apply."""
        with np.errstate(all="ignore"):  # overflow for tiny coefficients: detected below, then the general search
            return self._closest_foot_unchecked(p)

    def _closest_foot_unchecked(self, p):
        c, k = self.coefficient, self.kink
        px, py = p[:, 0], p[:, 1]
        a = 2.0 * c * c
        if a == 0.0:
            raise FloatingPointError
        big_p, big_q = (1.0 - 2.0 * c * py) / a, (k - px) / a
        disc = 0.25 * big_q * big_q + big_p ** 3 / 27.0
        root = np.cbrt(-0.5 * big_q - np.copysign(np.sqrt(np.maximum(disc, 0.0)), big_q))
        u = root - np.where(root != 0.0, big_p / (3.0 * root), 0.0)
        if not (disc > 0.0).all():  # points beyond the arch's evolute have three real roots: the trigonometric form
            radius = 2.0 * np.sqrt(np.maximum(-big_p / 3.0, 0.0))
            cosine = 1.5 * big_q / big_p * np.sqrt(np.maximum(-3.0 / big_p, 0.0))
            third = np.arccos(np.clip(cosine, -1.0, 1.0)) / 3.0
            u = np.where((disc > 0.0)[:, None], u[:, None], radius[:, None] * np.cos(third[:, None] - _THIRDS))
            big_p, big_q = big_p[:, None], big_q[:, None]
        dg = 3.0 * u * u + big_p
        u = u - ((u * u + big_p) * u + big_q) / np.where(dg != 0.0, dg, np.inf)   # one Newton polish
        if not np.isfinite(u).all():
            raise FloatingPointError
        # a root beyond the arch stands for its end point, which the line (s >= kink) or the ray (s <= 0)
        # covers at least as well: drop it, so that round-off ties cannot pick the end over the true foot
        beyond = (u > 0.0) | (u < -k)
        u = np.minimum(np.maximum(u, -k), 0.0)   # np.clip, at a third of its call cost
        if u.ndim == 2:             # the nearest of the three arch roots (ties: the first)
            d_roots = np.where(beyond, np.inf, (k + u - px[:, None]) ** 2 + (c * u * u - py[:, None]) ** 2)
            rows, best = np.arange(len(px)), np.argmin(d_roots, axis=1)
            u, beyond = u[rows, best], beyond[rows, best]
        return self._nearest_candidate(px, py, u, beyond)

    def _nearest_candidate(self, px, py, u, beyond):
        """(s_bar, foot, eta2'(s_bar)): the nearest of the arch root ``u = s - kink``, the line and the start ray.

        Ties go to the arch, then the line; an arch root ``beyond`` the arch is no candidate.
        """
        c, k = self.coefficient, self.kink
        y0, slope0 = c * k * k, -2.0 * c * k          # eta(0), and eta2'(0) of the ray before s = 0
        s_arch, y_arch = k + u, c * u * u
        d_arch = np.where(beyond, np.inf, (s_arch - px) ** 2 + (y_arch - py) ** 2)
        s_line = np.maximum(px, k)
        d_line = (s_line - px) ** 2 + py * py
        s_ray = np.minimum((px + (py - y0) * slope0) / (1.0 + slope0 * slope0), 0.0)
        y_ray = y0 + slope0 * s_ray
        d_ray = (s_ray - px) ** 2 + (y_ray - py) ** 2
        arch = (d_arch <= d_line) & (d_arch <= d_ray)
        if arch.all():              # the common case of a body along the arch: no selection needed
            s, y, slope = s_arch, y_arch, 2.0 * c * u
        else:
            line = ~arch & (d_line <= d_ray)
            s = np.where(arch, s_arch, np.where(line, s_line, s_ray))
            y = np.where(arch, y_arch, np.where(line, 0.0, y_ray))
            slope = np.where(arch, 2.0 * c * u, np.where(line, 0.0, slope0))
        foot = np.empty((len(s), 2))
        foot[:, 0], foot[:, 1] = s, y
        if not np.isfinite(foot).all():
            raise FloatingPointError
        return s, foot, slope

    def frame_expressions(self, s, ops, branch=None):
        c, branch = self.coefficient, s if branch is None else branch
        on_curve = ops.max(s, 0.0)                # the extension before s = 0 is linear in s
        u = ops.min(on_curve - self.kink, 0.0)
        slope = 2.0 * c * u                       # eta2'; eta1' = 1 everywhere
        rate = ops.where(branch < 0.0, 0.0, ops.where(branch <= self.kink, 2.0 * c / (1.0 + slope * slope), 0.0))
        return s, c * u * u + (s - on_curve) * slope, 1.0, slope, ops.atan(slope), rate


@dataclasses.dataclass(frozen=True)
class StraightLine(Curve):
    """Segment from ``start`` to ``end`` in arclength parametrization, s in [0, |end - start|].

    Parameters
    ----------
    start, end : array_like, shape (2,)
        Distinct finite end points.
    """

    start: tuple
    end: tuple

    def __post_init__(self):
        object.__setattr__(self, "start", _vector2("start", self.start))
        object.__setattr__(self, "end", _vector2("end", self.end))
        if self.start == self.end:
            raise CurveError(f"start and end must be distinct, both are {list(self.start)}")
        self._build_table()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: math.dist(self.start, self.end), doc="|end - start|.")
    breakpoints = property(lambda self: (), doc="().")

    def _eval(self, s):
        z0 = complex(*self.start)
        unit = (complex(*self.end) - z0) / self.s_end
        return z0 + unit * s, np.full(len(s), unit), np.zeros(len(s), complex)

    def _parameters(self):
        return {"start": list(self.start), "end": list(self.end)}

    def frame_expressions(self, s, ops, branch=None):
        ux, uy = ((b - a) / self.s_end for a, b in zip(self.start, self.end))
        angle = math.atan2(uy, ux)
        return self.start[0] + ux * s, self.start[1] + uy * s, ux, uy, angle + 0.0 * s, 0.0 * s


@dataclasses.dataclass(frozen=True)
class CircularArc(Curve):
    """Circular arc in arclength parametrization, s in [0, radius |sweep|].

    eta(s) = center + radius (cos phi, sin phi), phi = start_angle + sign(sweep) s / radius.

    Parameters
    ----------
    center : array_like, shape (2,)
        Centre of the circle.
    radius : float
        Radius, > 0.
    start_angle : float
        Polar angle (rad) of the point at s = 0.
    sweep : float
        Swept angle (rad), nonzero, |sweep| <= 2 pi; > 0 is counter-clockwise.
    """

    center: tuple
    radius: float
    start_angle: float
    sweep: float

    def __post_init__(self):
        object.__setattr__(self, "center", _vector2("center", self.center))
        for name in ("radius", "start_angle", "sweep"):
            object.__setattr__(self, name, _finite(name, getattr(self, name)))
        if self.radius <= 0.0:
            raise CurveError(f"radius must be > 0, got {self.radius}")
        if self.sweep == 0.0 or abs(self.sweep) > _TWO_PI:
            raise CurveError(f"sweep must be nonzero with |sweep| <= 2*pi, got {self.sweep}")
        self._build_table()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: self.radius * abs(self.sweep), doc="radius |sweep|.")
    breakpoints = property(lambda self: (), doc="().")

    def _eval(self, s):
        sign = math.copysign(1.0, self.sweep)
        radial = np.exp(1j * (self.start_angle + (sign / self.radius) * s))
        return (complex(*self.center) + self.radius * radial, (1j * sign) * radial,
                (-1.0 / self.radius) * radial)

    def _parameters(self):
        return {"center": list(self.center), "radius": self.radius,
                "start_angle": self.start_angle, "sweep": self.sweep}

    def frame_expressions(self, s, ops, branch=None):
        sign, r = math.copysign(1.0, self.sweep), self.radius
        branch = s if branch is None else branch
        on_arc = ops.min(ops.max(s, 0.0), self.s_end)  # beyond the ends: along the end tangents
        phi = self.start_angle + (sign / r) * on_arc
        cos, sin = ops.cos(phi), ops.sin(phi)
        dx, dy = -sign * sin, sign * cos
        beyond = s - on_arc
        rate = ops.where(branch < 0.0, 0.0, ops.where(branch <= self.s_end, sign / r, 0.0))
        return (self.center[0] + r * cos + beyond * dx, self.center[1] + r * sin + beyond * dy, dx, dy,
                self._start_tangent_angle + (sign / r) * on_arc, rate)

    @functools.cached_property
    def _start_tangent_angle(self):
        return float(self.angle(0.0))
