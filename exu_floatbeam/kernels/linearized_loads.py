"""Compiled loads with their Jacobians: what the Exudyn engine holds to first order over a time step.

One call gives the generalized forces ``f`` of every load the package computes itself (the nonlinear part of the
exact-strain law beyond ``Kbar q``, the head feedback (10a), (10b) at the frame or the head section, the modal
shape feedback (10c) with its conforming terms or the nodal springs, the anisotropic plane friction, the substrate
contact on the exact curve or on facets) and, on
request, their Jacobians ``Jq = df/dzeta`` and ``Jv = df/dzeta_dot``, analytic (tests/unit/test_linearized_loads.py
checks them against central differences and the forces against the numpy reference laws). The Exudyn engine hands
``f + Jq (zeta - zeta0) + Jv (zeta_dot - zeta_dot0)`` to one ``ObjectGenericODE2``
(:mod:`exu_floatbeam.exudyn_model.held_loads`).

Conventions (zeta = (d1, d2, theta, q), n = 3 + m): a point with body-frame position ``u`` and shape rows ``S``
sits at ``p = d + A u`` and moves with ``v = P zeta_dot``, ``P = [I, A J u, A S]``. A global force ``F`` on it has
the generalized force ``P^T F``, whose Jacobian is ``P^T dF/dzeta`` plus the geometric terms of ``P``
(theta-theta ``-F . A u``, theta-q_j and q_j-theta ``F . A J S_j``); ``dv/dzeta = [0, -theta_dot A u + A J S
q_dot, theta_dot A J S_j]``. The sums ``P^T dF/dzeta`` of all point forces are one matrix product at the end.

The closest substrate points and the commanded pose enter as arrays (:data:`PROJECTION_COLUMNS`,
:data:`TARGET_SIZE`): filled here for the closed-form curves and the paper's target (``HeldLaw.projection_in_kernel``,
``target_in_kernel``), by the caller otherwise (a SplineCurve, a user's Curve, the mean-axis target). Moving the foot
of the closest point with the point: ``d foot / dp = t t^T / (1 - kappa delta)`` (``t`` the unit tangent, ``kappa``
the curvature per arc length, ``delta`` the signed distance along ``J t``); its parameter ``ds/dp = t^T /
(|eta'| (1 - kappa delta))``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .curves import PAPER, closest, frame
from .packing import ElasticArrays
from .rhs import FRAME, INLINE, MODAL, NODAL, SECTION, _exact_strain_force, _section_state
from .substrate_contact import FACETS, midpoint_spacing, station_contact

NONE = -1                 # no head feedback / shape feedback (and no closed-form curve)
HEAD, SHAPE, FRICTION, ELASTIC, CONTACT = 1, 2, 4, 8, 16   # the parts of held_loads (a bit mask)
ALL_PARTS = HEAD | SHAPE | FRICTION | ELASTIC | CONTACT
TARGET_SIZE = 9           # x, y, vx, vy, angle, rate, feedforward (F1, F2, tau)
PROJECTION_COLUMNS = 8    # s, foot x, foot y, unit tangent x, y, curvature, |eta'|, d curvature / ds
__all__ = ["HeldLaw", "HeldArrays", "held_loads", "shape_points", "NONE", "FRAME", "SECTION", "MODAL", "NODAL",
           "TARGET_SIZE", "PROJECTION_COLUMNS", "work_rows", "HEAD", "SHAPE", "FRICTION", "ELASTIC", "CONTACT",
           "ALL_PARTS"]


class HeldLaw(NamedTuple):
    """The scalars of the held loads: which parts are on, gains, speed, gap, friction coefficients.

    Attributes
    ----------
    head, shape : int
        :data:`FRAME`/:data:`SECTION`, :data:`MODAL`/:data:`NODAL`, or :data:`NONE` (no path following / no
        shape feedback).
    curve_kind : int
        The :class:`~exu_floatbeam.kernels.curves.CurveSpec` kind, or :data:`NONE` for a curve without a closed form.
    position_gain, velocity_gain, angle_gain, angular_velocity_gain, shape_gain : float
        kd, kbd, kt, kbt, kb.
    speed, gap1, gap2 : float
    target_in_kernel, projection_in_kernel : bool
        The commanded pose (the paper's target point, no feedforward) and the closest points are computed here.
    curvature_feedforward, spring_reaction : bool
        The conforming terms of the modal shape feedback.
    exact_strain, friction : bool
        The exact-strain law's nonlinear part; the plane friction.
    forward, backward, lateral, friction_gravity, regularization_velocity : float
        The plane friction's law.
    contact : bool
        The substrate contact (its numbers in :attr:`HeldArrays.contact`).
    contact_kind : int
        The contact substrate's closed-form curve kind, or :data:`~exu_floatbeam.kernels.substrate_contact.FACETS`.
    """

    head: int
    shape: int
    curve_kind: int
    position_gain: float
    velocity_gain: float
    angle_gain: float
    angular_velocity_gain: float
    shape_gain: float
    speed: float
    gap1: float
    gap2: float
    target_in_kernel: bool
    projection_in_kernel: bool
    curvature_feedforward: bool
    spring_reaction: bool
    exact_strain: bool
    friction: bool
    forward: float
    backward: float
    lateral: float
    friction_gravity: float
    regularization_velocity: float
    contact: bool
    contact_kind: int


class HeldArrays(NamedTuple):
    """Everything :func:`held_loads` takes besides the state.

    Attributes
    ----------
    law : HeldLaw
    curve : ndarray, shape (8,)
        The closed-form curve's parameters (zeros without one).
    elastic : ElasticArrays
        The exact-strain law (placeholders for the linear one).
    stations, weights : ndarray, shape (N,)
    axis_shapes : ndarray, shape (N, 2, m)
    head_shape : ndarray, shape (2, m)
    head_rotation : ndarray, shape (m,)
    modal_w, modal_w_weighted : ndarray, shape (N, n_w)
        W and diag(l) W of the modal shape feedback.
    modal_rows : ndarray, shape (n_w,), int64
        The w-amplitudes' rows in q.
    modal_stiffness : ndarray, shape (n_w, n_w)
        kb W^T diag(l) W.
    moment_weighted : ndarray, shape (N, n_psi)
        k_ff alpha1 alpha2 diag(l) psibar' (curvature feedforward).
    psi_rows : ndarray, shape (n_psi,), int64
    station_psi : ndarray, shape (N, m)
        psi at the stations as rows on q (plane friction).
    nodal_shape_sum : ndarray, shape (2, m)
        ``sum kb l_i S_i`` of the stations' axis shapes (nodal springs).
    nodal_gram : ndarray, shape (m, m)
        ``sum kb l_i S_i^T S_i``.
    contact : ndarray, shape (7,)
        The substrate contact's R, side sign, k, c (per unit length), mu, v_reg and the facets searched on either
        side of the nearest (:func:`~exu_floatbeam.kernels.body_loads.load_arrays`' layout).
    contact_curve : ndarray, shape (8,)
        The contact substrate's closed-form parameters (exact geometry).
    contact_vertices : ndarray, shape (K + 1, 2)
        Its facets' vertices (facet geometry).
    """

    law: HeldLaw
    curve: np.ndarray
    elastic: ElasticArrays
    stations: np.ndarray
    weights: np.ndarray
    axis_shapes: np.ndarray
    head_shape: np.ndarray
    head_rotation: np.ndarray
    modal_w: np.ndarray
    modal_w_weighted: np.ndarray
    modal_rows: np.ndarray
    modal_stiffness: np.ndarray
    moment_weighted: np.ndarray
    psi_rows: np.ndarray
    station_psi: np.ndarray
    nodal_shape_sum: np.ndarray
    nodal_gram: np.ndarray
    contact: np.ndarray
    contact_curve: np.ndarray
    contact_vertices: np.ndarray


def work_rows(n_stations: int) -> int:
    """Rows of the work matrices :func:`held_loads` takes (two per point force: the stations three times -- shape
    feedback, friction, contact --, the head).

    Parameters
    ----------
    n_stations : int

    Returns
    -------
    int
    """
    return 2 * (3 * n_stations + 1)


@njit(**INLINE)
def _point_rows(zeta_dot, ux, uy, shape, cos, sin, rows, vrows, r):
    """``P`` and ``dv/dzeta`` of the point ``(u, S)`` into rows ``r, r + 1`` of ``rows`` and ``vrows``."""
    m = shape.shape[1]
    omega = zeta_dot[2]
    aux, auy = cos * ux - sin * uy, sin * ux + cos * uy            # A u
    sqx = sqy = 0.0
    for j in range(m):
        sx, sy = shape[0, j], shape[1, j]
        asx, asy = cos * sx - sin * sy, sin * sx + cos * sy        # A S_j
        rows[r, 3 + j], rows[r + 1, 3 + j] = asx, asy
        vrows[r, 3 + j], vrows[r + 1, 3 + j] = -omega * asy, omega * asx   # theta_dot A J S_j
        sqx += sx * zeta_dot[3 + j]
        sqy += sy * zeta_dot[3 + j]
    rows[r, 0], rows[r, 1], rows[r + 1, 0], rows[r + 1, 1] = 1.0, 0.0, 0.0, 1.0
    rows[r, 2], rows[r + 1, 2] = -auy, aux                         # A J u
    asqx, asqy = cos * sqx - sin * sqy, sin * sqx + cos * sqy      # A S q_dot
    vrows[r, 0] = vrows[r, 1] = vrows[r + 1, 0] = vrows[r + 1, 1] = 0.0
    vrows[r, 2], vrows[r + 1, 2] = -omega * aux - asqy, -omega * auy + asqx
    return aux, auy


@njit(**INLINE)
def _apply_point_force(fx, fy, aux, auy, rows, r, f, jq, with_jacobian):
    """``f += P^T F`` for the rows ``r, r + 1``; the geometric terms of ``P`` into ``jq``."""
    n = f.shape[0]
    for i in range(n):
        f[i] += rows[r, i] * fx + rows[r + 1, i] * fy
    if with_jacobian:
        jq[2, 2] -= fx * aux + fy * auy
        for j in range(3, n):
            g = -fx * rows[r + 1, j] + fy * rows[r, j]             # F . A J S_j
            jq[2, j] += g
            jq[j, 2] += g


@njit(**INLINE)
def _local(zeta, x1, shape):
    ux, uy = x1 - 1.0, 0.0
    for j in range(shape.shape[1]):
        ux += shape[0, j] * zeta[3 + j]
        uy += shape[1, j] * zeta[3 + j]
    return ux, uy


@njit(cache=True, error_model="numpy")
def shape_points(zeta, shape_kind, stations, axis_shapes, out):
    """The points the shape feedback projects: undeformed axis points (modal), current ones (nodal).

    Parameters
    ----------
    zeta : ndarray, shape (3 + m,)
    shape_kind : int
        :data:`MODAL` or :data:`NODAL`.
    stations : ndarray, shape (N,)
    axis_shapes : ndarray, shape (N, 2, m)
    out : ndarray, shape (N, 2)
        Written in place.
    """
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    for i in range(stations.shape[0]):
        if shape_kind == MODAL:
            ux, uy = stations[i] - 1.0, 0.0
        else:
            ux, uy = _local(zeta, stations[i], axis_shapes[i])
        out[i, 0] = zeta[0] + cos * ux - sin * uy
        out[i, 1] = zeta[1] + sin * ux + cos * uy


@njit(**INLINE)
def _curvature_slope(kind, p, s):
    """d curvature / ds of a closed-form curve (zero on lines, arcs and the extensions)."""
    if kind == PAPER and 0.0 < s < p[1]:
        c = p[2]
        slope = 2.0 * c * (s - p[1])
        return -12.0 * c * c * slope * (1.0 + slope * slope) ** -2.5
    return 0.0


@njit(**INLINE)
def _project(kind, p, points, projection):
    """The closest points of ``points`` on a closed-form curve, as :data:`PROJECTION_COLUMNS`."""
    for i in range(points.shape[0]):
        s, fx, fy, dx, dy = closest(kind, p, points[i, 0], points[i, 1])
        speed = math.hypot(dx, dy)
        projection[i, 0], projection[i, 1], projection[i, 2] = s, fx, fy
        projection[i, 3], projection[i, 4] = dx / speed, dy / speed
        projection[i, 5] = frame(kind, p, s)[5] / speed
        projection[i, 6] = speed
        projection[i, 7] = _curvature_slope(kind, p, s)


@njit(**INLINE)
def _foot_motion(px, py, projection, i):
    """Unit tangent, the foot's ``1 / (1 - kappa delta)`` and the foot of point ``i``."""
    fx, fy, tx, ty = projection[i, 1], projection[i, 2], projection[i, 3], projection[i, 4]
    delta = (px - fx) * -ty + (py - fy) * tx
    return fx, fy, tx, ty, 1.0 / (1.0 - projection[i, 5] * delta)


@njit(**INLINE)
def _head(t, zeta, zeta_dot, law, head_shape, rot, target, f, jq, jv, rows, vrows, cq, cv):
    """(10a), (10b) (plus the target's feedforward); returns the work rows it used (0 or 2)."""
    n = zeta.shape[0]
    kd, kbd, kt, kbt = law.position_gain, law.velocity_gain, law.angle_gain, law.angular_velocity_gain
    theta, omega = zeta[2], zeta_dot[2]
    cos, sin = math.cos(theta), math.sin(theta)
    gx, gy = cos * law.gap1 - sin * law.gap2, sin * law.gap1 + cos * law.gap2        # A g
    section = law.head == SECTION
    if section:
        px, py, vx, vy, meas, meas_rate, _, _ = _section_state(zeta, zeta_dot, head_shape, rot, cos, sin)
    else:
        px, py, vx, vy, meas, meas_rate = zeta[0], zeta[1], zeta_dot[0], zeta_dot[1], theta, omega
    fx = kd * (target[0] - px - gx) + kbd * (target[2] - vx + omega * gy) + target[6]
    fy = kd * (target[1] - py - gy) + kbd * (target[3] - vy - omega * gx) + target[7]
    torque = kt * (target[4] - meas) + kbt * (target[5] - meas_rate) + target[8]
    with_jacobian = jq.shape[0] == n
    used = 0
    if section:
        ux, uy = _local(zeta, 1.0, head_shape)
        aux, auy = _point_rows(zeta_dot, ux, uy, head_shape, cos, sin, rows, vrows, 0)
        _apply_point_force(fx, fy, aux, auy, rows, 0, f, jq, with_jacobian)
        f[2] += torque
        for j in range(n - 3):
            f[3 + j] += rot[j] * torque
        used = 2
    else:
        f[0] += fx
        f[1] += fy
        f[2] += torque
    if not with_jacobian:
        return used
    # dF/dtheta of the gap terms, dF/dtheta_dot of the gap rate
    gtx, gty = kd * gy + kbd * omega * gx, -kd * gx + kbd * omega * gy
    gvx, gvy = kbd * gy, -kbd * gx
    if section:
        for j in range(n):
            cq[0, j] = -kd * rows[0, j] - kbd * vrows[0, j]
            cq[1, j] = -kd * rows[1, j] - kbd * vrows[1, j]
            cv[0, j] = -kbd * rows[0, j]
            cv[1, j] = -kbd * rows[1, j]
        cq[0, 2] += gtx
        cq[1, 2] += gty
        cv[0, 2] += gvx
        cv[1, 2] += gvy
        for i in range(n):              # the torque on the section angle: v = e_theta + rho
            vi = 1.0 if i == 2 else (rot[i - 3] if i > 2 else 0.0)
            if vi == 0.0:
                continue
            for j in range(2, n):
                vj = 1.0 if j == 2 else rot[j - 3]
                jq[i, j] -= kt * vi * vj
                jv[i, j] -= kbt * vi * vj
    else:
        jq[0, 0] -= kd
        jq[1, 1] -= kd
        jv[0, 0] -= kbd
        jv[1, 1] -= kbd
        jq[0, 2] += gtx
        jq[1, 2] += gty
        jv[0, 2] += gvx
        jv[1, 2] += gvy
        jq[2, 2] -= kt
        jv[2, 2] -= kbt
    return used


@njit(**INLINE)
def _modal(zeta, law, stations, weights, w, ww, w_rows, stiffness, moment, psi_rows, points, projection, f, jq):
    """The modal (10c) on the w-rows, the curvature feedforward on the psi-rows, the springs' reaction on the frame."""
    n = zeta.shape[0]
    with_jacobian = jq.shape[0] == n
    kb = law.shape_gain
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    total = lever = 0.0
    for i in range(stations.shape[0]):
        px, py = points[i, 0], points[i, 1]
        fx, fy, tx, ty, g = _foot_motion(px, py, projection, i)
        gap = (fx - px) * -sin + (fy - py) * cos
        deformation = 0.0
        for j in range(w_rows.shape[0]):
            deformation += w[i, j] * zeta[3 + w_rows[j]]
        b2 = kb * (gap - law.gap2 - deformation)
        for j in range(w_rows.shape[0]):
            f[3 + w_rows[j]] += ww[i, j] * b2
        xi = stations[i] - 1.0
        if law.curvature_feedforward:
            for k in range(psi_rows.shape[0]):
                f[3 + psi_rows[k]] += moment[i, k] * projection[i, 5]
        if law.spring_reaction:
            total += weights[i] * b2
            lever += weights[i] * b2 * xi
        if not with_jacobian:
            continue
        t_e2 = tx * -sin + ty * cos
        ax, ay = g * tx * t_e2 + sin, g * ty * t_e2 - cos        # (G - I)^T e2, G = g t t^T
        d_gap = (ax, ay, (ax * -sin + ay * cos) * xi - ((fx - px) * cos + (fy - py) * sin))
        for j in range(w_rows.shape[0]):
            for c in range(3):
                jq[3 + w_rows[j], c] += kb * ww[i, j] * d_gap[c]
        if law.curvature_feedforward:
            rate = projection[i, 7] * g / projection[i, 6]     # d kappa / dp = kappa' t^T g / |eta'|
            d_kappa = (rate * tx, rate * ty, rate * t_e2 * xi)
            for k in range(psi_rows.shape[0]):
                for c in range(3):
                    jq[3 + psi_rows[k], c] += moment[i, k] * d_kappa[c]
        if law.spring_reaction:
            for row, factor in ((0, -sin * weights[i]), (1, cos * weights[i]), (2, weights[i] * xi)):
                for c in range(3):
                    jq[row, c] += factor * kb * d_gap[c]
                for j in range(w_rows.shape[0]):
                    jq[row, 3 + w_rows[j]] -= factor * kb * w[i, j]
    if law.spring_reaction:
        f[0] += -sin * total
        f[1] += cos * total
        f[2] += lever
        if with_jacobian:
            jq[0, 2] -= cos * total
            jq[1, 2] -= sin * total
    if with_jacobian:
        for i in range(w_rows.shape[0]):
            for j in range(w_rows.shape[0]):
                jq[3 + w_rows[i], 3 + w_rows[j]] -= stiffness[i, j]


@njit(**INLINE)
def _nodal(zeta, zeta_dot, law, stations, weights, axis, shape_sum, gram, points, projection, f, jq, rows, cq, cv,
           r0):
    """The nodal springs ``F_i = k_i (foot - p_i)``; returns the work rows used so far.

    Jacobian: ``dF/dp = -k I + k g t t^T``; the ``-k P^T P`` sum in closed form (its q-q block and the q-columns of
    its d-rows are constant: ``gram = sum k S^T S``, ``shape_sum = sum k S``), the rank-one parts as one row each.
    """
    n = zeta.shape[0]
    m = n - 3
    with_jacobian = jq.shape[0] == n
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    scratch = np.empty((4, n))
    r = r0
    total = sum_ax = sum_ay = sum_u2 = 0.0
    theta_q = np.zeros(m)
    for i in range(stations.shape[0]):
        ux, uy = _local(zeta, stations[i], axis[i])
        px, py = points[i, 0], points[i, 1]
        fx, fy, tx, ty, g = _foot_motion(px, py, projection, i)
        k = law.shape_gain * weights[i]
        sx, sy = k * (fx - px), k * (fy - py)
        aux, auy = _point_rows(zeta_dot, ux, uy, axis[i], cos, sin, scratch, scratch[2:], 0)
        _apply_point_force(sx, sy, aux, auy, scratch, 0, f, jq, with_jacobian)
        if not with_jacobian:
            continue
        total += k
        sum_ax -= k * auy                    # k A J u
        sum_ay += k * aux
        sum_u2 += k * (ux * ux + uy * uy)
        for j in range(m):
            theta_q[j] += k * (-uy * axis[i, 0, j] + ux * axis[i, 1, j])      # k (J u)^T S_j
        c = k * g
        for j in range(n):
            w = tx * scratch[0, j] + ty * scratch[1, j]                         # t^T P
            rows[r, j], cq[r, j], cv[r, j] = w, c * w, 0.0
        r += 1
    if with_jacobian:
        jq[0, 0] -= total
        jq[1, 1] -= total
        jq[0, 2] -= sum_ax
        jq[2, 0] -= sum_ax
        jq[1, 2] -= sum_ay
        jq[2, 1] -= sum_ay
        jq[2, 2] -= sum_u2
        for j in range(m):
            asx = cos * shape_sum[0, j] - sin * shape_sum[1, j]
            asy = sin * shape_sum[0, j] + cos * shape_sum[1, j]
            jq[0, 3 + j] -= asx
            jq[3 + j, 0] -= asx
            jq[1, 3 + j] -= asy
            jq[3 + j, 1] -= asy
            jq[2, 3 + j] -= theta_q[j]
            jq[3 + j, 2] -= theta_q[j]
            for i in range(m):
                jq[3 + i, 3 + j] -= gram[i, j]
    return r


@njit(**INLINE)
def _friction(zeta, zeta_dot, law, stations, weights, axis, psi_rows, f, jq, rows, vrows, cq, cv, r0):
    """The anisotropic plane friction at the stations' axis points; returns the work rows used so far."""
    n = zeta.shape[0]
    m = n - 3
    with_jacobian = jq.shape[0] == n
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    r = r0
    for i in range(stations.shape[0]):
        ux, uy = _local(zeta, stations[i], axis[i])
        aux, auy = _point_rows(zeta_dot, ux, uy, axis[i], cos, sin, rows, vrows, r)
        vx = vy = 0.0
        for j in range(n):
            vx += rows[r, j] * zeta_dot[j]
            vy += rows[r + 1, j] * zeta_dot[j]
        phi = zeta[2]
        for j in range(m):
            phi += psi_rows[i, j] * zeta[3 + j]
        ex, ey = math.cos(phi), math.sin(phi)
        vt, vn = vx * ex + vy * ey, vy * ex - vx * ey
        speed = math.hypot(vt, vn)
        scale = law.friction_gravity * weights[i] / max(speed, law.regularization_velocity)
        mu_t = law.forward if vt > 0.0 else law.backward
        mu_n = law.lateral
        fx = -scale * (mu_t * vt * ex - mu_n * vn * ey)
        fy = -scale * (mu_t * vt * ey + mu_n * vn * ex)
        _apply_point_force(fx, fy, aux, auy, rows, r, f, jq, with_jacobian)
        if with_jacobian:
            # dF/dv = -scale B (- F v^T / |v|^2 beyond the regularization), B = mu_t e e^T + mu_n n n^T
            bxx = mu_t * ex * ex + mu_n * ey * ey
            bxy = (mu_t - mu_n) * ex * ey
            byy = mu_t * ey * ey + mu_n * ex * ex
            mxx, mxy, myx, myy = -scale * bxx, -scale * bxy, -scale * bxy, -scale * byy
            if speed > law.regularization_velocity:
                s2 = speed * speed
                mxx -= fx * vx / s2
                mxy -= fx * vy / s2
                myx -= fy * vx / s2
                myy -= fy * vy / s2
            # dF/dphi = -scale (mu_t - mu_n) (n vt + e vn), phi = theta + psi . q
            dpx = -scale * (mu_t - mu_n) * (-ey * vt + ex * vn)
            dpy = -scale * (mu_t - mu_n) * (ex * vt + ey * vn)
            for j in range(n):
                cq[r, j] = mxx * vrows[r, j] + mxy * vrows[r + 1, j]
                cq[r + 1, j] = myx * vrows[r, j] + myy * vrows[r + 1, j]
                cv[r, j] = mxx * rows[r, j] + mxy * rows[r + 1, j]
                cv[r + 1, j] = myx * rows[r, j] + myy * rows[r + 1, j]
            cq[r, 2] += dpx
            cq[r + 1, 2] += dpy
            for j in range(m):
                cq[r, 3 + j] += dpx * psi_rows[i, j]
                cq[r + 1, 3 + j] += dpy * psi_rows[i, j]
        r += 2
    return r


@njit(**INLINE)
def _contact(zeta, zeta_dot, model, f, jq, rows, vrows, cq, cv, r0):
    """The substrate contact at the stations' axis points (:func:`~exu_floatbeam.kernels.substrate_contact.
    station_contact`, its tangent through the point rows); returns the work rows used so far (two per station in
    contact)."""
    n = zeta.shape[0]
    with_jacobian = jq.shape[0] == n
    c = model.contact
    radius, side_sign, stiffness, damping, mu, v_reg, reach = c[0], c[1], c[2], c[3], c[4], c[5], int(c[6] + 0.5)
    kind, stations, weights, axis = model.law.contact_kind, model.stations, model.weights, model.axis_shapes
    cos, sin = math.cos(zeta[2]), math.sin(zeta[2])
    out = np.empty(10)
    spacing = midpoint_spacing(model.contact_vertices) if kind == FACETS else 0.0
    guess = -1
    r = r0
    for i in range(stations.shape[0]):
        ux, uy = _local(zeta, stations[i], axis[i])
        aux, auy = _point_rows(zeta_dot, ux, uy, axis[i], cos, sin, rows, vrows, r)
        vx = vy = 0.0
        for j in range(n):
            vx += rows[r, j] * zeta_dot[j]
            vy += rows[r + 1, j] * zeta_dot[j]
        active, nearest = station_contact(zeta[0] + aux, zeta[1] + auy, vx, vy, kind, model.contact_curve,
                                          model.contact_vertices, reach, guess, spacing, radius, side_sign,
                                          stiffness * weights[i], damping * weights[i], mu, v_reg, out)
        guess = nearest if nearest >= 0 else guess
        if not active:
            continue
        _apply_point_force(out[0], out[1], aux, auy, rows, r, f, jq, with_jacobian)
        if with_jacobian:       # dF/dzeta = dF/dp P + dF/dv dv/dzeta, dF/dzeta_dot = dF/dv P
            for j in range(n):
                a, b, va, vb = rows[r, j], rows[r + 1, j], vrows[r, j], vrows[r + 1, j]
                cq[r, j] = out[2] * a + out[3] * b + out[6] * va + out[7] * vb
                cq[r + 1, j] = out[4] * a + out[5] * b + out[8] * va + out[9] * vb
                cv[r, j] = out[6] * a + out[7] * b
                cv[r + 1, j] = out[8] * a + out[9] * b
        r += 2
    return r


@njit(**INLINE)
def _exact_strain_hessian(q, u0, nu, w0, nw, p0, npsi, du, dw, pp, dpp, wq, a1, a2, jq):
    """``jq[3:, 3:] -= d^2 U / dq^2`` of the exact strains (:func:`~exu_floatbeam.kernels.rhs._exact_strain_force`)."""
    nq = wq.shape[0]
    h = np.empty((7, nq))
    for k in range(nq):
        eu = ew = ep = 0.0
        for j in range(nu):
            eu += du[k, j] * q[u0 + j]
        for j in range(nw):
            ew += dw[k, j] * q[w0 + j]
        for j in range(npsi):
            ep += pp[k, j] * q[p0 + j]
        c, s = math.cos(ep), math.sin(ep)
        eps = (1.0 + eu) * c + ew * s - 1.0
        gam = ew * c - (1.0 + eu) * s
        wk = wq[k]
        # the Hessian of 1/2 (a1 eps^2 + gamma^2) in (u', w', psi); grad eps = (c, s, gamma), grad gamma = (-s, c,
        # -(1 + eps)); the second derivatives of eps and gamma act in the psi column only
        h[0, k] = wk * (a1 * c * c + s * s)
        h[1, k] = wk * (a1 - 1.0) * c * s
        h[2, k] = wk * (a1 * s * s + c * c)
        h[3, k] = wk * (a1 * (c * gam - eps * s) + s * (1.0 + eps) - gam * c)
        h[4, k] = wk * (a1 * (s * gam + eps * c) - c * (1.0 + eps) - gam * s)
        h[5, k] = wk * (a1 * (gam * gam - eps * (1.0 + eps)) + (1.0 + eps) ** 2 - gam * gam)
        h[6, k] = wk * a1 * a2
    blocks = ((du, du, 0, u0, u0), (dw, dw, 2, w0, w0), (pp, pp, 5, p0, p0), (dpp, dpp, 6, p0, p0),
              (du, dw, 1, u0, w0), (du, pp, 3, u0, p0), (dw, pp, 4, w0, p0))
    for a, b, row, ra, rb in blocks:
        block = a.T @ (h[row][:, None] * b)
        for i in range(block.shape[0]):
            for j in range(block.shape[1]):
                jq[3 + ra + i, 3 + rb + j] -= block[i, j]
                if ra != rb:
                    jq[3 + rb + j, 3 + ra + i] -= block[i, j]


@njit(**INLINE)
def _elastic(q, e, f, jq, with_jacobian):
    """The exact-strain law's part beyond ``Kbar q``: ``f(q) + Kbar q`` on the q-rows."""
    m = q.shape[0]
    force = f[3:]
    _exact_strain_force(q, e.u_start, e.n_u, e.w_start, e.n_w, e.psi_start, e.n_psi, e.du, e.dw, e.psi, e.dpsi,
                        e.weights, e.alpha1, e.alpha2, force)
    kbar = e.stiffness
    for i in range(m):
        acc = 0.0
        for j in range(m):
            acc += kbar[i, j] * q[j]
        force[i] += acc
    if with_jacobian:
        for i in range(m):
            for j in range(m):
                jq[3 + i, 3 + j] += kbar[i, j]
        _exact_strain_hessian(q, e.u_start, e.n_u, e.w_start, e.n_w, e.psi_start, e.n_psi, e.du, e.dw, e.psi,
                              e.dpsi, e.weights, e.alpha1, e.alpha2, jq)


@njit(cache=True, error_model="numpy")
def held_loads(t, zeta, zeta_dot, model, target, points, projection, f, jq, jv, rows, vrows, cq, cv,
               parts=ALL_PARTS):
    """The generalized forces of the held loads and, if ``jq`` is (n, n), their Jacobians (module docstring).

    Parameters
    ----------
    t : float
    zeta, zeta_dot : ndarray, shape (n,)
    model : HeldArrays
    target : ndarray, shape (TARGET_SIZE,)
        The commanded pose and the feedforward; filled here when ``model.law.target_in_kernel``.
    points, projection : ndarray, shape (N, 2), (N, PROJECTION_COLUMNS)
        The shape feedback's points and their closest substrate points; filled here when
        ``model.law.projection_in_kernel`` (else the caller filled them at this ``zeta``).
    f : ndarray, shape (n,)
        Overwritten.
    jq, jv : ndarray, shape (n, n), or (0, 0) for the forces only
        Overwritten.
    rows, vrows, cq, cv : ndarray, shape (work_rows(N), n)
        Scratch space.
    parts : int
        The parts to evaluate, a bit mask of :data:`HEAD`, :data:`SHAPE`, :data:`FRICTION`, :data:`ELASTIC`,
        :data:`CONTACT`.
    """
    law = model.law
    n = zeta.shape[0]
    with_jacobian = jq.shape[0] == n
    f[:] = 0.0
    if with_jacobian:
        jq[:, :] = 0.0
        jv[:, :] = 0.0
    if law.target_in_kernel and parts & HEAD:
        x, y, dx, dy, angle, rate = frame(law.curve_kind, model.curve, law.speed * t)
        target[0], target[1], target[2], target[3] = x, y, law.speed * dx, law.speed * dy
        target[4], target[5] = angle, law.speed * rate
        target[6] = target[7] = target[8] = 0.0
    used = 0
    if law.head != NONE and parts & HEAD:
        used = _head(t, zeta, zeta_dot, law, model.head_shape, model.head_rotation, target, f, jq, jv, rows, vrows,
                     cq, cv)
    if law.shape != NONE and parts & SHAPE:
        if law.projection_in_kernel:
            shape_points(zeta, law.shape, model.stations, model.axis_shapes, points)
            _project(law.curve_kind, model.curve, points, projection)
        if law.shape == MODAL:
            _modal(zeta, law, model.stations, model.weights, model.modal_w, model.modal_w_weighted, model.modal_rows,
                   model.modal_stiffness, model.moment_weighted, model.psi_rows, points, projection, f, jq)
        else:
            used = _nodal(zeta, zeta_dot, law, model.stations, model.weights, model.axis_shapes,
                          model.nodal_shape_sum, model.nodal_gram, points, projection, f, jq, rows, cq, cv, used)
    if law.friction and parts & FRICTION:
        used = _friction(zeta, zeta_dot, law, model.stations, model.weights, model.axis_shapes, model.station_psi,
                         f, jq, rows, vrows, cq, cv, used)
    if law.contact and parts & CONTACT:
        used = _contact(zeta, zeta_dot, model, f, jq, rows, vrows, cq, cv, used)
    if law.exact_strain and parts & ELASTIC:
        _elastic(zeta[3:], model.elastic, f, jq, with_jacobian)
    if with_jacobian and used:
        jq += rows[:used].T @ cq[:used]
        if (law.friction and parts & FRICTION) or (law.head == SECTION and parts & HEAD) or \
                (law.contact and parts & CONTACT):
            jv += rows[:used].T @ cv[:used]
