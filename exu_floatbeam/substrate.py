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

import abc
import dataclasses
import math
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial import cKDTree

from .errors import CurveError

__all__ = ["CurvePoint", "Curve", "PaperPath", "StraightLine", "CircularArc",
           "SplineCurve", "curve_from_dict"]

_TWO_PI = 2.0 * math.pi
_MAX_TURN = 0.02         # rad, largest tangent turn between closest-point samples
_ARC_FRACTION = 2000     # at least this many samples along the arclength
_MAX_SAMPLES = 400_000
_NEWTON_ITERATIONS = 8
_THIRDS = np.array([0.0, 2.0, 4.0]) * math.pi / 3.0  # phases of the three real roots of a cubic


@dataclasses.dataclass(frozen=True)
class CurvePoint:
    """Position and derivatives of a curve, from `Curve.evaluate`.

    Attributes
    ----------
    position, derivative, second_derivative : ndarray, shape s.shape + (2,)
        eta(s), d eta/ds and d^2 eta/ds^2 in global coordinates.
    """

    position: np.ndarray
    derivative: np.ndarray
    second_derivative: np.ndarray


@dataclasses.dataclass(frozen=True)
class CurveFrame:
    """The curve at one parameter value (see :meth:`Curve.frame`).

    Attributes
    ----------
    position, derivative : ndarray, shape (2,)
    angle : float
        Continuous tangent angle theta_eta [rad].
    angle_rate : float
        d theta_eta / ds.
    """

    position: np.ndarray
    derivative: np.ndarray
    angle: float
    angle_rate: float


@dataclasses.dataclass(frozen=True)
class _SampleTable:
    """Dense samples for `Curve.closest` and `Curve.angle`.

    Plane points are complex numbers x + iy: that halves the number of NumPy
    calls on the closest-point hot path. Per-sample arrays have shape (n,);
    ``end_*`` arrays have shape (2,) for (s_start, s_end).
    """

    s: np.ndarray            # increasing; includes the ends and the breakpoints
    s_prev: np.ndarray       # s[max(i - 1, 0)]
    s_next: np.ndarray       # s[min(i + 1, n - 1)]
    z: np.ndarray            # eta
    dz_conj: np.ndarray      # conj(eta')
    ddz_conj: np.ndarray     # conj(eta'')
    speed2: np.ndarray       # |eta'|^2
    theta: np.ndarray        # unwrapped tangent angle
    end_z: np.ndarray        # eta at the ends
    end_u: np.ndarray        # outward unit tangents of the extension rays
    end_s: np.ndarray        # s_start, s_end
    end_rate: np.ndarray     # ds per unit length along the rays: -1/|eta'|, +1/|eta'|
    tree: cKDTree            # over the sample positions
    step_tolerance: float    # Newton step accepted as converged
    max_chord: float         # largest distance between neighbouring samples


class ScalarOps:
    """The ``ops`` of :meth:`Curve.frame_expressions` for Python floats (:meth:`Curve.frame` uses them)."""

    min, max = staticmethod(min), staticmethod(max)
    atan, sin, cos = staticmethod(math.atan), staticmethod(math.sin), staticmethod(math.cos)

    @staticmethod
    def where(condition, a, b):
        return a if condition else b


def _finite(name, value):
    try:
        out = float(value)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a real number, got {value!r}") from err
    if not math.isfinite(out):
        raise CurveError(f"{name} must be finite, got {out}")
    return out


