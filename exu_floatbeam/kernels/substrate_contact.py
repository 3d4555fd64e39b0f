"""The substrate contact's generalized force as one compiled loop (numba), on the exact closed-form curves.

The law of :mod:`exu_floatbeam.model.loads.contact` (the tested reference) with ``geometry="exact"``: per
station, the closest point of the curve (:func:`~exu_floatbeam.kernels.curves.closest`), the signed distance
along the side normal, and where ``0 < distance < R`` the penalty normal force with its damping and the
regularized Coulomb friction, summed into the generalized force with the station kinematics of
:mod:`exu_floatbeam.model.stations`. :func:`add_contact` is inlined into the standalone solver's right-hand side
(:mod:`exu_floatbeam.kernels.body_loads`). The facet geometry (``geometry="facets"``) stays on the numpy path.
"""

from __future__ import annotations

import math

from numba import njit

from .curves import closest


@njit(cache=True, error_model="numpy", inline="always")
def add_contact(zeta, zeta_dot, stations, axis_shapes, weights, curve_kind, curve, radius, side_sign, stiffness,
                damping, friction, v_reg, out):  # pragma: no cover (compiled)
    """Adds the substrate contact's generalized force to ``out`` (module docstring).

    Parameters
    ----------
    zeta, zeta_dot : ndarray, shape (3 + m,)
    stations : ndarray, shape (N,)
    axis_shapes : ndarray, shape (N, 2, m)
    weights : ndarray, shape (N,)
        The stations' quadrature weights w_j (their masses).
    curve_kind : int
    curve : ndarray, shape (8,)
        The substrate's :class:`~exu_floatbeam.kernels.curves.CurveSpec`.
    radius, side_sign : float
        R, and +1 (left side) or -1 (right side).
    stiffness, damping : float
        k and c = 2 zeta sqrt(k) per unit length (nondimensional).
    friction, v_reg : float
        mu and the regularization velocity.
    out : ndarray, shape (3 + m,)
        Added to.
    """
    m = zeta.shape[0] - 3
    c, s = math.cos(zeta[2]), math.sin(zeta[2])
    omega = zeta_dot[2]
    for j in range(stations.shape[0]):
        ux, uy, rx, ry = stations[j] - 1.0, 0.0, 0.0, 0.0
        for k in range(m):
            ux += axis_shapes[j, 0, k] * zeta[3 + k]
            uy += axis_shapes[j, 1, k] * zeta[3 + k]
        px, py = zeta[0] + c * ux - s * uy, zeta[1] + s * ux + c * uy
        _, fx, fy, dx, dy = closest(curve_kind, curve, px, py)
        length = math.hypot(dx, dy)
        nx, ny = -side_sign * dy / length, side_sign * dx / length        # the side normal, toward the body
        distance = (px - fx) * nx + (py - fy) * ny
        if not (distance > 0.0 and distance < radius):
            continue
        for k in range(m):
            rx += axis_shapes[j, 0, k] * zeta_dot[3 + k]
            ry += axis_shapes[j, 1, k] * zeta_dot[3 + k]
        rx -= omega * uy
        ry += omega * ux
        vx = zeta_dot[0] + c * rx - s * ry
        vy = zeta_dot[1] + s * rx + c * ry
        vn = vx * nx + vy * ny
        p = -(stiffness * weights[j] * (distance - radius) + damping * weights[j] * vn)
        tx, ty = vx - vn * nx, vy - vn * ny
        scale = -friction * p / max(math.hypot(tx, ty), v_reg)
        gx, gy = p * nx + scale * tx, p * ny + scale * ty
        bx, by = c * gx + s * gy, -s * gx + c * gy                      # A^T F
        out[0] += gx
        out[1] += gy
        out[2] += ux * by - uy * bx
        for k in range(m):
            out[3 + k] += axis_shapes[j, 0, k] * bx + axis_shapes[j, 1, k] * by
