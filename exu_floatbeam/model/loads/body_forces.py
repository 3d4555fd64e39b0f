"""Gravity, modal damping and anisotropic friction on a plane: body loads of both engines.

Gravity (a uniform field g e_g, mass-proportional): with the point cloud's
first moment c = I1 + Sbar q (:mod:`exu_floatbeam.model.body`), the potential
is V = -g e_g . (m d + A c) and the generalized force

    Q = ( m g e_g,  (A J c) . g e_g,  Sbar^T A^T g e_g ).

Modal damping with ratio zeta on every elastic mode: with K phi_k = omega_k^2 M_ff phi_k
(M_ff-orthonormal), D = M_ff Phi diag(2 zeta omega_k) Phi^T M_ff and Q_q = -D q_dot.

Friction on a horizontal plane (the body's plane of motion lies on the ground,
gravity g presses each station with its weight w_j g; Hu et al., PNAS 106 (2009)
10081, as PyElastica's ``AnisotropicFrictionalPlane``): with the station's
cross-section direction e_j = (cos phi_j, sin phi_j), phi_j = theta + psi(x_j)
(the skin's scales turn with the section) and n_j = J e_j,

    F_j = -w_j g [mu_t (v . e_j) e_j + mu_n (v . n_j) n_j] / max(|v|, v_reg),
    mu_t = mu_forward if v . e_j > 0 else mu_backward,    mu_n = mu_lateral,

isotropic for equal coefficients, where it is the contact's regularized Coulomb law. A slip tolerance
v_tol > 0 adds PyElastica's kinetic dead zone (``RodPlaneContactWithAnisotropicFriction``, no static friction):
each component's force is scaled by its kinetic weight

    s(v_c) = min(1, max(0, |v_c| / v_tol - 1)),   v_c = v . e_j or v . n_j,

zero below v_tol and full above 2 v_tol (v_tol = 0: s = 1, the default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..._validate import FieldsDict, nonnegative, positive, vector2
from ...errors import ParameterError
from ..body import FloatingBody, J, rotation
from ..stations import section_angles, station_generalized_force, station_motion
from .base import BodyLoad


def gravity_vector(gravity: float, direction) -> np.ndarray:
    """``g e_g`` with ``e_g`` the unit vector of ``direction``.

    Parameters
    ----------
    gravity : float
        g >= 0 (nondimensional: per unit mass).
    direction : (float, float)
        Nonzero; normalized here.

    Returns
    -------
    ndarray, shape (2,)
    """
    g = nonnegative("gravity", gravity)
    e = np.array(vector2("gravity_direction", direction))
    norm = float(np.linalg.norm(e))
    if not norm > 0.0:
        raise ParameterError(f"gravity_direction must be a nonzero vector, got {direction!r}")
    return g * e / norm


class Gravity(BodyLoad):
    """A uniform gravity field on the body (module docstring).

    Parameters
    ----------
    body : FloatingBody
    gravity : float
        g (per unit mass).
    direction : (float, float)
        Direction of the field (normalized), default -y.
    """

    name = "gravity"

    def __init__(self, body: FloatingBody, gravity: float, direction=(0.0, -1.0)):
        self.body = body
        unit = np.asarray(direction, dtype=float)
        self.vector = gravity * unit / np.linalg.norm(unit)

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force`."""
        b = self.body
        a = rotation(zeta[2])
        c = b.first_moment + b.shape_sum @ zeta[3:]
        out = np.empty(b.n_coordinates)
        out[:2] = b.mass * self.vector
        out[2] = (a @ (J @ c)) @ self.vector
        out[3:] = b.shape_sum.T @ (a.T @ self.vector)
        return out

    def potential(self, zeta: np.ndarray) -> float:
        """``V = -g e_g . (m d + A c)``.

        Parameters
        ----------
        zeta : ndarray, shape (3 + m,)

        Returns
        -------
        float
        """
        b = self.body
        c = b.first_moment + b.shape_sum @ zeta[3:]
        return -float(self.vector @ (b.mass * zeta[:2] + rotation(zeta[2]) @ c))


def modal_damping_matrix(body: FloatingBody, ratio: float) -> np.ndarray:
    """``D = M_ff Phi diag(2 zeta omega) Phi^T M_ff`` on the elastic coordinates (module docstring).

    Parameters
    ----------
    body : FloatingBody
    ratio : float
        zeta >= 0, the same for every mode (checked by the caller: a Scenario, ``add_float_beam``,
        ``set_modal_damping``).

    Returns
    -------
    ndarray, shape (m, m)
    """
    from scipy.linalg import eigh
    zeta = ratio
    values, vectors = eigh(body.stiffness, body.modal_mass)
    omega = np.sqrt(np.clip(values, 0.0, None))
    left = body.modal_mass @ vectors
    damping = left @ np.diag(2.0 * zeta * omega) @ left.T
    return 0.5 * (damping + damping.T)


