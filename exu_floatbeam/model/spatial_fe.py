"""Finite-element check of the spatial beam's free-free frequencies: axial, torsion and both bending planes.

Independent of the analytic modes (:mod:`~exu_floatbeam.model.spatial_modes`): a three-dimensional two-node
Timoshenko element with six degrees of freedom per node, ``(u, w2, w3, t1, t2, t3)`` (displacements along e1,
e2, e3 and small rotations about them), in the paper's units:

    strain energy   1/2 int [alpha1 u'^2 + (w2' - t3)^2 + (w3' + t2)^2
                             + alpha_t t1'^2 + alpha1 alpha3 t2'^2 + alpha1 alpha2 t3'^2] dX
    kinetic energy  1/2 int [u_t^2 + w2_t^2 + w3_t^2 + (alpha2 + alpha3) t1_t^2 + alpha3 t2_t^2 + alpha2 t3_t^2] dX

linear shape functions, the shear strains at the element midpoint (one-point rule, no shear locking), the
rest integrated exactly, consistent mass. The assembled 3D matrices of a doubly symmetric section do not couple
the four families ``(u)``, ``(t1)``, ``(w2, t3)``, ``(w3, t2)`` (checked: their cross blocks vanish), so each
family's frequencies are the eigenvalues of its own block, extrapolated over three meshes like the planar
check (:mod:`~exu_floatbeam.model.fe`, whose eigen-solution and Richardson steps serve here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import instance, integer
from ..errors import ParameterError, SolverError
from .fe import FEMatrices, _frequencies, _matrices
from .spatial_beam import SpatialBeamParameters

# the degrees of freedom of each family at a node, and its rigid modes
_FAMILIES = {"axial": ((0,), 1), "torsion": ((3,), 1), "bending_2": ((1, 5), 2), "bending_3": ((2, 4), 2)}


@dataclass(frozen=True)
class SpatialFrequencies:
    """Free-free elastic frequencies of the four families, each shape (n,), units 1/t_bar.

    Attributes
    ----------
    axial, torsion, bending_2, bending_3 : ndarray, shape (n,)
        Axial, torsional, bending in the e1-e2 plane and bending in the e1-e3 plane.
    """

    axial: np.ndarray
    torsion: np.ndarray
    bending_2: np.ndarray
    bending_3: np.ndarray


def spatial_fe_matrices(beam: SpatialBeamParameters, n_elements: int) -> FEMatrices:
    """The assembled free-free 3D Timoshenko matrices (module docstring), six dofs per node.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n_elements : int
        Equal two-node elements (>= 8).

    Returns
    -------
    FEMatrices
        Dofs interleaved per node ``(u, w2, w3, t1, t2, t3)``.
    """
    instance("beam", beam, SpatialBeamParameters)
    return _assemble(beam, integer("n_elements", n_elements, 8))


def _assemble(beam: SpatialBeamParameters, n_elements: int) -> FEMatrices:
    h = 1.0 / n_elements
    a1, a2, a3, at = beam.alpha1, beam.alpha2, beam.alpha3, beam.torsional_stiffness
    rows = []                            # element dofs: node 1 (0..5), node 2 (6..11)

    def _row(weight, entries):
        r = np.zeros(12)
        for index, value in entries:
            r[index] = value
        rows.append(np.sqrt(weight * h) * r)

    _row(a1, [(0, -1.0 / h), (6, 1.0 / h)])                                     # u'
    _row(1.0, [(1, -1.0 / h), (7, 1.0 / h), (5, -0.5), (11, -0.5)])            # w2' - t3 at the midpoint
    _row(1.0, [(2, -1.0 / h), (8, 1.0 / h), (4, 0.5), (10, 0.5)])              # w3' + t2 at the midpoint
    _row(at, [(3, -1.0 / h), (9, 1.0 / h)])                                     # t1'
    _row(a1 * a3, [(4, -1.0 / h), (10, 1.0 / h)])                               # t2'
    _row(a1 * a2, [(5, -1.0 / h), (11, 1.0 / h)])                               # t3'
    lin = h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    mass = np.zeros((12, 12))
    for dof, inertia in enumerate((1.0, 1.0, 1.0, a2 + a3, a3, a2)):
        mass[np.ix_([dof, dof + 6], [dof, dof + 6])] = inertia * lin
    return _matrices(np.array(rows), mass, n_elements, 6)


def _family(beam: SpatialBeamParameters, name: str, n_elements: int) -> FEMatrices:
    """The block of one family of the assembled matrices, its cross blocks checked to vanish."""
    mats = _assemble(beam, n_elements)
    dofs, _ = _FAMILIES[name]
    n_nodes = n_elements + 1
    cols = (6 * np.arange(n_nodes)[:, None] + np.array(dofs)[None, :]).ravel()
    others = np.setdiff1d(np.arange(6 * n_nodes), cols)
    for what, matrix in (("stiffness", mats.stiffness), ("mass", mats.mass)):
        cross = matrix[cols][:, others]
        if cross.count_nonzero() and abs(cross).max() > 1e-14 * abs(matrix).max():
            raise SolverError(f"the 3D element's {what} couples the {name} family to the others")
    return FEMatrices(stiffness=mats.stiffness[cols][:, cols].tocsr(), mass=mats.mass[cols][:, cols].tocsr(),
                      nodes=mats.nodes, dofs_per_node=len(dofs), strain=mats.strain[:, cols].tocsr())


def spatial_fe_frequencies(beam: SpatialBeamParameters, n: int, *, n_elements: int = 400,
                           extrapolate: bool = True) -> SpatialFrequencies:
    """The first ``n`` elastic free-free frequencies of each family by the 3D finite elements.

    Parameters
    ----------
    beam : SpatialBeamParameters
    n : int
        Frequencies per family (>= 1).
    n_elements : int
        Elements of the coarsest mesh (>= 8); with ``extrapolate`` also 2x and 4x.
    extrapolate : bool
        Richardson-extrapolate omega^2 over the three meshes (as :func:`~exu_floatbeam.fe_bending_frequencies`).

    Returns
    -------
    SpatialFrequencies
    """
    instance("beam", beam, SpatialBeamParameters)
    n, n_elements = integer("n", n, 1), integer("n_elements", n_elements, 8)
    if not isinstance(extrapolate, bool):
        raise ParameterError(f"extrapolate must be True or False, got {extrapolate!r}")
    out = {}
    for name, (dofs, n_rigid) in _FAMILIES.items():
        out[name] = _frequencies(lambda n_el, name=name: _family(beam, name, n_el), len(dofs), n_rigid, n,
                                 n_elements, extrapolate)
    return SpatialFrequencies(**out)
