"""Compiled (numba) frames and closest points of the closed-form space curves, for the spatial hot path.

The same mathematics as the numpy reference of :mod:`exu_floatbeam.substrate.space_curves` (the tested
reference), one point at a time:

* :class:`~exu_floatbeam.substrate.space_curves.SpaceLine`: orthogonal projection; the frame turned by the
  twist about the line;
* :class:`~exu_floatbeam.substrate.space_curves.Helix`: Newton on ``(eta(s) - p) . eta'(s) = 0`` from the
  point's polar angle on its nearest turn (by height), then the two neighbouring turns when the point is far
  from the helix, and the end rays; the frame in closed form (principal normal and binormal turned by
  ``alpha0 + (twist - torsion) s``);
* :class:`~exu_floatbeam.substrate.space_curves.EmbeddedPlanarCurve` of a planar curve the planar kernels cover
  (:mod:`exu_floatbeam.kernels.curves`): their closest point of (x, y) and their tangent angle.

:func:`space_curve_spec` packs a curve as ``(kind, parameters)`` or returns None (a spline, a curve on a
cylinder, a user's curve: the numpy path).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..substrate.space_curves import EmbeddedPlanarCurve, Helix, SpaceLine
from .curves import closest as planar_closest
from .curves import curve_spec
from .curves import frame as planar_frame

LINE3, HELIX, EMBEDDED = 0, 1, 2
_TWO_PI = 2.0 * math.pi
N_PARAMETERS = 24


class SpaceCurveSpec(NamedTuple):
    """A closed-form space curve as the kernels take it.

    Attributes
    ----------
    kind : int
        :data:`LINE3`, :data:`HELIX` or :data:`EMBEDDED`.
    parameters : ndarray, shape (24,)
        ``LINE3``: start (3), unit direction (3), start normal (3), twist rate, length;
        ``HELIX``: center (3), radius, rise c, length L, hand, start angle, frame angle alpha0, twist rate,
        torsion, s_end, start position (3), start tangent (3), end position (3), end tangent (3);
        ``EMBEDDED``: the planar kind, then its 8 parameters (:class:`~exu_floatbeam.kernels.curves.CurveSpec`).
    """

    kind: int
    parameters: np.ndarray


def space_curve_spec(curve) -> SpaceCurveSpec | None:
    """The :class:`SpaceCurveSpec` of a curve the compiled kernels cover, else None.

    Parameters
    ----------
    curve : SpaceCurve

    Returns
    -------
    SpaceCurveSpec or None
    """
    p = np.zeros(N_PARAMETERS)
    if type(curve) is SpaceLine:
        p[0:3], p[3:6], p[6:9] = curve.start, curve._direction, curve._start_normal
        p[9], p[10] = curve.twist_rate, curve.s_end
        return SpaceCurveSpec(LINE3, p)
    if type(curve) is Helix:
        p[0:3] = curve.center
        p[3:12] = (curve.radius, curve._rise, curve._length, curve._hand, curve.start_angle, curve._frame_angle,
                   curve.twist_rate, curve.torsion, curve.s_end)
        t = curve._table
        p[12:15], p[15:18] = t.end_position[0], -t.end_direction[0]
        p[18:21], p[21:24] = t.end_position[1], t.end_direction[1]
        return SpaceCurveSpec(HELIX, p)
    if type(curve) is EmbeddedPlanarCurve:
        planar = curve_spec(curve.curve)
        if planar is None:
            return None
        p[0], p[1:9] = planar.kind, planar.parameters
        return SpaceCurveSpec(EMBEDDED, p)
    return None


@njit(cache=True, error_model="numpy", inline="always")
def _helix_point(p, s):
    """Position, unit tangent and the principal normal's polar angle of the helix at s (in its domain)."""
    r, c, length, hand, phi0 = p[3], p[4], p[5], p[6], p[7]
    phi = phi0 + hand * s / length
    cos, sin = math.cos(phi), math.sin(phi)
    return (p[0] + r * cos, p[1] + r * sin, p[2] + c * s / length, -hand * r * sin / length, hand * r * cos / length,
            c / length, cos, sin)


