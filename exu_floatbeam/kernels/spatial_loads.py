"""Compiled (numba) spatial feedback: the head PD on position and orientation and the distributed springs.

The twin of :class:`~exu_floatbeam.model.loads.spatial_feedback.SpatialFeedbackLoads` (the tested reference):
:func:`feedback_into` adds the generalized forces of the head variant (frame or section) and of the shape variant
(modal or nodal) to a force vector, with the target and the closest points of
:mod:`exu_floatbeam.kernels.space_curves`.
"""

from numba import njit

from .rotations import exp_into, log_of
from .space_curves import space_closest, space_frame

FRAME, SECTION = 0, 1
MODAL, NODAL = 0, 1
INLINE = dict(cache=True, error_model="numpy", inline="always")


@njit(**INLINE)
def _head(t, d, r, q, v, w, qd, law, curve, shape, rot, work, out):
    """Adds the head force and torque (10a), (10b) of the frame or section variant to ``out``."""
    frame, meas, rs = work[:18], work[18:27].reshape((3, 3)), work[27:36].reshape((3, 3))
    local, rate, theta, theta_rate = work[36:39], work[39:42], work[42:45], work[45:48]
    space_frame(law.curve_kind, curve, law.speed * t, frame)
    m = q.shape[0]
    section = law.head == SECTION
    local[:] = 0.0          # the measured point's ubar (S_h q for the section, 0 for the frame) and its rate
    rate[:] = 0.0
    theta[:] = 0.0          # the section rotation Theta_h q and its rate
    theta_rate[:] = 0.0
    if section:
        for i in range(3):
            for j in range(m):
                local[i] += shape[i, j] * q[j]
                rate[i] += shape[i, j] * qd[j]
                theta[i] += rot[i, j] * q[j]
                theta_rate[i] += rot[i, j] * qd[j]
    g = (law.gap1, law.gap2, law.gap3)
    # body components of the measured point plus the gap, and of its velocity
    bx, by, bz = local[0] + g[0], local[1] + g[1], local[2] + g[2]
    cx = w[1] * bz - w[2] * by + rate[0]
    cy = w[2] * bx - w[0] * bz + rate[1]
    cz = w[0] * by - w[1] * bx + rate[2]
    kd, kbd, kt, kbt, speed = law.position_gain, law.velocity_gain, law.angle_gain, law.angular_velocity_gain, \
        law.speed
    f = work[48:51]
    tq = work[51:54]
    for i in range(3):
        position = d[i] + r[i, 0] * bx + r[i, 1] * by + r[i, 2] * bz
        velocity = v[i] + r[i, 0] * cx + r[i, 1] * cy + r[i, 2] * cz
        f[i] = kd * (frame[i] - position) + kbd * (speed * frame[3 + i] - velocity)
    if section:
        exp_into(theta[0], theta[1], theta[2], rs)
        for i in range(3):
            for k in range(3):
                meas[i, k] = r[i, 0] * rs[0, k] + r[i, 1] * rs[1, k] + r[i, 2] * rs[2, k]
    else:
        for i in range(3):
            for k in range(3):
                meas[i, k] = r[i, k]
    for i in range(3):          # rs <- R_t^T R_measured (frame[6:15] holds R_t row by row)
        for k in range(3):
            rs[i, k] = frame[6 + i] * meas[0, k] + frame[9 + i] * meas[1, k] + frame[12 + i] * meas[2, k]
    e0, e1, e2 = log_of(rs)
    w0, w1, w2 = w[0] + theta_rate[0], w[1] + theta_rate[1], w[2] + theta_rate[2]
    rel = work[54:57]           # omega_t - omega, global
    for i in range(3):
        rel[i] = speed * frame[15 + i] - (r[i, 0] * w0 + r[i, 1] * w1 + r[i, 2] * w2)
    eps = (e0, e1, e2)
    for k in range(3):          # the target frame's components, the roll (k = 0) scaled
        tq[k] = -kt * eps[k] + kbt * (frame[6 + k] * rel[0] + frame[9 + k] * rel[1] + frame[12 + k] * rel[2])
    tq[0] *= law.roll_scale
    l0, l1, l2 = tq[0], tq[1], tq[2]
    for i in range(3):
        tq[i] = frame[6 + 3 * i] * l0 + frame[7 + 3 * i] * l1 + frame[8 + 3 * i] * l2
    # the force at the measured point, the torque on the frame (and on the section rotation)
    lfx = r[0, 0] * f[0] + r[1, 0] * f[1] + r[2, 0] * f[2]
    lfy = r[0, 1] * f[0] + r[1, 1] * f[1] + r[2, 1] * f[2]
    lfz = r[0, 2] * f[0] + r[1, 2] * f[1] + r[2, 2] * f[2]
    lt0 = r[0, 0] * tq[0] + r[1, 0] * tq[1] + r[2, 0] * tq[2]
    lt1 = r[0, 1] * tq[0] + r[1, 1] * tq[1] + r[2, 1] * tq[2]
    lt2 = r[0, 2] * tq[0] + r[1, 2] * tq[1] + r[2, 2] * tq[2]
    lx, ly, lz = local[0], local[1], local[2]
    out[0] += f[0]
    out[1] += f[1]
    out[2] += f[2]
    out[3] += ly * lfz - lz * lfy + lt0
    out[4] += lz * lfx - lx * lfz + lt1
    out[5] += lx * lfy - ly * lfx + lt2
    if section:
        for j in range(m):
            out[6 + j] += (shape[0, j] * lfx + shape[1, j] * lfy + shape[2, j] * lfz
                           + rot[0, j] * lt0 + rot[1, j] * lt1 + rot[2, j] * lt2)


