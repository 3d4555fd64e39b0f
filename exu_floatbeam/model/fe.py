"""Finite-element check of the free-free Timoshenko beam and bar frequencies.

Independent of the analytic frequency code; used to cross-check it.

Nondimensional governing equations on 0 <= X <= 1 (length 1, mass per length 1,
axial stiffness alpha1, shear stiffness 1, bending stiffness alpha1*alpha2,
rotary inertia alpha2)::

    u_tt = alpha1 u''                                           (axial)
    w_tt = (w' - psi)'                                          (transverse)
    alpha2 psi_tt = alpha1 alpha2 psi'' + (w' - psi)            (rotation)

with free ends u' = 0, w' - psi = 0, psi' = 0 at X = 0 and X = 1.  Frequencies
omega are in units of 1/t_bar (the time scale of these equations).

Discretisation: uniform mesh of two-node linear elements, consistent mass,
exact integration of the bending energy alpha1*alpha2*psi'^2 and one-point
(midpoint) integration of the shear energy (w' - psi)^2, which avoids shear
locking.  The generalized eigenproblem K x = omega^2 M x is solved with
``scipy.sparse.linalg.eigsh`` in shift-invert mode, followed by a Rayleigh-Ritz
step on the computed eigenvectors with the strain energy evaluated element by
element (keeps ~1e-15 relative accuracy for slender beams).  The discrete eigenvalues
of these symmetric elements on a uniform mesh have the error expansion
lambda_h = lambda + c2 h^2 + c4 h^4 + O(h^6), which Richardson extrapolation
over the meshes N, 2N, 4N exploits.

The rigid-body modes (one for the bar; transverse translation and rotation for
the beam) have omega = 0 and are dropped; only elastic frequencies are returned.
"""
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from .._validate import integer as check_int
from .._validate import positive as check_positive
from ..errors import ParameterError, SolverError

__all__ = ["FEMatrices", "fe_bending_matrices", "fe_bending_frequencies",
           "fe_axial_frequencies"]

_N_RIGID_AXIAL = 1
_N_RIGID_BENDING = 2
_MARGIN = 2          # extra eigenpairs computed beyond the requested ones
_ZERO_TOL = 1e-8     # |rigid eigenvalue| <= _ZERO_TOL * first elastic one
_DENSE_MAX_DOF = 200  # below this size the eigenproblem is solved densely
_SIGMA_MESH = 32     # elements of the coarse mesh that sets the shift and scale


@dataclass(frozen=True)
class FEMatrices:
    """Assembled finite-element matrices on a uniform mesh.

    Attributes
    ----------
    stiffness : scipy.sparse.csr_matrix, shape (n_dof, n_dof)
        Stiffness matrix K, nondimensional.  Symmetric positive semi-definite;
        its null space is spanned by the rigid-body modes.
    mass : scipy.sparse.csr_matrix, shape (n_dof, n_dof)
        Consistent mass matrix M, nondimensional, symmetric positive definite.
    nodes : ndarray, shape (n_elements + 1,)
        Nodal coordinates X, 0 = X[0] < ... < X[-1] = 1, uniform.
    dofs_per_node : int
        2 for the beam: degrees of freedom interleaved as
        ``[w_0, psi_0, w_1, psi_1, ..., w_N, psi_N]``, i.e. w_i at index 2*i
        and psi_i at index 2*i + 1.  1 for the bar: ``[u_0, ..., u_N]``.
    strain : scipy.sparse.csr_matrix, shape (n_strain, n_dof)
        Quadrature-weighted strain operator B with K = B^T B; for the beam
        rows 2*e and 2*e + 1 are sqrt(h) * gamma_e (midpoint shear strain) and
        sqrt(alpha1*alpha2*h) * kappa_e (curvature) of element e; for the bar
        row e is sqrt(alpha1*h) * u'_e.  Strain energies computed as
        |B x|^2 avoid the cancellation in x^T K x for slender beams.
    """

    stiffness: scipy.sparse.csr_matrix
    mass: scipy.sparse.csr_matrix
    nodes: np.ndarray
    dofs_per_node: int
    strain: scipy.sparse.csr_matrix


