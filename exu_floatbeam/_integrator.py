"""A compiled (numba) Dormand-Prince 8(5,3) loop for the standalone solver's compiled right-hand sides.

The method is Hairer, Norsett and Wanner's DOP853 (Solving Ordinary Differential Equations I, 2nd ed.,
Sec. II.10): 12 stages with the first-same-as-last evaluation, the combined 5th/3rd-order error estimate

    err = |h| ||e5||^2 / sqrt(n (||e5||^2 + 0.01 ||e3||^2)),   e_k = sum_i E_k[i] K_i / scale,
    scale_i = atol_i + rtol max(|y_i|, |y_new_i|),

the error estimate of ``scipy.integrate.solve_ivp(method="DOP853")``, whose published tableau
(``scipy.integrate._ivp.dop853_coefficients``) this module reads. The step size follows the stabilized (PI)
control of Hairer's DOPRI codes (Solving ODEs II, Sec. IV.2),

    h <- h min(10, max(0.2, 0.9 err^-(1/8 - 0.2 beta) err_old^beta)),   beta = 0.04,

with ``err_old`` the error of the last accepted step and no growth right after a rejection. With
``beta = 0`` (scipy's rule) the paper scenario, whose step is bounded by the stability of a real pole
near -56, rejects about a third of its steps; with 0.04 almost none (n = 1: 76k instead of 101k
right-hand sides at the same accuracy). Steps are shortened to land on the output times instead of
interpolating; after such a step the size proposed before the shortening is kept (unless the error
estimate asks for less). ``atol`` is a vector: one absolute tolerance per state component.

The loop stops with a status instead of raising (the caller raises the package's SolverError): a budget of
right-hand sides per output interval, a non-finite rate, a step size below the spacing of floats at t.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _tableau

from .model._compiled import rhs, work_size

OK, BUDGET, NON_FINITE, STEP_TOO_SMALL = 0, 1, 2, 3
N_STAGES = _tableau.N_STAGES
TABLEAU = (np.ascontiguousarray(_tableau.A[:N_STAGES, :N_STAGES]), np.ascontiguousarray(_tableau.B),
           np.ascontiguousarray(_tableau.C[:N_STAGES]), np.ascontiguousarray(_tableau.E3),
           np.ascontiguousarray(_tableau.E5))
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
BETA = 0.04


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
    model : tuple
        ``(kind, body, feedback, static)`` of :class:`~exu_floatbeam.model.compiled.CompiledModel`.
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
    scale = atol + np.abs(y0) * rtol
    d0, d1 = _rms(y0, scale), _rms(f0, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_bound - t0)
    f1 = np.empty(n)
    work = np.empty(work_size(model[1][4].shape[0]))
    rhs(model[0], t0 + h0, y0 + h0 * f0, model[1], model[2], model[3], f1, work)
    stats[0] += 1
    d2 = _rms(f1 - f0, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1.0))
    return min(100.0 * h0, h1, t_bound - t0)


@njit(cache=True, error_model="numpy")
def _attempt(model, t, y, h, k, y_new, rtol, atol, tableau, work):
    """One DOP853 step of size h from (t, y) (k[0] holds f(t, y)); the error norm, or NaN on a non-finite rate."""
    a, b, c, e3, e5 = tableau
    n = y.shape[0]
    stage, s5, s3 = work[:n], work[n:2 * n], work[2 * n:3 * n]
    rhs_work = work[3 * n:]
    for s in range(1, N_STAGES):          # the sums as vector updates (contiguous, no dependency chain)
        stage[:] = y
        for j in range(s):
            f = h * a[s, j]
            if f != 0.0:
                for i in range(n):
                    stage[i] += f * k[j, i]
        rhs(model[0], t + c[s] * h, stage, model[1], model[2], model[3], k[s], rhs_work)
    y_new[:] = y
    for j in range(N_STAGES):
        f = h * b[j]
        if f != 0.0:
            for i in range(n):
                y_new[i] += f * k[j, i]
    rhs(model[0], t + h, y_new, model[1], model[2], model[3], k[N_STAGES], rhs_work)
    s5[:] = 0.0
    s3[:] = 0.0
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
    model : tuple
        ``(kind, body, feedback, static)``.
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
    work = np.empty(3 * n + work_size(model[1][4].shape[0]))
    rhs(model[0], t_rate, y, model[1], model[2], model[3], k[0], work)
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
            y[:] = y_new
            k[0, :] = k[N_STAGES]
        out[m, :] = y
    return OK, t, h


def integrate(compiled, y0, t_eval, cuts, *, rtol, atol, budget, stats, progress=None, beta=BETA,
              method="DOP853", rate_times=None):
    """Integrate a compiled model through ``t_eval``, restarting at the times ``cuts`` (breakpoints).

    Parameters
    ----------
    compiled : CompiledModel
    y0 : ndarray, shape (n,)
        The state at ``t_eval[0]``.
    t_eval : ndarray, shape (T,)
        Increasing output times.
    cuts : sequence of float
        Times inside ``(t_eval[0], t_eval[-1])`` at which the integration restarts with a fresh step size
        (the substrate's curvature jumps).
    rtol : float
    atol : ndarray, shape (n,)
    budget : int
        Right-hand sides allowed per output interval.
    stats : ndarray, shape (5,), int64
        ``[right-hand sides, accepted steps, rejected steps, Jacobians, LU factorizations]``, incremented.
    progress : callable, optional
        ``progress(t)`` at every output time (the loop then returns to Python once per output interval).
    beta : float
        The step-size control's weight of the last error (see the module docstring; DOP853 only).
    method : {"DOP853", "Radau"}
        This module's loop, or the Radau IIA loop of :mod:`exu_floatbeam._radau`.
    rate_times : sequence of float, optional
        For each segment (``len(cuts) + 1``), the time of its first rate: past a breakpoint the right-hand
        side must take its value on the segment's side (default: the segment starts).

    Returns
    -------
    states : ndarray, shape (T, n)
    status : int
        :data:`OK`, or the reason the loop stopped.
    t : float
        The time reached.
    """
    from . import _radau

    model = (compiled.kind, compiled.body, compiled.feedback, compiled.static)
    out = np.empty((len(t_eval), len(y0)))
    out[0] = y0
    y = np.array(y0, dtype=float)
    atol = np.ascontiguousarray(atol, dtype=float)
    edges = [float(t_eval[0]), *cuts, float(t_eval[-1])]
    rate_times = edges[:-1] if rate_times is None else rate_times
    for lo, hi, t_rate in zip(edges[:-1], edges[1:], rate_times):
        inside = np.flatnonzero((t_eval > lo) & (t_eval <= hi))
        seg_t = t_eval[inside]
        if seg_t.size == 0 or seg_t[-1] < hi:
            seg_t = np.append(seg_t, hi)   # the next segment restarts from the exact end state
        f0 = compiled.rhs(t_rate, y)
        stats[0] += 1
        h = initial_step(model, lo, y, f0, hi, rtol, atol, stats, 7 if method == "DOP853" else 3)
        seg_out = np.empty((len(seg_t), len(y)))
        chunks = [(0, len(seg_t))] if progress is None else [(i, i + 1) for i in range(len(seg_t))]
        t = lo
        for start, stop in chunks:
            t_first = t_rate if start == 0 else t
            if method == "DOP853":
                status, t, h = advance(model, t, t_first, y, h, seg_t[start:stop], seg_out[start:stop], rtol, atol,
                                       budget, TABLEAU, stats, beta)
            else:
                status, t, h = _radau.advance(model, t, t_first, y, h, seg_t[start:stop], seg_out[start:stop], rtol,
                                              atol, budget, _radau.TABLEAU, stats)
            if status != OK:
                return out, status, t
            if progress is not None:
                progress(t)
        out[inside] = seg_out[:len(inside)]
    return out, OK, float(t_eval[-1])


@njit(cache=True, error_model="numpy")
def jacobian(model, t, y, f0, out):
    """Forward-difference Jacobian ``d f / d y`` of a compiled model at ``(t, y)`` (for the implicit methods).

    Parameters
    ----------
    model : tuple
        ``(kind, body, feedback, static)``.
    t : float
    y, f0 : ndarray, shape (n,)
        The state and its rate.
    out : ndarray, shape (n, n)
        Written in place; column j is ``(f(y + d_j e_j) - f0) / d_j``, ``d_j = sqrt(eps) max(1, |y_j|)``.
    """
    n = y.shape[0]
    work = np.empty(work_size(model[1][4].shape[0]))
    shifted, rate = y.copy(), np.empty(n)
    for j in range(n):
        step = 1.4901161193847656e-08 * max(1.0, abs(y[j]))
        shifted[j] = y[j] + step
        step = shifted[j] - y[j]              # the step actually represented
        rhs(model[0], t, shifted, model[1], model[2], model[3], rate, work)
        for i in range(n):
            out[i, j] = (rate[i] - f0[i]) / step
        shifted[j] = y[j]