def _vector2(name, value):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a length-2 real vector, got {value!r}") from err
    if arr.shape != (2,):
        raise CurveError(f"{name} must have shape (2,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise CurveError(f"{name} must be finite, got {arr.tolist()}")
    return (float(arr[0]), float(arr[1]))


def _parameter(s):
    """s as a flat float array, and its shape."""
    arr = np.asarray(s, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise CurveError("s must be finite, got non-finite values")
    return arr.reshape(-1), arr.shape


def _query_points(points):
    """Closest-point query points as a contiguous (P, 2) float array, and their leading shape."""
    p = np.asarray(points, dtype=float)
    if p.ndim == 0 or p.shape[-1] != 2:
        raise CurveError(f"points must have shape (P, 2) or (2,), got shape {p.shape}")
    if not np.isfinite(p).all():
        raise CurveError("points must be finite, got non-finite values")
    return np.ascontiguousarray(p.reshape(-1, 2)), p.shape[:-1]


def _vectors(z, shape):
    """Complex ndarray (n,) -> real ndarray `shape` + (2,) of (real, imag)."""
    return np.stack([z.real, z.imag], axis=-1).reshape(shape + (2,))


class Curve(abc.ABC):
    """Planar curve eta(s) on [s_start, s_end], extended along its end tangents.

    All methods are vectorized: ``s`` is a float or an ndarray of any shape
    and may lie outside the domain (on the extensions); vector results have
    shape s.shape + (2,), scalar results shape s.shape.

    Attributes
    ----------
    s_start, s_end : float
        Parameter domain.
    breakpoints : tuple of float
        Interior s where the curve is C1 but not C2 (curvature jumps); ``()``
        if none.

    Notes
    -----
    Subclasses are frozen dataclasses that provide the attributes above,
    implement `_eval` (inside the domain) and `_parameters`, and call
    `_build_table` at the end of ``__post_init__``.
    """

    s_start: float
    s_end: float
    breakpoints: tuple

    @abc.abstractmethod
    def _eval(self, s):
        """eta, eta', eta'' as complex ndarrays (n,) for s, ndarray (n,) in the domain."""

    @abc.abstractmethod
    def _parameters(self):
        """Constructor arguments as a JSON-serializable dict."""

    def _nodes(self):
        """Parameter values that must be samples of the closest-point table."""
        return np.asarray(self.breakpoints, dtype=float)

    def _eval_extended(self, s):
        """Complex eta, eta', eta'' on the extended curve for s, ndarray (n,)."""
        clipped = np.clip(s, self.s_start, self.s_end)
        z, dz, ddz = self._eval(clipped)
        outside = s != clipped
        if outside.any():
            z = z + (s - clipped) * dz
            ddz = np.where(outside, 0.0, ddz)
        return z, dz, ddz

    def evaluate(self, s):
        """Position and both derivatives in one pass.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter.

        Returns
        -------
        CurvePoint
            Fields of shape s.shape + (2,).
        """
        flat, shape = _parameter(s)
        return CurvePoint(*(_vectors(v, shape) for v in self._eval_extended(flat)))

    def position(self, s):
        """eta(s), ndarray of shape s.shape + (2,)."""
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[0], shape)

    def derivative(self, s):
        """d eta/ds, ndarray of shape s.shape + (2,)."""
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[1], shape)

    def second_derivative(self, s):
        """d^2 eta/ds^2 (zero on the extensions), ndarray of shape s.shape + (2,)."""
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[2], shape)

    def tangent(self, s):
        """Unit tangent eta'/|eta'|, ndarray of shape s.shape + (2,)."""
        flat, shape = _parameter(s)
        dz = self._eval_extended(flat)[1]
        return _vectors(dz / np.abs(dz), shape)

    def angle(self, s):
        """Tangent angle theta_eta(s) in rad, continuous in s; shape s.shape.

        ``angle(s_start)`` lies in (-pi, pi]; along the curve the angle is
        unwrapped (a full circle ends at angle(s_start) +- 2 pi), and it is
        constant on the extensions.
        """
        flat, shape = _parameter(s)
        raw = np.angle(self._eval_extended(flat)[1])
        reference = np.interp(flat, self._table.s, self._table.theta)
        return (raw + _TWO_PI * np.round((reference - raw) / _TWO_PI)).reshape(shape)[()]

    def angle_rate(self, s):
        """Exact tangent-angle rate, shape s.shape (rad per unit s, erratum E7).

        d theta_eta/ds = (eta1' eta2'' - eta2' eta1'') / |eta'|^2, zero on the extensions.
        """
        flat, shape = _parameter(s)
        _, dz, ddz = self._eval_extended(flat)
        return ((dz.conj() * ddz).imag / (dz.real**2 + dz.imag**2)).reshape(shape)[()]

    def curvature(self, s):
        """Signed curvature per unit arclength, angle_rate / |eta'|; shape s.shape.

        Positive where the curve turns counter-clockwise.
        """
        flat, shape = _parameter(s)
        _, dz, ddz = self._eval_extended(flat)
        return ((dz.conj() * ddz).imag / np.abs(dz) ** 3).reshape(shape)[()]

    def frame(self, s):
        """Position, derivative, tangent angle and its rate at one scalar ``s``, in one pass.

        The same values as ``position(s)``, ``derivative(s)``, ``angle(s)`` and
        ``angle_rate(s)``, for hot loops (the feedback's moving target).

        Returns
        -------
        CurveFrame
        """
        flat, _ = _parameter(s)
        if flat.size != 1:
            raise CurveError(f"frame() takes one scalar s, got {flat.size} values")
        closed = self.frame_expressions(float(flat[0]), ScalarOps)
        if closed is not None:  # about 10x cheaper than the general path below
            x, y, dx, dy, angle, rate = closed
            return CurveFrame(np.array([x, y]), np.array([dx, dy]), float(angle), float(rate))
        z, dz, ddz = (complex(v[0]) for v in self._eval_extended(flat))
        raw = math.atan2(dz.imag, dz.real)
        reference = float(np.interp(flat[0], self._table.s, self._table.theta))
        angle = raw + _TWO_PI * round((reference - raw) / _TWO_PI)
        rate = (dz.real * ddz.imag - dz.imag * ddz.real) / (dz.real ** 2 + dz.imag ** 2)
        return CurveFrame(np.array([z.real, z.imag]), np.array([dz.real, dz.imag]), angle, rate)

    def frame_expressions(self, s, ops):
        """The curve at ``s`` in closed form, built from the functions of ``ops``; ``None`` if it has none.

        The same values as :meth:`frame` (extensions included), written once
        for any arithmetic that provides ``ops``: numpy arrays in tests, or
        Exudyn's symbolic expressions (``exudyn.symbolic``), which evaluate the
        moving target on the C++ side.

        Parameters
        ----------
        s : float, ndarray or expression
            Curve parameter.
        ops : namespace
            ``min(a, b)``, ``max(a, b)``, ``atan(x)``, ``sin(x)``, ``cos(x)``
            and ``where(condition, a, b)``, with conditions from ``<`` and ``<=``.

        Returns
        -------
        tuple or None
            ``(eta1, eta2, eta1', eta2', theta_eta, dtheta_eta/ds)``.
        """
        return None

    def project(self, points):
        """Closest points: ``(s_bar, eta(s_bar))`` for points (P, 2) -> ((P,), (P, 2)); see :meth:`closest`."""
        s_bar = np.atleast_1d(self.closest(points))
        foot = self._eval_extended(s_bar.reshape(-1))[0]
        return s_bar, np.stack([foot.real, foot.imag], axis=-1).reshape(s_bar.shape + (2,))

    def _build_table(self):
        """Sample the curve densely and build the k-d tree (once, at construction).

        Coarse nodes (uniform, plus `_nodes`) are subdivided so that between
        samples the tangent turns by at most ``_MAX_TURN`` and the arclength
        is at most 1/``_ARC_FRACTION`` of the curve length.
        """
        s0, s1 = self.s_start, self.s_end
        nodes = np.unique(np.concatenate([np.linspace(s0, s1, 513), self._nodes()]))
        nodes = nodes[(nodes >= s0) & (nodes <= s1)]
        probe = np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:])])
        _, dz, ddz = self._eval(probe)
        speed = np.abs(dz)
        if not np.all(speed > 0.0):  # also catches NaN
            raise CurveError(f"the curve derivative vanishes at s={probe[np.argmin(speed)]:.6g}; "
                             "a regular parametrization (eta' != 0) is expected")
        rate = np.abs((dz.conj() * ddz).imag) / speed**2
        m = len(nodes)
        peak_rate = np.maximum.reduce([rate[:m - 1], rate[1:m], rate[m:]])
        arc = np.diff(nodes) * np.maximum.reduce([speed[:m - 1], speed[1:m], speed[m:]])
        n_sub = np.ceil(np.maximum(np.diff(nodes) * peak_rate / _MAX_TURN,
                                   arc * _ARC_FRACTION / arc.sum()))
        n_sub = np.maximum(n_sub, 1)
        if n_sub.sum() > _MAX_SAMPLES:
            n_sub = np.maximum(np.floor(n_sub * _MAX_SAMPLES / n_sub.sum()), 1)
        s = np.concatenate([np.linspace(a, b, int(k), endpoint=False)
                            for a, b, k in zip(nodes[:-1], nodes[1:], n_sub)] + [nodes[-1:]])
        z, dz, ddz = self._eval(s)
        if not (np.isfinite(z).all() and np.isfinite(dz).all() and np.isfinite(ddz).all()):
            raise CurveError("the curve evaluates to non-finite values")
        theta = np.unwrap(np.angle(dz))
        if theta[0] <= -math.pi:
            theta = theta + _TWO_PI
        end_speed = np.abs(dz[[0, -1]])
        table = _SampleTable(
            s=s, s_prev=np.concatenate([s[:1], s[:-1]]), s_next=np.concatenate([s[1:], s[-1:]]),
            z=z, dz_conj=dz.conj(), ddz_conj=ddz.conj(), speed2=np.abs(dz) ** 2, theta=theta,
            end_z=z[[0, -1]], end_u=np.array([-dz[0], dz[-1]]) / end_speed, end_s=s[[0, -1]],
            end_rate=np.array([-1.0, 1.0]) / end_speed,
            tree=cKDTree(np.stack([z.real, z.imag], axis=1), leafsize=32, balanced_tree=False),
            step_tolerance=1e-9 * max(abs(s0), abs(s1), s1 - s0),
            max_chord=float(np.max(np.abs(np.diff(z)))))
        for value in vars(table).values():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
        object.__setattr__(self, "_table", table)

    def closest(self, points):
        """Global closest point on the extended curve, s_bar = argmin_s |p - eta(s)|.

        The nearest dense sample s_k (k-d tree) and the sign of f(s) =
        (eta(s) - p) . eta'(s) there select the sample interval holding the
        local minimizer; Newton on f, clipped to it, refines it (breakpoints
        are samples: no interval straddles a curvature jump). The extension
        rays are projected in closed form; the nearest candidate wins. Only if
        two branches are almost equally near may the distance exceed the
        global minimum, by at most half the largest sample chord.

        Parameters
        ----------
        points : ndarray, shape (P, 2) or (2,)
            Query points in global coordinates (in general (..., 2)).

        Returns
        -------
        ndarray of shape (P,), or float
            s_bar, possibly outside [s_start, s_end] (on the extensions).
        """
        p, shape = _query_points(points)
        if p.size == 0:
            return np.empty(shape)
        q = p.view(np.complex128)[:, 0]
        t = self._table
        d_near, k = t.tree.query(p)
        k = np.minimum(k, len(t.s) - 1)  # the tree reports len(s) when a distance overflows (absurdly far points)
        s_k = t.s[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            # f(s_k) < 0: |eta - p| decreases at s_k, the minimizer is right of s_k.
            # The first Newton step uses the tabulated eta, eta', eta'' at s_k.
            r = t.z[k] - q
            f = (r * t.dz_conj[k]).real
            right = f < 0.0
            lo = np.where(right, s_k, t.s_prev[k])
            hi = np.where(right, t.s_next[k], s_k)
            s = s_k - f / (t.speed2[k] + (r * t.ddz_conj[k]).real)
            s = np.fmin(np.fmax(s, lo), hi)  # fmax/fmin also replace NaN
            for _ in range(_NEWTON_ITERATIONS):
                z, dz, ddz = self._eval(s)
                r = z - q
                dz_conj = dz.conj()
                f = (r * dz_conj).real
                fp = (dz * dz_conj).real + (r * ddz.conj()).real
                s_new = np.fmin(np.fmax(s - f / fp, lo), hi)
                converged = np.abs(s_new - s).max() <= t.step_tolerance
                s = s_new
                if converged:
                    break
            else:  # not converged (pathological): measure the distance at the final s
                r = self._eval(s)[0] - q
        # once converged, |r| at the last evaluated s differs from the distance at
        # the returned s only by O(step^2), far below round-off
        distance = np.abs(r)
        use_sample = d_near < distance  # only where the refinement failed
        if use_sample.any():
            s = np.where(use_sample, s_k, s)
            distance = np.fmin(distance, d_near)
        # extension rays; tau: distance of the foot beyond the end along the ray.
        # With tau = 0 the foot is an end sample, never nearer than s_k.
        rel = q[:, None] - t.end_z  # (P, 2)
        tau = np.fmax((rel * t.end_u.conj()).real, 0.0)
        if tau.any():
            ray_distance = np.abs(rel - tau * t.end_u)
            rows, end = np.arange(len(q)), ray_distance.argmin(axis=1)
            use_ray = ray_distance[rows, end] < distance
            s = np.where(use_ray, (t.end_s + tau * t.end_rate)[rows, end], s)
        return s.reshape(shape)[()]

    def to_dict(self):
        """JSON-serializable description ``{'type': class name, **constructor arguments}``."""
        return {"type": type(self).__name__, **self._parameters()}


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
        """
        p, shape = _query_points(points)
        try:
            return self._closest_foot(p)[0].reshape(shape)[()]
        except FloatingPointError:  # coefficient 0 or so small that 1 / (2 c^2) overflows
            return super().closest(points)

    def project(self, points):
        p, shape = _query_points(points)
        try:
            s, foot = self._closest_foot(p)
        except FloatingPointError:
            return super().project(points)
        return s.reshape(shape), foot.reshape(shape + (2,))

    def _closest_foot(self, p):
        """(s_bar, foot) for points (P, 2); raises FloatingPointError where the closed form does not apply."""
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
        u = (root - np.where(root != 0.0, big_p / (3.0 * root), 0.0))[:, None]
        if not (disc > 0.0).all():  # three real roots (points beyond the arch's evolute): the trigonometric form
            radius = 2.0 * np.sqrt(np.maximum(-big_p / 3.0, 0.0))
            cosine = 1.5 * big_q / big_p * np.sqrt(np.maximum(-3.0 / big_p, 0.0))
            third = np.arccos(np.clip(cosine, -1.0, 1.0)) / 3.0
            u = np.where((disc > 0.0)[:, None], u, radius[:, None] * np.cos(third[:, None] - _THIRDS))
        g, dg = (u * u + big_p[:, None]) * u + big_q[:, None], 3.0 * u * u + big_p[:, None]
        u = u - g / np.where(dg != 0.0, dg, np.inf)
        # a root beyond the arch stands for its end point, which the line (s >= kink) or the ray (s <= 0)
        # covers at least as well: drop it, so that round-off ties cannot pick the end over the true foot
        beyond = (u > 0.0) | (u < -k)
        u = np.clip(u, -k, 0.0)
        y0, slope0 = c * k * k, -2.0 * c * k          # eta(0), and eta2'(0) of the ray before s = 0
        s_ray = np.minimum((px + (py - y0) * slope0) / (1.0 + slope0 * slope0), 0.0)
        s = np.column_stack([k + u, np.maximum(px, k), s_ray])
        y = np.column_stack([c * u * u, np.zeros_like(px), y0 + slope0 * s_ray])
        d2 = (s - px[:, None]) ** 2 + (y - py[:, None]) ** 2
        d2[:, :u.shape[1]][beyond] = np.inf
        best = np.argmin(d2, axis=1)   # ties: the arch's interior root first
        rows = np.arange(len(px))
        s, y = s[rows, best], y[rows, best]
        if not (np.isfinite(s).all() and np.isfinite(y).all()):
            raise FloatingPointError
        return s, np.column_stack([s, y])

    def frame_expressions(self, s, ops):
        c = self.coefficient
        on_curve = ops.max(s, 0.0)                # the extension before s = 0 is linear in s
        u = ops.min(on_curve - self.kink, 0.0)
        slope = 2.0 * c * u                       # eta2'; eta1' = 1 everywhere
        rate = ops.where(s < 0.0, 0.0, ops.where(s <= self.kink, 2.0 * c / (1.0 + slope * slope), 0.0))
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

    def frame_expressions(self, s, ops):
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

    def frame_expressions(self, s, ops):
        sign, r = math.copysign(1.0, self.sweep), self.radius
        on_arc = ops.min(ops.max(s, 0.0), self.s_end)  # beyond the ends: along the end tangents
        phi = self.start_angle + (sign / r) * on_arc
        cos, sin = ops.cos(phi), ops.sin(phi)
        dx, dy = -sign * sin, sign * cos
        beyond = s - on_arc
        rate = ops.where(s < 0.0, 0.0, ops.where(s <= self.s_end, sign / r, 0.0))
        angle0 = float(self.angle(0.0))
        return (self.center[0] + r * cos + beyond * dx, self.center[1] + r * sin + beyond * dy, dx, dy,
                angle0 + (sign / r) * on_arc, rate)


def _validate_points(points, name="points", labels=None):
    """Check points, shape (N, 2); `labels` name the rows in messages."""
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a real array of shape (N, 2): {err}") from err
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise CurveError(f"{name} must have shape (N, 2), got shape {arr.shape}")
    labels = labels or [f"row {i}" for i in range(len(arr))]
    bad = np.flatnonzero(~np.all(np.isfinite(arr), axis=1))
    if len(bad):
        raise CurveError(f"{name} contains NaN or inf values "
                         f"({', '.join(labels[i] for i in bad[:5])})")
    distinct = len(np.unique(arr, axis=0))
    if distinct < 2:
        raise CurveError(f"{name} must contain at least two distinct points, got {len(arr)} "
                         f"point(s) with {distinct} distinct")
    repeated = np.flatnonzero(np.all(arr[1:] == arr[:-1], axis=1))
    if len(repeated):
        pairs = "; ".join(f"{labels[i]} and {labels[i + 1]}" for i in repeated[:5])
        raise CurveError(f"{name} has repeated consecutive points ({pairs}); "
                         "remove the duplicates")
    return arr


@dataclasses.dataclass(frozen=True, repr=False)
class SplineCurve(Curve):
    """C2 interpolating cubic spline through user points.

    A natural cubic spline (`scipy.interpolate.CubicSpline`) of both
    coordinates over the cumulative chord length (u_0 = 0,
    u_i = u_{i-1} + |x_i - x_{i-1}|), so s in [0, total chord length]; through
    two points it is the straight segment.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        Interpolated points: N >= 2, at least two distinct, no repeated
        consecutive points.
    """

    points: tuple

    def __post_init__(self):
        arr = _validate_points(self.points)
        object.__setattr__(self, "points", tuple(map(tuple, arr.tolist())))
        chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(arr, axis=0).T))])
        spline = CubicSpline(chord, arr, axis=0, bc_type="natural")
        # complex power-basis coefficients per interval, eta = c3 h^3 + c2 h^2 + c1 h + c0
        # with h = s - knot, plus the derivative's 3 c3, 2 c2 and 6 c3
        c3, c2, c1, c0 = spline.c[..., 0] + 1j * spline.c[..., 1]
        coefficients = (c3, c2, c1, c0, 3.0 * c3, 2.0 * c2, 6.0 * c3)
        for value in coefficients + (spline.x,):
            value.flags.writeable = False
        object.__setattr__(self, "_knots", spline.x)
        object.__setattr__(self, "_coefficients", coefficients)
        self._build_table()

    s_start = property(lambda self: 0.0, doc="0.")
    s_end = property(lambda self: float(self._knots[-1]), doc="Total chord length.")
    breakpoints = property(lambda self: (), doc="() (the spline is C2).")

    def _nodes(self):
        return self._knots

    def _eval(self, s):
        i = np.searchsorted(self._knots[1:-1], s, side="right")  # interval index
        h = s - self._knots[i]
        c3, c2, c1, c0, d2, d1, e1 = (c[i] for c in self._coefficients)
        return ((c3 * h + c2) * h + c1) * h + c0, (d2 * h + d1) * h + c1, e1 * h + 2.0 * c2

    def _parameters(self):
        return {"points": [list(p) for p in self.points]}

    def __repr__(self):
        return f"SplineCurve(<{len(self.points)} points>, s_end={self.s_end:.6g})"

    @classmethod
    def from_csv(cls, path):
        """Read the points from a CSV file of two numeric columns x, y.

        Comma separated; an optional one-line header; blank lines ignored.

        Parameters
        ----------
        path : str or os.PathLike
            The CSV file.

        Returns
        -------
        SplineCurve
        """
        path = Path(path)
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as err:
            raise CurveError(f"cannot read curve file '{path}': {err}") from err
        rows, labels, first = [], [], True
        for number, line in enumerate(lines, start=1):
            if not line.strip():
                continue
            try:
                values = [float(v) for v in line.split(",")]
            except ValueError as err:
                if first:  # the one optional header line
                    first = False
                    continue
                raise CurveError(f"line {number} of '{path}' is not numeric: "
                                 f"{line.strip()!r}") from err
            first = False
            if len(values) != 2:
                raise CurveError(f"line {number} of '{path}' has {len(values)} columns, "
                                 "expected 2 (x, y)")
            rows.append(values)
            labels.append(f"line {number}")
        if not rows:
            raise CurveError(f"curve file '{path}' contains no data rows")
        return cls(_validate_points(rows, name=f"curve file '{path}'", labels=labels))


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