@njit(**INLINE)
def _modal_shape(d, r, q, law, curve, w2, w2w, w3, w3w, p_local, start2, start3, out):
    """Adds the modal springs' generalized forces on the w2- and w3-amplitudes to ``out``."""
    kb = law.shape_gain
    n2, n3 = w2.shape[1], w3.shape[1]
    for i in range(p_local.shape[0]):
        px, py, pz = d[0] + p_local[i] * r[0, 0], d[1] + p_local[i] * r[1, 0], d[2] + p_local[i] * r[2, 0]
        _, fx, fy, fz = space_closest(law.curve_kind, curve, px, py, pz)
        gx, gy, gz = fx - px, fy - py, fz - pz
        v2 = v3 = 0.0
        for j in range(n2):
            v2 += w2[i, j] * q[start2 + j]
        for j in range(n3):
            v3 += w3[i, j] * q[start3 + j]
        b2 = kb * (gx * r[0, 1] + gy * r[1, 1] + gz * r[2, 1] - law.gap2 - v2)
        b3 = kb * (gx * r[0, 2] + gy * r[1, 2] + gz * r[2, 2] - law.gap3 - v3)
        for j in range(n2):
            out[6 + start2 + j] += w2w[i, j] * b2
        for j in range(n3):
            out[6 + start3 + j] += w3w[i, j] * b3


@njit(**INLINE)
def _nodal_shape(d, r, q, law, curve, axis, stations, weights, out):
    """Adds the nodal springs' generalized forces to ``out``."""
    kb = law.shape_gain
    m = q.shape[0]
    for i in range(stations.shape[0]):
        ux, uy, uz = stations[i] - 1.0, 0.0, 0.0
        for j in range(m):
            ux += axis[i, 0, j] * q[j]
            uy += axis[i, 1, j] * q[j]
            uz += axis[i, 2, j] * q[j]
        px = d[0] + r[0, 0] * ux + r[0, 1] * uy + r[0, 2] * uz
        py = d[1] + r[1, 0] * ux + r[1, 1] * uy + r[1, 2] * uz
        pz = d[2] + r[2, 0] * ux + r[2, 1] * uy + r[2, 2] * uz
        _, fx, fy, fz = space_closest(law.curve_kind, curve, px, py, pz)
        k = kb * weights[i]
        fx, fy, fz = k * (fx - px), k * (fy - py), k * (fz - pz)
        lx = r[0, 0] * fx + r[1, 0] * fy + r[2, 0] * fz
        ly = r[0, 1] * fx + r[1, 1] * fy + r[2, 1] * fz
        lz = r[0, 2] * fx + r[1, 2] * fy + r[2, 2] * fz
        out[0] += fx
        out[1] += fy
        out[2] += fz
        out[3] += uy * lz - uz * ly
        out[4] += uz * lx - ux * lz
        out[5] += ux * ly - uy * lx
        for j in range(m):
            out[6 + j] += axis[i, 0, j] * lx + axis[i, 1, j] * ly + axis[i, 2, j] * lz


@njit(**INLINE)
def feedback_into(t, d, r, q, v, w, qd, body, feedback, work, out):
    """All feedback generalized forces added to ``out`` (6 + m,).

    Parameters
    ----------
    t : float
    d, r, q, v, w, qd
        The frame's position, rotation matrix, elastic coordinates and their rates (as :func:`_head` reads them).
    body, feedback
        The compiled body and feedback records.
    work : ndarray
        Scratch.
    out : ndarray, shape (6 + m,)
        Added to.
    """
    law, curve = feedback.law, feedback.curve
    _head(t, d, r, q, v, w, qd, law, curve, body.head_shape, body.head_rotation, work, out)
    if law.shape_gain != 0.0:
        if law.shape == MODAL:
            _modal_shape(d, r, q, law, curve, feedback.w2, feedback.w2_weighted, feedback.w3, feedback.w3_weighted,
                         feedback.p_local, feedback.start2, feedback.start3, out)
        else:
            _nodal_shape(d, r, q, law, curve, body.axis_shapes, body.stations, body.weights, out)
