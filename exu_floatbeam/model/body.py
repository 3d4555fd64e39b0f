"""The discrete floating body shared by both engines.

Kinematics (paper eqs. (1)-(5) with delta = 1, see docs/model.md): the frame origin
``d`` (global components) is the head ``X1 = 1``, the frame angle is ``theta``,
``e1 = (cos theta, sin theta)``, ``e2 = (-sin theta, cos theta)``. A material
point (X1, X2) sits at

    chi = d + A(theta) ubar,   ubar = ubar0 + S q,   ubar0 = (X1 - 1, X2),
    S q = (u - X2 psi, w),     q = (a, b, c),   u = ubar . a, w = wbar . b, psi = psibar . c

(separate amplitudes a, b, c as in the paper's Sec. 4, laid out by the basis'
:class:`~exu_floatbeam.model.basis.FieldLayout`; any
:class:`~exu_floatbeam.model.basis.Basis` serves, the couplings below are formed
from its fields). The cross-section integral of the kinetic energy is exact
with two points per station at ``X2 = +-r``, ``r = sqrt(alpha2)`` (the radius
of gyration), each with half the station's mass. Stations are Gauss-Lobatto
points in X1 with masses equal to the quadrature weights
(:func:`~exu_floatbeam.model.quadrature.gauss_lobatto`), so every inertia integral below is
the same finite sum the Exudyn FFRF object forms from its nodes.

Generalized coordinates ``zeta = (d1, d2, theta, q)``. With ``J`` the rotation by
+90 degrees, d'Alembert's principle for the point cloud gives (equivalently the
Lagrange equations of T = 1/2 sum m |chi_dot|^2, see tests/unit/test_lagrangian.py)

    M(theta, q) zeta_ddot = Q_e + Q_v - (0, 0, K q)

    M = [[m I,  A J c,  A Sbar],
         [ .,   I_tt,   (g0 + G q)^T],
         [ .,    .,     M_ff]]
    c    = sum m ubar = I1 + Sbar q,    I_tt = sum m |ubar|^2 = I0 + 2 h0.q + q.M_ff q
    Q_v  = ( A (theta_dot^2 c - 2 theta_dot J Sbar q_dot),
             -2 theta_dot (h0 + M_ff q) . q_dot,
             theta_dot^2 (h0 + M_ff q) - 2 theta_dot G q_dot )

with ``Sbar = sum m S``, ``M_ff = sum m S^T S``, ``h0 = sum m S^T ubar0``,
``g0 = sum m S^T J ubar0``, ``G = sum m S^T J S`` (skew). ``K q`` stands for
the elastic forces (:mod:`exu_floatbeam.model.elastic`); ``stiffness`` is the
paper's reduced stiffness Kbar (Sec. 4), integrated with high-order Gauss-Legendre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validate import instance, integer
from ..errors import ParameterError
from ..parameters import BeamParameters
from .basis import Basis, FieldLayout
from .modes import ModalBasis, modal_basis, too_many_modes
from .quadrature import gauss_lobatto

J = np.array([[0.0, -1.0], [1.0, 0.0]])    # rotation by +90 degrees


def rotation(theta: float) -> np.ndarray:
    """Planar rotation matrix ``A(theta)``.

    Parameters
    ----------
    theta : float
        Angle [rad].

    Returns
    -------
    ndarray, shape (2, 2)
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def axis_shape_rows(basis: Basis, x1: np.ndarray) -> np.ndarray:
    """``S`` of axis points (X2 = 0) at ``x1``, rows (u, w).

    Parameters
    ----------
    basis : Basis
    x1 : ndarray, shape (k,)
        Material coordinates.

    Returns
    -------
    ndarray, shape (k, 2, m)
    """
    lay = basis.layout
    out = np.zeros((len(x1), 2, lay.size))
    out[:, 0, lay.u] = basis.u(x1)
    out[:, 1, lay.w] = basis.w(x1)
    return out



