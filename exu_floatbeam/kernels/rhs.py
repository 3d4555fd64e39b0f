"""Compiled (numba) right-hand sides of the discrete model, both deformation variants.

The same equations as the numpy reference (:class:`~exu_floatbeam.model.body.FloatingBody`,
:class:`~exu_floatbeam.model.loads.feedback.FeedbackLoads`, the head and shape variants of
:mod:`~exu_floatbeam.model.head` and :mod:`~exu_floatbeam.model.shape`, the orientation targets
(:mod:`~exu_floatbeam.kernels.targets`), the conforming terms of :mod:`~exu_floatbeam.model.conform`, the ramped
start (:func:`~exu_floatbeam.model.control.head_ramp`), the elastic laws of
:mod:`~exu_floatbeam.model.elastic` and the quasi-static solve of :mod:`~exu_floatbeam.model.quasi_static`),
written as loops over the small arrays (no allocation of temporaries beyond a few vectors of length m).

The entry points take the named tuples of :mod:`exu_floatbeam.kernels.packing` (a
:class:`~exu_floatbeam.kernels.packing.PackedModel`: its ``body``, ``elastic``, ``feedback`` and quasi-static
``static`` arrays) and read their fields once; the helpers they inline take single arrays and the all-scalar
:class:`~exu_floatbeam.kernels.packing.FeedbackLaw` (a tuple of arrays handed on to an inlined helper is
copied, and numba then counts references to all of its arrays at every call).

The kernels compile with the fast-math flags :data:`FAST` (reassociation, contraction to fused multiply-adds,
no signed zeros, reciprocals): the many short dot products then vectorize. Not the flags that assume finite
values: the loops must see a NaN or an infinity to stop a diverging run. The results agree with the numpy path
to round-off (tests/unit/test_compiled.py, tests/unit/test_compiled_variants.py).
"""

import math

from numba import njit

from .body_loads import add_body_loads
from .curves import closest, curvature
from .targets import commanded_pose, rigid_feedforward

FRAME, SECTION = 0, 1          # head kinds
MODAL, NODAL = 0, 1            # shape kinds
DYNAMIC, QUASI_STATIC = 0, 1   # deformation kinds


FAST = {"reassoc", "contract", "nsz", "arcp"}   # see the module docstring
INLINE = dict(cache=True, error_model="numpy", inline="always", fastmath=FAST)


@njit(**INLINE)
def _section_state(zeta, zeta_dot, shape, rot, cos, sin):
    """The head section's axis point, velocity, angle and rate, and ``A J local`` (SectionHead.measure)."""
    lx = ly = sx = sy = rq = rqd = 0.0
    for j in range(zeta.shape[0] - 3):
        lx += shape[0, j] * zeta[3 + j]
        ly += shape[1, j] * zeta[3 + j]
        sx += shape[0, j] * zeta_dot[3 + j]
        sy += shape[1, j] * zeta_dot[3 + j]
        rq += rot[j] * zeta[3 + j]
        rqd += rot[j] * zeta_dot[3 + j]
    jlx, jly = -(cos * ly + sin * lx), cos * lx - sin * ly    # A J local
    theta_dot = zeta_dot[2]
    return (zeta[0] + cos * lx - sin * ly, zeta[1] + sin * lx + cos * ly,
            zeta_dot[0] + theta_dot * jlx + cos * sx - sin * sy, zeta_dot[1] + theta_dot * jly + sin * sx + cos * sy,
            zeta[2] + rq, theta_dot + rqd, jlx, jly)


