"""Compiled (numba) right-hand side of the spatial model (the feedback in :mod:`.spatial_loads`, the rotations in
:mod:`.rotations`).

The same equations as the numpy reference (:class:`~exu_floatbeam.model.spatial_body.SpatialBody`,
:class:`~exu_floatbeam.model.loads.spatial_feedback.SpatialFeedbackLoads`,
:mod:`~exu_floatbeam.model.spatial_elastic`, the state of :mod:`~exu_floatbeam.galerkin.spatial_engine`), as
loops over small arrays. The point cloud's product tensor ``P``, the gyroscopic matrices ``G_a``, ``M_ff^-1``
and Kbar enter as lists of their nonzero entries (:mod:`~exu_floatbeam.kernels.spatial_packing`): the
symmetric section and the separate fields make them sparse (for n modes per field ``P`` has 17 n^2 nonzero
entries of its 324 n^2), so the cost grows like the planar kernel's.
"""

import math

from numba import njit

from .rotations import coefficients, exp_into, rotation_of
from .spatial_loads import FRAME, MODAL, NODAL, SECTION, feedback_into

__all__ = ["FRAME", "SECTION", "MODAL", "NODAL", "spatial_rhs", "spatial_work_size", "exudyn_feedback",
           "exact_strain_beyond_linear"]
INLINE = dict(cache=True, error_model="numpy", inline="always")


