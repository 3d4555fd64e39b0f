"""The discrete floating body in space, shared by both engines (the spatial twin of :mod:`.body`).

Kinematics (docs/spatial.md): the frame origin ``d`` (global components) is the head ``X1 = 1``, the frame's
rotation is ``R`` (columns e1, e2, e3), its angular velocity ``omega`` has body components
(``R_dot = R [omega]x``). A material point sits at

    chi = d + R ubar,   ubar = ubar0 + S q,   ubar0 = (X1 - 1, X2, X3),

with the six fields of :mod:`~exu_floatbeam.model.spatial_basis` in ``S q``. The cross-section integrals of the
kinetic energy are exact with four points per station at ``(X2, X3) = (-+a, 0), (0, -+b)``,
``a = sqrt(2 alpha2)``, ``b = sqrt(2 alpha3)``, a quarter of the station's mass each: they reproduce the mass,
the first moments (zero), ``int X2^2 = alpha2``, ``int X3^2 = alpha3`` and ``int X2 X3 = 0`` per unit length.
Stations are the Gauss-Lobatto points with their weights as masses (as in the planar body), so every sum below
is the one the Exudyn FFRF object forms from its nodes. On a motion in the e1-e2 plane the cloud has the planar
body's moments, and the equations are the planar ones.

Velocity coordinates ``nu = (v, omega, q_dot)`` (``v = d_dot``, global). d'Alembert's principle for the cloud
(equivalently Lagrange's equations in the quasi-velocity omega, tests/unit/test_spatial_body.py) gives

    M(R, q) nu_dot = Q_v(R, q, omega, q_dot) + Q,

    M = [[m I,     -R [c]x,   R Sbar],
         [ .,       J(q),     M_wq(q)],
         [ .,       .,        M_ff]]

    Q_v = ( -R (omega x (omega x c) + 2 omega x Sbar q_dot),
            -omega x J omega - 2 (tr(B) omega - B omega),
            -(omega^T E_k omega - |omega|^2 tr E_k) - 2 sum_a omega_a G_a q_dot )

with the invariants of the cloud (sums over the points, mass ``m_p``):

    c = sum m ubar = I1 + Sbar q,           M_ff = sum m S^T S,
    E[i, j, k] = sum m S_ik ubar_j = E0 + P q,   P[i, j, k, l] = sum m S_ik S_jl,
    U = sum m ubar ubar^T = U0 + E0[j, i] q + E q,   J = tr(U) I - U,
    M_wq[r, k] = eps_rij E[j, i, k],   B = E q_dot,   G_a[k, l] = eps_iab P[i, b, k, l].

A force F (global) at a material point adds ``(F, ubar x R^T F, S^T R^T F)``; a torque tau (global) on the frame
adds ``R^T tau`` to the omega-rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validate import instance, integer
from ..errors import ParameterError
from .quadrature import gauss_lobatto
from .rotations import skew
from .spatial_basis import SpatialBasis, SpatialFieldLayout, build_spatial_basis
from .spatial_beam import SpatialBeamParameters

_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0
_MAX_MASS_CONDITION = 1e13
POINTS_PER_STATION = 4


def axis_rows(basis: SpatialBasis, x1: np.ndarray) -> np.ndarray:
    """``S`` of the axis points (X2 = X3 = 0) at ``x1``: rows (u, w2, w3).

    Parameters
    ----------
    basis : SpatialBasis
    x1 : ndarray, shape (k,)

    Returns
    -------
    ndarray, shape (k, 3, m)
    """
    lay = basis.layout
    out = np.zeros((len(x1), 3, lay.size))
    out[:, 0, lay.slice("u")] = basis.field("u", x1)
    out[:, 1, lay.slice("w2")] = basis.field("w2", x1)
    out[:, 2, lay.slice("w3")] = basis.field("w3", x1)
    return out


def section_rotation_rows(basis: SpatialBasis, x1: np.ndarray) -> np.ndarray:
    """The section rotation vector ``theta_s = (phi, -psi3, psi2)`` as rows on q at ``x1``.

    Parameters
    ----------
    basis : SpatialBasis
    x1 : ndarray, shape (k,)

    Returns
    -------
    ndarray, shape (k, 3, m)
    """
    lay = basis.layout
    out = np.zeros((len(x1), 3, lay.size))
    out[:, 0, lay.slice("phi")] = basis.field("phi", x1)
    out[:, 1, lay.slice("psi3")] = -basis.field("psi3", x1)
    out[:, 2, lay.slice("psi2")] = basis.field("psi2", x1)
    return out


@dataclass(frozen=True, eq=False)
class SpatialBody:
    """Point-cloud FFRF model of the spatial floating Timoshenko beam (build with :func:`make_spatial_body`).

    Arrays (``N`` stations, ``P = 4N`` points, ``m = layout.size`` elastic coordinates):

    stations, weights : (N,) Gauss-Lobatto X1 and weights (= station masses).
    section_offsets : (a, b), the cloud's section points ``(-+a, 0)``, ``(0, -+b)``.
    point_mass : (P,); local_positions : (P, 3) ``ubar0``; shapes : (P, 3, m) ``S`` (rows of ``-a, +a, -b, +b``
    in this order, each tail to head).
    axis_shapes : (N, 3, m) ``S`` of the axis points; section_rotations : (N, 3, m) ``theta_s`` rows.
    head_shape, head_rotation : (3, m): the head axis point's ``S`` and ``theta_s`` rows (X1 = 1).
    stiffness : (m, m) Kbar. The invariants of the module docstring: mass, first_moment I1 (3,), shape_sum
    Sbar (3, m), modal_mass M_ff (m, m), second_moment U0 (3, 3), shape_moment E0 (3, 3, m), shape_products
    P (3, 3, m, m).
    """

    beam: SpatialBeamParameters
    basis: SpatialBasis
    layout: SpatialFieldLayout
    stations: np.ndarray
    weights: np.ndarray
    section_offsets: tuple
    point_mass: np.ndarray
    local_positions: np.ndarray
    shapes: np.ndarray
    axis_shapes: np.ndarray
    section_rotations: np.ndarray
    head_shape: np.ndarray
    head_rotation: np.ndarray
    stiffness: np.ndarray
    mass: float
    first_moment: np.ndarray
    shape_sum: np.ndarray
    modal_mass: np.ndarray
    second_moment: np.ndarray
    shape_moment: np.ndarray
    shape_products: np.ndarray

    @property
    def n(self) -> int:
        """Modes per field of the basis (its ``n_modes``)."""
        return self.basis.n_modes

    @property
    def n_elastic(self) -> int:
        """Elastic coordinates ``m``."""
        return self.layout.size

    @property
    def n_coordinates(self) -> int:
        """``6 + m``: the coordinates with the rotation as a rotation vector (as the Exudyn engine samples them)."""
        return 6 + self.layout.size

    @property
    def n_velocities(self) -> int:
        """Velocity coordinates ``6 + m``: ``(v, omega, q_dot)``."""
        return 6 + self.layout.size

    # ------------------------------------------------------------ inertia terms
    def inertia_terms(self, q: np.ndarray):
        """The state-dependent invariants at ``q``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        c : ndarray, shape (3,)
        moment : ndarray, shape (3, 3, m)
            ``E = E0 + P q``.
        inertia : ndarray, shape (3, 3)
            ``J(q)``, the inertia tensor about the frame origin in body components.
        coupling : ndarray, shape (3, m)
            ``M_wq(q)``.
        """
        c = self.first_moment + self.shape_sum @ q
        moment = self.shape_moment + self.shape_products @ q
        u = self.second_moment + np.einsum("jik,k->ij", self.shape_moment, q) + moment @ q
        inertia = np.trace(u) * np.eye(3) - u
        coupling = np.einsum("rij,jik->rk", _EPS, moment)
        return c, moment, inertia, coupling

    def mass_matrix(self, rotation: np.ndarray, q: np.ndarray) -> np.ndarray:
        """``M(R, q)`` in the velocity coordinates ``(v, omega, q_dot)``.

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
            ``R``.
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (6 + m, 6 + m)
        """
        c, _, inertia, coupling = self.inertia_terms(q)
        n = self.n_velocities
        out = np.zeros((n, n))
        out[:3, :3] = self.mass * np.eye(3)
        out[:3, 3:6] = -rotation @ skew(c)
        out[:3, 6:] = rotation @ self.shape_sum
        out[3:6, 3:6] = inertia
        out[3:6, 6:] = coupling
        out[6:, 6:] = self.modal_mass
        out[3:, :3] = out[:3, 3:].T
        out[6:, 3:6] = coupling.T
        return out

    def quadratic_velocity(self, rotation: np.ndarray, q: np.ndarray, omega: np.ndarray,
                           q_dot: np.ndarray) -> np.ndarray:
        """``Q_v``: the centrifugal, gyroscopic and Coriolis generalized forces (module docstring).

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q, q_dot : ndarray, shape (m,)
        omega : ndarray, shape (3,)
            Body-frame angular velocity.

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        c, moment, inertia, _ = self.inertia_terms(q)
        out = np.empty(self.n_velocities)
        out[:3] = -rotation @ (np.cross(omega, np.cross(omega, c)) + 2.0 * np.cross(omega, self.shape_sum @ q_dot))
        b = moment @ q_dot
        out[3:6] = -np.cross(omega, inertia @ omega) - 2.0 * (np.trace(b) * omega - b @ omega)
        centrifugal = np.einsum("ijk,i,j->k", moment, omega, omega) - (omega @ omega) * np.einsum("iik->k", moment)
        out[6:] = -centrifugal - 2.0 * np.einsum("a,akl,l->k", omega, self._gyro, q_dot)
        return out

    @cached_property
    def _gyro(self) -> np.ndarray:
        """``G_a[k, l] = eps_iab P[i, b, k, l]``, shape (3, m, m), each skew."""
        return np.einsum("iab,ibkl->akl", _EPS, self.shape_products)

    @cached_property
    def _modal_mass_inv(self) -> np.ndarray:
        return np.linalg.inv(self.modal_mass)

    def accelerations(self, rotation: np.ndarray, q: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Solve ``M(R, q) nu_dot = force`` by the Schur complement of the constant ``M_ff``.

        In body components of the translation (``a = R^T v_dot``, ``f = R^T force[:3]``) the rigid rows are
        ``[[m I, -[c]x], [[c]x, J]]`` with the coupling ``C = [Sbar; M_wq]`` to q; the 6x6 Schur complement
        ``A - C M_ff^-1 C^T`` is solved, then ``q_ddot = M_ff^-1 (f_q - C^T (a, omega_dot))``. Equals
        ``np.linalg.solve(self.mass_matrix(R, q), force)`` (tests/unit/test_spatial_body.py).

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        force : ndarray, shape (6 + m,)

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        c, _, inertia, coupling = self.inertia_terms(q)
        rigid = np.zeros((6, 6))
        rigid[:3, :3] = self.mass * np.eye(3)
        rigid[:3, 3:] = -skew(c)
        rigid[3:, :3] = skew(c)
        rigid[3:, 3:] = inertia
        cross = np.vstack([self.shape_sum, coupling])                  # C, (6, m)
        inv_ct = self._modal_mass_inv @ cross.T                        # M_ff^-1 C^T, (m, 6)
        f_rigid = np.concatenate([rotation.T @ force[:3], force[3:6]])
        f_q = force[6:]
        inv_f = self._modal_mass_inv @ f_q
        x = np.linalg.solve(rigid - cross @ inv_ct, f_rigid - cross @ inv_f)
        out = np.empty(self.n_velocities)
        out[:3] = rotation @ x[:3]
        out[3:6] = x[3:]
        out[6:] = inv_f - inv_ct @ x
        return out

    def kinetic_energy(self, rotation: np.ndarray, q: np.ndarray, nu: np.ndarray) -> float:
        """``1/2 nu^T M nu``.

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)
            ``(v, omega, q_dot)``.

        Returns
        -------
        float
        """
        return 0.5 * float(nu @ self.mass_matrix(rotation, q) @ nu)

    # ------------------------------------------------------------- kinematics
    def point_positions(self, position: np.ndarray, rotation: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Global positions of the cloud points.

        Parameters
        ----------
        position : ndarray, shape (3,)
            ``d``.
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (P, 3)
        """
        return position + (self.local_positions + self.shapes @ q) @ rotation.T

    def point_velocities(self, rotation: np.ndarray, q: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """Global velocities of the cloud points, ``v + R (omega x ubar + S q_dot)``.

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        ndarray, shape (P, 3)
        """
        ubar = self.local_positions + self.shapes @ q
        local = np.cross(nu[3:6], ubar) + self.shapes @ nu[6:]
        return nu[:3] + local @ rotation.T

    def axis_points(self, position: np.ndarray, rotation: np.ndarray, q: np.ndarray, x1=None) -> np.ndarray:
        """Global points of the deformed axis (X2 = X3 = 0).

        Parameters
        ----------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        x1 : array_like, shape (k,), optional
            Material coordinates; default the stations.

        Returns
        -------
        ndarray, shape (k, 3)
        """
        if x1 is None:
            x1, shapes = self.stations, self.axis_shapes
        else:
            x1 = np.asarray(x1, dtype=float)
            shapes = axis_rows(self.basis, x1)
        ubar = np.zeros((len(x1), 3))
        ubar[:, 0] = x1 - 1.0
        return position + (ubar + shapes @ q) @ rotation.T

    def point_force(self, rotation: np.ndarray, q: np.ndarray, local_position: np.ndarray, shape: np.ndarray,
                    force: np.ndarray) -> np.ndarray:
        """Generalized forces of a global force at a material point: ``(F, ubar x R^T F, S^T R^T F)``.

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        local_position : ndarray, shape (3,)
            ``ubar0`` of the point.
        shape : ndarray, shape (3, m)
            ``S`` of the point.
        force : ndarray, shape (3,)

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        local = rotation.T @ force
        ubar = local_position + shape @ q
        return np.concatenate([force, np.cross(ubar, local), shape.T @ local])

    def linear_momentum(self, rotation: np.ndarray, q: np.ndarray, nu: np.ndarray) -> np.ndarray:
        """Total linear momentum of the cloud.

        Parameters
        ----------
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        ndarray, shape (3,)
        """
        return self.point_mass @ self.point_velocities(rotation, q, nu)

    def angular_momentum(self, position: np.ndarray, rotation: np.ndarray, q: np.ndarray, nu: np.ndarray,
                         about=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Angular momentum of the cloud about the global point ``about``.

        Parameters
        ----------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)
        about : array_like, shape (3,)

        Returns
        -------
        ndarray, shape (3,)
        """
        r = self.point_positions(position, rotation, q) - np.asarray(about, dtype=float)
        return self.point_mass @ np.cross(r, self.point_velocities(rotation, q, nu))


def make_spatial_body(beam: SpatialBeamParameters, n_modes: int | SpatialBasis, *,
                      n_stations: int | None = None) -> SpatialBody:
    """Build the discrete spatial body of ``beam`` on a basis.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n_modes : int or SpatialBasis
        Modes per field of the free-free basis (>= 1), or a spatial basis built for ``beam``.
    n_stations : int, optional
        Gauss-Lobatto stations (>= 3); default the basis' ``default_station_count()``.

    Returns
    -------
    SpatialBody
    """
    instance("beam", beam, SpatialBeamParameters)
    if isinstance(n_modes, SpatialBasis):
        if not n_modes.matches(beam):
            raise ParameterError("the spatial basis was built for another beam (its alphas or torsion numbers "
                                 "differ); build it for this beam")
        basis = n_modes
    else:
        from .modes import FreeFree
        basis = build_spatial_basis(beam, integer("n_modes", n_modes, 1), FreeFree())
    n_st = basis.default_station_count() if n_stations is None else integer("n_stations", n_stations, 3, 100_000)
    return assemble_spatial_body(beam, basis, n_st)


def assemble_spatial_body(beam: SpatialBeamParameters, basis: SpatialBasis, n_stations: int) -> SpatialBody:
    """The body of checked arguments, refused when its FFRF mass matrix is singular.

    Parameters
    ----------
    beam : SpatialBeamParameters
    basis : SpatialBasis
    n_stations : int

    Returns
    -------
    SpatialBody
    """
    body = _point_cloud(beam, basis, n_stations)
    condition = np.linalg.cond(body.mass_matrix(np.eye(3), np.zeros(body.n_elastic)))
    if not condition < _MAX_MASS_CONDITION:
        raise ParameterError(f"the basis makes the spatial FFRF mass matrix singular (condition number "
                             f"{condition:.3g} with {n_stations} stations): its fields repeat a rigid motion or "
                             f"each other, or the stations are too few for its fields")
    return body


def _point_cloud(beam: SpatialBeamParameters, basis: SpatialBasis, n_st: int) -> SpatialBody:
    """The four-point cloud, its shape rows and invariants (module docstring)."""
    lay = basis.layout
    x, wts = gauss_lobatto(n_st)
    a, b = np.sqrt(2.0 * beam.alpha2), np.sqrt(2.0 * beam.alpha3)
    axis = axis_rows(basis, x)
    psi2, psi3, phi = basis.field("psi2", x), basis.field("psi3", x), basis.field("phi", x)
    offsets = [(-a, 0.0), (a, 0.0), (0.0, -b), (0.0, b)]
    x2 = np.concatenate([np.full(n_st, o[0]) for o in offsets])
    x3 = np.concatenate([np.full(n_st, o[1]) for o in offsets])
    u0 = np.column_stack([np.tile(x - 1.0, 4), x2, x3])
    pm = 0.25 * np.tile(wts, 4)
    shapes = np.tile(axis, (4, 1, 1))
    tile = lambda f: np.tile(f, (4, 1))      # noqa: E731
    shapes[:, 0, lay.slice("psi2")] -= x2[:, None] * tile(psi2)
    shapes[:, 0, lay.slice("psi3")] -= x3[:, None] * tile(psi3)
    shapes[:, 1, lay.slice("phi")] -= x3[:, None] * tile(phi)
    shapes[:, 2, lay.slice("phi")] += x2[:, None] * tile(phi)
    weighted = pm[:, None, None] * shapes
    mff = np.einsum("pim,pik->mk", weighted, shapes)
    products = np.einsum("pik,pjl->ijkl", weighted, shapes)
    head = np.array([1.0])
    return SpatialBody(
        beam=beam, basis=basis, layout=lay, stations=x, weights=wts, section_offsets=(float(a), float(b)),
        point_mass=pm, local_positions=u0, shapes=shapes, axis_shapes=axis,
        section_rotations=section_rotation_rows(basis, x), head_shape=axis_rows(basis, head)[0],
        head_rotation=section_rotation_rows(basis, head)[0], stiffness=basis.reduced_stiffness(),
        mass=float(pm.sum()), first_moment=pm @ u0, shape_sum=weighted.sum(axis=0), modal_mass=0.5 * (mff + mff.T),
        second_moment=np.einsum("p,pi,pj->ij", pm, u0, u0), shape_moment=np.einsum("pik,pj->ijk", weighted, u0),
        shape_products=products)
