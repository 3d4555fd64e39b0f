"""The space-curve interface (see :mod:`exu_floatbeam.substrate.space_curves`): evaluation, frames, closest points."""

from __future__ import annotations

import abc
import dataclasses

import numpy as np

from .._validate import finite_float
from ..errors import CurveError
from ._space_search import build_table, closest_on_table, query_points, transport, twist_rotation


@dataclasses.dataclass(frozen=True)
class SpaceFrame:
    """The curve and its orientation target at one parameter value (:meth:`SpaceCurve.frame`).

    Attributes
    ----------
    position, derivative : ndarray, shape (3,)
        ``eta(s)`` and ``eta'(s)``.
    rotation : ndarray, shape (3, 3)
        The target frame ``[T, D2, D3]`` (columns: unit tangent, normal, binormal of the frame).
    angular_rate : ndarray, shape (3,)
        Its rotation per unit s, global: ``d rotation / ds = [angular_rate]x rotation``.
    """

    position: np.ndarray
    derivative: np.ndarray
    rotation: np.ndarray
    angular_rate: np.ndarray


def vector3(name: str, value) -> tuple[float, float, float]:
    """A finite real 3-vector as a tuple (CurveError otherwise).

    Parameters
    ----------
    name : str
    value : array_like, shape (3,)

    Returns
    -------
    tuple of float
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"{name} must be a length-3 real vector, got {value!r}") from err
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise CurveError(f"{name} must be a finite vector of shape (3,), got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _parameter(s):
    try:
        arr = np.asarray(s, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"s must be real numbers, got {s!r}") from err
    if not np.all(np.isfinite(arr)):
        raise CurveError("s must be finite, got non-finite values")
    return arr.reshape(-1), arr.shape


class SpaceCurve(abc.ABC):
    """A space curve eta(s) on [s_start, s_end], extended along its end tangents, with an orientation target.

    The target frame is ``[T, D2, D3]``: the unit tangent, a unit normal and ``D3 = T x D2``. By default the
    normal is carried along the curve by parallel transport (the rotation-minimizing frame: it does not turn
    about the tangent) from ``normal`` at ``s_start``, and turned about the tangent by ``twist_rate`` radians
    per unit arclength. On the extensions the frame is that of the end. Its rotation per unit s is
    ``eta' x eta'' / |eta'|^2 + |eta'| roll T`` (``roll = twist_rate`` for the transported frame).

    Subclasses are frozen dataclasses with the fields ``normal`` (None: the class's default) and
    ``twist_rate``; they implement ``_eval`` (positions and the two derivatives, (n, 3) arrays, inside the
    domain) and ``_parameters``, provide ``s_start``, ``s_end`` and ``breakpoints``, may give the frame or the
    closest points in closed form (``_frame_normal``, ``_roll_rate``, ``closest``), and call
    ``_setup()`` at the end of ``__post_init__``.
    """

    s_start: float
    s_end: float
    breakpoints: tuple = ()
    table_frame: bool = True       # the normals come from the sample table (subclasses in closed form: False)

    @abc.abstractmethod
    def _eval(self, s):
        """eta, eta', eta'' as ndarrays (n, 3) for s, ndarray (n,) in the domain."""

    @abc.abstractmethod
    def _parameters(self) -> dict:
        """Constructor arguments as a JSON-serializable dict."""

    def _nodes(self):
        return np.asarray(self.breakpoints, dtype=float)

    def _default_normal(self, tangent: np.ndarray) -> np.ndarray:
        """The start normal when none is given: global e3 made orthogonal to the tangent (e1 if they are parallel)."""
        for axis in (np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])):
            n = axis - (axis @ tangent) * tangent
            if np.linalg.norm(n) > 1e-3:
                return n / np.linalg.norm(n)
        raise CurveError("no default normal found")     # unreachable: e3 and e1 cannot both be parallel to t

    def _setup(self) -> None:
        """Check the frame's arguments and build the sample table (at the end of ``__post_init__``)."""
        object.__setattr__(self, "twist_rate", finite_float("twist_rate", self.twist_rate, CurveError))
        _, d1, _ = self._eval(np.array([self.s_start]))
        tangent = d1[0] / np.linalg.norm(d1[0])
        if self.normal is None:
            n0 = self._default_normal(tangent)
        else:
            given = np.array(vector3("normal", self.normal))
            n0 = given - (given @ tangent) * tangent
            if not np.linalg.norm(n0) > 1e-6 * max(np.linalg.norm(given), 1e-300):
                raise CurveError(f"normal must not be parallel to the tangent {tangent.tolist()} at s_start, got "
                                 f"{list(self.normal)}")
            object.__setattr__(self, "normal", tuple(float(v) for v in given))
            n0 = n0 / np.linalg.norm(n0)
        object.__setattr__(self, "_start_normal", n0)
        object.__setattr__(self, "_table", build_table(self, n0 if self.table_frame else None))

    # ------------------------------------------------------------ evaluation
    def _eval_extended(self, s):
        clipped = np.clip(s, self.s_start, self.s_end)
        x, d1, d2 = self._eval(clipped)
        outside = s != clipped
        if outside.any():
            x = x + (s - clipped)[:, None] * d1
            d2 = np.where(outside[:, None], 0.0, d2)
        return x, d1, d2

    def position(self, s):
        """The position eta(s) (the extensions included).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3,)
        """
        flat, shape = _parameter(s)
        return self._eval_extended(flat)[0].reshape(shape + (3,))

    def derivative(self, s):
        """The derivative d eta/ds.

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3,)
        """
        flat, shape = _parameter(s)
        return self._eval_extended(flat)[1].reshape(shape + (3,))

    def second_derivative(self, s):
        """The second derivative (zero on the extensions).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3,)
        """
        flat, shape = _parameter(s)
        return self._eval_extended(flat)[2].reshape(shape + (3,))

    def tangent(self, s):
        """The unit tangent.

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3,)
        """
        d1 = self.derivative(s)
        return d1 / np.linalg.norm(d1, axis=-1, keepdims=True)

    def curvature(self, s):
        """The curvature ``|eta' x eta''| / |eta'|^3`` per unit arclength (zero on the extensions).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        float or ndarray, shape s.shape
        """
        flat, shape = _parameter(s)
        _, d1, d2 = self._eval_extended(flat)
        return (np.linalg.norm(np.cross(d1, d2), axis=1) / np.linalg.norm(d1, axis=1) ** 3).reshape(shape)[()]

    def arclength(self, s):
        """Arclength from s_start (negative before it; the extensions are unit-speed rays of their end's speed).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        float or ndarray, shape s.shape
        """
        flat, shape = _parameter(s)
        return self._arclength(flat).reshape(shape)[()]

    def _arclength(self, s):
        t = self._table
        clipped = np.clip(s, self.s_start, self.s_end)
        k = np.clip(np.searchsorted(t.s, clipped, side="right") - 1, 0, len(t.s) - 2)
        nodes, weights = np.polynomial.legendre.leggauss(6)
        half = 0.5 * (clipped - t.s[k])
        points = (t.s[k] + half)[:, None] + half[:, None] * nodes[None, :]
        speed = np.linalg.norm(self._eval(points.ravel())[1], axis=1).reshape(points.shape)
        inside = t.arclength[k] + half * (speed @ weights)
        end_speed = np.linalg.norm(t.derivative[[0, -1]], axis=1)
        return inside + np.where(s < self.s_start, (s - self.s_start) * end_speed[0], 0.0) + \
            np.where(s > self.s_end, (s - self.s_end) * end_speed[1], 0.0)

    # ---------------------------------------------------------------- frames
    def _frame_normal(self, s, tangent):
        """The frame's normal D2 at s (inside the domain), (n, 3): the transported normal turned by the twist."""
        t = self._table
        k = np.clip(np.searchsorted(t.s, s, side="right") - 1, 0, len(t.s) - 1)
        x, _, _ = self._eval(s)
        normal = transport(t.normal[k], t.tangent[k], tangent, t.position[k], x)
        if self.twist_rate == 0.0:
            return normal
        return twist_rotation(normal, tangent, self.twist_rate * self._arclength(s))

    def _roll_rate(self, s):
        """The frame's rotation about the tangent per unit arclength, (n,) (the twist rate for the transport)."""
        return np.full(len(s), self.twist_rate)

    def rotation(self, s):
        """The target frame ``[T, D2, D3]`` as rotation matrices (columns; the end's frame on the extensions).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3, 3)
        """
        flat, shape = _parameter(s)
        clipped = np.clip(flat, self.s_start, self.s_end)
        _, d1, _ = self._eval(clipped)
        tangent = d1 / np.linalg.norm(d1, axis=1, keepdims=True)
        normal = self._frame_normal(clipped, tangent)
        out = np.stack([tangent, normal, np.cross(tangent, normal)], axis=-1)
        return out.reshape(shape + (3, 3))

    def angular_rate(self, s):
        """The frame's rotation per unit s, global (zero on the extensions).

        Parameters
        ----------
        s : float or ndarray, any shape

        Returns
        -------
        ndarray, shape s.shape + (3,)
        """
        flat, shape = _parameter(s)
        clipped = np.clip(flat, self.s_start, self.s_end)
        _, d1, d2 = self._eval(clipped)
        speed = np.linalg.norm(d1, axis=1)
        roll = self._roll_rate(clipped)
        rate = np.cross(d1, d2) / speed[:, None] ** 2 + roll[:, None] * d1
        rate[flat != clipped] = 0.0
        return rate.reshape(shape + (3,))

    def frame(self, s) -> SpaceFrame:
        """Position, derivative, target frame and its rate at one scalar ``s``.

        Parameters
        ----------
        s : float

        Returns
        -------
        SpaceFrame
        """
        flat, _ = _parameter(s)
        if flat.size != 1:
            raise CurveError(f"frame() takes one scalar s, got {flat.size} values")
        x, d1, _ = self._eval_extended(flat)
        return SpaceFrame(x[0], d1[0], self.rotation(flat)[0], self.angular_rate(flat)[0])

    # -------------------------------------------------------- closest points
    def closest(self, points):
        """Global closest point on the extended curve, ``s_bar = argmin_s |p - eta(s)|``.

        Parameters
        ----------
        points : ndarray, shape (P, 3) or (3,)

        Returns
        -------
        ndarray of shape (P,), or float
        """
        return closest_on_table(self, points)

    def project(self, points):
        """Closest points and their feet.

        Parameters
        ----------
        points : ndarray, shape (P, 3) or (3,)

        Returns
        -------
        s_bar : ndarray, shape (P,)
        feet : ndarray, shape (P, 3)
        """
        p, _ = query_points(points)
        s_bar = np.atleast_1d(self.closest(p)).reshape(-1)
        return s_bar, self._eval_extended(s_bar)[0]

    def to_dict(self) -> dict:
        """JSON-serializable description ``{'type': class name, **constructor arguments}``.

        Returns
        -------
        dict
        """
        frame = {"normal": None if self.normal is None else list(self.normal), "twist_rate": self.twist_rate}
        return {"type": type(self).__name__, **self._parameters(), **frame}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(s in [{self.s_start:.6g}, {self.s_end:.6g}])"