@njit(**INLINE)
def _exact_strain(q, e, force, lam):
    """Adds ``-dU/dq`` of the exact strains (:class:`~exu_floatbeam.model.spatial_elastic.SpatialExactStrainForce`)
    to ``force`` (m,); ``lam`` (3, 3) is scratch."""
    du, dw2, dw3, phi, dphi, psi2, dpsi2, psi3, dpsi3 = (e.du, e.dw2, e.dw3, e.phi, e.dphi, e.psi2, e.dpsi2, e.psi3,
                                                         e.dpsi3)
    su, sw2, sw3, sphi, spsi2, spsi3 = e.starts[0], e.starts[1], e.starts[2], e.starts[3], e.starts[4], e.starts[5]
    cg0, cg1, cg2, ck0, ck1, ck2 = e.c_gamma[0], e.c_gamma[1], e.c_gamma[2], e.c_kappa[0], e.c_kappa[1], e.c_kappa[2]
    for k in range(e.weights.shape[0]):
        r0, r1, r2 = 1.0, 0.0, 0.0
        t0 = t1 = t2 = s0 = s1 = s2 = 0.0
        for j in range(du.shape[1]):
            r0 += du[k, j] * q[su + j]
        for j in range(dw2.shape[1]):
            r1 += dw2[k, j] * q[sw2 + j]
        for j in range(dw3.shape[1]):
            r2 += dw3[k, j] * q[sw3 + j]
        for j in range(phi.shape[1]):
            t0 += phi[k, j] * q[sphi + j]
            s0 += dphi[k, j] * q[sphi + j]
        for j in range(psi3.shape[1]):
            t1 -= psi3[k, j] * q[spsi3 + j]
            s1 -= dpsi3[k, j] * q[spsi3 + j]
        for j in range(psi2.shape[1]):
            t2 += psi2[k, j] * q[spsi2 + j]
            s2 += dpsi2[k, j] * q[spsi2 + j]
        a = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        _, c1, c2, d1, d2 = coefficients(a)
        exp_into(t0, t1, t2, lam)
        # Gamma = Lambda^T r' - e1, F_G = C_G Gamma, Lambda F_G
        g0 = lam[0, 0] * r0 + lam[1, 0] * r1 + lam[2, 0] * r2 - 1.0
        g1 = lam[0, 1] * r0 + lam[1, 1] * r1 + lam[2, 1] * r2
        g2 = lam[0, 2] * r0 + lam[1, 2] * r1 + lam[2, 2] * r2
        fg0, fg1, fg2 = cg0 * g0, cg1 * g1, cg2 * g2
        lf0 = lam[0, 0] * fg0 + lam[0, 1] * fg1 + lam[0, 2] * fg2
        lf1 = lam[1, 0] * fg0 + lam[1, 1] * fg1 + lam[1, 2] * fg2
        lf2 = lam[2, 0] * fg0 + lam[2, 1] * fg1 + lam[2, 2] * fg2
        # K = theta' - c1 v + c2 theta x v, v = theta x theta'
        v0, v1, v2 = t1 * s2 - t2 * s1, t2 * s0 - t0 * s2, t0 * s1 - t1 * s0
        tv0, tv1, tv2 = t1 * v2 - t2 * v1, t2 * v0 - t0 * v2, t0 * v1 - t1 * v0
        fk0 = ck0 * (s0 - c1 * v0 + c2 * tv0)
        fk1 = ck1 * (s1 - c1 * v1 + c2 * tv1)
        fk2 = ck2 * (s2 - c1 * v2 + c2 * tv2)
        # dU/dtheta' = T(theta) F_K = F_K + c1 theta x F_K + c2 theta x (theta x F_K)
        x0, x1, x2 = t1 * fk2 - t2 * fk1, t2 * fk0 - t0 * fk2, t0 * fk1 - t1 * fk0
        xx0, xx1, xx2 = t1 * x2 - t2 * x1, t2 * x0 - t0 * x2, t0 * x1 - t1 * x0
        ds0, ds1, ds2 = fk0 + c1 * x0 + c2 * xx0, fk1 + c1 * x1 + c2 * xx1, fk2 + c1 * x2 + c2 * xx2
        # dU/dtheta: T(-theta) ((Lambda F_G) x r') - c1 theta' x F_K + c2 (v x F_K + theta' x (F_K x theta))
        #            + (d2 F_K . (theta x v) - d1 F_K . v) theta
        y0, y1, y2 = lf1 * r2 - lf2 * r1, lf2 * r0 - lf0 * r2, lf0 * r1 - lf1 * r0
        z0, z1, z2 = t1 * y2 - t2 * y1, t2 * y0 - t0 * y2, t0 * y1 - t1 * y0      # theta x y
        zz0, zz1, zz2 = t1 * z2 - t2 * z1, t2 * z0 - t0 * z2, t0 * z1 - t1 * z0
        j0, j1, j2 = y0 - c1 * z0 + c2 * zz0, y1 - c1 * z1 + c2 * zz1, y2 - c1 * z2 + c2 * zz2
        a0, a1, a2 = s1 * fk2 - s2 * fk1, s2 * fk0 - s0 * fk2, s0 * fk1 - s1 * fk0        # theta' x F_K
        b0, b1, b2 = v1 * fk2 - v2 * fk1, v2 * fk0 - v0 * fk2, v0 * fk1 - v1 * fk0        # v x F_K
        h0, h1, h2 = fk1 * t2 - fk2 * t1, fk2 * t0 - fk0 * t2, fk0 * t1 - fk1 * t0        # F_K x theta
        e0, e1, e2 = s1 * h2 - s2 * h1, s2 * h0 - s0 * h2, s0 * h1 - s1 * h0              # theta' x (F_K x theta)
        scalar = d2 * (fk0 * tv0 + fk1 * tv1 + fk2 * tv2) - d1 * (fk0 * v0 + fk1 * v1 + fk2 * v2)
        dt0 = j0 - c1 * a0 + c2 * (b0 + e0) + scalar * t0
        dt1 = j1 - c1 * a1 + c2 * (b1 + e1) + scalar * t1
        dt2 = j2 - c1 * a2 + c2 * (b2 + e2) + scalar * t2
        wk = e.weights[k]
        for j in range(du.shape[1]):
            force[su + j] -= wk * lf0 * du[k, j]
        for j in range(dw2.shape[1]):
            force[sw2 + j] -= wk * lf1 * dw2[k, j]
        for j in range(dw3.shape[1]):
            force[sw3 + j] -= wk * lf2 * dw3[k, j]
        for j in range(phi.shape[1]):
            force[sphi + j] -= wk * (dt0 * phi[k, j] + ds0 * dphi[k, j])
        for j in range(psi3.shape[1]):
            force[spsi3 + j] += wk * (dt1 * psi3[k, j] + ds1 * dpsi3[k, j])
        for j in range(psi2.shape[1]):
            force[spsi2 + j] -= wk * (dt2 * psi2[k, j] + ds2 * dpsi2[k, j])