def _check_bool(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _chain_operator(block, n_elements, dofs_per_node):
    """Sparse operator from element blocks (shape (r, 2*dpn)) on a chain mesh.

    Element e owns rows r*e ... r*e + r - 1 and the dofs of its two nodes.
    """
    n_r, n_c = block.shape
    rows = n_r * np.arange(n_elements)[:, None, None] + np.arange(n_r)[None, :, None]
    cols = (dofs_per_node * np.arange(n_elements)[:, None, None]
            + np.arange(n_c)[None, None, :])
    rows, cols = np.broadcast_arrays(rows, cols)
    data = np.broadcast_to(block, rows.shape)
    shape = (n_r * n_elements, dofs_per_node * (n_elements + 1))
    op = scipy.sparse.coo_matrix((data.ravel(), (rows.ravel(), cols.ravel())),
                                 shape=shape).tocsr()
    op.eliminate_zeros()
    return op


def _matrices(strain_block, mass_block, n_elements, dofs_per_node):
    """FEMatrices from the element strain rows and the element mass matrix."""
    strain = _chain_operator(strain_block, n_elements, dofs_per_node)
    # gather: global dofs -> stacked element dof vectors, shape (n_el*2*dpn, n_dof)
    gather = _chain_operator(np.eye(mass_block.shape[0]), n_elements, dofs_per_node)
    blocks = scipy.sparse.kron(scipy.sparse.eye(n_elements), mass_block)
    mass = gather.T @ blocks @ gather
    nodes = np.linspace(0.0, 1.0, n_elements + 1)
    nodes.flags.writeable = False
    return FEMatrices(stiffness=(strain.T @ strain).tocsr(), mass=mass.tocsr(),
                      nodes=nodes, dofs_per_node=dofs_per_node, strain=strain)


def _bending_matrices(alpha1, alpha2, n_elements):
    h = 1.0 / n_elements
    # Element dofs [w1, psi1, w2, psi2].  Row 0: midpoint shear strain
    # gamma = (w2 - w1)/h - (psi1 + psi2)/2 with weight h (one-point rule);
    # row 1: curvature (psi2 - psi1)/h, constant, weight alpha1*alpha2*h (exact).
    strain_block = np.array([
        np.sqrt(h) * np.array([-1.0 / h, -0.5, 1.0 / h, -0.5]),
        np.sqrt(alpha1 * alpha2 * h) * np.array([0.0, -1.0 / h, 0.0, 1.0 / h])])
    lin = h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])       # exact int N_i N_j
    mass_block = np.zeros((4, 4))
    mass_block[np.ix_([0, 2], [0, 2])] = lin
    mass_block[np.ix_([1, 3], [1, 3])] = alpha2 * lin
    return _matrices(strain_block, mass_block, n_elements, 2)


def _axial_matrices(alpha1, n_elements):
    h = 1.0 / n_elements
    strain_block = np.sqrt(alpha1 * h) * np.array([[-1.0 / h, 1.0 / h]])
    mass_block = h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    return _matrices(strain_block, mass_block, n_elements, 1)


def fe_bending_matrices(alpha1, alpha2, n_elements):
    """Stiffness and consistent mass of the free-free Timoshenko beam.

    Parameters
    ----------
    alpha1 : float
        Axial-to-shear stiffness ratio, nondimensional, finite and > 0.
    alpha2 : float
        Rotary inertia (1/slenderness^2), nondimensional, finite and > 0.
    n_elements : int
        Number of equal two-node elements, >= 8.

    Returns
    -------
    FEMatrices
        K and M of shape (2*(n_elements+1), 2*(n_elements+1)), dofs
        interleaved ``[w_0, psi_0, ..., w_N, psi_N]``; nodes of shape
        (n_elements + 1,).  Shear energy is integrated with the midpoint rule.

    Raises
    ------
    ParameterError
        If an argument is out of range.
    """
    alpha1 = check_positive("alpha1", alpha1)
    alpha2 = check_positive("alpha2", alpha2)
    n_elements = check_int("n_elements", n_elements, 8)
    return _bending_matrices(alpha1, alpha2, n_elements)


