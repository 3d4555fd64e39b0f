"""The shape feedback (10c): the shape-feedback variants and the closest-point machinery they share.

* :class:`ModalShape` (``"modal"``, the paper): (10c) with the gap of the
  undeformed axis points ``p_i = d + (X_i - 1) e1``, as a generalized force on
  the w-amplitudes b: ``Q_b = W^T diag(l) kb (gap - g2 - W b)``, ``W`` the
  w-fields at the stations and ``l`` their weights. It is affine in b at a fixed
  frame pose (``linear``): the quasi-static deformation solves one constant
  linear system;
* :class:`NodalShape` (``"nodal"``): a physical spring
  ``kb l_i (eta(s_bar(x_i)) - x_i)`` at every station's current axis point x_i.

A variant's :meth:`ShapeFeedback.bind` gives the load for one body
(:class:`ShapeLoad`). The closest substrate points come from a projector:
the substrate itself (exact), or a :class:`TangentLineProjector` refreshed once
per time step, for which :class:`FrozenModalFeedback` is the modal load in
closed form.
"""

from __future__ import annotations

import abc
import math
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ParameterError
from .control import shape_load, spring_forces
from .variants import Variant

if TYPE_CHECKING:
    from ..parameters import ControlGains
    from ..substrate import Curve
    from .body import FloatingBody


class ShapeLoad(abc.ABC):
    """A shape feedback bound to one body: the points it projects and its generalized force.

    Attributes
    ----------
    body : FloatingBody
    gains : ControlGains
    gap : ndarray, shape (2,)
        The gap vector g in body-frame components.
    """

    def __init__(self, body: FloatingBody, gains: ControlGains, gap):
        self.body, self.gains, self.gap = body, gains, np.asarray(gap, dtype=float)

    @abc.abstractmethod
    def points(self, zeta: np.ndarray) -> np.ndarray:
        """The global points the feedback projects onto the substrate.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (N, 2)
        """

    @abc.abstractmethod
    def force(self, zeta: np.ndarray, projector) -> np.ndarray:
        """Generalized forces of the feedback.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        projector : Curve or TangentLineProjector
            Anything with ``project(points) -> (s, feet)``.

        Returns
        -------
        ndarray, shape (3+m,)
        """


class ModalShapeLoad(ShapeLoad):
    """(10c) on the w-amplitudes (see the module docstring); the one place its modal form is written."""

    def __init__(self, body, gains, gap):
        super().__init__(body, gains, gap)
        self.w_stations = body.basis.w(body.stations)                   # W, (N, n_w)
        self.w_weighted = self.w_stations * body.weights[:, None]        # diag(l) W
        self.p_local = body.stations - 1.0                               # p_i = d + p_local_i e1
        self.stiffness = gains.shape_gain * (self.w_weighted.T @ self.w_stations)   # kb W^T diag(l) W, (n_w, n_w)
        self.rows = body.layout.w

    def points(self, zeta):
        """The undeformed axis points ``d + (X_i - 1) e1``.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,) or (3,)

        Returns
        -------
        ndarray, shape (N, 2)
        """
        return zeta[:2] + self.p_local[:, None] * np.array([math.cos(zeta[2]), math.sin(zeta[2])])

    def rest(self, gap) -> np.ndarray:
        """``W^T diag(l) kb (gap - g2)``: the generalized force on b at ``b = 0``.

        Parameters
        ----------
        gap : ndarray, shape (N,) or (N, k)
            Normal gaps of the undeformed axis points (k columns at once).

        Returns
        -------
        ndarray, shape (n_w,) or (n_w, k)
        """
        return self.w_weighted.T @ shape_load(self.gains, gap, 0.0, self.gap[1])

    def line_load(self, zeta: np.ndarray, projector):
        """The spring line load ``b2`` of (10c) at the stations and the closest-point parameters.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        projector : Curve or TangentLineProjector

        Returns
        -------
        b2 : ndarray, shape (N,)
            Per unit length along e2.
        s_bar : ndarray, shape (N,)
            Closest-point parameters of the undeformed axis points.
        """
        e2 = np.array([-math.sin(zeta[2]), math.cos(zeta[2])])
        points = self.points(zeta)
        s_bar, feet = projector.project(points)
        b = zeta[3:][self.rows]
        return shape_load(self.gains, (feet - points) @ e2, self.w_stations @ b, self.gap[1]), s_bar

    def force(self, zeta, projector):
        """``Q_b = rest(gap) - stiffness b`` on the w-rows, zero elsewhere.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        projector : Curve or TangentLineProjector

        Returns
        -------
        ndarray, shape (3+m,)
        """
        b2, _ = self.line_load(zeta, projector)
        out = np.zeros(self.body.n_coordinates)
        out[3:][self.rows] = self.w_weighted.T @ b2
        return out


