"""A compiled (numba) Radau IIA loop (order 5, three stages) for the stiff variants of the standalone solver.

The method of Hairer and Wanner (Solving Ordinary Differential Equations II, 2nd ed., Sec. IV.8): the
collocation system ``Z = h (A x I) F(Z)`` of the stage increments is solved by simplified Newton
iterations on ``W = (T^-1 x I) Z``, where ``T^-1 A^-1 T`` is block diagonal with the real eigenvalue
``gamma`` of ``A^-1`` and the 2x2 block of its complex pair ``alpha +- i beta``; one real and one complex
system of size n per iteration, with the LU factors of ``gamma/h I - J`` and ``(alpha - i beta)/h I - J``
(``J`` a forward-difference Jacobian, or the approximate analytic one where it covers the model:
:func:`exu_floatbeam.galerkin.loop_shared.step_jacobian`). Both deformations'
states are ``y = (x, x_dot)`` with the rate ``(x_dot, a(x, x_dot))``, so ``J = [[0, I], [A, B]]`` and each system
``(s I - J) z = r`` reduces to one of half the size, ``(s^2 I - s B - A) z1 = r2 + (s I - B) r1``,
``z2 = s z1 - r1`` (:func:`_reduced_factor`, :func:`_reduced_solve`): an eighth of the LU work. The local error is

    err = (gamma/h I - J)^-1 (f(t, y) + (e . Z) / h),   e = (-13 - 7 sqrt 6, -13 + 7 sqrt 6, -1) / 3,

measured like the explicit loop's (``atol`` per component plus ``rtol`` times the larger of ``|y|`` and
``|y_new|``, root mean square) and, after a rejection, refined once by the same solve at ``y + err``.
The step size follows Gustafsson's predictive controller with the exponent 1/4 and the safety factor
``0.9 (2 k_max + 1) / (2 k_max + k)`` for ``k`` Newton iterations, and does not grow right after a rejection
(RADAU5's rule; it halves the Newton failures and the cost of validation/snake_vs_pyelastica.py's continuum
snake, 2.2 -> 1.1 s). The Jacobian is kept while the Newton
iterations contract fast. The starting guess of the stages extrapolates the last step's collocation
polynomial, and the same polynomial gives the states at the output times inside a step (dense output,
of the stage order 3 in the step; scipy's Radau does the same): unlike :mod:`~exu_floatbeam.galerkin.dop853`, the
steps are not shortened to land on every output time (a slow quasi-static motion would otherwise take one or
more steps per output interval), only on the last one of a call, where the integration restarts. The loop
returns a status of :mod:`~exu_floatbeam.galerkin.loop_shared` instead of raising.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.dispatch import model_work_size, rhs
from .loop_shared import BUDGET, NON_FINITE, OK, STEP_TOO_SMALL, step_jacobian

_S6 = math.sqrt(6.0)
_C = np.array([(4.0 - _S6) / 10.0, (4.0 + _S6) / 10.0, 1.0])
_A = np.array([[(88.0 - 7.0 * _S6) / 360.0, (296.0 - 169.0 * _S6) / 1800.0, (-2.0 + 3.0 * _S6) / 225.0],
               [(296.0 + 169.0 * _S6) / 1800.0, (88.0 + 7.0 * _S6) / 360.0, (-2.0 - 3.0 * _S6) / 225.0],
               [(16.0 - _S6) / 36.0, (16.0 + _S6) / 36.0, 1.0 / 9.0]])
_E = np.array([-13.0 - 7.0 * _S6, -13.0 + 7.0 * _S6, -1.0]) / 3.0
_NEWTON_MAX = 6
FAST = {"reassoc", "contract", "nsz", "arcp"}     # the linear algebra's sums (no flags assuming finite values)


def _transformation():
    """``T``, ``T^-1`` and ``(gamma, alpha, beta)`` with ``T^-1 A^-1 T = [[gamma, 0, 0], [0, alpha, beta],
    [0, -beta, alpha]]``."""
    values, vectors = np.linalg.eig(np.linalg.inv(_A))
    real, pair = int(np.argmin(np.abs(values.imag))), int(np.argmax(values.imag))
    t = np.column_stack([vectors[:, real].real, vectors[:, pair].real, vectors[:, pair].imag])
    t_inv = np.linalg.inv(t)
    block = t_inv @ np.linalg.inv(_A) @ t
    gamma, alpha, beta = block[0, 0], block[1, 1], block[1, 2]
    expected = np.array([[gamma, 0.0, 0.0], [0.0, alpha, beta], [0.0, -beta, alpha]])
    if not np.allclose(block, expected, atol=1e-12):
        raise RuntimeError("the Radau IIA eigen-decomposition lost its block structure")
    return np.ascontiguousarray(t), np.ascontiguousarray(t_inv), np.array([gamma, alpha, beta])


_T, _T_INV, _EIGEN = _transformation()
TABLEAU = (_C, _E, _T, _T_INV, _EIGEN)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _factor(a, piv):
    """LU factorization with partial pivoting, in place (real or complex ``a`` of shape (n, n)).

    The pivot is the entry of the largest ``|re| + |im|`` (LAPACK's choice for complex matrices); the rows are
    scaled by the pivot's reciprocal, computed once.
    """
    n = a.shape[0]
    for k in range(n):
        p, best = k, abs(a[k, k].real) + abs(a[k, k].imag)
        for i in range(k + 1, n):
            size = abs(a[i, k].real) + abs(a[i, k].imag)
            if size > best:
                p, best = i, size
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot = a[k, k]
        if pivot != 0.0:
            inverse = 1.0 / pivot
            for i in range(k + 1, n):
                f = a[i, k] * inverse
                a[i, k] = f
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _solve(lu, piv, b):
    """Solve ``A x = b`` in place with the factors of :func:`_factor`."""
    n = lu.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        for j in range(i):
            b[i] -= lu[i, j] * b[j]
    for i in range(n - 1, -1, -1):
        for j in range(i + 1, n):
            b[i] -= lu[i, j] * b[j]
        b[i] /= lu[i, i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _reduced_factor(jac, shift, lu, piv):
    """LU factors of ``shift^2 I - shift B - A``, the half-size matrix of ``shift I - J`` (module docstring)."""
    half = lu.shape[0]
    for i in range(half):
        for j in range(half):
            lu[i, j] = -shift * jac[half + i, half + j] - jac[half + i, j]
        lu[i, i] += shift * shift
    _factor(lu, piv)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _reduced_solve(lu, piv, jac, shift, r):
    """Solve ``(shift I - J) x = r`` in place from the factors of :func:`_reduced_factor`.

    With ``r = (r1, r2)``: ``(shift^2 I - shift B - A) x1 = r2 + (shift I - B) r1``, ``x2 = shift x1 - r1``.
    """
    half = lu.shape[0]
    top = np.empty(half, r.dtype)
    for i in range(half):
        top[i] = r[i]
    for i in range(half):
        acc = r[half + i] + shift * top[i]
        for j in range(half):
            acc -= jac[half + i, half + j] * top[j]
        r[i] = acc
    _solve(lu, piv, r[:half])
    for i in range(half):
        r[half + i] = shift * r[i] - top[i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _scaled_rms(x, y, y_new, rtol, atol):
    acc = 0.0
    for i in range(x.shape[0]):
        acc += (x[i] / (atol[i] + max(abs(y[i]), abs(y_new[i])) * rtol)) ** 2
    return math.sqrt(acc / x.shape[0])


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _newton(model, t, y, h, z, jac, lu_r, piv_r, lu_c, piv_c, rtol, atol, tableau, work, stats):
    """Simplified Newton on the collocation system from the guess ``z`` (3, n), in place.

    Returns (converged, iterations, contraction rate, non-finite).
    """
    c, _, t_m, t_inv, eig = tableau
    n = y.shape[0]
    gamma, alpha, beta = eig[0] / h, eig[1] / h, eig[2] / h
    w = np.zeros((3, n))
    for i in range(3):
        for j in range(3):
            for m in range(n):
                w[i, m] += t_inv[i, j] * z[j, m]
    f = np.empty((3, n))
    stage = np.empty(n)
    real, cplx = np.empty(n), np.empty(n, np.complex128)
    tol = max(10.0 * 2.220446049250313e-16 / rtol, min(0.03, rtol ** 0.5))
    old, rate = -1.0, -1.0
    for k in range(_NEWTON_MAX):
        for i in range(3):
            for m in range(n):
                stage[m] = y[m] + z[i, m]
            rhs(model, t + c[i] * h, stage, f[i], work)
        stats[0] += 3
        finite = True
        for i in range(3):
            for m in range(n):
                finite = finite and math.isfinite(f[i, m])
        if not finite:
            return False, k + 1, rate, True
        for m in range(n):       # the transformed residuals: G = T^-1 F - Lambda W / h
            g0 = t_inv[0, 0] * f[0, m] + t_inv[0, 1] * f[1, m] + t_inv[0, 2] * f[2, m]
            g1 = t_inv[1, 0] * f[0, m] + t_inv[1, 1] * f[1, m] + t_inv[1, 2] * f[2, m]
            g2 = t_inv[2, 0] * f[0, m] + t_inv[2, 1] * f[1, m] + t_inv[2, 2] * f[2, m]
            real[m] = g0 - gamma * w[0, m]
            cplx[m] = complex(g1 - alpha * w[1, m] - beta * w[2, m], g2 + beta * w[1, m] - alpha * w[2, m])
        _reduced_solve(lu_r, piv_r, jac, gamma, real)
        _reduced_solve(lu_c, piv_c, jac, complex(alpha, -beta), cplx)
        norm = 0.0
        for m in range(n):
            scale = atol[m] + abs(y[m]) * rtol
            norm += (real[m] / scale) ** 2 + (cplx[m].real / scale) ** 2 + (cplx[m].imag / scale) ** 2
        norm = math.sqrt(norm / (3 * n))
        if old > 0.0:
            rate = norm / old
            if rate >= 1.0 or rate ** (_NEWTON_MAX - k) / (1.0 - rate) * norm > tol:
                return False, k + 1, rate, False
        for m in range(n):
            w[0, m] += real[m]
            w[1, m] += cplx[m].real
            w[2, m] += cplx[m].imag
        for i in range(3):
            for m in range(n):
                z[i, m] = t_m[i, 0] * w[0, m] + t_m[i, 1] * w[1, m] + t_m[i, 2] * w[2, m]
        if norm == 0.0 or (rate > 0.0 and rate / (1.0 - rate) * norm < tol):
            return True, k + 1, rate, False
        old = norm
    return False, _NEWTON_MAX, rate, False


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _factors(jac, h, eig, lu_r, piv_r, lu_c, piv_c):
    """The (half-size) LU factors of ``gamma/h I - J`` and ``(alpha - i beta)/h I - J``."""
    _reduced_factor(jac, eig[0] / h, lu_r, piv_r)
    _reduced_factor(jac, complex(eig[1] / h, -eig[2] / h), lu_c, piv_c)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _guess(z, z_prev, ratio, c):
    """Stage guesses from the last step's collocation polynomial (nodes 0, c1, c2, 1), ``ratio = h / h_prev``."""
    for j in range(3):
        x = 1.0 + c[j] * ratio
        for m in range(z.shape[1]):
            z[j, m] = -z_prev[2, m]
        for i in range(3):
            basis = x / c[i]
            for k in range(3):
                if k != i:
                    basis *= (x - c[k]) / (c[i] - c[k])
            for m in range(z.shape[1]):
                z[j, m] += basis * z_prev[i, m]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _dense(y, z, c, x, out):
    """``out = y + P(x)``: the step's collocation polynomial (nodes 0, c1, c2, 1; ``P(c_i) = z_i``) at ``x``."""
    for m in range(y.shape[0]):
        out[m] = y[m]
    for i in range(3):
        basis = x / c[i]
        for k in range(3):
            if k != i:
                basis *= (x - c[k]) / (c[i] - c[k])
        for m in range(y.shape[0]):
            out[m] += basis * z[i, m]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _predicted(step, h_old, err, err_old):
    """Gustafsson's predictive step factor (before the safety factor)."""
    if err == 0.0:
        return np.inf
    multiplier = 1.0 if (err_old < 0.0 or h_old < 0.0) else step / h_old * (err_old / err) ** 0.25
    return min(1.0, multiplier) * err ** -0.25


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _error_norm(model, t, y, step, z, f0, y_new, err, jac, gamma, lu_r, piv_r, rejected, rtol, atol, e, work,
                stats):
    """``y_new`` and the scaled local error of a converged step (refined once after a rejection)."""
    n = y.shape[0]
    probe = np.empty(n)
    for i in range(n):
        y_new[i] = y[i] + z[2, i]
        err[i] = f0[i] + (e[0] * z[0, i] + e[1] * z[1, i] + e[2] * z[2, i]) / step
    _reduced_solve(lu_r, piv_r, jac, gamma, err)
    norm = _scaled_rms(err, y, y_new, rtol, atol)
    if rejected and norm > 1.0:      # Hairer's refined estimate after a rejection
        for i in range(n):
            y_new[i] += err[i]           # y + err, borrowed from y_new for the probe
        rhs(model, t, y_new, probe, work)
        for i in range(n):
            y_new[i] = y[i] + z[2, i]
        stats[0] += 1
        for i in range(n):
            err[i] = probe[i] + (e[0] * z[0, i] + e[1] * z[1, i] + e[2] * z[2, i]) / step
        _reduced_solve(lu_r, piv_r, jac, gamma, err)
        norm = _scaled_rms(err, y, y_new, rtol, atol)
    return norm


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _fresh_jacobian(model, t, y, f0, jac, stats):
    """The Jacobian at ``(t, y)`` into ``jac``; returns the right-hand sides it took."""
    spent = step_jacobian(model, t, y, f0, jac)
    stats[0] += spent
    stats[3] += 1
    return spent


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _prepare(jac, step, h_lu, h_prev, z, z_prev, c, eig, lu_r, piv_r, lu_c, piv_c, stats):
    """Factors for ``step`` (unless those of ``h_lu`` are), the stage guess; returns the factors' step size."""
    if step != h_lu:
        _factors(jac, step, eig, lu_r, piv_r, lu_c, piv_c)
        stats[4] += 1
    if h_prev > 0.0:
        _guess(z, z_prev, step / h_prev, c)
    else:
        for j in range(3):
            for m in range(z.shape[1]):
                z[j, m] = 0.0
    return step


@njit(cache=True, error_model="numpy", fastmath=FAST)
def advance(model, t, t_rate, y, h, t_out, out, rtol, atol, budget, tableau, stats):
    """Integrate from ``(t, y)`` through the output times ``t_out`` (as :func:`exu_floatbeam.galerkin.dop853.advance`).

    ``t_rate`` is the time of the start rate and Jacobian (past a breakpoint: on the integration's side of
    it); ``y`` is overwritten with the state reached, ``out`` (T, n) with the states at ``t_out``; ``budget``
    counts right-hand sides and Jacobian columns per output interval; ``tableau`` is :data:`TABLEAU`;
    ``stats`` (5,) int64 accumulates ``[right-hand sides, accepted, rejected, Jacobians, LU pairs]``.

    Parameters
    ----------
    model, t, t_rate, y, h, t_out, out, rtol, atol, budget, tableau, stats
        As above; ``h`` the first step's size.

    Returns
    -------
    (int, float, float)
        ``(status, t reached, next step size)``.
    """
    c, e, _, _, eig = tableau
    n = y.shape[0]
    work = np.empty(model_work_size(model))
    f0, y_new, err = np.empty(n), np.empty(n), np.empty(n)
    jac = np.empty((n, n))
    half = n // 2
    lu_r, lu_c = np.empty((half, half)), np.empty((half, half), np.complex128)
    piv_r, piv_c = np.empty(half, np.int64), np.empty(half, np.int64)
    z, z_prev = np.zeros((3, n)), np.zeros((3, n))
    rhs(model, t_rate, y, f0, work)
    stats[0] += step_jacobian(model, t_rate, y, f0, jac) + 1
    stats[3] += 1
    fresh, h_lu, h_prev, h_old, err_old = True, -1.0, -1.0, -1.0, -1.0
    n_out = t_out.shape[0]
    target, m, spent = t_out[n_out - 1], 0, 0
    while m < n_out:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h = max(h, min_step)
        rejected = False
        while True:
            if h < min_step:
                return STEP_TOO_SMALL, t, h
            step = h
            shortened = t + step >= target
            if shortened:
                step = target - t
            h_lu = _prepare(jac, step, h_lu, h_prev, z, z_prev, c, eig, lu_r, piv_r, lu_c, piv_c, stats)
            converged, iterations, rate, bad = _newton(model, t, y, step, z, jac, lu_r, piv_r, lu_c, piv_c,
                                                       rtol, atol, tableau, work, stats)
            spent += 3 * iterations
            if bad:
                return NON_FINITE, t, h
            if spent > budget:
                return BUDGET, t, h
            if not converged:
                if not fresh:        # first a Jacobian at this state, then a smaller step
                    spent += _fresh_jacobian(model, t, y, f0, jac, stats)
                    fresh, h_lu = True, -1.0
                else:
                    h, h_lu, rejected = 0.5 * step, -1.0, True
                    stats[2] += 1
                continue
            norm = _error_norm(model, t, y, step, z, f0, y_new, err, jac, eig[0] / step, lu_r, piv_r, rejected,
                               rtol, atol, e, work, stats)
            safety = 0.9 * (2 * _NEWTON_MAX + 1) / (2 * _NEWTON_MAX + iterations)
            if not math.isfinite(norm):
                return NON_FINITE, t, h
            if norm > 1.0:
                h, rejected = step * max(0.2, safety * _predicted(step, h_old, norm, err_old)), True
                stats[2] += 1
                continue
            break
        factor = min(10.0, safety * _predicted(step, h_old, norm, err_old))
        if rejected:
            factor = min(factor, 1.0)        # no growth right after a rejection (Hairer's RADAU5)
        refresh = iterations > 2 and rate > 1e-3
        if not refresh and 1.0 <= factor < 1.2:
            factor = 1.0                     # keep the factors
        if not shortened or factor < 1.0:
            h = step * factor
        h_old, err_old, h_prev = step, norm, step
        for j in range(3):
            for i in range(n):
                z_prev[j, i] = z[j, i]
        t_new = target if shortened else t + step
        while m < n_out and t_out[m] <= t_new:     # the output times this step passed
            if t_out[m] == t_new:
                for i in range(n):
                    out[m, i] = y_new[i]
            else:
                _dense(y, z, c, (t_out[m] - t) / step, out[m])
            m, spent = m + 1, 0
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
        rhs(model, t, y, f0, work)
        stats[0] += 1
        stats[1] += 1
        spent += 1
        if refresh:
            _fresh_jacobian(model, t, y, f0, jac, stats)
            fresh, h_lu = True, -1.0
        else:
            fresh = False
    return OK, t, h