@njit(**INLINE)
def _head_loads(t, zeta, zeta_dot, law, curve, shape, rot, stations, weights, nodes, cumulative, arc_ends, mass,
                inertia0, fm, out):
    """Adds the generalized forces of (10a), (10b) (and the target's acceleration feedforward) to ``out``."""
    kd, kbd, kt, kbt = law.position_gain, law.velocity_gain, law.angle_gain, law.angular_velocity_gain
    g1, g2 = law.gap1, law.gap2
    x, y, tvx, tvy, angle, rate, ax, ay, alpha = commanded_pose(law.target, law.curve_kind, curve, t, law.speed,
                                                                stations, weights, nodes, cumulative, arc_ends)
    theta, theta_dot = zeta[2], zeta_dot[2]
    cos, sin = math.cos(theta), math.sin(theta)
    gx, gy = cos * g1 - sin * g2, sin * g1 + cos * g2          # A g
    grx, gry = -theta_dot * gy, theta_dot * gx                 # theta_dot J A g
    section = law.head == SECTION
    if section:
        px, py, vx, vy, meas, meas_rate, jlx, jly = _section_state(zeta, zeta_dot, shape, rot, cos, sin)
    else:
        px, py, vx, vy, meas, meas_rate, jlx, jly = zeta[0], zeta[1], zeta_dot[0], zeta_dot[1], theta, theta_dot, \
            0.0, 0.0
    fx = kd * (x - px - gx) + kbd * (tvx - vx - grx)
    fy = kd * (y - py - gy) + kbd * (tvy - vy - gry)
    torque = kt * (angle - meas) + kbt * (rate - meas_rate)
    if law.acceleration_feedforward > 0.0:
        ff1, ff2, ff_torque = rigid_feedforward(law.acceleration_feedforward, mass, inertia0, fm, angle, rate, ax, ay,
                                                alpha)
        fx, fy, torque = fx + ff1, fy + ff2, torque + ff_torque
    if law.head_ramp > 0.0 and t < law.head_ramp:      # a band-limited start: model.control.head_ramp
        x = max(t, 0.0) / law.head_ramp
        factor = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
        fx, fy, torque = factor * fx, factor * fy, factor * torque
    out[0] += fx
    out[1] += fy
    if section:       # the force at the head axis point, the torque on the section angle
        out[2] += jlx * fx + jly * fy + torque
        lfx, lfy = cos * fx + sin * fy, cos * fy - sin * fx    # A^T F
        for j in range(out.shape[0] - 3):
            out[3 + j] += shape[0, j] * lfx + shape[1, j] * lfy + rot[j] * torque
    else:
        out[2] += torque


@njit(**INLINE)
def _modal_shape(zeta, law, curve, w, ww, p_local, rows, moment, psi_rows, weights, feedforward, reaction, out):
    """Adds the modal (10c) on the w-rows to ``out``; with ``feedforward`` the curvature feedforward on the
    psi-rows, with ``reaction`` the springs' line load on the frame rows (:mod:`~exu_floatbeam.model.conform`)."""
    kb, g2 = law.shape_gain, law.gap2
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    total = lever = 0.0
    for i in range(p_local.shape[0]):
        px, py = zeta[0] + p_local[i] * cos, zeta[1] + p_local[i] * sin
        s_bar, fx, fy, _, _ = closest(law.curve_kind, curve, px, py)
        wi = 0.0
        for j in range(rows.shape[0]):
            wi += w[i, j] * zeta[3 + rows[j]]
        load = kb * (((fx - px) * -sin + (fy - py) * cos) - g2 - wi)
        for j in range(rows.shape[0]):
            out[3 + rows[j]] += ww[i, j] * load
        if feedforward:
            kappa = curvature(law.curve_kind, curve, s_bar)
            for j in range(psi_rows.shape[0]):
                out[3 + psi_rows[j]] += moment[i, j] * kappa
        if reaction:
            total += weights[i] * load
            lever += weights[i] * load * p_local[i]
    if reaction:
        out[0] += -sin * total
        out[1] += cos * total
        out[2] += lever


@njit(**INLINE)
def _nodal_shape(zeta, law, curve, axis, stations, weights, out):
    """Adds the nodal springs' generalized forces to ``out``."""
    kb = law.shape_gain
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    m = zeta.shape[0] - 3
    for i in range(stations.shape[0]):
        ux, uy = stations[i] - 1.0, 0.0
        for j in range(m):
            ux += axis[i, 0, j] * zeta[3 + j]
            uy += axis[i, 1, j] * zeta[3 + j]
        px, py = zeta[0] + cos * ux - sin * uy, zeta[1] + sin * ux + cos * uy
        _, fx, fy, _, _ = closest(law.curve_kind, curve, px, py)
        k = kb * weights[i]
        fx, fy = k * (fx - px), k * (fy - py)
        lx, ly = fx * cos + fy * sin, -fx * sin + fy * cos      # A^T F_i
        out[0] += fx
        out[1] += fy
        out[2] += ux * ly - uy * lx
        for j in range(m):
            out[3 + j] += axis[i, 0, j] * lx + axis[i, 1, j] * ly