@njit(**INLINE)
def _inertia(q, b, moment, inertia, coupling, c):
    """``c``, ``E = E0 + P q``, ``J(q)`` and ``M_wq(q)`` (:meth:`SpatialBody.inertia_terms`) into the arrays given."""
    m = q.shape[0]
    for i in range(3):
        acc = b.first_moment[i]
        for k in range(m):
            acc += b.shape_sum[i, k] * q[k]
        c[i] = acc
    moment[:, :, :] = b.shape_moment
    pi, pj, pk, pl, pv = b.p_i, b.p_j, b.p_k, b.p_l, b.p_v
    for n in range(pv.shape[0]):
        moment[pi[n], pj[n], pk[n]] += pv[n] * q[pl[n]]
    trace = 0.0
    for i in range(3):
        for j in range(3):
            acc = b.second_moment[i, j]
            for k in range(m):
                acc += (b.shape_moment[j, i, k] + moment[i, j, k]) * q[k]
            inertia[i, j] = -acc
        trace -= inertia[i, i]
    for i in range(3):
        inertia[i, i] += trace
    for k in range(m):
        coupling[0, k] = moment[2, 1, k] - moment[1, 2, k]
        coupling[1, k] = moment[0, 2, k] - moment[2, 0, k]
        coupling[2, k] = moment[1, 0, k] - moment[0, 1, k]


@njit(**INLINE)
def _solve6(a, x):
    """Solve ``a x = x`` in place (Gaussian elimination with partial pivoting, a (6, 6) overwritten)."""
    n = 6
    for k in range(n):
        p, best = k, abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                p, best = i, abs(a[i, k])
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
            x[k], x[p] = x[p], x[k]
        for i in range(k + 1, n):
            f = a[i, k] / a[k, k]
            for j in range(k, n):
                a[i, j] -= f * a[k, j]
            x[i] -= f * x[k]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, n):
            acc -= a[i, j] * x[j]
        x[i] = acc / a[i, i]