def _smallest_eigenvalues(mats, n_eig, sigma):
    """The n_eig smallest eigenvalues of K x = lambda M x, ascending.

    The eigenvectors from the solver are refined by a Rayleigh-Ritz step with
    the strain energy |B X|^2 computed element by element: the assembled K
    loses ~eps*||K|| absolutely through cancellation, which dominates the
    small bending eigenvalues of slender beams.
    """
    k, m = mats.stiffness, mats.mass
    if k.shape[0] <= _DENSE_MAX_DOF:
        _, x = scipy.linalg.eigh(k.toarray(), m.toarray(),
                                 subset_by_index=(0, n_eig - 1))
    else:
        try:
            _, x = scipy.sparse.linalg.eigsh(k, n_eig, M=m, sigma=sigma, which="LM")
        except scipy.sparse.linalg.ArpackError as err:
            raise SolverError(f"eigsh failed for {k.shape[0]} dofs: {err}") from err
    bx = mats.strain @ x
    return scipy.linalg.eigh(bx.T @ bx, x.T @ (m @ x), eigvals_only=True)


def _reference_eigenvalue(build, n_rigid):
    """First elastic eigenvalue of a coarse mesh (dense solve): sets the shift
    and the scale against which 'zero' rigid-mode eigenvalues are judged."""
    vals = _smallest_eigenvalues(build(_SIGMA_MESH), n_rigid + 1, None)
    return vals[n_rigid]


def _elastic_eigenvalues(mats, n_rigid, n_eig, lam_ref):
    """Elastic eigenvalues omega^2, shape (n_eig,), after dropping rigid modes."""
    # K is singular (rigid modes): shift slightly below zero.
    vals = _smallest_eigenvalues(mats, n_rigid + n_eig, -0.1 * lam_ref)
    rigid, elastic = vals[:n_rigid], vals[n_rigid:]
    if np.any(np.abs(rigid) > _ZERO_TOL * lam_ref) or elastic[0] < 0.5 * lam_ref:
        raise SolverError(
            f"expected exactly {n_rigid} zero (rigid-body) eigenvalues with "
            f"{mats.nodes.size - 1} elements, got {vals[:n_rigid + 1]} (the last "
            f"should be elastic, near {lam_ref:.6g})")
    return elastic


def _frequencies(build, dofs_per_node, n_rigid, n, n_elements, extrapolate):
    n_eig = n + _MARGIN
    n_dof = dofs_per_node * (n_elements + 1)
    if n_rigid + n_eig > n_dof - 1:
        raise ParameterError(
            f"n={n} is too large for n_elements={n_elements} ({n_dof} dofs); "
            f"expected n <= {n_dof - 1 - n_rigid - _MARGIN}")
    lam_ref = _reference_eigenvalue(build, n_rigid)
    factors = (1, 2, 4) if extrapolate else (1,)
    lam = np.array([_elastic_eigenvalues(build(f * n_elements), n_rigid, n_eig, lam_ref)
                    for f in factors])                       # (len(factors), n_eig)
    if not extrapolate:
        return np.sqrt(lam[0, :n])
    # Index matching: each coarse eigenvalue must lie closer to its own index
    # on the finest mesh than half the gap to the neighbouring ones.
    fine = lam[2]
    gap = np.minimum(np.diff(fine, prepend=-np.inf), np.diff(fine, append=np.inf))[:n]
    shift = np.max(np.abs(lam[:2, :n] - fine[:n]), axis=0)
    if np.any(shift >= 0.5 * gap):
        bad = np.flatnonzero(shift >= 0.5 * gap)
        raise SolverError(
            f"modes {bad + 1} move by more than half the gap to a neighbouring "
            f"mode between meshes {n_elements} and {4 * n_elements} elements, so "
            f"matching modes by index is unreliable; increase n_elements")
    # Asymptotic regime: successive differences should shrink by ~4 (h^2).
    d1, d2 = lam[0, :n] - lam[1, :n], lam[1, :n] - lam[2, :n]
    resolved = np.abs(d2) > 1e-11 * fine[:n]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = d1 / d2
    if np.any(resolved & ((ratio < 3.0) | (ratio > 5.5))):
        warnings.warn(f"FE eigenvalues not in the asymptotic h^2 regime for "
                      f"n_elements={n_elements} (difference ratios {ratio}, expected "
                      f"~4); extrapolated frequencies may be inaccurate", stacklevel=3)
    # Richardson for lambda_h = lambda + c2 h^2 + c4 h^4 on h, h/2, h/4.
    lam_x = (64.0 * lam[2, :n] - 20.0 * lam[1, :n] + lam[0, :n]) / 45.0
    return np.sqrt(lam_x)