class NodalShapeLoad(ShapeLoad):
    """Physical springs at the stations' current axis points."""

    def points(self, zeta):
        """The current axis points of the stations.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (N, 2)
        """
        return self.body.axis_points(zeta)

    def force(self, zeta, projector):
        """The springs' generalized forces (their virtual work at the axis points).

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        projector : Curve or TangentLineProjector

        Returns
        -------
        ndarray, shape (3+m,)
        """
        b = self.body
        forces = spring_forces(self.gains, projector, self.points(zeta), b.weights)
        local = forces @ np.array([[math.cos(zeta[2]), -math.sin(zeta[2])],
                                   [math.sin(zeta[2]), math.cos(zeta[2])]])            # A^T F_i
        ubar = np.column_stack([b.stations - 1.0, np.zeros_like(b.stations)]) + b.axis_shapes @ zeta[3:]
        out = np.empty(b.n_coordinates)
        out[:2] = forces.sum(axis=0)
        out[2] = np.sum(ubar[:, 0] * local[:, 1] - ubar[:, 1] * local[:, 0])     # (J ubar) . A^T F
        out[3:] = np.einsum("jim,ji->m", b.axis_shapes, local)
        return out


class ShapeFeedback(Variant):
    """A shape-feedback variant (``Scenario(shape_feedback=...)``).

    Attributes
    ----------
    linear : bool
        The generalized force is affine in q at a fixed frame pose and loads only the elastic rows
        (the quasi-static deformation needs this).
    """

    _registry: ClassVar[dict] = {}
    linear: ClassVar[bool] = False

    @abc.abstractmethod
    def bind(self, body: FloatingBody, gains: ControlGains, gap=(0.0, 0.0)) -> ShapeLoad:
        """The feedback on ``body``.

        Parameters
        ----------
        body : FloatingBody
        gains : ControlGains
        gap : (float, float)
            The gap vector g in body-frame components.

        Returns
        -------
        ShapeLoad
        """


class ModalShape(ShapeFeedback):
    """(10c) as a generalized force on the w-amplitudes (the paper)."""

    name = "modal"
    linear = True

    def bind(self, body, gains, gap=(0.0, 0.0)) -> ModalShapeLoad:
        """:class:`ModalShapeLoad` on ``body``.

        Parameters
        ----------
        body : FloatingBody
        gains : ControlGains
        gap : (float, float)

        Returns
        -------
        ModalShapeLoad
        """
        return ModalShapeLoad(body, gains, gap)


class NodalShape(ShapeFeedback):
    """(10c) as physical springs at the stations."""

    name = "nodal"

    def bind(self, body, gains, gap=(0.0, 0.0)) -> NodalShapeLoad:
        """:class:`NodalShapeLoad` on ``body``.

        Parameters
        ----------
        body : FloatingBody
        gains : ControlGains
        gap : (float, float)

        Returns
        -------
        NodalShapeLoad
        """
        return NodalShapeLoad(body, gains, gap)


class TangentLineProjector:
    """Closest points frozen at the last :meth:`refresh` and updated to first order in between.

    ``project(p)`` returns the projection of ``p`` onto the substrate's tangent
    line at the frozen foot ``eta(s0)``: exact to ``O(kappa |dp|^2)`` for a move
    ``dp`` along the curve since the refresh. The Exudyn plug-in refreshes once
    per time step (``closest_points="step"``) instead of projecting exactly at
    every Runge-Kutta stage.

    Parameters
    ----------
    substrate : Curve
    """

    def __init__(self, substrate: Curve):
        self.substrate = substrate
        self.s0 = None

    def refresh(self, points: np.ndarray) -> None:
        """Exact closest points of ``points``; later calls must pass as many points.

        Parameters
        ----------
        points : ndarray, shape (N, 2)
        """
        self.s0, self.foot, self.derivative = self.substrate.project_derivative(points)
        self.speed = np.sqrt(np.sum(self.derivative * self.derivative, axis=1))
        self.unit = self.derivative / self.speed[:, None]

    def project(self, points: np.ndarray):
        """The feet on the frozen tangent lines (refreshes first if never refreshed or the count changed).

        Parameters
        ----------
        points : ndarray, shape (N, 2)

        Returns
        -------
        s : ndarray, shape (N,)
        feet : ndarray, shape (N, 2)
        """
        if self.s0 is None or len(points) != len(self.s0):
            self.refresh(points)
        along = np.sum((points - self.foot) * self.unit, axis=1)
        return self.s0 + along / self.speed, self.foot + along[:, None] * self.unit


