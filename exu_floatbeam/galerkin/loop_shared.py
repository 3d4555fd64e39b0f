"""What the two compiled step loops (:mod:`~exu_floatbeam.galerkin.dop853`, :mod:`~exu_floatbeam.galerkin.radau`)
share: their status codes, Hairer's starting step size and the Jacobian of a packed model (forward differences,
or the approximate analytic one of :mod:`exu_floatbeam.kernels.jacobian` where it covers the model).

A loop stops with a status instead of raising (the engine raises the package's SolverError): :data:`OK`, a
spent budget of right-hand sides per output interval (:data:`BUDGET`), a non-finite rate
(:data:`NON_FINITE`), a step size below the spacing of floats at t (:data:`STEP_TOO_SMALL`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.jacobian import approximate_jacobian, covers
from ..kernels.rhs import rhs, work_size

OK, BUDGET, NON_FINITE, STEP_TOO_SMALL = 0, 1, 2, 3


@njit(cache=True, error_model="numpy")
def _rms(x, scale):
    acc = 0.0
    for i in range(x.shape[0]):
        acc += (x[i] / scale[i]) ** 2
    return math.sqrt(acc / x.shape[0])


@njit(cache=True, error_model="numpy")
def initial_step(model, t0, y0, f0, t_bound, rtol, atol, stats, order=7):
    """Hairer's starting step size (one extra right-hand side), as in Solving ODEs I, Sec. II.4.

    Parameters
    ----------
    model : PackedModel
        :mod:`exu_floatbeam.kernels.packing`.
    t0 : float
    y0, f0 : ndarray, shape (n,)
        The state and its rate at ``t0``.
    t_bound : float
        The end of the interval (> t0).
    rtol : float
    atol : ndarray, shape (n,)
    stats : ndarray, shape (3,), int64
        ``[right-hand sides, accepted steps, rejected steps]``, incremented.
    order : int
        The order of the method's error estimate (7 for DOP853, 3 for Radau IIA).

    Returns
    -------
    float
    """
    n = y0.shape[0]
    scale, shifted, diff = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        scale[i] = atol[i] + abs(y0[i]) * rtol
    d0, d1 = _rms(y0, scale), _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_bound - t0)
    f1 = np.empty(n)
    work = np.empty(work_size(model.body.h0.shape[0]))
    for i in range(n):
        shifted[i] = y0[i] + h0 * f0[i]
    rhs(model, t0 + h0, shifted, f1, work)
    for i in range(n):
        diff[i] = f1[i] - f0[i]
    stats[0] += 1
    d2 = _rms(diff, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, t_bound - t0)


@njit(cache=True, error_model="numpy")
def jacobian(model, t, y, f0, out):
    """Forward-difference Jacobian ``d f / d y`` of a packed model at ``(t, y)`` (for the implicit methods).

    Parameters
    ----------
    model : PackedModel
    t : float
    y, f0 : ndarray, shape (n,)
        The state and its rate.
    out : ndarray, shape (n, n)
        Written in place; column j is ``(f(y + d_j e_j) - f0) / d_j``, ``d_j = sqrt(eps) max(1, |y_j|)``.
    """
    n = y.shape[0]
    work = np.empty(work_size(model.body.h0.shape[0]))
    shifted, rate = np.empty(n), np.empty(n)
    for i in range(n):
        shifted[i] = y[i]
    for j in range(n):
        step = 1.4901161193847656e-08 * max(1.0, abs(y[j]))
        shifted[j] = y[j] + step
        step = shifted[j] - y[j]              # the step actually represented
        rhs(model, t, shifted, rate, work)
        for i in range(n):
            out[i, j] = (rate[i] - f0[i]) / step
        shifted[j] = y[j]


@njit(cache=True, error_model="numpy")
def step_jacobian(model, t, y, f0, out):
    """The implicit loop's Jacobian: :func:`~exu_floatbeam.kernels.jacobian.approximate_jacobian` where it
    covers the model (the dynamic deformation without path following), else :func:`jacobian`.

    Parameters
    ----------
    model : PackedModel
    t : float
    y, f0 : ndarray, shape (n,)
        The state and its rate.
    out : ndarray, shape (n, n)
        Written in place.

    Returns
    -------
    int
        The right-hand sides it took (0 for the analytic one).
    """
    if covers(model):
        approximate_jacobian(model, t, y, out)
        return 0
    jacobian(model, t, y, f0, out)
    return y.shape[0]