def fe_bending_frequencies(alpha1, alpha2, n, *, n_elements=400, extrapolate=True):
    """Elastic free-free Timoshenko bending frequencies by finite elements.

    Parameters
    ----------
    alpha1 : float
        Axial-to-shear stiffness ratio, nondimensional, finite and > 0.
    alpha2 : float
        Rotary inertia (1/slenderness^2), nondimensional, finite and > 0.
    n : int
        Number of elastic frequencies returned, >= 1.
    n_elements : int, optional
        Elements of the (coarsest) mesh, >= 8.
    extrapolate : bool, optional
        If True, Richardson-extrapolate omega^2 over meshes with n_elements,
        2*n_elements and 4*n_elements (error c2 h^2 + c4 h^4 removed); modes
        are matched by index and the ordering is checked.  If False, return
        the frequencies of the n_elements mesh.

    Returns
    -------
    omega : ndarray, shape (n,)
        Lowest n elastic angular frequencies in 1/t_bar, ascending; the two
        rigid-body modes (omega = 0) are excluded.

    Raises
    ------
    ParameterError
        If an argument is out of range.
    SolverError
        If the eigensolver fails, the rigid modes are not found at zero, or the
        mode order is inconsistent across the meshes.

    Warns
    -----
    UserWarning
        If the meshes are not in the asymptotic h^2 regime.
    """
    alpha1 = check_positive("alpha1", alpha1)
    alpha2 = check_positive("alpha2", alpha2)
    n = check_int("n", n, 1)
    n_elements = check_int("n_elements", n_elements, 8)
    extrapolate = _check_bool("extrapolate", extrapolate)
    return _frequencies(lambda n_el: _bending_matrices(alpha1, alpha2, n_el),
                        2, _N_RIGID_BENDING, n, n_elements, extrapolate)


def fe_axial_frequencies(alpha1, n, *, n_elements=400, extrapolate=True):
    """Elastic free-free axial (bar) frequencies by finite elements.

    Parameters
    ----------
    alpha1 : float
        Axial stiffness, nondimensional, finite and > 0.
    n : int
        Number of elastic frequencies returned, >= 1.
    n_elements : int, optional
        Elements of the (coarsest) mesh, >= 8.
    extrapolate : bool, optional
        As in :func:`fe_bending_frequencies`.

    Returns
    -------
    omega : ndarray, shape (n,)
        Lowest n elastic angular frequencies in 1/t_bar, ascending (exact
        values k*pi*sqrt(alpha1)); the rigid translation is excluded.

    Raises
    ------
    ParameterError
        If an argument is out of range.
    SolverError
        As in :func:`fe_bending_frequencies`.
    """
    alpha1 = check_positive("alpha1", alpha1)
    n = check_int("n", n, 1)
    n_elements = check_int("n_elements", n_elements, 8)
    extrapolate = _check_bool("extrapolate", extrapolate)
    return _frequencies(lambda n_el: _axial_matrices(alpha1, n_el),
                        1, _N_RIGID_AXIAL, n, n_elements, extrapolate)
