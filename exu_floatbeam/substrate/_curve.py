"""The curve interface and shared helpers (see :mod:`exu_floatbeam.substrate`); the general search is in ``_search``."""
import abc
import dataclasses
import math

import numpy as np

from .._validate import finite_float
from ..errors import CurveError
from ._search import _TWO_PI, build_table, closest_on_table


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
    try:
        arr = np.asarray(s, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"s must be real numbers, got {s!r}") from err
    if not np.all(np.isfinite(arr)):
        raise CurveError("s must be finite, got non-finite values")
    return arr.reshape(-1), arr.shape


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

    def evaluate_complex(self, s):
        """Position and both derivatives as complex numbers ``x + i y`` (cheaper than :meth:`evaluate` for arrays).

        Parameters
        ----------
        s : ndarray, shape (n,)
            Finite curve parameters (the extensions beyond the ends included; not checked, unlike :meth:`evaluate`).

        Returns
        -------
        eta, eta1, eta2 : ndarray, shape (n,), complex
            ``eta(s)``, ``eta'(s)``, ``eta''(s)`` (zero on the extensions).
        """
        return self._eval_extended(np.asarray(s, dtype=float).reshape(-1))

    def position(self, s):
        """The position eta(s).

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        ndarray, shape s.shape + (2,)
        """
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[0], shape)

    def derivative(self, s):
        """The derivative d eta/ds.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        ndarray, shape s.shape + (2,)
        """
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[1], shape)

    def second_derivative(self, s):
        """The second derivative d^2 eta/ds^2 (zero on the extensions).

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        ndarray, shape s.shape + (2,)
        """
        flat, shape = _parameter(s)
        return _vectors(self._eval_extended(flat)[2], shape)

    def tangent(self, s):
        """The unit tangent eta'/|eta'|.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        ndarray, shape s.shape + (2,)
        """
        flat, shape = _parameter(s)
        dz = self._eval_extended(flat)[1]
        return _vectors(dz / np.abs(dz), shape)

    def angle(self, s):
        """Tangent angle theta_eta(s) in rad, continuous in s; shape s.shape.

        ``angle(s_start)`` lies in (-pi, pi]; along the curve the angle is
        unwrapped (a full circle ends at angle(s_start) +- 2 pi), and it is
        constant on the extensions.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        float or ndarray, shape s.shape
        """
        flat, shape = _parameter(s)
        raw = np.angle(self._eval_extended(flat)[1])
        reference = np.interp(flat, self._table.s, self._table.theta)
        return (raw + _TWO_PI * np.round((reference - raw) / _TWO_PI)).reshape(shape)[()]

    def angle_rate(self, s):
        """Exact tangent-angle rate, shape s.shape (rad per unit s, erratum E7).

        d theta_eta/ds = (eta1' eta2'' - eta2' eta1'') / |eta'|^2, zero on the extensions.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        float or ndarray, shape s.shape
        """
        flat, shape = _parameter(s)
        _, dz, ddz = self._eval_extended(flat)
        return ((dz.conj() * ddz).imag / (dz.real**2 + dz.imag**2)).reshape(shape)[()]

    def curvature(self, s):
        """Signed curvature per unit arclength, angle_rate / |eta'|; shape s.shape.

        Positive where the curve turns counter-clockwise.

        Parameters
        ----------
        s : float or ndarray, any shape
            Curve parameter (the extensions beyond the ends included).

        Returns
        -------
        float or ndarray, shape s.shape
        """
        flat, shape = _parameter(s)
        _, dz, ddz = self._eval_extended(flat)
        return ((dz.conj() * ddz).imag / np.abs(dz) ** 3).reshape(shape)[()]

    def frame(self, s, branch=None):
        """Position, derivative, tangent angle and its rate at one scalar ``s``, in one pass.

        The same values as ``position(s)``, ``derivative(s)``, ``angle(s)`` and
        ``angle_rate(s)``, for hot loops (the feedback's moving target).

        Parameters
        ----------
        s : float
            One curve parameter.
        branch : float, optional
            Which side of a curvature jump the angle rate is taken on (:meth:`frame_expressions`); a curve without a
            closed form takes the side of ``s`` itself.

        Returns
        -------
        CurveFrame
        """
        if not (isinstance(s, float) and math.isfinite(s)):   # a float is the hot path: no array round trip
            flat, _ = _parameter(s)
            if flat.size != 1:
                raise CurveError(f"frame() takes one scalar s, got {flat.size} values")
            s = float(flat[0])
        closed = self.frame_expressions(s, ScalarOps, branch)
        if closed is not None:  # about 10x cheaper than the general path below
            x, y, dx, dy, angle, rate = closed
            return CurveFrame(np.array([x, y]), np.array([dx, dy]), float(angle), float(rate))
        z, dz, ddz = (complex(v[0]) for v in self._eval_extended(np.array([s])))
        raw = math.atan2(dz.imag, dz.real)
        reference = float(np.interp(s, self._table.s, self._table.theta))
        angle = raw + _TWO_PI * round((reference - raw) / _TWO_PI)
        rate = (dz.real * ddz.imag - dz.imag * ddz.real) / (dz.real ** 2 + dz.imag ** 2)
        return CurveFrame(np.array([z.real, z.imag]), np.array([dz.real, dz.imag]), angle, rate)

    def frame_expressions(self, s, ops, branch=None):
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
        branch : float, ndarray or expression, optional
            The parameter the conditions test (default ``s``): which side of a
            curvature jump the angle rate is taken on at ``s``. A caller that
            integrates up to a jump and on from it passes ``s`` moved into the
            step's side, so that at the jump itself each side gets its own
            one-sided rate; every other value is that of ``s`` itself.

        Returns
        -------
        tuple or None
            ``(eta1, eta2, eta1', eta2', theta_eta, dtheta_eta/ds)``.
        """
        return None

    def project(self, points):
        """Closest points and their feet on the curve (see :meth:`closest`).

        Parameters
        ----------
        points : ndarray, shape (P, 2) or (2,)

        Returns
        -------
        s_bar : ndarray, shape (P,)
        feet : ndarray, shape (P, 2)
            ``eta(s_bar)``.
        """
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
        """Sample the curve densely and build the k-d tree (once, at construction; :func:`_search.build_table`)."""
        object.__setattr__(self, "_table", build_table(self))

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
        return closest_on_table(self, points)

    def to_dict(self):
        """JSON-serializable description ``{'type': class name, **constructor arguments}``."""
        return {"type": type(self).__name__, **self._parameters()}
