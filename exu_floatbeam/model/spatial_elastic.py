"""Elastic forces of the spatial body: the linear law and the exact (Reissner-Simo) strains of the fields.

``elastic="linear"``: ``U = 1/2 q^T Kbar q`` with the spatial Kbar (:mod:`~exu_floatbeam.model.spatial_basis`).

``elastic="exact_strain"``: the strains of the geometrically exact (Reissner-Simo) beam of the body-frame
fields. The deformed axis has the tangent ``r' = (1 + u', w2', w3')`` and the section the rotation
``Lambda = exp([theta]x)``, ``theta = (phi, -psi3, psi2)`` (exact in the FFRF kinematics, where the fields are
relative to the frame); the material strains are

    Gamma = Lambda^T r' - e1,      K = T(-theta) theta'      ([K]x = Lambda^T Lambda'),

``T`` the tangent operator of :mod:`~exu_floatbeam.model.rotations`, and the energy
``U = 1/2 int (Gamma . C_G Gamma + K . C_K K) dX1`` with ``C_G = diag(alpha1, 1, 1)`` (axial, the two shears)
and ``C_K = diag(alpha_t, alpha1 alpha3, alpha1 alpha2)`` (twist, the two bending planes), by Gauss-Legendre
quadrature. Its linearization at q = 0 is Kbar; in the e1-e2 plane it is the planar law
(:class:`~exu_floatbeam.model.elastic.ExactStrainForce`). The gradient, with ``F_G = C_G Gamma``,
``F_K = C_K K``, ``v = theta x theta'``:

    dU/dr'     = Lambda F_G
    dU/dtheta' = T(theta) F_K
    dU/dtheta  = T(-theta) ((Lambda F_G) x r') - c1 theta' x F_K + c2 (v x F_K + theta' x (F_K x theta))
                 + (d2 F_K . (theta x v) - d1 F_K . v) theta.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .elastic import ElasticForce, ElasticLaw, LinearElasticForce, strain_points
from .quadrature import piecewise_gauss_legendre
from .rotations import exp_so3, left_jacobian, tangent_coefficients
from .spatial_basis import FIELDS
from .spatial_body import SpatialBody


class SpatialExactStrainForce(ElasticForce):
    """Elastic forces of the exact strains of the spatial fields (module docstring).

    Parameters
    ----------
    body : SpatialBody
    n_quadrature : int, optional
        Gauss-Legendre points on each piece between the basis' kinks (default: the planar law's
        :func:`~exu_floatbeam.model.elastic.strain_points`, so that on a planar motion the two laws are the same
        quadrature).
    """

    def __init__(self, body: SpatialBody, n_quadrature: int | None = None):
        basis, lay = body.basis, body.layout
        x, self.wq = piecewise_gauss_legendre(n_quadrature or strain_points(basis.n_modes), basis.kinks())
        self.layout, self.stiffness = lay, body.stiffness
        self.fields = {name: (basis.field(name, x), basis.field(name, x, 1)) for name in FIELDS}
        beam = body.beam
        self.c_gamma = np.array([beam.alpha1, 1.0, 1.0])
        self.c_kappa = np.array([beam.torsional_stiffness, beam.alpha1 * beam.alpha3, beam.alpha1 * beam.alpha2])

    def _values(self, q: np.ndarray):
        """``r'``, ``theta``, ``theta'`` at the quadrature points, each (K, 3)."""
        lay, f = self.layout, self.fields

        def _field(name, k):
            return f[name][k] @ q[lay.slice(name)]

        r1 = np.column_stack([1.0 + _field("u", 1), _field("w2", 1), _field("w3", 1)])
        theta = np.column_stack([_field("phi", 0), -_field("psi3", 0), _field("psi2", 0)])
        theta1 = np.column_stack([_field("phi", 1), -_field("psi3", 1), _field("psi2", 1)])
        return r1, theta, theta1

    def strains(self, q: np.ndarray):
        """The material strains at the quadrature points.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        gamma : ndarray, shape (K, 3)
            ``Lambda^T r' - e1``: axial strain and the two shear strains.
        kappa : ndarray, shape (K, 3)
            Twist and the two curvatures.
        """
        r1, theta, theta1 = self._values(q)
        lam = exp_so3(theta)
        gamma = np.einsum("kji,kj->ki", lam, r1)
        gamma[:, 0] -= 1.0
        _, c1, c2, _, _ = tangent_coefficients(np.linalg.norm(theta, axis=1))
        v = np.cross(theta, theta1)
        kappa = theta1 - c1[:, None] * v + c2[:, None] * np.cross(theta, v)
        return gamma, kappa

    def energy(self, q: np.ndarray) -> float:
        """``U(q)``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        float
        """
        gamma, kappa = self.strains(q)
        return 0.5 * float(self.wq @ (gamma ** 2 @ self.c_gamma + kappa ** 2 @ self.c_kappa))

    def force(self, q: np.ndarray) -> np.ndarray:
        """``-dU/dq``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        r1, theta, theta1 = self._values(q)
        lam = exp_so3(theta)
        gamma = np.einsum("kji,kj->ki", lam, r1)
        gamma[:, 0] -= 1.0
        _, c1, c2, d1, d2 = tangent_coefficients(np.linalg.norm(theta, axis=1))
        v = np.cross(theta, theta1)
        kappa = theta1 - c1[:, None] * v + c2[:, None] * np.cross(theta, v)
        f_gamma = gamma * self.c_gamma
        f_kappa = kappa * self.c_kappa
        spatial_force = np.einsum("kij,kj->ki", lam, f_gamma)                    # Lambda F_G
        jac = left_jacobian(theta)
        d_r1 = spatial_force
        d_theta1 = np.einsum("kij,kj->ki", jac, f_kappa)                           # T(theta) F_K
        d_theta = (np.einsum("kji,kj->ki", jac, np.cross(spatial_force, r1))       # T(-theta) ((Lambda F_G) x r')
                   - c1[:, None] * np.cross(theta1, f_kappa)
                   + c2[:, None] * (np.cross(v, f_kappa) + np.cross(theta1, np.cross(f_kappa, theta)))
                   + (d2 * np.sum(f_kappa * np.cross(theta, v), axis=1) - d1 * np.sum(f_kappa * v, axis=1))[:, None]
                   * theta)
        return -self._to_amplitudes(d_r1, d_theta, d_theta1)

    def _to_amplitudes(self, d_r1, d_theta, d_theta1) -> np.ndarray:
        """The chain rule from the point values' gradients to the amplitudes."""
        lay, f, wq = self.layout, self.fields, self.wq
        out = np.zeros(lay.size)
        out[lay.slice("u")] = (wq * d_r1[:, 0]) @ f["u"][1]
        out[lay.slice("w2")] = (wq * d_r1[:, 1]) @ f["w2"][1]
        out[lay.slice("w3")] = (wq * d_r1[:, 2]) @ f["w3"][1]
        out[lay.slice("phi")] = (wq * d_theta[:, 0]) @ f["phi"][0] + (wq * d_theta1[:, 0]) @ f["phi"][1]
        out[lay.slice("psi3")] = -((wq * d_theta[:, 1]) @ f["psi3"][0] + (wq * d_theta1[:, 1]) @ f["psi3"][1])
        out[lay.slice("psi2")] = (wq * d_theta[:, 2]) @ f["psi2"][0] + (wq * d_theta1[:, 2]) @ f["psi2"][1]
        return out


def bind_spatial_elastic(law: ElasticLaw, body: SpatialBody) -> ElasticForce:
    """The elastic forces of a law for the spatial body: ``"linear"`` (Kbar) or ``"exact_strain"``.

    Parameters
    ----------
    law : ElasticLaw
        The Scenario's elastic law (the planar family's variant names).
    body : SpatialBody

    Returns
    -------
    ElasticForce
    """
    if law.name == "linear":
        return LinearElasticForce(body.stiffness)
    if law.name == "exact_strain":
        return SpatialExactStrainForce(body)
    raise ParameterError(f"the spatial model has the elastic laws 'linear' and 'exact_strain', got "
                         f"elastic={law.name!r}")