class ModalDamping(BodyLoad):
    """Damping ratio ``zeta`` on every elastic mode: ``Q_q = -D q_dot`` (module docstring).

    Parameters
    ----------
    body : FloatingBody
    ratio : float
    """

    name = "modal damping"

    def __init__(self, body: FloatingBody, ratio: float):
        self.body, self.ratio = body, float(ratio)
        self.matrix = modal_damping_matrix(body, self.ratio)

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force`."""
        out = np.zeros(self.body.n_coordinates)
        out[3:] = -self.matrix @ zeta_dot[3:]
        return out


@dataclass(frozen=True, kw_only=True)
class PlaneFrictionLaw(FieldsDict):
    """Anisotropic friction on a horizontal plane (a Scenario's ``plane_friction``; module docstring).

    Parameters
    ----------
    forward, backward, lateral : float
        Kinetic coefficients against motion along +e (toward the head), along -e and across (>= 0).
    gravity : float
        g pressing the body on the plane (> 0).
    regularization_velocity : float
        v_reg (> 0).
    slip_tolerance : float
        v_tol >= 0 of the kinetic dead zone (module docstring); 0 (default): none.
    """

    forward: float = 0.1
    backward: float = 0.1
    lateral: float = 0.1
    gravity: float = 1.0
    regularization_velocity: float = 1e-3
    slip_tolerance: float = 0.0

    def __post_init__(self):
        for name in ("forward", "backward", "lateral"):
            object.__setattr__(self, name, nonnegative(name, getattr(self, name)))
        object.__setattr__(self, "gravity", positive("gravity", self.gravity))
        object.__setattr__(self, "regularization_velocity",
                           positive("regularization_velocity", self.regularization_velocity))
        object.__setattr__(self, "slip_tolerance", nonnegative("slip_tolerance", self.slip_tolerance))

    def stable_step(self) -> float:
        """The largest explicit step (stability radius ~2.8) while sticking: the law is a damper mu g / v_reg.

        Returns
        -------
        float
        """
        rate = max(self.forward, self.backward, self.lateral) * self.gravity / self.regularization_velocity
        return 2.8 / rate if rate > 0.0 else math.inf


def kinetic_weight(velocity, tolerance: float) -> np.ndarray:
    """The dead zone's kinetic weight ``s(v) = min(1, max(0, |v| / v_tol - 1))`` (module docstring).

    Parameters
    ----------
    velocity : array_like
        A slip velocity component.
    tolerance : float
        v_tol > 0.

    Returns
    -------
    ndarray, the shape of ``velocity``
    """
    return np.clip(np.abs(velocity) / tolerance - 1.0, 0.0, 1.0)


def plane_friction_forces(law: PlaneFrictionLaw, weights: np.ndarray, angles: np.ndarray,
                          velocities: np.ndarray) -> np.ndarray:
    """The station forces of the anisotropic law (module docstring), global.

    Parameters
    ----------
    law : PlaneFrictionLaw
    weights : ndarray, shape (N,)
        Station masses w_j.
    angles : ndarray, shape (N,)
        Section angles phi_j [rad].
    velocities : ndarray, shape (N, 2)

    Returns
    -------
    ndarray, shape (N, 2)
    """
    e = np.column_stack([np.cos(angles), np.sin(angles)])
    vt = np.sum(velocities * e, axis=1)
    vn = velocities[:, 1] * e[:, 0] - velocities[:, 0] * e[:, 1]            # v . J e
    scale = law.gravity * weights / np.maximum(np.hypot(vt, vn), law.regularization_velocity)
    ft = -np.where(vt > 0.0, law.forward, law.backward) * vt * scale
    fn = -law.lateral * vn * scale
    if law.slip_tolerance > 0.0:
        ft = ft * kinetic_weight(vt, law.slip_tolerance)
        fn = fn * kinetic_weight(vn, law.slip_tolerance)
    return np.column_stack([ft * e[:, 0] - fn * e[:, 1], ft * e[:, 1] + fn * e[:, 0]])


class PlaneFriction(BodyLoad):
    """The anisotropic plane friction (module docstring) as a body load.

    Parameters
    ----------
    body : FloatingBody
    law : PlaneFrictionLaw
    """

    name = "plane friction"

    def __init__(self, body: FloatingBody, law: PlaneFrictionLaw):
        self.body, self.law = body, law

    def station_forces(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The friction force on every station, global.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (N, 2)
        """
        _, velocities, _ = station_motion(self.body, zeta, zeta_dot)
        return plane_friction_forces(self.law, self.body.weights, section_angles(self.body, zeta[2], zeta[3:]),
                                     velocities)

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`BodyLoad.generalized_force` (the reference of the compiled law,
        :class:`exu_floatbeam.kernels.plane_friction.CompiledPlaneFriction`, which the engines use)."""
        _, velocities, local = station_motion(self.body, zeta, zeta_dot)
        forces = plane_friction_forces(self.law, self.body.weights, section_angles(self.body, zeta[2], zeta[3:]),
                                       velocities)
        return station_generalized_force(self.body, zeta[2], local, forces)

    def outputs(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> dict:
        """The Solution's friction outputs at the output times.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)

        Returns
        -------
        dict
            ``friction_force`` (T, N, 2), ``friction_total_force`` (T, 2).
        """
        forces = np.array([self.station_forces(z, zd) for z, zd in zip(zeta, np.nan_to_num(zeta_dot))])
        return {"friction_force": forces, "friction_total_force": forces.sum(axis=1)}