@njit(cache=True, error_model="numpy")
def spatial_rhs(model, t, y, out, work):
    """The state's rate of the spatial model (:class:`~exu_floatbeam.galerkin.spatial_engine.SpatialGalerkinModel`).

    Parameters
    ----------
    model : SpatialPackedModel
    t : float
    y, out : ndarray, shape (13 + 2 m,)
    work : ndarray, shape (>= spatial_work_size(m),)
    """
    b, f, e = model.body, model.feedback, model.elastic
    m = b.shape_sum.shape[1]
    d, p, q = y[0:3], y[3:7], y[7:7 + m]
    v, w, qd = y[7 + m:10 + m], y[10 + m:13 + m], y[13 + m:13 + 2 * m]
    r = work[0:9].reshape((3, 3))
    rotation_of(p, r)
    c = work[9:12]
    inertia = work[12:21].reshape((3, 3))
    coupling = work[21:21 + 3 * m].reshape((3, m))
    moment = work[21 + 3 * m:21 + 12 * m].reshape((3, 3, m))
    force = work[21 + 12 * m:27 + 13 * m]
    scratch = work[27 + 13 * m:]
    _inertia(q, b, moment, inertia, coupling, c)
    force[:] = 0.0
    if model.path_following:
        feedback_into(t, d, r, q, v, w, qd, b, f, scratch, force)
    # Q_v: the v-rows -R (w x (w x c) + 2 w x Sbar q_dot)
    sq = scratch[60:63]
    for i in range(3):
        acc = 0.0
        for k in range(m):
            acc += b.shape_sum[i, k] * qd[k]
        sq[i] = acc
    wc0, wc1, wc2 = w[1] * c[2] - w[2] * c[1], w[2] * c[0] - w[0] * c[2], w[0] * c[1] - w[1] * c[0]
    l0 = w[1] * wc2 - w[2] * wc1 + 2.0 * (w[1] * sq[2] - w[2] * sq[1])
    l1 = w[2] * wc0 - w[0] * wc2 + 2.0 * (w[2] * sq[0] - w[0] * sq[2])
    l2 = w[0] * wc1 - w[1] * wc0 + 2.0 * (w[0] * sq[1] - w[1] * sq[0])
    for i in range(3):
        force[i] -= r[i, 0] * l0 + r[i, 1] * l1 + r[i, 2] * l2
    # the omega-rows: -w x J w - 2 (tr(B) w - B w), B = E q_dot
    bm = scratch[63:72].reshape((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(m):
                acc += moment[i, j, k] * qd[k]
            bm[i, j] = acc
    jw0 = inertia[0, 0] * w[0] + inertia[0, 1] * w[1] + inertia[0, 2] * w[2]
    jw1 = inertia[1, 0] * w[0] + inertia[1, 1] * w[1] + inertia[1, 2] * w[2]
    jw2 = inertia[2, 0] * w[0] + inertia[2, 1] * w[1] + inertia[2, 2] * w[2]
    trace = bm[0, 0] + bm[1, 1] + bm[2, 2]
    force[3] -= w[1] * jw2 - w[2] * jw1 + 2.0 * (trace * w[0] - (bm[0, 0] * w[0] + bm[0, 1] * w[1] + bm[0, 2] * w[2]))
    force[4] -= w[2] * jw0 - w[0] * jw2 + 2.0 * (trace * w[1] - (bm[1, 0] * w[0] + bm[1, 1] * w[1] + bm[1, 2] * w[2]))
    force[5] -= w[0] * jw1 - w[1] * jw0 + 2.0 * (trace * w[2] - (bm[2, 0] * w[0] + bm[2, 1] * w[1] + bm[2, 2] * w[2]))
    # the q-rows: -(w^T E_k w - |w|^2 tr E_k) - 2 sum_a w_a G_a q_dot
    w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    for k in range(m):
        acc = -w2 * (moment[0, 0, k] + moment[1, 1, k] + moment[2, 2, k])
        for i in range(3):
            acc += w[i] * (moment[i, 0, k] * w[0] + moment[i, 1, k] * w[1] + moment[i, 2, k] * w[2])
        force[6 + k] -= acc
    for n in range(b.g_v.shape[0]):
        force[6 + b.g_k[n]] -= 2.0 * w[b.g_a[n]] * b.g_v[n] * qd[b.g_l[n]]
    # elastic forces
    if e.exact_strain:
        _exact_strain(q, e, force[6:], scratch[114 + 7 * m:123 + 7 * m].reshape((3, 3)))
    else:
        for n in range(e.k_v.shape[0]):
            force[6 + e.k_i[n]] -= e.k_v[n] * q[e.k_j[n]]
    _accelerations(b, r, c, inertia, coupling, force, scratch, out[7 + m:])
    out[0:3] = v
    out[3] = 0.5 * (-p[1] * w[0] - p[2] * w[1] - p[3] * w[2])
    out[4] = 0.5 * (p[0] * w[0] + p[2] * w[2] - p[3] * w[1])
    out[5] = 0.5 * (p[0] * w[1] + p[3] * w[0] - p[1] * w[2])
    out[6] = 0.5 * (p[0] * w[2] + p[1] * w[1] - p[2] * w[0])
    out[7:7 + m] = qd


@njit(**INLINE)
def _accelerations(b, r, c, inertia, coupling, force, scratch, out):
    """Solve ``M nu_dot = force`` by the Schur complement of the constant M_ff into ``out`` (6 + m,)."""
    m = coupling.shape[1]
    a = scratch[72:108].reshape((6, 6))
    x = scratch[108:114]
    inv_f = scratch[114:114 + m]
    inv_ct = scratch[114 + m:114 + 7 * m].reshape((m, 6))     # M_ff^-1 C^T
    inv_f[:] = 0.0
    inv_ct[:, :] = 0.0
    mi, mj, mv = b.minv_i, b.minv_j, b.minv_v
    for n in range(mv.shape[0]):
        i, j, val = mi[n], mj[n], mv[n]
        inv_f[i] += val * force[6 + j]
        for k in range(3):
            inv_ct[i, k] += val * b.shape_sum[k, j]
            inv_ct[i, 3 + k] += val * coupling[k, j]
    a[:, :] = 0.0
    for i in range(3):
        a[i, i] = b.mass
    a[0, 4], a[0, 5], a[1, 3], a[1, 5], a[2, 3], a[2, 4] = c[2], -c[1], -c[2], c[0], c[1], -c[0]     # -[c]x
    for i in range(3):
        for j in range(3):
            a[3 + i, j] = -a[i, 3 + j]
            a[3 + i, 3 + j] = inertia[i, j]
    for i in range(6):
        row = b.shape_sum[i] if i < 3 else coupling[i - 3]
        acc = force[i] if i >= 3 else r[0, i] * force[0] + r[1, i] * force[1] + r[2, i] * force[2]
        for k in range(m):
            acc -= row[k] * inv_f[k]
        x[i] = acc
        for j in range(6):
            s = 0.0
            for k in range(m):
                s += row[k] * inv_ct[k, j]
            a[i, j] -= s
    _solve6(a, x)
    for i in range(3):
        out[i] = r[i, 0] * x[0] + r[i, 1] * x[1] + r[i, 2] * x[2]
        out[3 + i] = x[3 + i]
    for k in range(m):
        acc = inv_f[k]
        for j in range(6):
            acc -= inv_ct[k, j] * x[j]
        out[6 + k] = acc


@njit(cache=True, error_model="numpy")
def spatial_work_size(m):
    """Scratch values :func:`spatial_rhs` needs for ``m`` elastic coordinates.

    Parameters
    ----------
    m : int

    Returns
    -------
    int
    """
    return 27 + 13 * m + 114 + 7 * m + 16


@njit(cache=True, error_model="numpy")
def exudyn_feedback(t, q, q_t, body, feedback, work, out):
    """Add the feedback's generalized forces in the coordinates of an Exudyn Lie-group FFRF body to ``out``.

    Parameters
    ----------
    t : float
    q, q_t : ndarray, shape (6 + m,)
        ``(d, rotation vector, q)`` and ``(v, omega, q_dot)``: the Lie-group node's coordinates are the rotation
        vector, its velocity coordinates the body-frame angular velocity, and the generalized forces on them the
        body-frame moments (the velocity coordinates of :mod:`~exu_floatbeam.model.spatial_body`).
    body : SpatialBodyArrays
    feedback : SpatialFeedbackArrays
    work : ndarray, shape (>= spatial_work_size(m),)
    out : ndarray, shape (6 + m,)
    """
    r = work[0:9].reshape((3, 3))
    exp_into(q[3], q[4], q[5], r)
    m = q.shape[0] - 6
    feedback_into(t, q[0:3], r, q[6:6 + m], q_t[0:3], q_t[3:6], q_t[6:6 + m], body, feedback, work[9:], out)


@njit(cache=True, error_model="numpy")
def exact_strain_beyond_linear(q, elastic, out, scratch):
    """Add ``force(q) + Kbar q`` of the exact strains (the part beyond the object's reduced stiffness) to ``out[6:]``.

    Parameters
    ----------
    q : ndarray, shape (6 + m,)
        The Exudyn object's coordinates (the modal ones from index 6).
    elastic : SpatialElasticArrays
    out : ndarray, shape (6 + m,)
    scratch : ndarray, shape (3, 3)
    """
    modal = q[6:]
    _exact_strain(modal, elastic, out[6:], scratch)
    for n in range(elastic.k_v.shape[0]):
        out[6 + elastic.k_i[n]] += elastic.k_v[n] * modal[elastic.k_j[n]]