@njit(cache=True, error_model="numpy", inline="always")
def _helix_newton(p, px, py, pz, s):
    """Newton on the closest-point condition from s; returns (s clipped to the domain, squared distance)."""
    r, length = p[3], p[5]
    for _ in range(8):
        x, y, z, tx, ty, tz, cos, sin = _helix_point(p, s)
        rx, ry, rz = x - px, y - py, z - pz
        f = rx * tx + ry * ty + rz * tz
        curvature = r / (length * length)
        fp = 1.0 - curvature * (rx * cos + ry * sin)             # |eta'|^2 + r . eta'', eta'' = -kappa (cos, sin, 0)
        step = f / fp
        s -= step
        if abs(step) < 1e-14 * (1.0 + abs(s)):
            break
    s = min(max(s, 0.0), p[11])
    x, y, z, _, _, _, _, _ = _helix_point(p, s)
    return s, (x - px) ** 2 + (y - py) ** 2 + (z - pz) ** 2


@njit(cache=True, error_model="numpy", inline="always")
def _ray(px, py, pz, ex, ey, ez, ux, uy, uz):
    """(tau >= 0, squared distance) of the projection onto the ray ``e + tau u``."""
    tau = max((px - ex) * ux + (py - ey) * uy + (pz - ez) * uz, 0.0)
    return tau, (px - ex - tau * ux) ** 2 + (py - ey - tau * uy) ** 2 + (pz - ez - tau * uz) ** 2


@njit(cache=True, error_model="numpy", inline="always")
def _helix_closest(p, px, py, pz):
    c, length, hand, phi0 = p[4], p[5], p[6], p[7]
    base = hand * (math.atan2(py - p[1], px - p[0]) - phi0)
    turn = round(((pz - p[2]) / c - base) / _TWO_PI) if c != 0.0 else 0.0
    s, best = _helix_newton(p, px, py, pz, length * (base + _TWO_PI * turn))
    if best > 0.0625 * (c * _TWO_PI) ** 2 or c == 0.0:      # far from the helix (a quarter pitch): the neighbours
        for k in (-1.0, 1.0):
            sk, dk = _helix_newton(p, px, py, pz, length * (base + _TWO_PI * (turn + k)))
            if dk < best:
                s, best = sk, dk
    tau, d = _ray(px, py, pz, p[12], p[13], p[14], -p[15], -p[16], -p[17])
    if tau > 0.0 and d < best:
        s, best = -tau, d
    tau, d = _ray(px, py, pz, p[18], p[19], p[20], p[21], p[22], p[23])
    if tau > 0.0 and d < best:
        s, best = p[11] + tau, d
    return s


