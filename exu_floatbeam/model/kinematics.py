"""Kinematics and quadrature of the discrete body: rotations, the Gauss-Lobatto stations, the axis fields.

The stations are Gauss-Lobatto points in X1 (both ends included, where the head
loads and sensors sit) with the quadrature weights as lumped station masses, so
the FFRF inertia terms Exudyn forms from its nodes equal the standalone
solver's integrals.
"""

from __future__ import annotations

import numpy as np
from scipy.special import eval_legendre, roots_jacobi

from .._validate import integer
from .basis import Basis

J = np.array([[0.0, -1.0], [1.0, 0.0]])    # rotation by +90 degrees


def gauss_lobatto(n_points: int):
    """Gauss-Lobatto nodes and weights on [0, 1].

    Parameters
    ----------
    n_points : int
        Number of nodes (>= 3), both ends included.

    Returns
    -------
    x : ndarray, shape (n_points,)
        Increasing nodes, ``x[0] = 0``, ``x[-1] = 1``.
    weights : ndarray, shape (n_points,)
        Positive weights summing to 1; exact for polynomials of degree <= 2 n_points - 3.
    """
    n = integer("n_points", n_points, 3)
    interior, _ = roots_jacobi(n - 2, 1.0, 1.0)  # roots of P'_{n-1}
    xi = np.concatenate(([-1.0], np.sort(interior), [1.0]))
    w = 2.0 / (n * (n - 1) * eval_legendre(n - 1, xi) ** 2)
    return 0.5 * (xi + 1.0), 0.5 * w


def default_station_count(n: int) -> int:
    """Gauss-Lobatto stations that integrate the mode products of an n-mode basis to ~1e-13.

    Parameters
    ----------
    n : int
        Modes per field.

    Returns
    -------
    int
        ``10 + 6 n``.
    """
    return 10 + 6 * integer("n", n, 1)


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


def reduced_stiffness(basis: Basis, n_quadrature: int | None = None) -> np.ndarray:
    """The paper's Kbar (Sec. 4) of ``basis`` (:meth:`~exu_floatbeam.model.basis.Basis.reduced_stiffness`).

    Parameters
    ----------
    basis : Basis
    n_quadrature : int, optional
        Gauss-Legendre points.

    Returns
    -------
    ndarray, shape (m, m)
    """
    return basis.reduced_stiffness(n_quadrature)
