"""Gauss-Legendre quadrature on [0, 1], computed once per point count.

The bases, the elastic laws and the attachment construction integrate with 64 to
200 points; numpy's ``leggauss`` solves an eigenvalue problem for them every time,
which was a tenth of a short run. The arrays returned are shared: read-only.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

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
