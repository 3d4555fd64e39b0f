"""Feedback laws (10a)-(10c) of the paper, as pure functions shared by both engines.

Interpretation (the choices the paper left open, docs/model.md):

* the target point moves along the substrate with ``s = speed * t``;
* (10a) is a physical force at the head, computed in global components
  ``F = kd (eta(s) - p - g) + kbd (speed eta'(s) - p_dot - g_dot)`` (its body
  components are the paper's ``f1, f2``), ``g = A(theta) (g1, g2)`` is the gap
  vector fixed in the body frame, ``g_dot = theta_dot J g``;
* (10b) ``f3 = kt (theta_eta(s) - theta) + kbt (speed dtheta_eta/ds - theta_dot)``
  is a physical torque, with the exact tangent-angle rate of a curve that is
  not parametrized by arclength (E7);
* (10c) ``b2(X1) = kb [ (eta(s_bar(X1)) - p(X1) - g) . e2 - w(X1) ]``, per unit
  length along e2, where ``s_bar`` is the closest substrate point of the
  undeformed axis point ``p(X1) = d + (X1 - 1) e1``;
* the "nodal" variant of (10c) is a physical spring per station,
  ``F_i = kb l_i (eta(s_bar(x_i)) - x_i)``, ``x_i`` the current axis point.

All quantities nondimensional (paper units).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:   # the parameters import the model's variants, which import this module
    from ..parameters import ControlGains
    from ..substrate import Curve


@dataclass(frozen=True)
class Target:
    """The moving target point of the path-following controller.

    Attributes
    ----------
    s : float
        Path parameter ``speed * t``.
    position : ndarray, shape (2,)
        ``eta(s)``.
    velocity : ndarray, shape (2,)
        ``speed * eta'(s)``.
    angle : float
        Continuous tangent angle ``theta_eta(s)`` [rad].
    angular_velocity : float
        ``speed * dtheta_eta/ds``.
    acceleration : ndarray, shape (2,), optional
        The commanded position's acceleration, where the orientation target provides it (the mean-axis target:
        ``d*_ddot``; None otherwise).
    angular_acceleration : float, optional
        The commanded angle's acceleration ``theta*_ddot``, with ``acceleration``.
    """

    s: float
    position: np.ndarray
    velocity: np.ndarray
    angle: float
    angular_velocity: float
    acceleration: np.ndarray | None = None
    angular_acceleration: float | None = None


def target_state(substrate: Curve, speed: float, t: float, branch_time: float | None = None) -> Target:
    """The target point at time ``t`` for forward speed ``speed``: ``s = speed * t``.

    Parameters
    ----------
    substrate : Curve
    speed : float
        Forward speed ``s_dot``.
    t : float
        Time.
    branch_time : float, optional
        The time whose side of a curvature jump the angular velocity is taken on (``Curve.frame``'s ``branch``;
        default ``t``).

    Returns
    -------
    Target
    """
    s = speed * t
    f = substrate.frame(s) if branch_time is None else substrate.frame(s, speed * branch_time)
    return Target(s=s, position=f.position, velocity=speed * f.derivative, angle=f.angle,
                  angular_velocity=speed * f.angle_rate)


def head_ramp(t: float, duration: float) -> float:
    """The factor of the head loads (10a), (10b) during a band-limited start (``Scenario.head_ramp``).

    ``10 x^3 - 15 x^4 + 6 x^5`` with ``x = t / duration`` clipped to [0, 1]: from 0 at t = 0 to 1 at
    ``t = duration`` with zero first and second derivatives at both ends, so that the head PD's start does not
    step (its spectrum falls like ``omega^-4`` beyond ``1 / duration``). ``duration = 0``: 1 (the paper's step).

    Parameters
    ----------
    t : float
    duration : float
        >= 0.

    Returns
    -------
    float
    """
    if duration <= 0.0 or t >= duration:
        return 1.0
    x = max(t, 0.0) / duration
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))


def head_force(gains: ControlGains, target: Target, position, velocity, gap=(0.0, 0.0), gap_rate=(0.0, 0.0)):
    """PD head force (10a), global components.

    Parameters
    ----------
    gains : ControlGains
    target : Target
        The moving target (:func:`target_state`).
    position, velocity : array_like, shape (2,)
        Measured head point and its velocity (global).
    gap, gap_rate : array_like, shape (2,)
        ``g`` and ``g_dot`` in global components.

    Returns
    -------
    ndarray, shape (2,)
    """
    return (gains.position_gain * (target.position - np.asarray(position) - np.asarray(gap))
            + gains.velocity_gain * (target.velocity - np.asarray(velocity) - np.asarray(gap_rate)))


def head_torque(gains: ControlGains, target: Target, angle: float, angular_velocity: float) -> float:
    """PD orientation torque (10b).

    Parameters
    ----------
    gains : ControlGains
    target : Target
    angle, angular_velocity : float
        Measured angle [rad] and its rate.

    Returns
    -------
    float
    """
    return (gains.angle_gain * (target.angle - angle)
            + gains.angular_velocity_gain * (target.angular_velocity - angular_velocity))


def substrate_gap(substrate: Curve, points: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Normal gap ``(eta(s_bar(p)) - p) . normal`` of each point to its closest substrate point.

    Parameters
    ----------
    substrate : Curve
        Anything with ``project(points) -> (s, feet)``.
    points : ndarray, shape (N, 2)
    normal : ndarray, shape (2,) or (N, 2)
        The body's e2 (one for all points, or one per point).

    Returns
    -------
    ndarray, shape (N,)
    """
    _, closest = substrate.project(points)
    normal = np.asarray(normal, dtype=float)
    if normal.ndim == 1:
        return (closest - points) @ normal
    return np.sum((closest - points) * normal, axis=-1)


def shape_load(gains: ControlGains, gap, w, gap_normal: float = 0.0) -> np.ndarray:
    """Distributed spring feedback (10c), per unit length along e2: ``kb (gap - g2 - w)``.

    Parameters
    ----------
    gains : ControlGains
    gap : ndarray, shape (N,) or (N, k)
        :func:`substrate_gap` of the undeformed axis points ``p(X1)``.
    w : ndarray, shape (N,)
        Transverse deformation ``w*(X1)`` at the same stations.
    gap_normal : float
        ``g . e2`` (the body-frame component g2).

    Returns
    -------
    ndarray, shape of ``gap``
    """
    return gains.shape_gain * (np.asarray(gap) - gap_normal - np.asarray(w))


def spring_forces(gains: ControlGains, substrate: Curve, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Nodal substrate springs ``kb l_i (eta(s_bar(x_i)) - x_i)``, global.

    Parameters
    ----------
    gains : ControlGains
    substrate : Curve
        Anything with ``project(points) -> (s, feet)``.
    points : ndarray, shape (N, 2)
        Current axis points of the stations.
    weights : ndarray, shape (N,)
        Quadrature weights ``l_i`` (the sum approximates the integral over X1).

    Returns
    -------
    ndarray, shape (N, 2)
    """
    _, feet = substrate.project(points)
    return gains.shape_gain * weights[:, None] * (feet - points)


def tracking_errors(substrate: Curve, s, head, theta) -> np.ndarray:
    """Fig. 1 tracking errors ``((eta(s) - p(1)) . e1, (eta(s) - p(1)) . e2, theta_eta(s) - theta)``.

    Parameters
    ----------
    substrate : Curve
    s : ndarray, shape (N,)
        Target path parameters.
    head : ndarray, shape (N, 2)
        Head positions ``p(1)``.
    theta : ndarray, shape (N,)
        Body angles.

    Returns
    -------
    ndarray, shape (N, 3)
    """
    s = np.asarray(s, dtype=float)
    theta = np.asarray(theta, dtype=float)
    diff = substrate.position(s) - np.asarray(head)
    e1 = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    e2 = np.stack([-np.sin(theta), np.cos(theta)], axis=-1)
    return np.stack([np.sum(diff * e1, axis=-1), np.sum(diff * e2, axis=-1), substrate.angle(s) - theta], axis=-1)
