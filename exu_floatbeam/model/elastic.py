"""The elastic-force protocol: the body's elastic generalized forces on the amplitudes q.

The paper's model is linear elasticity in the floating frame: the strain
energy ``U = 1/2 q^T Kbar q`` and the force ``-Kbar q``
(:class:`LinearElasticity`). Another law (for example forces from the exact
beam strains of the body-frame fields) is an :class:`ElasticLaw` whose
:meth:`~ElasticLaw.bind` returns an :class:`ElasticForce` for a body; both
engines take it: the standalone solver adds ``force(q)``, the Exudyn engine puts
the linear part ``stiffness`` into the FFRF object's reduced stiffness and the
rest ``force(q) + stiffness q`` into the object's force user function.
"""

from __future__ import annotations

import abc
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .quadrature import piecewise_gauss_legendre
from .variants import Variant

if TYPE_CHECKING:
    from .body import FloatingBody


class ElasticForce(abc.ABC):
    """Elastic generalized forces of one body (what a bound :class:`ElasticLaw` provides).

    Attributes
    ----------
    stiffness : ndarray, shape (m, m)
        The tangent stiffness at q = 0 (the paper's Kbar for a consistent law).
    linear : bool
        True when ``force(q) = -stiffness q`` exactly (the quasi-static solve then needs one LU factor).
    """

    stiffness: np.ndarray
    linear: bool = False

    @abc.abstractmethod
    def force(self, q: np.ndarray) -> np.ndarray:
        """``-dU/dq`` at the amplitudes ``q``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """

    @abc.abstractmethod
    def energy(self, q: np.ndarray) -> float:
        """Strain energy ``U(q)``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        float
        """

    def nonlinear_part(self, q: np.ndarray) -> np.ndarray:
        """``force(q) + stiffness q``: what a law adds to the linear ``-stiffness q``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        return self.force(q) + self.stiffness @ q


class LinearElasticForce(ElasticForce):
    """``U = 1/2 q^T K q``, force ``-K q``.

    Parameters
    ----------
    stiffness : ndarray, shape (m, m)
        Symmetric positive semi-definite.
    """

    linear = True

    def __init__(self, stiffness: np.ndarray):
        self.stiffness = np.asarray(stiffness, dtype=float)

    def force(self, q: np.ndarray) -> np.ndarray:
        """``-K q``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        return -(self.stiffness @ q)

    def energy(self, q: np.ndarray) -> float:
        """``1/2 q^T K q``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        float
        """
        return 0.5 * float(q @ self.stiffness @ q)

    def nonlinear_part(self, q: np.ndarray) -> np.ndarray:
        """Zero: the law is linear.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        return np.zeros_like(q)


class ElasticLaw(Variant):
    """The elastic law a Scenario names (``Scenario(elastic=...)``); :meth:`bind` makes its forces for a body.

    Attributes
    ----------
    linear : bool
        The bound forces are exactly ``-stiffness q``.
    """

    _registry: ClassVar[dict] = {}
    linear: ClassVar[bool] = False

    @abc.abstractmethod
    def bind(self, body: FloatingBody) -> ElasticForce:
        """The law's elastic forces for ``body`` (its basis, beam and stiffness).

        Parameters
        ----------
        body : FloatingBody

        Returns
        -------
        ElasticForce
        """


class LinearElasticity(ElasticLaw):
    """The paper's linear elasticity in the floating frame: ``-Kbar q`` with the basis' reduced stiffness."""

    name = "linear"
    linear = True

    def bind(self, body: FloatingBody) -> ElasticForce:
        """``LinearElasticForce(body.stiffness)``.

        Parameters
        ----------
        body : FloatingBody

        Returns
        -------
        LinearElasticForce
        """
        return LinearElasticForce(body.stiffness)


def strain_points(n_modes: int) -> int:
    """Gauss-Legendre points of the exact-strain energy per piece: ``16 + 4 n_modes``.

    The fewest that integrate the elastic forces of the free-free, attachment and Krylov bases (n = 1-12) at 3 %
    strains to the round-off of the fields' evaluation (1e-10 of the largest force or better, against 400
    points; bench/bench_accuracy.py ``--quadrature``); the former ``64 + 16 n_modes`` cost four times the work of
    the right-hand side's quadrature for no change in the forces.

    Parameters
    ----------
    n_modes : int

    Returns
    -------
    int
    """
    return 16 + 4 * n_modes


class ExactStrainForce(ElasticForce):
    """Elastic forces from the exact (Reissner) strains of the body-frame fields.

    With the axis point ``(X1 - 1 + u, w)`` and the section angle ``psi`` in the
    body frame (both exact in the FFRF kinematics) the strains are
    ``eps = (1 + u') cos psi + w' sin psi - 1``, ``gamma = w' cos psi - (1 + u') sin psi``,
    ``kappa = psi'`` and ``U = 1/2 int (alpha1 eps^2 + gamma^2 + alpha1 alpha2 kappa^2) dX1``
    (Gauss-Legendre quadrature). An axial force then stiffens or softens bending
    (geometric stiffening), which ``Kbar``, the linearization of U at q = 0, leaves out.

    Parameters
    ----------
    body : FloatingBody
    n_quadrature : int, optional
        Gauss-Legendre points on each piece between the basis' kinks; default :func:`strain_points`.
    """

    def __init__(self, body: FloatingBody, n_quadrature: int | None = None):
        b = body.basis
        x, self.wq = piecewise_gauss_legendre(n_quadrature or strain_points(b.n_modes), b.kinks())
        self.du, self.dw, self.p, self.dp = b.u(x, 1), b.w(x, 1), b.psi(x), b.psi(x, 1)
        self.layout, self.a1, self.a2 = body.layout, body.beam.alpha1, body.beam.alpha2
        self.stiffness = body.stiffness

    def strains(self, q: np.ndarray):
        """The strains at the quadrature points.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        eps, gamma, kappa, cos_psi, sin_psi : ndarray, shape (n_quadrature,)
        """
        lay = self.layout
        du, dw = self.du @ q[lay.u], self.dw @ q[lay.w]
        p, dp = self.p @ q[lay.psi], self.dp @ q[lay.psi]
        c, s = np.cos(p), np.sin(p)
        return (1.0 + du) * c + dw * s - 1.0, dw * c - (1.0 + du) * s, dp, c, s

    def energy(self, q: np.ndarray) -> float:
        """``U(q)`` from the exact strains.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        float
        """
        eps, gamma, kappa, _, _ = self.strains(q)
        return 0.5 * float(self.wq @ (self.a1 * eps ** 2 + gamma ** 2 + self.a1 * self.a2 * kappa ** 2))

    def force(self, q: np.ndarray) -> np.ndarray:
        """``-dU/dq``.

        Parameters
        ----------
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (m,)
        """
        eps, gamma, kappa, c, s = self.strains(q)
        a1, wq = self.a1, self.wq
        # d eps / d(u', w', psi) = (c, s, gamma), d gamma / d(u', w', psi) = (-s, c, -(1 + eps))
        return -np.concatenate([(wq * (a1 * eps * c - gamma * s)) @ self.du,
                                (wq * (a1 * eps * s + gamma * c)) @ self.dw,
                                (wq * (a1 * eps * gamma - gamma * (1.0 + eps))) @ self.p
                                + (wq * (a1 * self.a2 * kappa)) @ self.dp])


class ExactStrain(ElasticLaw):
    """``elastic="exact_strain"``: the elastic forces of the exact strains of the fields (:class:`ExactStrainForce`)."""

    name = "exact_strain"

    def bind(self, body: FloatingBody) -> ElasticForce:
        """:class:`ExactStrainForce` of ``body``.

        Parameters
        ----------
        body : FloatingBody

        Returns
        -------
        ExactStrainForce
        """
        return ExactStrainForce(body)
