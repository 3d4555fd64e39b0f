"""The stations' axis points as a whole: positions, velocities, and forces on them as generalized forces.

A station j's axis point (X1 = x_j, X2 = 0) sits at (:mod:`exu_floatbeam.model.body`)

    chi_j = d + A(theta) ubar_j,   ubar_j = (x_j - 1, 0) + S_j q,
    chi_j_dot = d_dot + A (theta_dot J ubar_j + S_j q_dot),

and a global force F_j on it has the generalized force (virtual work F_j . d chi_j)

    Q = ( sum F_j,  sum (A J ubar_j) . F_j,  sum S_j^T A^T F_j ).

These are the Exudyn engine's station markers (``MarkerSuperElementPosition`` of
each station's two nodes with weights 1/2), where contact and friction act.
"""

from __future__ import annotations

import math

import numpy as np

from .body import FloatingBody


def station_local(body: FloatingBody, q: np.ndarray) -> np.ndarray:
    """``ubar_j`` of every station's axis point in the body frame.

    Parameters
    ----------
    body : FloatingBody
    q : ndarray, shape (m,)

    Returns
    -------
    ndarray, shape (N, 2)
    """
    local = body.axis_shapes @ q
    local[:, 0] += body.stations - 1.0
    return local


def station_motion(body: FloatingBody, zeta: np.ndarray, zeta_dot: np.ndarray):
    """Global positions and velocities of the stations' axis points.

    Parameters
    ----------
    body : FloatingBody
    zeta, zeta_dot : ndarray, shape (3 + m,)

    Returns
    -------
    positions, velocities : ndarray, shape (N, 2)
    local : ndarray, shape (N, 2)
        ``ubar_j`` (for :func:`station_generalized_force`).
    """
    c, s = math.cos(zeta[2]), math.sin(zeta[2])
    local = station_local(body, zeta[3:])
    rate = body.axis_shapes @ zeta_dot[3:]
    rate[:, 0] -= zeta_dot[2] * local[:, 1]                 # theta_dot J ubar + S q_dot
    rate[:, 1] += zeta_dot[2] * local[:, 0]
    positions = np.column_stack([zeta[0] + c * local[:, 0] - s * local[:, 1],
                                 zeta[1] + s * local[:, 0] + c * local[:, 1]])
    velocities = np.column_stack([zeta_dot[0] + c * rate[:, 0] - s * rate[:, 1],
                                  zeta_dot[1] + s * rate[:, 0] + c * rate[:, 1]])
    return positions, velocities, local


def station_generalized_force(body: FloatingBody, theta: float, local: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Generalized forces of global forces on the stations' axis points (module docstring).

    Parameters
    ----------
    body : FloatingBody
    theta : float
        Frame angle [rad].
    local : ndarray, shape (N, 2)
        ``ubar_j`` (:func:`station_motion`).
    forces : ndarray, shape (N, 2)
        Global forces.

    Returns
    -------
    ndarray, shape (3 + m,)
    """
    c, s = math.cos(theta), math.sin(theta)
    body_frame = np.column_stack([c * forces[:, 0] + s * forces[:, 1], -s * forces[:, 0] + c * forces[:, 1]])
    out = np.empty(body.n_coordinates)
    out[:2] = forces.sum(axis=0)
    out[2] = float(np.sum(local[:, 0] * body_frame[:, 1] - local[:, 1] * body_frame[:, 0]))   # (J ubar) . A^T F
    out[3:] = np.einsum("jim,ji->m", body.axis_shapes, body_frame)
    return out


def section_angles(body: FloatingBody, theta: float, q: np.ndarray) -> np.ndarray:
    """Cross-section angles ``theta + psi(x_j)`` of the stations [rad].

    Parameters
    ----------
    body : FloatingBody
    theta : float
    q : ndarray, shape (m,)

    Returns
    -------
    ndarray, shape (N,)
    """
    return theta + station_psi(body) @ q


def station_psi(body: FloatingBody) -> np.ndarray:
    """``psi(x_j)`` of the stations as rows on q (cached on the body).

    Parameters
    ----------
    body : FloatingBody

    Returns
    -------
    ndarray, shape (N, m)
    """
    cached = body.__dict__.get("_station_psi")
    if cached is None:
        cached = np.zeros((len(body.stations), body.n_elastic))
        cached[:, body.layout.psi] = body.basis.psi(body.stations)
        body.__dict__["_station_psi"] = cached
    return cached
