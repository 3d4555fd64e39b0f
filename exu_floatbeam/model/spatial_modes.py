"""Free-free modes of the spatial Timoshenko beam: axial, torsion and the bending of both planes.

In the paper's units the linear free-free problem of the doubly symmetric beam splits into four families
(:mod:`~exu_floatbeam.model.spatial_basis` states the fields and the energy):

* axial, ``u_tt = alpha1 u''``: ``u_k = sqrt(2) cos(k pi X1)``, ``omega_k = k pi sqrt(alpha1)``;
* torsion, ``alpha_p phi_tt = alpha_t phi''`` (``alpha_p = alpha2 + alpha3``, ``phi' = 0`` at the free ends):
  ``phi_k = sqrt(2 / alpha_p) cos(k pi X1)`` (``int alpha_p phi_i phi_j = delta_ij``),
  ``omega_k = k pi sqrt(alpha_t / alpha_p)``;
* bending in the e1-e2 plane, ``(w2, psi2)``: the planar beam's modes with ``alpha2``
  (:mod:`~exu_floatbeam.model.modes`, both wave-number regimes);
* bending in the e1-e3 plane, ``(w3, psi3)``: the planar beam's modes with ``alpha3``.

Six rigid motions (three translations, three rotations) are excluded: they are the floating frame's.
:func:`~exu_floatbeam.model.spatial_fe.spatial_fe_frequencies` checks all four families with a 3D finite
element model.
"""

from __future__ import annotations

import numpy as np

from .._validate import instance, integer
from .modes import axial_frequencies, bending_frequencies
from .spatial_basis import SpatialBasis, build_spatial_basis
from .spatial_beam import SpatialBeamParameters
from .spatial_fe import SpatialFrequencies


def torsional_frequencies(beam: SpatialBeamParameters, n: int) -> np.ndarray:
    """The first ``n`` free-free torsional frequencies ``k pi sqrt(alpha_t / alpha_p)``, units 1/t_bar.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n : int
        How many (>= 1).

    Returns
    -------
    ndarray, shape (n,)
    """
    instance("beam", beam, SpatialBeamParameters)
    n = integer("n", n, 1)
    return np.arange(1, n + 1) * np.pi * beam.torsion_frequency_scale


def spatial_frequencies(beam: SpatialBeamParameters, n: int) -> SpatialFrequencies:
    """The first ``n`` free-free frequencies of each family (module docstring), analytic.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n : int
        Frequencies per family (>= 1).

    Returns
    -------
    SpatialFrequencies
    """
    instance("beam", beam, SpatialBeamParameters)
    n = integer("n", n, 1)
    return SpatialFrequencies(axial=axial_frequencies(beam.planar, n), torsion=torsional_frequencies(beam, n),
                              bending_2=bending_frequencies(beam.plane(2), n),
                              bending_3=bending_frequencies(beam.plane(3), n))


def spatial_modal_basis(beam: SpatialBeamParameters, n_modes: int) -> SpatialBasis:
    """The first ``n_modes`` free-free modes of each of the four families as a spatial basis.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n_modes : int
        Modes per field (>= 1).

    Returns
    -------
    SpatialBasis
        Layout ``(n, n, n, n, n, n)``: u, w2, psi2, w3, psi3, phi.
    """
    from .modes import FreeFree
    instance("beam", beam, SpatialBeamParameters)
    return build_spatial_basis(beam, integer("n_modes", n_modes, 1), FreeFree())