@dataclass(frozen=True, eq=False)
class FloatingBody:
    """Point-cloud FFRF model of the floating Timoshenko beam (build with :func:`make_body`).

    Arrays (``N`` stations, ``P = 2N`` points, ``m = layout.size`` elastic coordinates):

    stations : (N,) Gauss-Lobatto X1 values; weights : (N,) their weights (= station masses).
    point_mass : (P,) half the station weight each (row ``X2 = -r`` first, then ``+r``).
    local_positions : (P, 2) ``ubar0``; shapes : (P, 2, m) ``S`` of each point.
    axis_shapes : (N, 2, m) ``S`` of the axis point (X2 = 0) of each station.
    head_shape : (2, m) ``S`` of the head axis point (X1 = 1); head_rotation : (m,) ``psi(1)`` as a row on q.
    stiffness : (m, m) the reduced stiffness Kbar.
    """

    beam: BeamParameters
    basis: Basis
    layout: FieldLayout
    stations: np.ndarray
    weights: np.ndarray
    radius: float
    point_mass: np.ndarray
    local_positions: np.ndarray
    shapes: np.ndarray
    axis_shapes: np.ndarray
    head_shape: np.ndarray
    head_rotation: np.ndarray
    stiffness: np.ndarray
    # inertia invariants
    mass: float
    first_moment: np.ndarray       # I1 = sum m ubar0, (2,)
    shape_sum: np.ndarray          # Sbar, (2, m)
    modal_mass: np.ndarray         # M_ff, (m, m)
    inertia0: float                # I0 = sum m |ubar0|^2
    h0: np.ndarray                 # (m,)
    g0: np.ndarray                 # (m,)
    gyro: np.ndarray               # G, (m, m), skew

    @property
    def n(self) -> int:
        """Modes per field of the basis (its ``n_modes``)."""
        return self.basis.n_modes

    @property
    def n_elastic(self) -> int:
        """Elastic coordinates ``m = n_u + n_w + n_psi``."""
        return self.layout.size

    @property
    def n_coordinates(self) -> int:
        """Generalized coordinates: 3 rigid + ``n_elastic``."""
        return 3 + self.layout.size

    def mass_matrix(self, theta: float, q: np.ndarray) -> np.ndarray:
        """The mass matrix ``M(theta, q)``.

        Parameters
        ----------
        theta : float
            Frame angle [rad].
        q : ndarray, shape (m,)
            Elastic amplitudes.

        Returns
        -------
        ndarray, shape (3+m, 3+m)
        """
        a = rotation(theta)
        c = self.first_moment + self.shape_sum @ q
        m = self.n_coordinates
        mat = np.empty((m, m))
        mat[:2, :2] = self.mass * np.eye(2)
        mat[:2, 2] = a @ (J @ c)
        mat[:2, 3:] = a @ self.shape_sum
        mat[2, 2] = self.inertia0 + 2.0 * self.h0 @ q + q @ self.modal_mass @ q
        mat[2, 3:] = self.g0 + self.gyro @ q
        mat[3:, 3:] = self.modal_mass
        mat[2:, :2] = mat[:2, 2:].T
        mat[3:, 2] = mat[2, 3:]
        return mat

    def quadratic_velocity(self, theta: float, q: np.ndarray, theta_dot: float, q_dot: np.ndarray) -> np.ndarray:
        """``Q_v``: centrifugal and Coriolis generalized forces.

        Parameters
        ----------
        theta, theta_dot : float
            Frame angle and its rate.
        q, q_dot : ndarray, shape (m,)
            Elastic amplitudes and their rates.

        Returns
        -------
        ndarray, shape (3+m,)
        """
        cos, sin = math.cos(theta), math.sin(theta)
        cx, cy = self.first_moment + self.shape_sum @ q
        vx, vy = self.shape_sum @ q_dot
        hq = self.h0 + self.modal_mass @ q
        w2, w2x2 = theta_dot * theta_dot, 2.0 * theta_dot
        lx, ly = w2 * cx + w2x2 * vy, w2 * cy - w2x2 * vx          # theta_dot^2 c - 2 theta_dot J Sbar q_dot
        out = np.empty(self.n_coordinates)
        out[0], out[1] = cos * lx - sin * ly, sin * lx + cos * ly
        out[2] = -w2x2 * (hq @ q_dot)
        out[3:] = w2 * hq - w2x2 * (self.gyro @ q_dot)
        return out

    def rigid_rows(self, theta: float, q: np.ndarray, theta_dot: float):
        """The rigid rows of the quasi-static deformation (docs/model.md).

        Parameters
        ----------
        theta, theta_dot : float
            Frame angle and its rate.
        q : ndarray, shape (m,)
            The (static) elastic amplitudes.

        Returns
        -------
        mass : ndarray, shape (3, 3)
            ``M_rr(theta, q)``.
        force : ndarray, shape (3,)
            The rigid rows of ``Q_v`` at ``q_dot = 0``.
        """
        a = rotation(theta)
        c = a @ (self.first_moment + self.shape_sum @ q)
        ajc = np.array([-c[1], c[0]])                               # A J c = J A c
        inertia = self.inertia0 + 2.0 * self.h0 @ q + q @ self.modal_mass @ q
        mass = np.array([[self.mass, 0.0, ajc[0]], [0.0, self.mass, ajc[1]], [ajc[0], ajc[1], inertia]])
        return mass, np.array([theta_dot ** 2 * c[0], theta_dot ** 2 * c[1], 0.0])

    def accelerations(self, theta: float, q: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Solve ``M(theta, q) zeta_ddot = force`` by the Schur complement of the constant ``M_ff``.

        Equivalent to ``np.linalg.solve(self.mass_matrix(theta, q), force)``
        (tests/unit/test_body.py checks it), at a fraction of the cost. In the
        body frame (``a = A^T d_ddot``, ``f = A^T force[:2]``) the translation
        rows ``[m I, J c, Sbar]`` do not depend on theta, so the 2x2 block
        ``m I - Sbar M_ff^-1 Sbar^T`` of the Schur complement is constant and the
        3x3 solve reduces to two scalar eliminations.

        Parameters
        ----------
        theta : float
        q : ndarray, shape (m,)
        force : ndarray, shape (3+m,)
            Generalized forces.

        Returns
        -------
        ndarray, shape (3+m,)
            ``zeta_ddot``.
        """
        cos, sin = math.cos(theta), math.sin(theta)
        f_d1, f_d2, f_theta = force[0], force[1], force[2]
        fx, fy = cos * f_d1 + sin * f_d2, cos * f_d2 - sin * f_d1          # A^T force[:2]
        force_q = force[3:]
        inv = self._modal_mass_inv
        k = self.g0 + self.gyro @ q                                          # M_theta,q
        k_inv = inv @ k
        f_inv = inv @ force_q
        cx, cy = self.first_moment + self.shape_sum @ q                      # c
        skx, sky = self.shape_sum @ k_inv
        sfx, sfy = self.shape_sum @ f_inv
        # Schur complement S = [[P, b], [b^T, m_tt]] with the constant P and its inverse p
        bx, by = -cy - skx, cx - sky                                         # J c - Sbar M_ff^-1 k
        m_tt = self.inertia0 + (self.h0 + self.h0 + self.modal_mass @ q) @ q - k @ k_inv
        rx, ry, r_theta = fx - sfx, fy - sfy, f_theta - k_inv @ force_q
        (p11, p12), (_, p22) = self._schur_translation_inv
        pbx, pby = p11 * bx + p12 * by, p12 * bx + p22 * by                 # P^-1 b
        theta_ddot = (r_theta - pbx * rx - pby * ry) / (m_tt - pbx * bx - pby * by)
        ax = p11 * (rx - bx * theta_ddot) + p12 * (ry - by * theta_ddot)
        ay = p12 * (rx - bx * theta_ddot) + p22 * (ry - by * theta_ddot)
        out = np.empty(self.n_coordinates)
        out[0], out[1], out[2] = cos * ax - sin * ay, sin * ax + cos * ay, theta_ddot
        out[3:] = f_inv - self._shape_sum_inv_t @ np.array([ax, ay]) - theta_ddot * k_inv
        return out

    @cached_property
    def _modal_mass_inv(self) -> np.ndarray:
        return np.linalg.inv(self.modal_mass)

    @cached_property
    def _shape_sum_inv_t(self) -> np.ndarray:
        """``M_ff^-1 Sbar^T``, shape (m, 2)."""
        return self._modal_mass_inv @ self.shape_sum.T

    @cached_property
    def _schur_translation_inv(self) -> np.ndarray:
        """``(m I - Sbar M_ff^-1 Sbar^T)^-1``, shape (2, 2): constant in the body frame."""
        return np.linalg.inv(self.mass * np.eye(2) - self.shape_sum @ self._shape_sum_inv_t)

    def kinetic_energy(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> float:
        """``1/2 zeta_dot^T M zeta_dot``.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3+m,)
            Generalized coordinates (d1, d2, theta, q) and velocities.

        Returns
        -------
        float
        """
        return 0.5 * zeta_dot @ self.mass_matrix(zeta[2], zeta[3:]) @ zeta_dot

    def point_positions(self, zeta: np.ndarray) -> np.ndarray:
        """Global positions of the cloud points.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (P, 2)
        """
        ubar = self.local_positions + self.shapes @ zeta[3:]
        return zeta[:2] + ubar @ rotation(zeta[2]).T

    def point_velocities(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """Global velocities of the cloud points (eq. (5)).

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3+m,)
            Generalized coordinates (d1, d2, theta, q) and velocities.

        Returns
        -------
        ndarray, shape (P, 2)
        """
        ubar = self.local_positions + self.shapes @ zeta[3:]
        local = zeta_dot[2] * ubar @ J.T + self.shapes @ zeta_dot[3:]
        return zeta_dot[:2] + local @ rotation(zeta[2]).T

    def axis_points(self, zeta: np.ndarray, x1=None) -> np.ndarray:
        """Global points of the deformed axis (X2 = 0), shape (len(x1), 2).

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        x1 : array_like, shape (k,), optional
            Material coordinates; default the stations.

        Returns
        -------
        ndarray, shape (k, 2)
        """
        if x1 is None:
            shapes = self.axis_shapes
            x1 = self.stations
        else:
            shapes = axis_shape_rows(self.basis, np.asarray(x1, dtype=float))
        ubar = np.stack([np.asarray(x1) - 1.0, np.zeros_like(x1, dtype=float)], axis=1) + shapes @ zeta[3:]
        return zeta[:2] + ubar @ rotation(zeta[2]).T

    def point_jacobian(self, zeta: np.ndarray, local_position: np.ndarray, shape: np.ndarray) -> np.ndarray:
        """``d chi / d zeta`` of one material point: maps a global force to generalized forces.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)
        local_position : ndarray, shape (2,)
            ``ubar0`` of the point.
        shape : ndarray, shape (2, m)
            ``S`` of the point.

        Returns
        -------
        ndarray, shape (2, 3+m)
        """
        a = rotation(zeta[2])
        ubar = local_position + shape @ zeta[3:]
        jac = np.empty((2, self.n_coordinates))
        jac[:, :2] = np.eye(2)
        jac[:, 2] = a @ (J @ ubar)
        jac[:, 3:] = a @ shape
        return jac

    def linear_momentum(self, zeta, zeta_dot) -> np.ndarray:
        """Total linear momentum from the point cloud.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3+m,)
            Generalized coordinates (d1, d2, theta, q) and velocities.

        Returns
        -------
        ndarray, shape (2,)
        """
        return self.point_mass @ self.point_velocities(zeta, zeta_dot)

    def angular_momentum(self, zeta, zeta_dot, about=(0.0, 0.0)) -> float:
        """Angular momentum about the global point ``about`` from the point cloud (includes section spin).

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3+m,)
            Generalized coordinates (d1, d2, theta, q) and velocities.
        about : (float, float)
            Global reference point.

        Returns
        -------
        float
        """
        r = self.point_positions(zeta) - np.asarray(about, dtype=float)
        v = self.point_velocities(zeta, zeta_dot)
        return float(self.point_mass @ (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]))


# The FFRF mass matrix of a basis whose fields (nearly) repeat a rigid motion or each other is singular.
_MAX_MASS_CONDITION = 1e13


def make_body(beam: BeamParameters, n_modes: int | Basis, *, n_stations: int | None = None) -> FloatingBody:
    """Build the discrete body of ``beam`` on a basis.

    Parameters
    ----------
    beam : BeamParameters
    n_modes : int or Basis
        Modes per field of the free-free basis (>= 1), or the basis itself
        (any :class:`~exu_floatbeam.model.basis.Basis` built for ``beam``).
    n_stations : int, optional
        Gauss-Lobatto stations along X1 (>= 3); default the basis' ``default_station_count()``.

    Returns
    -------
    FloatingBody
    """
    instance("beam", beam, BeamParameters)
    if isinstance(n_modes, Basis):
        basis = n_modes.check(beam)
    else:
        basis = modal_basis(beam, n_modes)
    n_st = basis.default_station_count() if n_stations is None else integer("n_stations", n_stations, 3, 100_000)
    return assemble_body(beam, basis, n_st)


def assemble_body(beam: BeamParameters, basis: Basis, n_stations: int) -> FloatingBody:
    """The body of checked arguments (:func:`make_body` checks them; so does a Scenario), refused when its FFRF
    mass matrix is singular (fields repeating a rigid motion or each other).

    Parameters
    ----------
    beam : BeamParameters
    basis : Basis
        Built for ``beam``.
    n_stations : int
        Gauss-Lobatto stations (>= 3).

    Returns
    -------
    FloatingBody
    """
    n_st = n_stations
    body = _point_cloud(beam, basis, n_st)
    mass = body.mass_matrix(0.0, np.zeros(body.layout.size))
    condition = np.linalg.cond(mass)
    if not condition < _MAX_MASS_CONDITION:
        if isinstance(basis, ModalBasis):
            raise ParameterError(too_many_modes(basis, mass, condition, _MAX_MASS_CONDITION))
        raise ParameterError(f"the basis makes the FFRF mass matrix singular (condition number {condition:.3g} "
                             f"with {n_st} stations): its fields repeat a rigid motion or each other, or the "
                             f"stations are too few for its fields; lower n_modes")
    return body


def _point_cloud(beam: BeamParameters, basis: Basis, n_st: int) -> FloatingBody:
    """The point cloud, shape rows and inertia invariants (module docstring), unchecked: for work on the fields."""
    lay = basis.layout
    x, wts = gauss_lobatto(n_st)
    r = np.sqrt(beam.alpha2)
    axis = axis_shape_rows(basis, x)
    psi = basis.psi(x)
    # points: row X2 = -r (stations 0..N-1) then row X2 = +r
    x1 = np.concatenate([x, x])
    x2 = np.concatenate([-r * np.ones(n_st), r * np.ones(n_st)])
    pm = 0.5 * np.concatenate([wts, wts])
    u0 = np.stack([x1 - 1.0, x2], axis=1)
    shapes = np.concatenate([axis, axis]).copy()
    shapes[:, 0, lay.psi] = -x2[:, None] * np.concatenate([psi, psi])
    wsh = pm[:, None, None] * shapes
    sbar = wsh.sum(axis=0)
    mff = np.einsum("pim,pik->mk", wsh, shapes)
    h0 = np.einsum("pim,pi->m", wsh, u0)
    g0 = np.einsum("pim,pi->m", wsh, u0 @ J.T)
    gyro = np.einsum("pim,ij,pjk->mk", wsh, J, shapes)
    head = np.array([1.0])
    head_rotation = np.zeros(lay.size)
    head_rotation[lay.psi] = basis.psi(head)[0]
    body = FloatingBody(
        beam=beam, basis=basis, layout=lay, stations=x, weights=wts, radius=r, point_mass=pm,
        local_positions=u0, shapes=shapes, axis_shapes=axis, head_shape=axis_shape_rows(basis, head)[0],
        head_rotation=head_rotation, stiffness=basis.reduced_stiffness(),
        mass=float(pm.sum()), first_moment=pm @ u0, shape_sum=sbar, modal_mass=0.5 * (mff + mff.T),
        inertia0=float(pm @ np.sum(u0 * u0, axis=1)), h0=h0, g0=g0, gyro=0.5 * (gyro - gyro.T))
    return body
