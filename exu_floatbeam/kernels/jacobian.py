"""An approximate Jacobian of the dynamic right-hand side for the implicit loop's simplified Newton iterations.

For the state ``y = (zeta, zeta_dot)`` of the dynamic deformation with the rate ``(zeta_dot, M^-1 Q)``,

    J ~ [[0, I], [-M^-1 K, M^-1 C]],

with M = M(theta, q) the mass matrix, K the tangent stiffness of the elastic law (Kbar for the linear law; for the
exact strains the Gauss-Newton tangent

    K = int w [alpha1 grad eps grad eps^T + grad gamma grad gamma^T] dX + alpha1 alpha2 int psibar' psibar'^T dX,

the exact Hessian without the terms proportional to the strains) and C the velocity tangent of the loads: the
plane friction's, sum_j G_j^T R_j C_j R_j^T G_j with G_j = d v_j / d zeta_dot = [I, A J u_j, A S_j], R_j the
section's frame (e_j, n_j) and C_j the 2x2 tangent of the local law, minus the modal and rotation damping
matrices. Left out: the gyroscopic and centrifugal terms, dM/dq, the configuration dependence of the friction
and gravity (all small against the stiff terms the implicit method exists for; the muscle couples depend on t
only). It costs about a fifth of a forward-difference Jacobian (2 (3 + m) right-hand sides) at m ~ 40 and the
Newton iterations converge as with the exact one (the Radau loop's error estimate needs no exact Jacobian).
It covers the dynamic deformation without path following (the feedback's tangent is not in it):
:func:`covers` says when; the loop takes forward differences otherwise.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .rhs import DYNAMIC

FAST = {"reassoc", "contract", "nsz", "arcp"}


@njit(cache=True, error_model="numpy")
def covers(model) -> bool:
    """Whether :func:`approximate_jacobian` covers ``model`` (dynamic, no path-following feedback, no contact:
    the contact's stiffness and damping are not in its tangent).

    Parameters
    ----------
    model : PackedModel

    Returns
    -------
    bool
    """
    return model.kind == DYNAMIC and not model.feedback.law.path_following and not model.loads.contact_on


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _strain_tangent(q, e, out):
    """The Gauss-Newton tangent of the exact strains (module docstring) into ``out`` (m, m)."""
    m = q.shape[0]
    ge, gg = np.zeros(m), np.zeros(m)
    u0, w0, p0 = e.u_start, e.w_start, e.psi_start
    a1, a2 = e.alpha1, e.alpha2
    for k in range(e.weights.shape[0]):
        eu, ew, ep = 0.0, 0.0, 0.0
        for j in range(e.n_u):
            eu += e.du[k, j] * q[u0 + j]
        for j in range(e.n_w):
            ew += e.dw[k, j] * q[w0 + j]
        for j in range(e.n_psi):
            ep += e.psi[k, j] * q[p0 + j]
        c, s = math.cos(ep), math.sin(ep)
        eps = (1.0 + eu) * c + ew * s - 1.0
        gam = ew * c - (1.0 + eu) * s
        for j in range(e.n_u):
            ge[u0 + j], gg[u0 + j] = c * e.du[k, j], -s * e.du[k, j]
        for j in range(e.n_w):
            ge[w0 + j], gg[w0 + j] = s * e.dw[k, j], c * e.dw[k, j]
        for j in range(e.n_psi):
            ge[p0 + j], gg[p0 + j] = gam * e.psi[k, j], -(1.0 + eps) * e.psi[k, j]
        wk = e.weights[k]
        for i in range(m):
            ai, bi = wk * a1 * ge[i], wk * gg[i]
            for j in range(m):
                out[i, j] += ai * ge[j] + bi * gg[j]
        for i in range(e.n_psi):
            fi = wk * a1 * a2 * e.dpsi[k, i]
            for j in range(e.n_psi):
                out[p0 + i, p0 + j] += fi * e.dpsi[k, j]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _friction_tangent(zeta, zeta_dot, b, law, psi_rows, out):
    """Adds the plane friction's velocity tangent sum_j G_j^T (R C R^T)_j G_j (module docstring) to ``out``."""
    nc = zeta.shape[0]
    m = nc - 3
    forward, backward, lateral, gravity, v_reg = law[0], law[1], law[2], law[3], law[4]
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    g = np.zeros((2, nc))
    h = np.zeros((2, nc))
    g[0, 0], g[1, 1] = 1.0, 1.0
    for j in range(b.stations.shape[0]):
        ux, uy, rx, ry, psi = b.stations[j] - 1.0, 0.0, 0.0, 0.0, 0.0
        for k in range(m):
            ux += b.axis_shapes[j, 0, k] * zeta[3 + k]
            uy += b.axis_shapes[j, 1, k] * zeta[3 + k]
            rx += b.axis_shapes[j, 0, k] * zeta_dot[3 + k]
            ry += b.axis_shapes[j, 1, k] * zeta_dot[3 + k]
            psi += psi_rows[j, k] * zeta[3 + k]
        rx -= zeta_dot[2] * uy
        ry += zeta_dot[2] * ux
        vx = zeta_dot[0] + cos * rx - sin * ry
        vy = zeta_dot[1] + sin * rx + cos * ry
        ex, ey = math.cos(zeta[2] + psi), math.sin(zeta[2] + psi)
        vt, vn = vx * ex + vy * ey, vy * ex - vx * ey
        speed = math.hypot(vt, vn)
        mu_t = forward if vt > 0.0 else backward
        scale = gravity * b.weights[j] / max(speed, v_reg)
        c11, c22 = -scale * mu_t, -scale * lateral
        c12 = c21 = 0.0
        if speed > v_reg:                       # f = -N (mu_t vt, mu_n vn) / |v|: d|v|/dv = v / |v|
            inv2 = 1.0 / (speed * speed)
            c11 += scale * mu_t * vt * vt * inv2
            c12 = scale * mu_t * vt * vn * inv2
            c21 = scale * lateral * vn * vt * inv2
            c22 += scale * lateral * vn * vn * inv2
        # R C R^T with R = [[ex, -ey], [ey, ex]] (columns e, n)
        a11, a12 = ex * c11 - ey * c21, ex * c12 - ey * c22
        a21, a22 = ey * c11 + ex * c21, ey * c12 + ex * c22
        t11, t12 = a11 * ex - a12 * ey, a11 * ey + a12 * ex
        t21, t22 = a21 * ex - a22 * ey, a21 * ey + a22 * ex
        g[0, 2], g[1, 2] = -cos * uy - sin * ux, -sin * uy + cos * ux          # A J u
        for k in range(m):
            g[0, 3 + k] = cos * b.axis_shapes[j, 0, k] - sin * b.axis_shapes[j, 1, k]
            g[1, 3 + k] = sin * b.axis_shapes[j, 0, k] + cos * b.axis_shapes[j, 1, k]
        for a in range(nc):
            h[0, a] = t11 * g[0, a] + t12 * g[1, a]
            h[1, a] = t21 * g[0, a] + t22 * g[1, a]
        for i in range(nc):
            g0i, g1i = g[0, i], g[1, i]
            if g0i == 0.0 and g1i == 0.0:
                continue
            for a in range(nc):
                out[i, a] += g0i * h[0, a] + g1i * h[1, a]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def _mass_matrix(zeta, b, out):
    """``M(theta, q)`` (:meth:`~exu_floatbeam.model.body.FloatingBody.mass_matrix`) into ``out``."""
    nc = zeta.shape[0]
    m = nc - 3
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    cx, cy = b.first_moment[0], b.first_moment[1]
    for k in range(m):
        cx += b.shape_sum[0, k] * zeta[3 + k]
        cy += b.shape_sum[1, k] * zeta[3 + k]
    out[0, 0], out[1, 1], out[0, 1] = b.mass, b.mass, 0.0
    out[0, 2], out[1, 2] = -cos * cy - sin * cx, -sin * cy + cos * cx
    m22 = b.inertia0
    for k in range(m):
        out[0, 3 + k] = cos * b.shape_sum[0, k] - sin * b.shape_sum[1, k]
        out[1, 3 + k] = sin * b.shape_sum[0, k] + cos * b.shape_sum[1, k]
        acc, mq = b.g0[k], 0.0
        for j in range(m):
            acc += b.gyro[k, j] * zeta[3 + j]
            mq += b.modal_mass[k, j] * zeta[3 + j]
            out[3 + k, 3 + j] = b.modal_mass[k, j]
        out[2, 3 + k] = acc
        m22 += (2.0 * b.h0[k] + mq) * zeta[3 + k]
    out[2, 2] = m22
    for i in range(nc):
        for k in range(i):
            out[i, k] = out[k, i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def approximate_jacobian(model, t, y, out):
    """The approximate Jacobian of the module docstring into ``out`` (n, n), n = 2 (3 + m).

    Parameters
    ----------
    model : PackedModel
        A model :func:`covers`.
    t : float
    y : ndarray, shape (n,)
    out : ndarray, shape (n, n)
        Written in place.
    """
    nc = y.shape[0] // 2
    m = nc - 3
    zeta, zeta_dot = y[:nc], y[nc:]
    b, e, ld = model.body, model.elastic, model.loads
    stiffness = np.zeros((m, m))
    if e.exact_strain:
        _strain_tangent(zeta[3:], e, stiffness)
    else:
        stiffness[:, :] = e.stiffness
    damping = np.zeros((nc, nc))
    if ld.friction_on:
        _friction_tangent(zeta, zeta_dot, b, ld.friction, ld.friction_psi, damping)
    if ld.damping_on:
        for i in range(m):
            for j in range(m):
                damping[3 + i, 3 + j] -= ld.damping[i, j]
    if ld.rotation_on:
        for i in range(m + 1):
            for j in range(m + 1):
                damping[2 + i, 2 + j] -= ld.rotation[i, j]
    mass = np.empty((nc, nc))
    _mass_matrix(zeta, b, mass)
    rates = np.zeros((nc, 2 * nc))
    for i in range(m):
        for j in range(m):
            rates[3 + i, 3 + j] = -stiffness[i, j]
    for i in range(nc):
        for j in range(nc):
            rates[i, nc + j] = damping[i, j]
    solved = np.linalg.solve(mass, rates)
    for i in range(nc):
        for j in range(2 * nc):
            out[i, j] = 0.0
        out[i, nc + i] = 1.0
        for j in range(2 * nc):
            out[nc + i, j] = solved[i, j]
