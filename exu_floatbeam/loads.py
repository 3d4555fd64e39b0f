"""The feedback laws of :mod:`control` acting on the discrete body: physical loads and generalized forces.

One implementation for both engines. The standalone solver uses the
generalized forces on ``zeta = (d1, d2, theta, q)``; the Exudyn plug-in applies
the head force and torque through Exudyn markers (so Exudyn maps them to
generalized forces itself) and the distributed feedback through the FFRF
object's force user function.

Variants (Scenario ``head_feedback``, ``shape_feedback``):

* ``"frame"``: (10a)/(10b) measured at the reference frame, the head point
  ``p(1) = d`` and the angle ``theta``, and applied to it (paper);
* ``"section"``: measured at the head cross-section, its axis point
  ``x_h = d + A (u(1), w(1))`` and section angle ``theta + psi(1)``, and applied to it;
* ``"modal"``: (10c) as a generalized force on the w-amplitudes b (paper);
* ``"nodal"``: a physical spring ``kb l_i (eta(s_bar(x_i)) - x_i)`` at every
  station's current axis point x_i (l_i the Gauss-Lobatto weight).
"""

from __future__ import annotations

import math

import numpy as np

from .body import FloatingBody, J, rotation
from .control import head_force, head_torque, shape_load, spring_forces, substrate_gap, target_state
from .parameters import (HEAD_FEEDBACKS, SHAPE_FEEDBACKS, ControlGains, check_choice, check_positive,
                         check_vector2)
from .errors import ParameterError
from .substrate import Curve


