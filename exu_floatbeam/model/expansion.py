"""Local expansions of the shape feedback (10c) about a state, for engines that refresh them per time window.

An engine that cannot evaluate the closest substrate points at every solver
stage (the Exudyn plug-in keeps the feedback on the C++ side between
refreshes) needs the feedback near a state in a form it can evaluate cheaply:

* :class:`ModalRestExpansion`: the modal feedback's rest force
  ``Q(pose) = kb W^T diag(l) (gap(pose) - g2)`` (:meth:`ModalShapeLoad.rest`,
  the force on the w-amplitudes at ``b = 0``) with its gradient in the frame
  pose ``(d1, d2, theta)`` and its second derivative along a pose velocity.
  With the pose moving as ``pose0 + pose_rate tau``,
  ``Q = Q0 + G (pose - pose0) + (1/2) Q'' tau^2 + O(tau^3)``.
* :class:`OsculatingCircles`: the circle of curvature of the substrate at the
  closest point of each station's axis point; the nodal spring toward that
  circle, ``kb l_i (R_i - |x - c_i|) (x - c_i) / |x - c_i|``, equals the nodal
  spring toward the substrate to ``O(kappa' ds^2 (ds + |gap|))`` for a point
  that has moved ``ds`` along the curve, at a distance ``gap`` from it.

Closest points (E9): for a point p with foot ``eta(s)``, ``r = eta(s) - p``
and the closest-point condition ``r . eta'(s) = 0``,

    ds/dtau = (p_dot . eta') / D,      D = |eta'|^2 + r . eta''                          (X1)
    D d2s/dtau2 = p_ddot . eta' - ds^2 eta'' . eta' - 2 ds r_dot . eta'' - ds^2 r . eta'''   (X2)
    r_dot = eta' ds - p_dot,   r_ddot = eta'' ds^2 + eta' d2s - p_ddot                 (X3)

The ``r . eta'''`` term of (X2) is left out: it vanishes on lines, circular
arcs (``eta'''`` is parallel to ``eta'``, ``r`` normal to it) and the paper's
parabola (``eta''' = 0``); on splines it is of the order of the gap times the
curve's third derivative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._validate import instance, positive
from ..errors import ParameterError
from .body import J, rotation
from .shape import ModalShapeLoad

if TYPE_CHECKING:
    from ..substrate import Curve
    from .body import FloatingBody


def axis_velocities(body: FloatingBody, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
    """Global velocities of the stations' axis points (X2 = 0), eq. (5).

    Parameters
    ----------
    body : FloatingBody
    zeta, zeta_dot : ndarray, shape (3+m,)

    Returns
    -------
    ndarray, shape (N, 2)
    """
    ubar = np.column_stack([body.stations - 1.0, np.zeros(len(body.stations))]) + body.axis_shapes @ zeta[3:]
    local = zeta_dot[2] * ubar @ J.T + body.axis_shapes @ zeta_dot[3:]
    return zeta_dot[:2] + local @ rotation(zeta[2]).T


@dataclass(frozen=True)
class RestExpansion:
    """The modal rest force near one frame pose (see :class:`ModalRestExpansion`).

    Attributes
    ----------
    force : ndarray, shape (n_w,)
        ``Q(pose0)``.
    gradient : ndarray, shape (n_w, 3)
        ``dQ / d(d1, d2, theta)`` at ``pose0``.
    second : ndarray, shape (n_w,)
        ``d^2 Q / dtau^2`` for the pose moving linearly with the pose rate.
    s : ndarray, shape (N,)
        Closest-point parameters of the undeformed axis points.
    s_rate, s_accel : ndarray, shape (N,)
        Their first and second derivatives in tau (X1), (X2).
    """

    force: np.ndarray
    gradient: np.ndarray
    second: np.ndarray
    s: np.ndarray
    s_rate: np.ndarray
    s_accel: np.ndarray

    def predict(self, pose0, pose, tau: float) -> np.ndarray:
        """``Q0 + G (pose - pose0) + (1/2) Q'' tau^2``: the rest force this expansion predicts.

        Parameters
        ----------
        pose0 : array_like, shape (3,)
            The pose the expansion was made at.
        pose : array_like, shape (3,)
            The current pose.
        tau : float
            Time since the expansion.

        Returns
        -------
        ndarray, shape (n_w,)
        """
        return self.force + self.gradient @ (np.asarray(pose) - np.asarray(pose0)) + 0.5 * self.second * tau * tau

    def guess(self, tau: float) -> np.ndarray:
        """The closest-point parameters ``tau`` later, to second order (a start for :class:`ClosestPoints`).

        Parameters
        ----------
        tau : float

        Returns
        -------
        ndarray, shape (N,)
        """
        return self.s + tau * (self.s_rate + 0.5 * tau * self.s_accel)


class ClosestPoints:
    """Closest substrate points of points that moved a little: one Newton step from a guess, else the global search.

    From a guess ``s`` (e.g. :meth:`RestExpansion.guess`): one evaluation of the
    curve and one Newton step ``delta = -f / f'`` on ``f(s) = (eta(s) - p) . eta'(s)``,
    with ``eta``, ``eta'`` moved to ``s + delta`` by their Taylor series (exact
    where ``eta''`` is constant, as on the paper's parabola, lines and rays; on
    arcs and splines ``eta'`` errs by the third derivative times ``delta^2`` and
    ``eta''`` by it times ``delta``, with ``delta ~ 1e-5``). The
    global search (:meth:`Curve.project`) is used without a guess, every
    ``check_every``-th call, when a Newton step exceeds ``max_step`` or when a
    guess lies within ``margin`` of a curvature jump (``s_breaks``: a Taylor
    step must not straddle one).

    Parameters
    ----------
    substrate : Curve
    s_breaks : array_like, shape (k,)
        Curvature jumps (breakpoints and the ends of the domain).
    check_every : int
    max_step, margin : float
        Curve-parameter bounds (nondimensional).
    iterations : int
        Newton steps allowed (each one evaluation of the curve) before the global search.
    """

    def __init__(self, substrate: Curve, s_breaks=(), check_every: int = 16, max_step: float = 1e-4,
                 margin: float = 1e-3, iterations: int = 1):
        self.substrate, self.s_breaks = substrate, np.asarray(s_breaks, dtype=float)
        self.check_every, self.max_step, self.margin = int(check_every), float(max_step), float(margin)
        self.iterations = int(iterations)
        if self.max_step >= self.margin:
            raise ParameterError(f"max_step must be < margin={margin!r}, got {max_step!r}")
        self.calls, self.searches = 0, 0

    def find(self, points: np.ndarray, guess=None):
        """``(s, eta(s), eta'(s), eta''(s))`` of the closest points, the vectors as complex numbers.

        Parameters
        ----------
        points : ndarray, shape (N,), complex
            The points ``x + i y``.
        guess : ndarray, shape (N,), optional
            Their closest-point parameters, approximately.

        Returns
        -------
        s : ndarray, shape (N,)
        eta, eta1, eta2 : ndarray, shape (N,), complex
        """
        self.calls += 1
        if guess is not None and self.calls % self.check_every:
            for _ in range(self.iterations):
                if not self._clear(guess):
                    break
                eta, d1, d2 = self.substrate.evaluate_complex(guess)
                r = eta - points
                d1c = d1.conjugate()
                delta = -(r * d1c).real / ((d1 * d1c).real + (r * d2.conjugate()).real)
                if np.abs(delta).max() <= self.max_step:      # < margin: s stays on the guess's side of every jump
                    return guess + delta, eta + delta * (d1 + 0.5 * delta * d2), d1 + delta * d2, d2
                guess = guess + delta
        self.searches += 1
        s, feet = self.substrate.project(np.column_stack([points.real, points.imag]))
        _, d1, d2 = self.substrate.evaluate_complex(s)
        return s, _complex(feet), d1, d2

    def _clear(self, s: np.ndarray) -> bool:
        return not self.s_breaks.size or np.abs(s[:, None] - self.s_breaks[None, :]).min() > self.margin


class ModalRestExpansion:
    """The modal feedback's rest force, its pose gradient and second derivative, from exact closest points.

    The undeformed axis points are ``p_i = d + xi_i e1`` (``xi_i = X_i - 1``),
    ``e1 = (cos theta, sin theta)``, ``e2 = (-sin theta, cos theta)``; the gap
    is ``gap_i = r_i . e2``. With (X1)-(X3) and ``p_dot = d_dot + xi theta_dot e2``,
    ``p_ddot = -xi theta_dot^2 e1`` (the pose moving linearly in time),

        d gap / d d     = (eta' . e2) eta' / D - e2
        d gap / d theta = xi (eta' . e2)^2 / D - xi - r . e1
        d2 gap / dtau2  = r_ddot . e2 - 2 theta_dot r_dot . e1 - theta_dot^2 r . e2

    Parameters
    ----------
    load : ModalShapeLoad
        The modal feedback bound to the body.
    substrate : Curve
    s_breaks : array_like, shape (k,)
        Curvature jumps of the substrate, for :class:`ClosestPoints`.
    """

    def __init__(self, load: ModalShapeLoad, substrate: Curve, s_breaks=()):
        if not isinstance(load, ModalShapeLoad):
            raise ParameterError(f"ModalRestExpansion needs the modal shape feedback, got {type(load).__name__}")
        self.load, self.substrate = load, substrate
        self.closest = ClosestPoints(substrate, s_breaks)
        self.xi = load.p_local
        self.weighted = load.gains.shape_gain * load.w_weighted        # kb diag(l) W, (N, n_w)

    def force(self, pose) -> np.ndarray:
        """The exact rest force at ``pose`` (no derivatives).

        Parameters
        ----------
        pose : array_like, shape (3,)
            ``(d1, d2, theta)``.

        Returns
        -------
        ndarray, shape (n_w,)
        """
        pose = np.asarray(pose, dtype=float)
        e2 = np.array([-math.sin(pose[2]), math.cos(pose[2])])
        points = self.load.points(pose)
        _, feet = self.substrate.project(points)
        return self.load.rest((feet - points) @ e2)

    def at(self, pose, pose_rate, guess=None) -> RestExpansion:
        """The expansion at ``pose`` for the pose moving with ``pose_rate``.

        Parameters
        ----------
        pose, pose_rate : array_like, shape (3,)
            ``(d1, d2, theta)`` and ``(d1_dot, d2_dot, theta_dot)``.
        guess : ndarray, shape (N,), optional
            The closest-point parameters, approximately (:meth:`RestExpansion.guess` of the last expansion).

        Returns
        -------
        RestExpansion
        """
        pose, rate = np.asarray(pose, dtype=float), np.asarray(pose_rate, dtype=float)
        w = float(rate[2])
        e1 = complex(math.cos(pose[2]), math.sin(pose[2]))   # complex numbers: e2 = i e1, a . b = Re(a conj(b))
        e1c, e2 = e1.conjugate(), 1j * e1
        xi_e1 = self.xi * e1
        p = complex(pose[0], pose[1]) + xi_e1
        s_bar, feet, d1, d2 = self.closest.find(p, guess)
        r = feet - p
        d1c, d2c = d1.conjugate(), d2.conjugate()
        inv_d = 1.0 / ((d1 * d1c).real + (r * d2c).real)                                 # 1 / D of (X1)
        r_body, d1_body = r * e1c, d1 * e1c          # body-frame components: .real along e1, .imag along e2
        t2 = d1_body.imag
        gt = t2 * inv_d
        grad_d = gt * d1 - e2                                                             # d gap / d (d1 + i d2)
        grad = np.empty((len(p), 3))
        grad[:, 0], grad[:, 1] = grad_d.real, grad_d.imag
        grad[:, 2] = self.xi * (t2 * gt - 1.0) - r_body.real
        p_dot = complex(rate[0], rate[1]) + (1j * w) * xi_e1
        p_ddot = (-w * w) * xi_e1
        s_dot = (p_dot * d1c).real * inv_d                                                # (X1)
        r_dot = d1 * s_dot - p_dot                                                        # (X3)
        s_ddot = ((p_ddot * d1c).real - s_dot * (s_dot * (d2 * d1c).real + 2.0 * (r_dot * d2c).real)) * inv_d  # (X2)
        r_ddot = d2 * (s_dot * s_dot) + d1 * s_ddot - p_ddot                              # (X3)
        gap = r_body.imag
        gap_ddot = (r_ddot * e1c).imag - 2.0 * w * (r_dot * e1c).real - (w * w) * gap
        weighted = self.weighted.T
        return RestExpansion(force=weighted @ (gap - self.load.gap[1]), gradient=weighted @ grad,
                             second=weighted @ gap_ddot, s=s_bar, s_rate=s_dot, s_accel=s_ddot)


def _complex(xy: np.ndarray) -> np.ndarray:
    """Points (N, 2) as complex numbers (N,)."""
    return np.ascontiguousarray(xy, dtype=float).view(np.complex128)[:, 0]


def _dot(a, b):
    """``a . b`` of planar vectors as complex numbers."""
    return (a * np.conjugate(b)).real


@dataclass(frozen=True)
class CircleFit:
    """Circles of curvature at the closest substrate points of some points (see :class:`OsculatingCircles`).

    Attributes
    ----------
    centers : ndarray, shape (N, 2)
        Global centers (on the concave side; at ``radius_max`` along the left normal where the curve is straight).
    radii : ndarray, shape (N,)
        ``min(1 / |kappa|, radius_max)``.
    feet : ndarray, shape (N, 2)
        The closest points ``eta(s)``.
    s : ndarray, shape (N,)
        Their parameters.
    s_rate : ndarray, shape (N,)
        Their rates (X1) for the given point velocities.
    """

    centers: np.ndarray
    radii: np.ndarray
    feet: np.ndarray
    s: np.ndarray
    s_rate: np.ndarray

    def guess(self, tau: float) -> np.ndarray:
        """The closest-point parameters ``tau`` later, to first order.

        Parameters
        ----------
        tau : float

        Returns
        -------
        ndarray, shape (N,)
        """
        return self.s + tau * self.s_rate


class OsculatingCircles:
    """Circles of curvature of the substrate at the closest points of a set of points.

    The foot of a point x on the circle (center c, radius R) is
    ``c + R (x - c) / |x - c|``: the nodal spring toward it is a linear spring of
    rest length R anchored at c. Where the curve is straight (``|kappa| <
    1 / radius_max``) the circle has radius ``radius_max``: it deviates from the
    line by ``ds^2 / (2 radius_max)`` after a move ``ds`` along it.

    Parameters
    ----------
    substrate : Curve
    radius_max : float
        Largest radius (straight parts).
    s_breaks : array_like, shape (k,)
        Curvature jumps of the substrate, for :class:`ClosestPoints`.
    """

    def __init__(self, substrate: Curve, radius_max: float = 1e5, s_breaks=()):
        from ..substrate import Curve
        self.substrate = instance("substrate", substrate, Curve, "substrate Curve")
        self.radius_max = positive("radius_max", radius_max)
        self.closest = ClosestPoints(substrate, s_breaks, iterations=2)   # the points vibrate: two Newton steps

    def at(self, points, velocities, guess=None) -> CircleFit:
        """The circles at the closest points of ``points``.

        Parameters
        ----------
        points, velocities : ndarray, shape (N, 2)
            Global points and their velocities.
        guess : ndarray, shape (N,), optional
            Their closest-point parameters, approximately (:meth:`CircleFit.guess` of the last fit).

        Returns
        -------
        CircleFit
        """
        p = _complex(points)
        s_bar, feet, d1, d2 = self.closest.find(p, guess)
        speed2 = (d1 * d1.conjugate()).real
        speed = np.sqrt(speed2)
        kappa = (d1.real * d2.imag - d1.imag * d2.real) / (speed2 * speed)                  # signed curvature
        curved = np.abs(kappa) * self.radius_max > 1.0
        radii = np.where(curved, 1.0 / np.where(curved, np.abs(kappa), 1.0), self.radius_max)
        centers = feet + (np.where(kappa < 0.0, -1.0, 1.0) * radii / speed) * (1j * d1)      # on the left normal
        big_d = speed2 + _dot(feet - p, d2)
        return CircleFit(centers=np.column_stack([centers.real, centers.imag]), radii=radii,
                         feet=np.column_stack([feet.real, feet.imag]), s=s_bar,
                         s_rate=_dot(_complex(velocities), d1) / big_d)

    @staticmethod
    def spring_forces(stiffness, centers, radii, points) -> np.ndarray:
        """Forces of springs ``stiffness_i`` of rest length ``radii`` from ``centers`` on ``points``.

        Parameters
        ----------
        stiffness : ndarray, shape (N,)
            ``kb l_i``.
        centers : ndarray, shape (N, 2)
        radii : ndarray, shape (N,)
        points : ndarray, shape (N, 2)

        Returns
        -------
        ndarray, shape (N, 2)
            Global forces on the points (toward the circles).
        """
        y = np.asarray(points) - np.asarray(centers)
        length = np.sqrt(np.einsum("ij,ij->i", y, y))
        return (np.asarray(stiffness) * (np.asarray(radii) - length) / length)[:, None] * y
