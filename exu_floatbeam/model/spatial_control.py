"""The path-following feedback in space, as pure functions shared by both engines (the spatial (10a)-(10c)).

The target moves along a space curve with ``s = speed t``; its pose is the curve's frame
(:meth:`~exu_floatbeam.substrate.space_curves.SpaceCurve.rotation`, ``R_t = [T, D2, D3]``) at the target point.

* head force (10a), global: ``F = kd (eta(s) - p - g) + kbd (speed eta'(s) - p_dot - g_dot)``, ``g = R gbar`` the
  gap vector fixed in the body frame, ``g_dot = omega x g`` (omega global);
* head torque (10b) on the orientation, with the rotation error ``eps = log(R_t^T R)`` (the SO(3) logarithm, no
  Euler angles; ``R = R_t exp([eps]x)``), in the target frame's components:
  ``tau = R_t G (-kt eps + kbt R_t^T (omega_t - omega))``, global, ``G = diag(roll_scale, 1, 1)``;
  ``omega_t = speed * angular_rate(s)`` is the target frame's angular velocity. The roll about the tangent acts
  on the body's small polar inertia ``alpha2 + alpha3`` (the other two axes on about 1/3): with the same gains
  (``roll_scale = 1``) its closed loop has a real pole near ``-kbt / (alpha2 + alpha3)`` (-2400 for the
  paper's beam), which bounds explicit steps; the default of the scenario scales the roll gains by the ratio of
  the inertias, which gives the roll the closed loop of the other axes. On a plane curve with a motion in its
  plane ``eps = (0, 0, theta - theta_eta)`` and this is the planar (10b) for any roll scale (errors below pi);
* the distributed springs (10c), per unit length toward the closest points of the curve:
  modal ``b_k = kb [(eta(s_bar(X1)) - p(X1) - g) . e_k - w_k]`` along e2 and e3 (``w_k`` = w2, w3), nodal
  ``F_i = kb l_i (eta(s_bar(x_i)) - x_i)`` at the current axis points.

All quantities nondimensional (paper units).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .rotations import log_so3

if TYPE_CHECKING:
    from ..parameters import ControlGains
    from ..substrate.space_curves import SpaceCurve


@dataclass(frozen=True)
class SpatialTarget:
    """The moving target of the spatial controller.

    Attributes
    ----------
    s : float
        Path parameter ``speed * t``.
    position, velocity : ndarray, shape (3,)
        ``eta(s)`` and ``speed * eta'(s)``.
    rotation : ndarray, shape (3, 3)
        The target frame ``R_t(s)``.
    angular_velocity : ndarray, shape (3,)
        ``speed * angular_rate(s)``, global.
    """

    s: float
    position: np.ndarray
    velocity: np.ndarray
    rotation: np.ndarray
    angular_velocity: np.ndarray


def spatial_target(substrate: SpaceCurve, speed: float, t: float) -> SpatialTarget:
    """The target at time ``t`` for the forward speed ``speed``.

    Parameters
    ----------
    substrate : SpaceCurve
    speed : float
    t : float

    Returns
    -------
    SpatialTarget
    """
    s = speed * t
    f = substrate.frame(s)
    return SpatialTarget(s=s, position=f.position, velocity=speed * f.derivative, rotation=f.rotation,
                         angular_velocity=speed * f.angular_rate)


def rotation_error(target_rotation: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``eps = log(R_t^T R)``: the rotation from the target to the measured frame, in their components.

    Parameters
    ----------
    target_rotation, rotation : ndarray, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
        Rotation vectors, angle in [0, pi].
    """
    return log_so3(np.swapaxes(target_rotation, -1, -2) @ rotation)


def spatial_head_force(gains: ControlGains, target: SpatialTarget, position, velocity, gap=(0.0, 0.0, 0.0),
                       gap_rate=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The head PD force (10a), global.

    Parameters
    ----------
    gains : ControlGains
    target : SpatialTarget
    position, velocity : array_like, shape (3,)
        Measured head point and its velocity.
    gap, gap_rate : array_like, shape (3,)
        ``g`` and ``g_dot`` (global).

    Returns
    -------
    ndarray, shape (3,)
    """
    return (gains.position_gain * (target.position - np.asarray(position) - np.asarray(gap))
            + gains.velocity_gain * (target.velocity - np.asarray(velocity) - np.asarray(gap_rate)))


def spatial_head_torque(gains: ControlGains, target: SpatialTarget, rotation: np.ndarray, angular_velocity,
                        roll_scale: float = 1.0) -> np.ndarray:
    """The head PD torque (10b) on the orientation, global: ``R_t G (-kt eps + kbt R_t^T (omega_t - omega))``.

    Parameters
    ----------
    gains : ControlGains
    target : SpatialTarget
    rotation : ndarray, shape (3, 3)
        Measured orientation.
    angular_velocity : array_like, shape (3,)
        Measured angular velocity, global.
    roll_scale : float
        The factor of both gains about the target's tangent (module docstring).

    Returns
    -------
    ndarray, shape (3,)
    """
    eps = rotation_error(target.rotation, rotation)
    local = (-gains.angle_gain * eps + gains.angular_velocity_gain
             * (target.rotation.T @ (target.angular_velocity - np.asarray(angular_velocity))))
    local[0] *= roll_scale
    return target.rotation @ local


def spatial_spring_forces(gains: ControlGains, substrate: SpaceCurve, points: np.ndarray,
                          weights: np.ndarray) -> np.ndarray:
    """The nodal springs ``kb l_i (eta(s_bar(x_i)) - x_i)``, global.

    Parameters
    ----------
    gains : ControlGains
    substrate : SpaceCurve
    points : ndarray, shape (N, 3)
        Current axis points.
    weights : ndarray, shape (N,)
        Their quadrature weights ``l_i``.

    Returns
    -------
    ndarray, shape (N, 3)
    """
    _, feet = substrate.project(points)
    return gains.shape_gain * weights[:, None] * (feet - points)


def spatial_tracking_errors(substrate: SpaceCurve, s, head, rotations):
    """The head's position error in the target frame and the rotation error.

    Parameters
    ----------
    substrate : SpaceCurve
    s : ndarray, shape (N,)
        Target path parameters.
    head : ndarray, shape (N, 3)
        Head positions ``p(1)``.
    rotations : ndarray, shape (N, 3, 3)
        Body orientations.

    Returns
    -------
    position : ndarray, shape (N, 3)
        ``R^T (eta(s) - p(1))``: along e1 (along the track), e2, e3 (across).
    rotation : ndarray, shape (N, 3)
        ``log(R_t^T R)``.
    """
    s = np.asarray(s, dtype=float)
    diff = substrate.position(s) - np.asarray(head)
    position = np.einsum("kji,kj->ki", rotations, diff)
    return position, rotation_error(substrate.rotation(s), rotations)
