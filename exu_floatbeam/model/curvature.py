"""The free-free modes plus one constant-curvature field (``basis="curvature"``).

Every free-free mode has zero curvature ``psi'`` at both free ends, so a body
that should lie on a curved substrate with a bending moment along it (the
curvature feedforward, :mod:`~exu_floatbeam.model.conform`) is reached only
slowly as n grows. This basis adds the pure-bending field of uniform curvature
``S``, one to the w-fields and one to the psi-fields (their amplitudes are
separate, like the modes' b and c):

    w = S (X1^2 - X1 + 1/6) / 2,    psi = S (X1 - 1/2),    S = 12 sqrt(5),

shear-free (``w' - psi = 0``), of curvature ``psi' = S``, mass-orthogonal to the
rigid motions (``int w = 0`` and ``int w (X1 - 1) + alpha2 int psi = 0``), and
normalized by ``int w^2 = 1``. Layout (:class:`~exu_floatbeam.model.basis.FieldLayout`):
``n`` axial modes, ``n + 1`` w-fields and ``n + 1`` psi-fields, the extra field
last in each.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .._validate import integer
from .basis import Basis, BasisFamily, FieldLayout, check_derivative, check_stations
from .modes import modal_basis

if TYPE_CHECKING:
    from ..parameters import BeamParameters

SCALE = 12.0 * math.sqrt(5.0)      # S: int_0^1 w^2 dX1 = S^2 / 720 = 1


def curvature_w(x: np.ndarray, derivative: int = 0) -> np.ndarray:
    """The constant-curvature field's w part (or an X1-derivative).

    Parameters
    ----------
    x : ndarray, shape (m,)
        Material coordinates X1.
    derivative : {0, 1, 2}

    Returns
    -------
    ndarray, shape (m,)
    """
    if derivative == 0:
        return 0.5 * SCALE * (x * x - x + 1.0 / 6.0)
    if derivative == 1:
        return SCALE * (x - 0.5)
    return np.full_like(x, SCALE)


def curvature_psi(x: np.ndarray, derivative: int = 0) -> np.ndarray:
    """The constant-curvature field's psi part (or an X1-derivative).

    Parameters
    ----------
    x : ndarray, shape (m,)
        Material coordinates X1.
    derivative : {0, 1, 2}

    Returns
    -------
    ndarray, shape (m,)
    """
    if derivative == 0:
        return SCALE * (x - 0.5)
    if derivative == 1:
        return np.full_like(x, SCALE)
    return np.zeros_like(x)


class CurvatureBasis(Basis):
    """The free-free modes of a beam plus the constant-curvature field (module docstring).

    Parameters
    ----------
    beam : BeamParameters
    n_modes : int
        Free-free modes per field (>= 1).
    """

    def __init__(self, beam: BeamParameters, n_modes: int):
        self.n_modes = integer("n_modes", n_modes, 1)
        self.alpha1, self.alpha2 = beam.alpha1, beam.alpha2
        self.modes = modal_basis(beam, self.n_modes)
        self.layout = FieldLayout(self.n_modes, self.n_modes + 1, self.n_modes + 1)

    def u(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.u` (the free-free axial modes)."""
        return self.modes.u(check_stations(x), check_derivative(derivative))

    def w(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.w` (the modes' w parts, then the curvature field's)."""
        x, d = check_stations(x), check_derivative(derivative)
        return np.column_stack([self.modes.w(x, d), curvature_w(x, d)])

    def psi(self, x, derivative: int = 0) -> np.ndarray:
        """See :meth:`Basis.psi` (the modes' psi parts, then the curvature field's)."""
        x, d = check_stations(x), check_derivative(derivative)
        return np.column_stack([self.modes.psi(x, d), curvature_psi(x, d)])


class Curvature(BasisFamily):
    """``basis="curvature"``: the free-free modes plus one constant-curvature field per bending field."""

    name = "curvature"

    def build(self, beam: BeamParameters, n_modes: int) -> CurvatureBasis:
        """The basis for ``beam``.

        Parameters
        ----------
        beam : BeamParameters
        n_modes : int

        Returns
        -------
        CurvatureBasis
        """
        return CurvatureBasis(beam, n_modes)