@njit(**INLINE)
def _feedback(t, zeta, zeta_dot, law, curve, shape, rot, w, ww, p_local, rows, moment, psi_rows, axis, stations,
              weights, nodes, cumulative, arc_ends, mass, inertia0, fm, out):
    """All feedback generalized forces into ``out`` (overwritten)."""
    for i in range(out.shape[0]):
        out[i] = 0.0
    _head_loads(t, zeta, zeta_dot, law, curve, shape, rot, stations, weights, nodes, cumulative, arc_ends, mass,
                inertia0, fm, out)
    if law.shape_gain != 0.0 or law.curvature_feedforward:
        if law.shape == MODAL:
            _modal_shape(zeta, law, curve, w, ww, p_local, rows, moment, psi_rows, weights, law.curvature_feedforward,
                         law.spring_reaction, out)
        else:
            _nodal_shape(zeta, law, curve, axis, stations, weights, out)


@njit(cache=True, error_model="numpy", fastmath=FAST)
def feedback_loads(t, zeta, zeta_dot, body, feedback, out):
    """All feedback generalized forces (:meth:`FeedbackLoads.loads`), written into ``out``.

    Parameters
    ----------
    t : float
    zeta, zeta_dot : ndarray, shape (3+m,)
    body : BodyArrays
    feedback : FeedbackArrays
    out : ndarray, shape (3+m,)
        Overwritten.
    """
    f, b = feedback, body
    _feedback(t, zeta, zeta_dot, f.law, f.curve, b.head_shape, b.head_rotation, f.modal_w, f.modal_w_weighted,
              f.modal_offsets, f.modal_rows, f.conform_moment, f.conform_psi_rows, b.axis_shapes, b.stations,
              b.weights, f.arc_nodes, f.arc_cumulative, f.arc_ends, b.mass, b.inertia0, b.first_moment, out)


@njit(**INLINE)
def _quadratic_velocity(theta, q, theta_dot, q_dot, fm, sbar, mff, h0, gyro, out):
    """``Q_v`` (:meth:`FloatingBody.quadratic_velocity`) added to ``out``."""
    m = q.shape[0]
    cx, cy, vx, vy = fm[0], fm[1], 0.0, 0.0
    for j in range(m):
        cx += sbar[0, j] * q[j]
        cy += sbar[1, j] * q[j]
        vx += sbar[0, j] * q_dot[j]
        vy += sbar[1, j] * q_dot[j]
    w2, w2x2 = theta_dot * theta_dot, 2.0 * theta_dot
    lx, ly = w2 * cx + w2x2 * vy, w2 * cy - w2x2 * vx
    cos, sin = math.cos(theta), math.sin(theta)
    out[0] += cos * lx - sin * ly
    out[1] += sin * lx + cos * ly
    hq_qd = 0.0
    for i in range(m):
        hq, gq = h0[i], 0.0
        for j in range(m):
            hq += mff[i, j] * q[j]
            gq += gyro[i, j] * q_dot[j]
        hq_qd += hq * q_dot[i]
        out[3 + i] += w2 * hq - w2x2 * gq
    out[2] += -w2x2 * hq_qd