@njit(cache=True, error_model="numpy", inline="always")
def space_closest(kind, p, px, py, pz):
    """The closest point of ``(px, py, pz)``: ``(s_bar, foot x, y, z)``.

    Parameters
    ----------
    kind : int
    p : ndarray, shape (24,)
    px, py, pz : float

    Returns
    -------
    tuple of float
    """
    if kind == LINE3:
        s = (px - p[0]) * p[3] + (py - p[1]) * p[4] + (pz - p[2]) * p[5]
        return s, p[0] + s * p[3], p[1] + s * p[4], p[2] + s * p[5]
    if kind == HELIX:
        s = _helix_closest(p, px, py, pz)
        if s < 0.0:
            return s, p[12] + s * p[15], p[13] + s * p[16], p[14] + s * p[17]
        if s > p[11]:
            beyond = s - p[11]
            return s, p[18] + beyond * p[21], p[19] + beyond * p[22], p[20] + beyond * p[23]
        x, y, z, _, _, _, _, _ = _helix_point(p, s)
        return s, x, y, z
    s, fx, fy, _, _ = planar_closest(int(p[0]), p[1:9], px, py)
    return s, fx, fy, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def space_frame(kind, p, s, out):
    """The curve and its target frame at ``s`` into ``out`` (18,): position (3), derivative (3), the frame's
    rotation matrix row by row (9), its rotation per unit s (3, global).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (24,)
    s : float
    out : ndarray, shape (18,)
    """
    if kind == LINE3:
        length, twist = p[10], p[9]
        sc = min(max(s, 0.0), length)
        ux, uy, uz, nx, ny, nz = p[3], p[4], p[5], p[6], p[7], p[8]
        bx, by, bz = uy * nz - uz * ny, uz * nx - ux * nz, ux * ny - uy * nx
        cos, sin = math.cos(twist * sc), math.sin(twist * sc)
        d2 = (cos * nx + sin * bx, cos * ny + sin * by, cos * nz + sin * bz)
        tangent = (ux, uy, uz)
        position = (p[0] + s * ux, p[1] + s * uy, p[2] + s * uz)
        rate = twist if s == sc else 0.0
        omega = (rate * ux, rate * uy, rate * uz)
    elif kind == HELIX:
        sc = min(max(s, 0.0), p[11])
        x, y, z, tx, ty, tz, cos, sin = _helix_point(p, sc)
        nx, ny = -cos, -sin                                          # principal normal (0 z-part)
        bx, by, bz = -ty * 0.0 + tz * sin, tz * nx - tx * 0.0, tx * ny - ty * nx      # T x N
        alpha = p[8] + (p[9] - p[10]) * sc
        ca, sa = math.cos(alpha), math.sin(alpha)
        d2 = (ca * nx + sa * bx, ca * ny + sa * by, sa * bz)
        tangent = (tx, ty, tz)
        beyond = s - sc
        position = (x + beyond * tx, y + beyond * ty, z + beyond * tz)
        kappa = p[3] / (p[5] * p[5])
        omega = (kappa * bx + p[9] * tx, kappa * by + p[9] * ty, kappa * bz + p[9] * tz) if beyond == 0.0 \
            else (0.0, 0.0, 0.0)
    else:
        x, y, dx, dy, angle, rate = planar_frame(int(p[0]), p[1:9], s)
        cos, sin = math.cos(angle), math.sin(angle)
        tangent, d2, position = (cos, sin, 0.0), (-sin, cos, 0.0), (x, y, 0.0)
        omega = (0.0, 0.0, rate)
        out[3], out[4], out[5] = dx, dy, 0.0
    if kind != EMBEDDED:
        speed = 1.0
        out[3], out[4], out[5] = speed * tangent[0], speed * tangent[1], speed * tangent[2]
    out[0], out[1], out[2] = position
    d3 = (tangent[1] * d2[2] - tangent[2] * d2[1], tangent[2] * d2[0] - tangent[0] * d2[2],
          tangent[0] * d2[1] - tangent[1] * d2[0])
    for i in range(3):
        out[6 + 3 * i], out[7 + 3 * i], out[8 + 3 * i] = tangent[i], d2[i], d3[i]
    out[15], out[16], out[17] = omega


@njit(cache=True, error_model="numpy")
def space_project_many(kind, p, points, out):
    """:func:`space_closest` of many points: ``out[i] = (s_bar, foot x, y, z)``.

    Parameters
    ----------
    kind : int
    p : ndarray, shape (24,)
    points : ndarray, shape (P, 3)
    out : ndarray, shape (P, 4)
    """
    for i in range(points.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], out[i, 3] = space_closest(kind, p, points[i, 0], points[i, 1], points[i, 2])


@njit(cache=True, error_model="numpy")
def space_frame_at(kind, p, s, out):
    """:func:`space_frame` as a kernel of its own (tests, Python callers).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (24,)
    s : float
    out : ndarray, shape (18,)
    """
    space_frame(kind, p, s, out)