class FrozenModalFeedback:
    """The modal (10c) with the closest points frozen, in closed form in the frame pose.

    Between two :meth:`refresh` calls the closest points are those of a
    :class:`TangentLineProjector` (the substrate's tangent lines at the feet
    found at the refresh). The gap of station i is then
    ``((f_i - p_i) . nu_i) (nu_i . e2)``, with ``f_i`` the frozen foot, ``nu_i``
    its unit normal, ``p_i = d + (X_i - 1) e1`` and ``e1 = (c, s)``,
    ``e2 = (-s, c)``. Expanded, it is linear in the nine monomials
    ``c, s, d1 c, d1 s, d2 c, d2 s, c^2, c s, s^2``, so the generalized force on
    the w-amplitudes b is ``C m(d, theta) - kb (g2 W^T l + W^T diag(l) W b)``:
    the quadrature sum is done once per refresh (``C``), not at every solver
    stage. It equals :meth:`ModalShapeLoad.force` with that projector to rounding.

    Parameters
    ----------
    load : ModalShapeLoad
    projector : TangentLineProjector
    """

    def __init__(self, load: ModalShapeLoad, projector: TangentLineProjector):
        if not isinstance(load, ModalShapeLoad):
            raise ParameterError(f"FrozenModalFeedback needs the modal shape feedback, got {type(load).__name__}")
        if getattr(load, "curvature_feedforward", 0.0) > 0.0 or getattr(load, "spring_reaction", False):
            raise ParameterError("FrozenModalFeedback is the paper's modal (10c) only; it has no form of "
                                 "curvature_feedforward and spring_reaction")
        self.load, self.projector = load, projector
        n_w = load.stiffness.shape[0]
        self.constant = -load.rest(np.zeros(len(load.p_local)))          # kb g2 W^T l
        self.coefficients = None                                         # C, (n_w, 9) after refresh
        self._matrix = np.hstack([np.zeros((n_w, 9)), -load.stiffness])   # [C | -kb W^T diag(l) W]

    def refresh(self, pose) -> None:
        """Exact closest points of the undeformed axis points for the frame pose ``(d1, d2, theta)``.

        Parameters
        ----------
        pose : array_like, shape (>= 3,)
            Only the first three entries are read.
        """
        pose = np.asarray(pose, dtype=float)
        self.projector.refresh(self.load.points(pose))
        nx, ny = -self.projector.unit[:, 1], self.projector.unit[:, 0]
        beta = self.projector.foot[:, 0] * nx + self.projector.foot[:, 1] * ny
        xi = self.load.p_local
        nxx, nyy, nxy = nx * nx, ny * ny, nx * ny
        columns = np.array([beta * ny, -beta * nx, -nxy, nxx, -nyy, nxy, -xi * nxy, xi * (nxx - nyy), xi * nxy])
        self.coefficients = self.load.rest(columns.T) + self.constant[:, None]
        self._matrix[:, :9] = self.coefficients

    def generalized_force(self, d1: float, d2: float, theta: float, b) -> np.ndarray:
        """Generalized force on the w-amplitudes for the frame pose ``(d1, d2, theta)``.

        Parameters
        ----------
        d1, d2, theta : float
        b : array_like, shape (n_w,)

        Returns
        -------
        ndarray, shape (n_w,)
        """
        c, s = math.cos(theta), math.sin(theta)
        state = np.array([c, s, d1 * c, d1 * s, d2 * c, d2 * s, c * c, c * s, s * s, *b])
        return self._matrix @ state - self.constant
