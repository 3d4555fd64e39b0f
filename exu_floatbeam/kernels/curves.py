"""Compiled (numba) closest points and frames of the closed-form curves, for the standalone solver's hot path.

The same mathematics as the numpy methods of :class:`~exu_floatbeam.substrate.PaperPath`,
:class:`~exu_floatbeam.substrate.StraightLine` and :class:`~exu_floatbeam.substrate.CircularArc`
(which stay the tested reference), one point at a time:

* ``PaperPath``: the depressed cubic ``u^3 + P u + Q = 0`` of the arch (``u = s - kink``), Cardano's
  stable form for one real root and the trigonometric form for three, one Newton polish, and the
  nearest of the arch root(s), the straight part and the ray before ``s = 0``;
* ``StraightLine``: the orthogonal projection onto the (extended) line;
* ``CircularArc``: the radial projection where the polar angle lies on the arc, else the nearer of the
  two end rays (the arc's extensions along its end tangents).

A curve enters the kernels as a :class:`CurveSpec` ``(kind, parameters)``: :func:`curve_spec` packs it, or
returns ``None`` for a curve these kernels do not cover (a :class:`~exu_floatbeam.substrate.SplineCurve`, a
user's Curve), which then keeps the numpy path. Kernels are compiled once per machine (``cache=True``);
:func:`closest` and :func:`frame` are inlined into their callers (a call that passes the parameter array costs
reference counting).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..substrate import CircularArc, PaperPath, StraightLine

PAPER, LINE, ARC = 0, 1, 2
_TWO_PI = 2.0 * math.pi


class CurveSpec(NamedTuple):
    """A closed-form curve as the kernels take it.

    Attributes
    ----------
    kind : int
        :data:`PAPER`, :data:`LINE` or :data:`ARC`.
    parameters : ndarray, shape (8,)
        ``PAPER``: ``(s_end, kink, coefficient, 0, ...)``; ``LINE``: ``(start x, start y, unit tangent x, y,
        tangent angle, length, 0, 0)``; ``ARC``: ``(center x, y, radius, start angle, sign of the sweep, length,
        start tangent angle, |sweep|)``.
    """

    kind: int
    parameters: np.ndarray


def curve_spec(curve) -> CurveSpec | None:
    """The :class:`CurveSpec` of a curve the compiled kernels cover, else ``None``.

    Parameters
    ----------
    curve : Curve

    Returns
    -------
    CurveSpec or None
    """
    p = np.zeros(8)
    if type(curve) is PaperPath:
        a = 2.0 * curve.coefficient ** 2
        if not (a > 1e-100 and np.isfinite(1.0 / a)):   # the numpy path falls back to the general search here
            return None
        p[:3] = curve.s_end, curve.kink, curve.coefficient
        return CurveSpec(PAPER, p)
    if type(curve) is StraightLine:
        length = curve.s_end
        ux, uy = ((b - a) / length for a, b in zip(curve.start, curve.end))
        p[:6] = curve.start[0], curve.start[1], ux, uy, math.atan2(uy, ux), length
        return CurveSpec(LINE, p)
    if type(curve) is CircularArc:
        p[:8] = (curve.center[0], curve.center[1], curve.radius, curve.start_angle, math.copysign(1.0, curve.sweep),
                 curve.s_end, curve._start_tangent_angle, abs(curve.sweep))
        return CurveSpec(ARC, p)
    return None


@njit(cache=True, error_model="numpy")
def _paper_candidate(px, py, c, k, u, beyond):
    """(s, foot x, foot y, eta2') of the nearest of the arch root ``u``, the line and the start ray."""
    y0, slope0 = c * k * k, -2.0 * c * k
    s_arch, y_arch = k + u, c * u * u
    d_arch = np.inf if beyond else (s_arch - px) ** 2 + (y_arch - py) ** 2
    s_line = max(px, k)
    d_line = (s_line - px) ** 2 + py * py
    s_ray = min((px + (py - y0) * slope0) / (1.0 + slope0 * slope0), 0.0)
    y_ray = y0 + slope0 * s_ray
    d_ray = (s_ray - px) ** 2 + (y_ray - py) ** 2
    if d_arch <= d_line and d_arch <= d_ray:
        return s_arch, s_arch, y_arch, 2.0 * c * u
    if d_line <= d_ray:
        return s_line, s_line, 0.0, 0.0
    return s_ray, s_ray, y_ray, slope0


@njit(cache=True, error_model="numpy")
def _polished(u, big_p, big_q, k):
    """One Newton step on the cubic, then (clipped root, beyond the arch)."""
    dg = 3.0 * u * u + big_p
    u = u - ((u * u + big_p) * u + big_q) / (dg if dg != 0.0 else np.inf)
    beyond = u > 0.0 or u < -k
    return min(max(u, -k), 0.0), beyond, u


@njit(cache=True, error_model="numpy")
def paper_closest(px, py, c, k):
    """Closest point of ``(px, py)`` on the paper's path: ``(s_bar, foot x, foot y, eta2'(s_bar))``.

    Parameters
    ----------
    px, py : float
        The query point.
    c, k : float
        The parabola coefficient and the kink.

    Returns
    -------
    tuple of float
        NaNs where the closed form does not apply (the numpy path then uses the general search).
    """
    a = 2.0 * c * c
    big_p, big_q = (1.0 - 2.0 * c * py) / a, (k - px) / a
    disc = 0.25 * big_q * big_q + big_p ** 3 / 27.0
    if disc > 0.0:
        root = np.cbrt(-0.5 * big_q - math.copysign(math.sqrt(disc), big_q))
        u = root - (big_p / (3.0 * root) if root != 0.0 else 0.0)
        u, beyond, raw = _polished(u, big_p, big_q, k)
        if not math.isfinite(raw):
            return np.nan, np.nan, np.nan, np.nan
    else:   # three real roots (beyond the arch's evolute): the nearest on the arch (ties: the first)
        radius = 2.0 * math.sqrt(max(-big_p / 3.0, 0.0))
        cosine = 1.5 * big_q / big_p * math.sqrt(max(-3.0 / big_p, 0.0))
        third = math.acos(min(max(cosine, -1.0), 1.0)) / 3.0
        best, u, beyond = np.inf, 0.0, True
        for j in range(3):
            uj, bj, raw = _polished(radius * math.cos(third - (2.0 * j) * math.pi / 3.0), big_p, big_q, k)
            if not math.isfinite(raw):
                return np.nan, np.nan, np.nan, np.nan
            dj = np.inf if bj else (k + uj - px) ** 2 + (c * uj * uj - py) ** 2
            if j == 0 or dj < best:
                best, u, beyond = dj, uj, bj
    return _paper_candidate(px, py, c, k, u, beyond)


@njit(cache=True, error_model="numpy")
def _ray(px, py, ex, ey, ux, uy, s_end, rate):
    """(distance, s, foot x, foot y) of the projection onto the ray ``e + tau u``, tau >= 0."""
    tau = max((px - ex) * ux + (py - ey) * uy, 0.0)
    fx, fy = ex + tau * ux, ey + tau * uy
    return math.hypot(px - fx, py - fy), s_end + tau * rate, fx, fy


@njit(cache=True, error_model="numpy", inline="always")
def closest(kind, p, px, py):
    """Closest point of ``(px, py)`` on the curve ``(kind, p)``: ``(s_bar, foot x, foot y, eta1', eta2')``.

    Parameters
    ----------
    kind : int
        :data:`PAPER`, :data:`LINE` or :data:`ARC`.
    p : ndarray, shape (8,)
        The parameters from :func:`curve_spec`.
    px, py : float

    Returns
    -------
    tuple of float
    """
    if kind == PAPER:
        s, fx, fy, slope = paper_closest(px, py, p[2], p[1])
        return s, fx, fy, 1.0, slope
    if kind == LINE:
        ux, uy = p[2], p[3]
        s = (px - p[0]) * ux + (py - p[1]) * uy
        return s, p[0] + s * ux, p[1] + s * uy, ux, uy
    cx, cy, r, phi0, sign, s_end = p[0], p[1], p[2], p[3], p[4], p[5]
    best, s, fx, fy, dx, dy = np.inf, 0.0, 0.0, 0.0, 0.0, 0.0
    rx, ry = px - cx, py - cy
    delta = (sign * (math.atan2(ry, rx) - phi0)) % _TWO_PI
    if delta <= p[7]:
        dist = math.hypot(rx, ry)
        best = abs(dist - r)
        s, phi = r * delta, phi0 + sign * delta
        fx, fy, dx, dy = cx + r * math.cos(phi), cy + r * math.sin(phi), -sign * math.sin(phi), sign * math.cos(phi)
    for end in range(2):
        phi = phi0 + sign * (s_end / r if end else 0.0)
        ex, ey = cx + r * math.cos(phi), cy + r * math.sin(phi)
        tx, ty = -sign * math.sin(phi), sign * math.cos(phi)
        d, se, gx, gy = _ray(px, py, ex, ey, tx if end else -tx, ty if end else -ty, s_end if end else 0.0,
                             1.0 if end else -1.0)
        if d < best:
            best, s, fx, fy, dx, dy = d, se, gx, gy, tx, ty
    return s, fx, fy, dx, dy


@njit(cache=True, error_model="numpy", inline="always")
def frame(kind, p, s):
    """The curve at ``s`` (extensions included): ``(eta1, eta2, eta1', eta2', theta_eta, dtheta_eta/ds)``.

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    s : float

    Returns
    -------
    tuple of float
        The values of :meth:`~exu_floatbeam.substrate.Curve.frame` (its ``frame_expressions``).
    """
    if kind == PAPER:
        c, k = p[2], p[1]
        on_curve = max(s, 0.0)
        u = min(on_curve - k, 0.0)
        slope = 2.0 * c * u
        rate = 0.0 if s < 0.0 else (2.0 * c / (1.0 + slope * slope) if s <= k else 0.0)
        return s, c * u * u + (s - on_curve) * slope, 1.0, slope, math.atan(slope), rate
    if kind == LINE:
        return p[0] + p[2] * s, p[1] + p[3] * s, p[2], p[3], p[4], 0.0
    cx, cy, r, phi0, sign, s_end = p[0], p[1], p[2], p[3], p[4], p[5]
    on_arc = min(max(s, 0.0), s_end)
    phi = phi0 + (sign / r) * on_arc
    cos, sin = math.cos(phi), math.sin(phi)
    dx, dy = -sign * sin, sign * cos
    beyond = s - on_arc
    rate = 0.0 if s < 0.0 else (sign / r if s <= s_end else 0.0)
    return cx + r * cos + beyond * dx, cy + r * sin + beyond * dy, dx, dy, p[6] + (sign / r) * on_arc, rate


@njit(cache=True, error_model="numpy", inline="always")
def second_derivative(kind, p, s):
    """``eta''(s)``, zero on the extensions beyond the ends (:meth:`~exu_floatbeam.substrate.Curve.second_derivative`;
    the shape hold's refresh and the compiled orientation targets).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    s : float

    Returns
    -------
    tuple of float
    """
    if kind == PAPER:
        return 0.0, (2.0 * p[2] if 0.0 <= s <= p[1] and s <= p[0] else 0.0)
    if kind == LINE or s < 0.0 or s > p[5]:
        return 0.0, 0.0
    phi = p[3] + (p[4] / p[2]) * s
    return -math.cos(phi) / p[2], -math.sin(phi) / p[2]


@njit(cache=True, error_model="numpy")
def project_many(kind, p, points, out):
    """:func:`closest` of many points: ``out[i] = (s_bar, foot x, foot y, eta1', eta2')``.

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    points : ndarray, shape (P, 2)
    out : ndarray, shape (P, 5)
        Written in place.
    """
    for i in range(points.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4] = closest(kind, p, points[i, 0], points[i, 1])


@njit(cache=True, error_model="numpy", inline="always")
def curvature(kind, p, s):
    """Signed curvature per unit arc length at ``s`` (:meth:`~exu_floatbeam.substrate.Curve.curvature`).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    s : float

    Returns
    -------
    float
        ``dtheta_eta/ds / |eta'(s)|``, zero on the extensions.
    """
    _, _, dx, dy, _, rate = frame(kind, p, s)
    return rate / math.hypot(dx, dy)
