"""A compiled (numba) Dormand-Prince 8(5,3) loop for the standalone solver's compiled right-hand sides.

The method is Hairer, Norsett and Wanner's DOP853 (Solving Ordinary Differential Equations I, 2nd ed.,
Sec. II.10; the tableau in :mod:`~exu_floatbeam.galerkin.dop853_tableau`): 12 stages with the
first-same-as-last evaluation, the combined 5th/3rd-order error estimate

    err = |h| ||e5||^2 / sqrt(n (||e5||^2 + 0.01 ||e3||^2)),   e_k = sum_i E_k[i] K_i / scale,
    scale_i = atol_i + rtol max(|y_i|, |y_new_i|),

the error estimate of Hairer's code and of ``scipy.integrate.solve_ivp(method="DOP853")``. The step size
follows the stabilized (PI) control of Hairer's DOPRI codes (Solving ODEs II, Sec. IV.2),

    h <- h min(10, max(0.2, 0.9 err^-(1/8 - 0.2 beta) err_old^beta)),   beta = 0.04,

with ``err_old`` the error of the last accepted step and no growth right after a rejection. With
``beta = 0`` (scipy's rule) the paper scenario, whose step is bounded by the stability of a real pole
near -56, rejects about a third of its steps; with 0.04 almost none (n = 1: 76k instead of 101k
right-hand sides at the same accuracy). Steps are shortened to land on the output times instead of
interpolating; after such a step the size proposed before the shortening is kept (unless the error
estimate asks for less). ``atol`` is a vector: one absolute tolerance per state component.

The loop stops with a status of :mod:`~exu_floatbeam.galerkin.loop_shared` instead of raising: a budget of
right-hand sides per output interval, a non-finite rate, a step size below the spacing of floats at t.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.dispatch import model_work_size, rhs
from . import dop853_tableau as _tableau
from .loop_shared import BUDGET, NON_FINITE, OK, STEP_TOO_SMALL

N_STAGES = _tableau.N_STAGES
TABLEAU = (np.ascontiguousarray(_tableau.A), np.ascontiguousarray(_tableau.B), np.ascontiguousarray(_tableau.C),
           np.ascontiguousarray(_tableau.E3), np.ascontiguousarray(_tableau.E5))
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
BETA = 0.04


@njit(cache=True, error_model="numpy")
def _attempt(model, t, y, h, k, y_new, rtol, atol, tableau, work):
    """One DOP853 step of size h from (t, y) (k[0] holds f(t, y)); the error norm, or NaN on a non-finite rate."""
    a, b, c, e3, e5 = tableau
    n = y.shape[0]
    stage, s5, s3 = work[:n], work[n:2 * n], work[2 * n:3 * n]
    rhs_work = work[3 * n:]
    for s in range(1, N_STAGES):          # the sums as vector updates (contiguous, no dependency chain)
        for i in range(n):
            stage[i] = y[i]
        for j in range(s):
            f = h * a[s, j]
            if f != 0.0:
                for i in range(n):
                    stage[i] += f * k[j, i]
        rhs(model, t + c[s] * h, stage, k[s], rhs_work)
    for i in range(n):
        y_new[i] = y[i]
    for j in range(N_STAGES):
        f = h * b[j]
        if f != 0.0:
            for i in range(n):
                y_new[i] += f * k[j, i]
    rhs(model, t + h, y_new, k[N_STAGES], rhs_work)
    for i in range(n):
        s5[i] = 0.0
        s3[i] = 0.0
    for j in range(N_STAGES + 1):
        f5, f3 = e5[j], e3[j]
        for i in range(n):
            s5[i] += f5 * k[j, i]
            s3[i] += f3 * k[j, i]
    err5 = err3 = 0.0
    for i in range(n):
        scale = atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol
        err5 += (s5[i] / scale) ** 2
        err3 += (s3[i] / scale) ** 2
    if not (math.isfinite(err5) and math.isfinite(err3)):
        return np.nan
    if err5 == 0.0 and err3 == 0.0:
        return 0.0
    return abs(h) * err5 / math.sqrt((err5 + 0.01 * err3) * n)


@njit(cache=True, error_model="numpy")
def advance(model, t, t_rate, y, h, t_out, out, rtol, atol, budget, tableau, stats, beta):
    """Integrate from ``(t, y)`` through the output times ``t_out``, storing the states at them.

    Parameters
    ----------
    model : PackedModel
        :mod:`exu_floatbeam.kernels.packing`.
    t : float
    t_rate : float
        The time at which the start rate is evaluated: ``t``, or at a breakpoint of the substrate the first
        time past it (the rate there is the limit from the side the integration goes).
    y : ndarray, shape (n,)
        The start state; overwritten with the state reached.
    h : float
        The step size to try first (> 0; :func:`initial_step`).
    t_out : ndarray, shape (T,)
        Increasing output times > t.
    out : ndarray, shape (T, n)
        The states at ``t_out``, written in place.
    rtol : float
    atol : ndarray, shape (n,)
    budget : int
        Right-hand sides allowed per output interval.
    tableau : tuple
        :data:`TABLEAU`.
    stats : ndarray, shape (3,), int64
        ``[right-hand sides, accepted steps, rejected steps]``, incremented.
    beta : float
        The PI control's weight of the last accepted error (:data:`BETA`; 0 is scipy's rule).

    Returns
    -------
    status : int
        :data:`OK`, :data:`BUDGET`, :data:`NON_FINITE` or :data:`STEP_TOO_SMALL`.
    t : float
        The time reached.
    h : float
        The step size proposed for the next step.
    """
    n = y.shape[0]
    exponent, err_old = -(1.0 / 8.0 - 0.2 * beta), 1e-4
    k = np.empty((N_STAGES + 1, n))
    y_new = np.empty(n)
    work = np.empty(3 * n + model_work_size(model))
    rhs(model, t_rate, y, k[0], work)
    stats[0] += 1
    for m in range(t_out.shape[0]):
        target, spent = t_out[m], 0
        while t < target:
            min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
            h = max(h, min_step)          # (a starting step may be smaller; only rejections may end the run)
            rejected = False
            while True:
                if h < min_step:
                    return STEP_TOO_SMALL, t, h
                step = h
                shortened = t + step >= target
                if shortened:
                    step = target - t
                err = _attempt(model, t, y, step, k, y_new, rtol, atol, tableau, work)
                stats[0] += N_STAGES
                spent += N_STAGES
                if math.isnan(err):
                    return NON_FINITE, t, h
                if spent > budget:
                    return BUDGET, t, h
                if err < 1.0:
                    factor = _MAX_FACTOR if err == 0.0 else \
                        min(_MAX_FACTOR, max(_MIN_FACTOR, _SAFETY * err ** exponent * err_old ** beta))
                    if rejected:
                        factor = min(1.0, factor)
                    if not shortened or factor < 1.0:
                        h = step * factor
                    err_old = max(err, 1e-4)
                    break
                h = step * max(_MIN_FACTOR, _SAFETY * err ** exponent)
                rejected = True
                stats[2] += 1
            stats[1] += 1
            t = target if shortened else t + step
            for i in range(n):
                y[i] = y_new[i]
                k[0, i] = k[N_STAGES, i]
        for i in range(n):
            out[m, i] = y[i]
    return OK, t, h