class FeedbackLoads:
    """Feedback (10a)-(10c) on a :class:`~exu_floatbeam.body.FloatingBody`.

    Parameters
    ----------
    body : FloatingBody
    substrate : Curve
    gains : ControlGains
    speed : float
        Forward speed of the target, ``s = speed * t``.
    head_feedback : {"frame", "section"}
    shape_feedback : {"modal", "nodal"}
    gap : (float, float)
        The gap vector g in body-frame components.
    """

    def __init__(self, body: FloatingBody, substrate: Curve, gains: ControlGains, speed: float, *,
                 head_feedback: str = "frame", shape_feedback: str = "modal", gap=(0.0, 0.0)):
        if not isinstance(body, FloatingBody):
            raise ParameterError(f"body must be a FloatingBody, got {type(body).__name__}")
        if not isinstance(substrate, Curve):
            raise ParameterError(f"substrate must be a substrate Curve, got {type(substrate).__name__}")
        if not isinstance(gains, ControlGains):
            raise ParameterError(f"gains must be a ControlGains, got {type(gains).__name__}")
        self.body, self.substrate, self.gains = body, substrate, gains
        self.speed = check_positive("speed", speed)
        self.head_feedback = check_choice("head_feedback", head_feedback, HEAD_FEEDBACKS)
        self.shape_feedback = check_choice("shape_feedback", shape_feedback, SHAPE_FEEDBACKS)
        self.gap = np.array(check_vector2("gap", gap))
        n = body.n
        self.n = n
        self.w_stations = body.basis.w(body.stations)               # (N, n)
        self.w_weighted = self.w_stations * body.weights[:, None]    # quadrature-weighted
        self.p_local = body.stations - 1.0                           # undeformed axis points along e1
        self._p_local_column = self.p_local[:, None]
        head = np.array([1.0])
        self.head_shape = np.zeros((2, 3 * n))                       # S of the head axis point
        self.head_shape[0, :n] = body.basis.u(head)[0]
        self.head_shape[1, n:2 * n] = body.basis.w(head)[0]
        self.head_rotation = np.zeros(3 * n)                         # psi(1) as a row on q
        self.head_rotation[2 * n:] = body.basis.psi(head)[0]
        self._target = (None, None)                                  # (t, Target): implicit solvers repeat t
        self.projector = substrate                                   # anything with project(points) -> (s, foot)

    def target(self, t: float):
        """The moving target at ``t`` (:func:`control.target_state`), memoized for the last ``t``."""
        if self._target[0] != t:
            self._target = (t, target_state(self.substrate, self.speed, t))
        return self._target[1]

    # ------------------------------------------------------------- the head
    def head_state(self, zeta: np.ndarray, zeta_dot: np.ndarray):
        """Measured head point, its velocity, angle and angular velocity of the chosen variant."""
        if self.head_feedback == "frame":
            return zeta[:2], zeta_dot[:2], zeta[2], zeta_dot[2]
        a = rotation(zeta[2])
        q, q_dot = zeta[3:], zeta_dot[3:]
        jac = self.body.point_jacobian(zeta, np.zeros(2), self.head_shape)
        return (zeta[:2] + a @ (self.head_shape @ q), jac @ zeta_dot,
                zeta[2] + self.head_rotation @ q, zeta_dot[2] + self.head_rotation @ q_dot)

    def head_force_torque(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray):
        """Head force (10a), global (2,), and torque (10b) of the chosen variant at time ``t``.

        For ``head_feedback="frame"`` only the frame part ``zeta[:3]``, ``zeta_dot[:3]`` is read.
        """
        target = self.target(t)
        position, velocity, angle, angular_velocity = self.head_state(zeta, zeta_dot)
        gap = rotation(zeta[2]) @ self.gap
        gap_rate = zeta_dot[2] * (J @ gap)
        force = head_force(self.gains, target, position, velocity, gap, gap_rate)
        return force, head_torque(self.gains, target, angle, angular_velocity)

    def head_loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """Generalized forces of the head force and torque, shape (3+3n,)."""
        force, torque = self.head_force_torque(t, zeta, zeta_dot)
        out = np.zeros(3 + 3 * self.n)
        if self.head_feedback == "frame":
            out[:2] = force                       # applied at d; d has global components (E5)
            out[2] = torque
            return out
        out += self.body.point_jacobian(zeta, np.zeros(2), self.head_shape).T @ force
        out[2] += torque                          # torque on the section angle theta + psi(1)
        out[3:] += self.head_rotation * torque
        return out

    # --------------------------------------------------- the shape feedback
    def modal_shape_load(self, zeta: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(10c) per unit length at the stations for frame state ``zeta`` and deformation ``w``, shape (N,)."""
        cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
        gap = substrate_gap(self.projector, self._frame_points(zeta, cos, sin), np.array([-sin, cos]))
        return shape_load(self.gains, gap, w, self.gap[1])

    def _frame_points(self, zeta, cos, sin) -> np.ndarray:
        """Undeformed axis points ``d + (X_i - 1) e1`` of the stations, shape (N, 2)."""
        return zeta[:2] + self._p_local_column * np.array([cos, sin])

    def station_forces(self, zeta: np.ndarray) -> np.ndarray:
        """Nodal springs at the stations' current axis points, global, shape (N, 2)."""
        return spring_forces(self.gains, self.projector, self.body.axis_points(zeta), self.body.weights)

    def shape_points(self, zeta: np.ndarray) -> np.ndarray:
        """The points the shape feedback projects onto the substrate, shape (N, 2)."""
        if self.shape_feedback == "modal":
            return self._frame_points(zeta, math.cos(zeta[2]), math.sin(zeta[2]))
        return self.body.axis_points(zeta)

    def shape_loads(self, zeta: np.ndarray) -> np.ndarray:
        """Generalized forces of the shape feedback, shape (3+3n,)."""
        n, b = self.n, self.body
        out = np.zeros(3 + 3 * n)
        if self.gains.shape_gain == 0.0:
            return out
        q = zeta[3:]
        if self.shape_feedback == "modal":
            out[3 + n:3 + 2 * n] = self.w_weighted.T @ self.modal_shape_load(zeta, self.w_stations @ q[n:2 * n])
            return out
        forces = self.station_forces(zeta)
        local = forces @ rotation(zeta[2])                      # A^T F_i
        ubar = np.column_stack([self.p_local, np.zeros_like(self.p_local)]) + b.axis_shapes @ q
        out[:2] = forces.sum(axis=0)
        out[2] = np.sum(ubar[:, 0] * local[:, 1] - ubar[:, 1] * local[:, 0])   # (J ubar) . A^T F
        out[3:] = np.einsum("jim,ji->m", b.axis_shapes, local)
        return out

    def loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """All feedback generalized forces, shape (3+3n,)."""
        return self.head_loads(t, zeta, zeta_dot) + self.shape_loads(zeta)


class TangentLineProjector:
    """Closest points frozen at the last :meth:`refresh` and updated to first order in between.

    ``project(p)`` returns the projection of ``p`` onto the substrate's tangent
    line at the frozen foot ``eta(s0)``: exact to ``O(kappa |dp|^2)`` for a move
    ``dp`` along the curve since the refresh. The Exudyn plug-in refreshes once
    per time step (``closest_points="step"``) instead of projecting exactly at
    every Runge-Kutta stage.
    """

    def __init__(self, substrate: Curve):
        self.substrate = substrate
        self.s0 = None

    def refresh(self, points: np.ndarray) -> None:
        """Exact closest points of ``points`` (N, 2); later calls must pass N points too."""
        self.s0, self.foot, self.derivative = self.substrate.project_derivative(points)
        self.speed = np.sqrt(np.sum(self.derivative * self.derivative, axis=1))
        self.unit = self.derivative / self.speed[:, None]

    def project(self, points: np.ndarray):
        if self.s0 is None or len(points) != len(self.s0):
            self.refresh(points)
        along = np.sum((points - self.foot) * self.unit, axis=1)
        return self.s0 + along / self.speed, self.foot + along[:, None] * self.unit


class FrozenModalFeedback:
    """(10c) "modal" with the closest points frozen, in closed form in the frame pose.

    Between two :meth:`refresh` calls the closest points are those of a
    :class:`TangentLineProjector` (the substrate's tangent lines at the feet
    found at the refresh). The gap of station i is then
    ``((f_i - p_i) . nu_i) (nu_i . e2)``, with ``f_i`` the frozen foot, ``nu_i``
    its unit normal, ``p_i = d + (X_i - 1) e1`` and ``e1 = (c, s)``,
    ``e2 = (-s, c)``. Expanded, it is linear in the nine monomials
    ``c, s, d1 c, d1 s, d2 c, d2 s, c^2, c s, s^2``, so the generalized force on
    the w-amplitudes b is ``C m(d, theta) - kb (g2 W^T 1 + W^T Wbar b)``: the
    quadrature sum is done once per refresh (``C``), not at every solver stage.
    It equals :meth:`FeedbackLoads.shape_loads` with that projector to rounding.
    """

    def __init__(self, feedback: FeedbackLoads, projector: TangentLineProjector):
        if feedback.shape_feedback != "modal":
            raise ParameterError(f"FrozenModalFeedback needs shape_feedback='modal', got {feedback.shape_feedback!r}")
        self.feedback, self.projector = feedback, projector
        k = feedback.gains.shape_gain
        weighted = feedback.w_weighted                                   # (N, n): l_i wbar_j(X_i)
        self.stiffness = k * (weighted.T @ feedback.w_stations)          # (n, n)
        self.constant = k * feedback.gap[1] * weighted.sum(axis=0)       # (n,)
        self.coefficients = None                                         # (n, 9) after refresh
        self._matrix = np.hstack([np.zeros((feedback.n, 9)), -self.stiffness])   # [C | -kb W^T Wbar]

    def refresh(self, zeta) -> None:
        """Exact closest points of the undeformed axis points for the frame pose ``zeta[:3] = (d1, d2, theta)``.

        Only the first three entries of ``zeta`` are read; the sums over the stations are formed here.
        """
        fb = self.feedback
        self.projector.refresh(fb.shape_points(np.asarray(zeta, dtype=float)))
        nx, ny = -self.projector.unit[:, 1], self.projector.unit[:, 0]
        beta = self.projector.foot[:, 0] * nx + self.projector.foot[:, 1] * ny
        xi = fb.p_local
        nxx, nyy, nxy = nx * nx, ny * ny, nx * ny
        columns = np.array([beta * ny, -beta * nx, -nxy, nxx, -nyy, nxy, -xi * nxy, xi * (nxx - nyy), xi * nxy])
        self.coefficients = fb.gains.shape_gain * (columns @ fb.w_weighted).T
        self._matrix[:, :9] = self.coefficients

    def generalized_force(self, d1: float, d2: float, theta: float, b) -> np.ndarray:
        """Generalized force on the w-amplitudes ``b`` (n,) for frame pose ``(d1, d2, theta)``."""
        c, s = math.cos(theta), math.sin(theta)
        state = np.array([c, s, d1 * c, d1 * s, d2 * c, d2 * s, c * c, c * s, s * s, *b])
        return self._matrix @ state - self.constant
