"""Compiled (numba) expansion of the modal shape feedback's rest force about a frame pose, for the Exudyn engine's
C++-side hold of that feedback on the explicit solvers (:class:`~exu_floatbeam.exudyn_model.shape_hold.ModalShapeHold`).

The same mathematics as :meth:`~exu_floatbeam.model.expansion.ModalRestExpansion.at` (the tested numpy
reference; its docstring has the formulas (X1)-(X3)), one axis point at a time, with the exact closest points of
a closed-form curve (:func:`~exu_floatbeam.kernels.curves.closest`) where the numpy version polishes the last
refresh's by a Newton step. Measured on the paper's path (n = 1, 21 points): 8 us against 170 us a refresh.
"""

from __future__ import annotations

import math

from numba import njit

from .curves import closest, second_derivative


@njit(cache=True, error_model="numpy")
def modal_rest_expansion(kind, p, pose, rate, xi, weighted, gap2, force, gradient, second, s, s_rate, s_accel):
    """The rest force ``Q`` at ``pose``, its pose gradient and its second derivative in time for the pose moving
    with ``rate``, with the closest points' parameters and their rates (the fields of
    :class:`~exu_floatbeam.model.expansion.RestExpansion`); False (outputs partly written) where the closed-form
    closest point does not apply.

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
        The curve (:func:`~exu_floatbeam.kernels.curves.curve_spec`).
    pose, rate : ndarray, shape (3,)
        ``(d1, d2, theta)`` and its rate.
    xi : ndarray, shape (N,)
        The undeformed axis points ``p_i = d + xi_i e1``.
    weighted : ndarray, shape (N, n_w)
        ``kb diag(l) W``.
    gap2 : float
        The gap's normal part (the rest force is ``weighted^T (gap - gap2)``).
    force : ndarray, shape (n_w,)
    gradient : ndarray, shape (n_w, 3)
    second : ndarray, shape (n_w,)
    s, s_rate, s_accel : ndarray, shape (N,)
        Written in place.

    Returns
    -------
    bool
    """
    n_w = weighted.shape[1]
    cos, sin = math.cos(pose[2]), math.sin(pose[2])
    w = rate[2]
    force[:] = 0.0
    gradient[:, :] = 0.0
    second[:] = 0.0
    for i in range(xi.shape[0]):
        x = xi[i]
        px, py = pose[0] + x * cos, pose[1] + x * sin
        sb, fx, fy, d1x, d1y = closest(kind, p, px, py)
        if not math.isfinite(sb):
            return False
        d2x, d2y = second_derivative(kind, p, sb)
        rx, ry = fx - px, fy - py
        inv_d = 1.0 / (d1x * d1x + d1y * d1y + rx * d2x + ry * d2y)                  # 1 / D of (X1)
        t2 = -d1x * sin + d1y * cos                                                  # eta' . e2
        gt = t2 * inv_d
        g0, g1 = gt * d1x + sin, gt * d1y - cos                                      # d gap / d d
        g2 = x * (t2 * gt - 1.0) - (rx * cos + ry * sin)                             # d gap / d theta
        pdx, pdy = rate[0] - w * x * sin, rate[1] + w * x * cos                      # p_dot
        pddx, pddy = -w * w * x * cos, -w * w * x * sin                              # p_ddot
        sd = (pdx * d1x + pdy * d1y) * inv_d                                         # (X1)
        rdx, rdy = d1x * sd - pdx, d1y * sd - pdy                                    # (X3)
        sdd = ((pddx * d1x + pddy * d1y) - sd * (sd * (d2x * d1x + d2y * d1y) + 2.0 * (rdx * d2x + rdy * d2y))) \
            * inv_d                                                                  # (X2)
        rddx, rddy = d2x * sd * sd + d1x * sdd - pddx, d2y * sd * sd + d1y * sdd - pddy
        gap = -rx * sin + ry * cos
        gap_ddot = (-rddx * sin + rddy * cos) - 2.0 * w * (rdx * cos + rdy * sin) - w * w * gap
        s[i], s_rate[i], s_accel[i] = sb, sd, sdd
        for k in range(n_w):
            wk = weighted[i, k]
            force[k] += wk * (gap - gap2)
            gradient[k, 0] += wk * g0
            gradient[k, 1] += wk * g1
            gradient[k, 2] += wk * g2
            second[k] += wk * gap_ddot
    return True
