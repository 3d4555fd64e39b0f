"""Quadrature on [0, 1]: Gauss-Legendre (whole, or split at the fields' kinks) and Gauss-Lobatto (the stations).

The bases, the elastic laws and the attachment construction integrate with 64 to
200 Gauss-Legendre points; numpy's ``leggauss`` solves an eigenvalue problem for
them every time, which was a tenth of a short run, so they are computed once per
point count (the arrays returned are shared: read-only). The body's stations are
Gauss-Lobatto points (both ends included, where the head loads and sensors sit)
with the quadrature weights as lumped station masses, so the FFRF inertia terms
Exudyn forms from its nodes equal the standalone solver's integrals.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import eval_legendre, roots_jacobi

from .._validate import integer


def gauss_legendre(n_points: int):
    """Gauss-Legendre nodes and weights on [0, 1].

    Parameters
    ----------
    n_points : int
        Number of nodes (>= 1).

    Returns
    -------
    x : ndarray, shape (n_points,)
        Increasing interior nodes (read-only).
    weights : ndarray, shape (n_points,)
        Positive weights summing to 1, exact for polynomials of degree <= 2 n_points - 1 (read-only).
    """
    return _gauss_legendre(integer("n_points", n_points, 1))


@lru_cache(maxsize=64)
def _gauss_legendre(n: int):
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = 0.5 * (x + 1.0), 0.5 * w
    x.flags.writeable = False
    w.flags.writeable = False
    return x, w


def piecewise_gauss_legendre(n_points: int, cuts=()):
    """Gauss-Legendre nodes and weights with ``n_points`` on each piece of [0, 1] split at ``cuts``.

    A field with a kink (a derivative that jumps, as at an interior load point of the attachment basis) makes
    a rule on the whole interval converge slowly; on the pieces it stays exact for polynomial pieces.

    Parameters
    ----------
    n_points : int
        Nodes per piece (>= 1).
    cuts : iterable of float
        Interior points of (0, 1); others (the ends) are ignored.

    Returns
    -------
    x : ndarray
        Increasing nodes (read-only).
    weights : ndarray
        Weights summing to 1 (read-only).
    """
    inner = tuple(sorted({float(c) for c in cuts if 0.0 < c < 1.0}))
    return _piecewise(integer("n_points", n_points, 1), inner)


@lru_cache(maxsize=64)
def _piecewise(n: int, cuts: tuple):
    if not cuts:
        return _gauss_legendre(n)
    x, w = _gauss_legendre(n)
    edges = (0.0, *cuts, 1.0)
    xs = np.concatenate([a + (b - a) * x for a, b in zip(edges[:-1], edges[1:])])
    ws = np.concatenate([(b - a) * w for a, b in zip(edges[:-1], edges[1:])])
    xs.flags.writeable = False
    ws.flags.writeable = False
    return xs, ws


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
