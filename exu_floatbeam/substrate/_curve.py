"""The curve interface, its general closest-point search, and shared helpers (see :mod:`exu_floatbeam.substrate`)."""
import abc
import dataclasses
import math

import numpy as np
from scipy.spatial import cKDTree

from .._validate import finite_float
from ..errors import CurveError

_TWO_PI = 2.0 * math.pi
_MAX_TURN = 0.02         # rad, largest tangent turn between closest-point samples
_ARC_FRACTION = 2000     # at least this many samples along the arclength
_MAX_SAMPLES = 400_000
_NEWTON_ITERATIONS = 8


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
    return finite_float(name, value, CurveError)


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
        if not (isinstance(s, float) and math.isfinite(s)):   # a float is the hot path: no array round trip
            flat, _ = _parameter(s)
            if flat.size != 1:
                raise CurveError(f"frame() takes one scalar s, got {flat.size} values")
            s = float(flat[0])
        closed = self.frame_expressions(s, ScalarOps)
        if closed is not None:  # about 10x cheaper than the general path below
            x, y, dx, dy, angle, rate = closed
            return CurveFrame(np.array([x, y]), np.array([dx, dy]), float(angle), float(rate))
        z, dz, ddz = (complex(v[0]) for v in self._eval_extended(np.array([s])))
        raw = math.atan2(dz.imag, dz.real)
        reference = float(np.interp(s, self._table.s, self._table.theta))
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

    def project_derivative(self, points):
        """Closest points with the curve's derivative there: ``(s_bar, eta(s_bar), eta'(s_bar))``.

        Parameters
        ----------
        points : ndarray, shape (P, 2)

        Returns
        -------
        tuple of ndarray, shapes (P,), (P, 2), (P, 2)
        """
        s_bar = np.atleast_1d(self.closest(points)).reshape(-1)
        z, dz, _ = self._eval_extended(s_bar)
        return s_bar, _vectors(z, s_bar.shape), _vectors(dz, s_bar.shape)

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
