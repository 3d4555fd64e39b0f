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