@njit(**INLINE)
def _accelerations(theta, q, force, inertia0, fm, sbar, mff, h0, g0, gyro, minv, sinvt, schur, out, work):
    """Solve ``M(theta, q) zeta_ddot = force`` into ``out`` (see :func:`accelerations`)."""
    m = q.shape[0]
    cos, sin = math.cos(theta), math.sin(theta)
    fx, fy = cos * force[0] + sin * force[1], cos * force[1] - sin * force[0]
    k, k_inv, f_inv = work[:m], work[m:2 * m], work[2 * m:3 * m]
    for i in range(m):
        acc = g0[i]
        for j in range(m):
            acc += gyro[i, j] * q[j]
        k[i] = acc
    for i in range(m):
        a_k = a_f = 0.0
        for j in range(m):
            a_k += minv[i, j] * k[j]
            a_f += minv[i, j] * force[3 + j]
        k_inv[i], f_inv[i] = a_k, a_f
    cx, cy, skx, sky, sfx, sfy = fm[0], fm[1], 0.0, 0.0, 0.0, 0.0
    m_tt, k_k, kf = inertia0, 0.0, 0.0
    for j in range(m):
        cx += sbar[0, j] * q[j]
        cy += sbar[1, j] * q[j]
        skx += sbar[0, j] * k_inv[j]
        sky += sbar[1, j] * k_inv[j]
        sfx += sbar[0, j] * f_inv[j]
        sfy += sbar[1, j] * f_inv[j]
        mq = 0.0
        for i in range(m):
            mq += mff[j, i] * q[i]
        m_tt += (h0[j] + h0[j] + mq) * q[j]
        k_k += k[j] * k_inv[j]
        kf += k_inv[j] * force[3 + j]
    m_tt -= k_k
    bx, by = -cy - skx, cx - sky
    rx, ry, r_theta = fx - sfx, fy - sfy, force[2] - kf
    p11, p12, p22 = schur[0, 0], schur[0, 1], schur[1, 1]
    pbx, pby = p11 * bx + p12 * by, p12 * bx + p22 * by
    theta_ddot = (r_theta - pbx * rx - pby * ry) / (m_tt - pbx * bx - pby * by)
    ax = p11 * (rx - bx * theta_ddot) + p12 * (ry - by * theta_ddot)
    ay = p12 * (rx - bx * theta_ddot) + p22 * (ry - by * theta_ddot)
    out[0], out[1], out[2] = cos * ax - sin * ay, sin * ax + cos * ay, theta_ddot
    for i in range(m):
        out[3 + i] = f_inv[i] - (sinvt[i, 0] * ax + sinvt[i, 1] * ay) - theta_ddot * k_inv[i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def accelerations(theta, q, force, body, out, work):
    """Solve ``M(theta, q) zeta_ddot = force`` (:meth:`FloatingBody.accelerations`) into ``out``.

    Parameters
    ----------
    theta : float
    q : ndarray, shape (m,)
    force : ndarray, shape (3+m,)
    body : BodyArrays
    out : ndarray, shape (3+m,)
    work : ndarray, shape (>= 3 m,)
        Scratch space.
    """
    b = body
    _accelerations(theta, q, force, b.inertia0, b.first_moment, b.shape_sum, b.modal_mass, b.h0, b.g0, b.gyro,
                   b.modal_mass_inv, b.shape_sum_inv_t, b.schur_translation_inv, out, work)


@njit(**INLINE)
def _static(rigid, law, curve, w, ww, p_local, rows, moment, psi_rows, weights, lu, piv, q, work):
    """The quasi-static amplitudes into ``q`` (see :func:`static_deformation`)."""
    for i in range(q.shape[0]):
        q[i] = 0.0
    if law.shape_gain != 0.0 or law.curvature_feedforward:
        n = 3 + q.shape[0]
        zeta, out = work[:n], work[n:2 * n]
        for i in range(n):
            zeta[i] = rigid[i] if i < 3 else 0.0
            out[i] = 0.0
        # W^T diag(l) kb (gap - g2) at b = 0, and the curvature feedforward
        _modal_shape(zeta, law, curve, w, ww, p_local, rows, moment, psi_rows, weights, law.curvature_feedforward,
                     False, out)
        for i in range(q.shape[0]):
            q[i] = out[3 + i]
    for i in range(q.shape[0]):                   # P L U q = rest (LAPACK getrs, no transpose)
        j = piv[i]
        if j != i:
            q[i], q[j] = q[j], q[i]
    for i in range(q.shape[0]):
        for j in range(i):
            q[i] -= lu[i, j] * q[j]
    for i in range(q.shape[0] - 1, -1, -1):
        for j in range(i + 1, q.shape[0]):
            q[i] -= lu[i, j] * q[j]
        q[i] /= lu[i, i]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def static_deformation(rigid, body, feedback, static, q, work):
    """The quasi-static amplitudes at the frame pose ``rigid`` (:meth:`QuasiStaticDeformation.deformation`).

    Parameters
    ----------
    rigid : ndarray, shape (>= 3,)
    body : BodyArrays
    feedback : FeedbackArrays
    static : StaticArrays
    q : ndarray, shape (m,)
        Written in place.
    work : ndarray, shape (>= 2 (3 + m),)
        Scratch space.
    """
    f = feedback
    _static(rigid, f.law, f.curve, f.modal_w, f.modal_w_weighted, f.modal_offsets, f.modal_rows, f.conform_moment,
            f.conform_psi_rows, body.weights, static.lu, static.pivots, q, work)


@njit(**INLINE)
def _exact_strain_force(q, u0, nu, w0, nw, p0, npsi, du, dw, pp, dpp, wq, a1, a2, force):
    """Adds ``-dU/dq`` of the exact strains to ``force`` (m,) (see ExactStrainForce)."""
    for k in range(len(wq)):
        eu, ew, ep, edp = 0.0, 0.0, 0.0, 0.0
        for j in range(nu):
            eu += du[k, j] * q[u0 + j]
        for j in range(nw):
            ew += dw[k, j] * q[w0 + j]
        for j in range(npsi):
            ep += pp[k, j] * q[p0 + j]
            edp += dpp[k, j] * q[p0 + j]
        c, s = math.cos(ep), math.sin(ep)
        eps = (1.0 + eu) * c + ew * s - 1.0
        gam = ew * c - (1.0 + eu) * s
        fu = wq[k] * (a1 * eps * c - gam * s)
        fw = wq[k] * (a1 * eps * s + gam * c)
        fp = wq[k] * (a1 * eps * gam - gam * (1.0 + eps))
        fdp = wq[k] * a1 * a2 * edp
        for j in range(nu):
            force[u0 + j] -= fu * du[k, j]
        for j in range(nw):
            force[w0 + j] -= fw * dw[k, j]
        for j in range(npsi):
            force[p0 + j] -= fp * pp[k, j] + fdp * dpp[k, j]


@njit(cache=True, error_model="numpy", fastmath=FAST)
def rhs(model, t, y, out, work):
    """The rate of either deformation variant (``model.kind`` :data:`DYNAMIC` or :data:`QUASI_STATIC`).

    ``DYNAMIC``: ``y = (zeta, zeta_dot)``, the rate ``(zeta_dot, M^-1 (Q_c + Q_v + Q_e(q) + Q_loads))`` (the
    body loads of :mod:`~exu_floatbeam.kernels.body_loads`)
    (:class:`~exu_floatbeam.galerkin.deformation_rows.DynamicRows`); ``QUASI_STATIC``: ``y = (d1, d2, theta,
    rates)``, the rigid rows at the static deformation
    (:class:`~exu_floatbeam.galerkin.deformation_rows.QuasiStaticRows`).

    Parameters
    ----------
    model : PackedModel
    t : float
    y, out : ndarray, shape (n_state,)
    work : ndarray, shape (>= work_size(m),)
        Scratch space (:func:`work_size`).
    """
    b, e, f = model.body, model.elastic, model.feedback
    fm, sbar, mff, h0 = b.first_moment, b.shape_sum, b.modal_mass, b.h0
    shape, rot = b.head_shape, b.head_rotation
    law, curve = f.law, f.curve
    w, ww, p_local, rows = f.modal_w, f.modal_w_weighted, f.modal_offsets, f.modal_rows
    moment, psi_rows = f.conform_moment, f.conform_psi_rows
    nodes, cumulative, arc_ends = f.arc_nodes, f.arc_cumulative, f.arc_ends
    m = mff.shape[0]
    if model.kind == DYNAMIC:
        nc = 3 + m
        zeta, zeta_dot = y[:nc], y[nc:]
        q, q_dot = zeta[3:], zeta_dot[3:]
        force = work[:nc]
        if law.path_following:
            _feedback(t, zeta, zeta_dot, law, curve, shape, rot, w, ww, p_local, rows, moment, psi_rows, b.axis_shapes,
                      b.stations, b.weights, nodes, cumulative, arc_ends, b.mass, b.inertia0, fm, force)
        else:
            for i in range(nc):
                force[i] = 0.0
        ld = model.loads
        add_body_loads(t, zeta, zeta_dot, ld.gravity_on, ld.gravity, ld.damping_on, ld.damping, ld.friction_on,
                       ld.friction, ld.friction_psi, ld.muscle_on, ld.muscle, ld.muscle_sin, ld.muscle_cos,
                       ld.rotation_on, ld.rotation, ld.contact_on, ld.contact_kind, ld.contact_curve,
                       ld.contact_vertices, ld.contact,
                       b.mass, fm, sbar, b.axis_shapes, b.stations, b.weights, force)
        _quadratic_velocity(zeta[2], q, zeta_dot[2], q_dot, fm, sbar, mff, h0, b.gyro, force)
        if e.exact_strain:
            _exact_strain_force(q, e.u_start, e.n_u, e.w_start, e.n_w, e.psi_start, e.n_psi, e.du, e.dw, e.psi,
                                e.dpsi, e.weights, e.alpha1, e.alpha2, force[3:])
        else:
            stiffness = e.stiffness
            for i in range(m):
                acc = 0.0
                for j in range(m):
                    acc += stiffness[i, j] * q[j]
                force[3 + i] -= acc
        for i in range(nc):
            out[i] = zeta_dot[i]
        _accelerations(zeta[2], q, force, b.inertia0, fm, sbar, mff, h0, b.g0, b.gyro, b.modal_mass_inv,
                       b.shape_sum_inv_t, b.schur_translation_inv, out[nc:], work[nc:])
        return
    q = work[:m]
    _static(y, law, curve, w, ww, p_local, rows, moment, psi_rows, b.weights, model.static.lu, model.static.pivots,
            q, work[m:])
    cos, sin = math.cos(y[2]), math.sin(y[2])
    cx, cy, inertia = fm[0], fm[1], b.inertia0
    for j in range(m):
        cx += sbar[0, j] * q[j]
        cy += sbar[1, j] * q[j]
        mq = 0.0
        for i in range(m):
            mq += mff[j, i] * q[i]
        inertia += (2.0 * h0[j] + mq) * q[j]
    cgx, cgy = cos * cx - sin * cy, sin * cx + cos * cy            # A c
    w2 = y[5] * y[5]
    force = work[m:m + 3]
    for i in range(3):
        force[i] = 0.0
    _head_loads(t, y[:3], y[3:], law, curve, shape, rot, b.stations, b.weights, nodes, cumulative, arc_ends, b.mass,
                b.inertia0, fm, force)
    if law.spring_reaction:        # the springs' line load at the static deformation, on the frame rows
        n = 3 + m
        zeta, reaction = work[m + 3:m + 3 + n], work[m + 3 + n:m + 3 + 2 * n]
        for i in range(n):
            zeta[i] = y[i] if i < 3 else q[i - 3]
            reaction[i] = 0.0
        _modal_shape(zeta, law, curve, w, ww, p_local, rows, moment, psi_rows, b.weights, False, True, reaction)
        for i in range(3):
            force[i] += reaction[i]
    f0, f1, f2 = force[0] + w2 * cgx, force[1] + w2 * cgy, force[2]
    mass, a0, a1 = b.mass, -cgy, cgx                                # A J c
    theta_ddot = (f2 - (a0 * f0 + a1 * f1) / mass) / (inertia - (a0 * a0 + a1 * a1) / mass)
    for i in range(3):
        out[i] = y[3 + i]
    out[3], out[4], out[5] = (f0 - a0 * theta_ddot) / mass, (f1 - a1 * theta_ddot) / mass, theta_ddot


@njit(cache=True, error_model="numpy", fastmath=FAST)
def work_size(m):
    """Scratch values :func:`rhs` needs for ``m`` elastic coordinates.

    Parameters
    ----------
    m : int

    Returns
    -------
    int
    """
    return 4 * (3 + m)
