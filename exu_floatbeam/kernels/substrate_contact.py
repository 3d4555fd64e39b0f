"""The substrate contact's generalized force as one compiled loop (numba), on the exact curves and on facets.

The law of :mod:`exu_floatbeam.model.loads.contact` (the tested reference) with ``geometry="exact"``: per
station, the closest point of the curve (:func:`~exu_floatbeam.kernels.curves.closest`), the signed distance
along the side normal, and where ``0 < distance < R`` the penalty normal force with its damping and the
regularized Coulomb friction, summed into the generalized force with the station kinematics of
:mod:`exu_floatbeam.model.stations`. :func:`add_contact` is inlined into the standalone solver's right-hand side
(:mod:`exu_floatbeam.kernels.body_loads`). :func:`add_facet_contact` is the same law on the facets
(``geometry="facets"``, :mod:`exu_floatbeam.model.loads.facets`), for any substrate. :func:`station_contact` is
the law at one station with its tangent (``dF/dp``, ``dF/dv``), on either geometry, for the Exudyn engine's held
loads (:mod:`exu_floatbeam.kernels.linearized_loads`).

The tangent of one contact (distance ``d``, unit normal ``n``, ``N = dn/dp``, symmetric): ``d d / dp = n^T``;
on the exact curve ``N = -sigma kappa t t^T / (1 - sigma kappa d)`` (``sigma`` the side sign, ``kappa`` the
curvature per arc length at the foot, ``t`` the unit tangent), on a facet ``N = 0`` where the foot is inside it
and ``(I - n n^T) / d`` at a vertex. With ``p = -(K (d - R) + C v_n)``, ``v_t = v - v_n n`` and ``F = p n + s v_t``,
``s = -mu p / max(|v_t|, v_reg)``: ``dp/dp = -K n^T - C v^T N``, ``dp/dv = -C n^T``, ``dv_t/dp = -n v^T N -
v_n N``, ``dv_t/dv = I - n n^T``, and beyond the regularization ``s`` also changes with ``|v_t|``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .curves import closest, curvature

FACETS = -1     # the contact's curve kind for the facet geometry (the closed-form kinds are curves.PAPER, ...)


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


@njit(cache=True, error_model="numpy", inline="always")
def _facet_test(vertices, i, px, py, radius, side_sign):
    """(near, inside, t, distance, diff x, diff y, side x, side y) of the point against facet i
    (:func:`~exu_floatbeam.model.loads.facets.facet_contacts`)."""
    ax, ay = vertices[i, 0], vertices[i, 1]
    ex, ey = vertices[i + 1, 0] - ax, vertices[i + 1, 1] - ay
    length2 = ex * ex + ey * ey
    t_raw = ((px - ax) * ex + (py - ay) * ey) / length2
    t = min(max(t_raw, 0.0), 1.0)
    dx, dy = px - ax - t * ex, py - ay - t * ey
    dist = math.sqrt(dx * dx + dy * dy)
    length = math.sqrt(length2)
    sx, sy = -side_sign * ey / length, side_sign * ex / length
    near = dist < radius and dx * sx + dy * sy > 0.0
    return near, near and t_raw > 0.0 and t_raw < 1.0, t_raw, dist, dx, dy, sx, sy


@njit(cache=True, error_model="numpy", inline="always")
def _counted_facet(vertices, i, w, width, px, py, radius, side_sign):
    """GeneralContact's rule for facet ``i`` (the ``w``-th of a window of ``width``): its weight -- 1 inside the
    facet, 1/2 at a vertex unless the window's neighbour sharing it is a full contact, 0 for no contact -- and
    :func:`_facet_test`'s ``inside, dist, dx, dy, sx, sy``."""
    near, inside, t_raw, dist, dx, dy, sx, sy = _facet_test(vertices, i, px, py, radius, side_sign)
    factor = 1.0 if near else 0.0
    if near and not inside:
        factor = 0.5
        if t_raw <= 0.0 and w > 0 and _facet_test(vertices, i - 1, px, py, radius, side_sign)[1]:
            factor = 0.0
        if t_raw >= 1.0 and w < width - 1 and _facet_test(vertices, i + 1, px, py, radius, side_sign)[1]:
            factor = 0.0
    return factor, inside, dist, dx, dy, sx, sy


@njit(cache=True, error_model="numpy", inline="always")
def add_facet_contact(zeta, zeta_dot, stations, axis_shapes, weights, vertices, reach, radius, side_sign, stiffness,
                      damping, friction, v_reg, out):  # pragma: no cover (compiled)
    """Adds the substrate contact's generalized force on facets (``geometry="facets"``) to ``out``.

    The contacts of :func:`~exu_floatbeam.model.loads.facets.facet_contacts`: the facets within ``reach`` of the
    one whose midpoint is nearest (:func:`nearest_facet`, started from the previous station's), full inside a
    facet, half at a vertex unless a neighbour sharing it is a full contact.

    Parameters
    ----------
    zeta, zeta_dot, stations, axis_shapes, weights
        As :func:`add_contact`.
    vertices : ndarray, shape (K + 1, 2)
        The facets' vertices (:class:`~exu_floatbeam.model.loads.facets.Facets`).
    reach : int
        Facets searched on either side of the nearest.
    radius, side_sign, stiffness, damping, friction, v_reg : float
        As :func:`add_contact`.
    out : ndarray, shape (3 + m,)
        Added to.
    """
    m = zeta.shape[0] - 3
    n_facets = vertices.shape[0] - 1
    width = min(2 * reach + 1, n_facets)
    c, s = math.cos(zeta[2]), math.sin(zeta[2])
    omega = zeta_dot[2]
    spacing = midpoint_spacing(vertices)
    nearest = -1                                   # the previous station's nearest facet: the next one's guess
    for j in range(stations.shape[0]):
        ux, uy, rx, ry = stations[j] - 1.0, 0.0, 0.0, 0.0
        for k in range(m):
            ux += axis_shapes[j, 0, k] * zeta[3 + k]
            uy += axis_shapes[j, 1, k] * zeta[3 + k]
            rx += axis_shapes[j, 0, k] * zeta_dot[3 + k]
            ry += axis_shapes[j, 1, k] * zeta_dot[3 + k]
        rx -= omega * uy
        ry += omega * ux
        px, py = zeta[0] + c * ux - s * uy, zeta[1] + s * ux + c * uy
        vx = zeta_dot[0] + c * rx - s * ry
        vy = zeta_dot[1] + s * rx + c * ry
        nearest = nearest_facet(vertices, px, py, nearest, spacing)
        first = min(max(nearest - reach, 0), n_facets - width)
        gx, gy = 0.0, 0.0
        for w in range(width):
            factor, inside, dist, dx, dy, sx, sy = _counted_facet(vertices, first + w, w, width, px, py, radius,
                                                                  side_sign)
            if factor == 0.0:
                continue
            if dist > 0.0:
                nx, ny = dx / dist, dy / dist
            else:
                nx, ny = sx, sy
            vn = vx * nx + vy * ny
            p = -factor * (stiffness * weights[j] * (dist - radius) + damping * weights[j] * vn)
            tx, ty = vx - vn * nx, vy - vn * ny
            scale = -friction * p / max(math.hypot(tx, ty), v_reg)
            gx += p * nx + scale * tx
            gy += p * ny + scale * ty
        if gx == 0.0 and gy == 0.0:
            continue
        bx, by = c * gx + s * gy, -s * gx + c * gy                      # A^T F
        out[0] += gx
        out[1] += gy
        out[2] += ux * by - uy * bx
        for k in range(m):
            out[3 + k] += axis_shapes[j, 0, k] * bx + axis_shapes[j, 1, k] * by


@njit(cache=True, error_model="numpy", inline="always")
def _tangent(vx, vy, nx, ny, nxx, nxy, nyy, dist, radius, stiff, damp, mu, v_reg):
    """One contact's force and its Jacobians (module docstring): ``(fx, fy, dF/dp (4, row-major), dF/dv (4))``."""
    vn = vx * nx + vy * ny
    p = -(stiff * (dist - radius) + damp * vn)
    tx, ty = vx - vn * nx, vy - vn * ny
    sliding = math.hypot(tx, ty)
    bound = max(sliding, v_reg)
    scale = -mu * p / bound
    ax, ay = vx * nxx + vy * nxy, vx * nxy + vy * nyy          # v^T N: d v_n / dp
    ppx, ppy = -stiff * nx - damp * ax, -stiff * ny - damp * ay  # dp/dp
    pvx, pvy = -damp * nx, -damp * ny                           # dp/dv
    spx, spy = -mu / bound * ppx, -mu / bound * ppy             # d scale / dp, dv at a fixed |v_t| bound
    svx, svy = -mu / bound * pvx, -mu / bound * pvy
    if sliding > v_reg:                                         # scale = -mu p / |v_t|
        w = mu * p / (sliding * sliding * sliding)
        spx -= w * vn * (tx * nxx + ty * nxy)                   # d|v_t|/dp = -v_n v_t^T N / |v_t|
        spy -= w * vn * (tx * nxy + ty * nyy)
        svx += w * tx                                           # d|v_t|/dv = v_t^T / |v_t|
        svy += w * ty
    pxx = nx * ppx + p * nxx + tx * spx - scale * (nx * ax + vn * nxx)
    pxy = nx * ppy + p * nxy + tx * spy - scale * (nx * ay + vn * nxy)
    pyx = ny * ppx + p * nxy + ty * spx - scale * (ny * ax + vn * nxy)
    pyy = ny * ppy + p * nyy + ty * spy - scale * (ny * ay + vn * nyy)
    vxx = nx * pvx + tx * svx + scale * (1.0 - nx * nx)
    vxy = nx * pvy + tx * svy - scale * nx * ny
    vyx = ny * pvx + ty * svx - scale * ny * nx
    vyy = ny * pvy + ty * svy + scale * (1.0 - ny * ny)
    return p * nx + scale * tx, p * ny + scale * ty, pxx, pxy, pyx, pyy, vxx, vxy, vyx, vyy


@njit(cache=True, error_model="numpy", inline="always")
def station_contact(px, py, vx, vy, kind, curve, vertices, reach, guess, spacing, radius, side_sign, stiff, damp,
                    friction, v_reg, out):  # pragma: no cover (compiled)
    """The contact force on one station and its Jacobians, on the exact curve or the facets (module docstring).

    Parameters
    ----------
    px, py, vx, vy : float
        The station's axis point and its velocity.
    kind : int
        The curve's closed-form kind, or :data:`FACETS`.
    curve : ndarray, shape (8,)
        The closed-form curve's parameters (exact geometry).
    vertices : ndarray, shape (K + 1, 2)
        The facets' vertices (facet geometry).
    reach : int
        Facets searched on either side of the nearest (as :func:`add_facet_contact`).
    guess : int
        A facet near the station (the previous station's nearest), or -1 (:func:`nearest_facet`).
    spacing : float
        :func:`midpoint_spacing` of ``vertices`` (facet geometry).
    radius, side_sign : float
    stiff, damp : float
        The station's k w_j and c w_j.
    friction, v_reg : float
    out : ndarray, shape (10,)
        Written: ``(Fx, Fy, dF/dp row-major (4), dF/dv row-major (4))``; all zero out of contact.

    Returns
    -------
    (bool, int)
        The station is in contact; the facet whose midpoint is nearest (-1 on the exact curve), the next
        station's ``guess``.
    """
    out[:] = 0.0
    if kind != FACETS:
        s, fx, fy, dx, dy = closest(kind, curve, px, py)
        length = math.hypot(dx, dy)
        tx, ty = dx / length, dy / length
        nx, ny = -side_sign * ty, side_sign * tx
        distance = (px - fx) * nx + (py - fy) * ny
        if not (distance > 0.0 and distance < radius):
            return False, -1
        kappa = curvature(kind, curve, s)
        g = -side_sign * kappa / (1.0 - side_sign * kappa * distance)
        values = _tangent(vx, vy, nx, ny, g * tx * tx, g * tx * ty, g * ty * ty, distance, radius, stiff, damp,
                          friction, v_reg)
        for k in range(10):
            out[k] = values[k]
        return True, -1
    n_facets = vertices.shape[0] - 1
    width = min(2 * reach + 1, n_facets)
    nearest = nearest_facet(vertices, px, py, guess, spacing)
    first = min(max(nearest - reach, 0), n_facets - width)
    active = False
    for w in range(width):
        factor, inside, dist, dx, dy, sx, sy = _counted_facet(vertices, first + w, w, width, px, py, radius,
                                                              side_sign)
        if factor == 0.0:
            continue
        nx, ny = (dx / dist, dy / dist) if dist > 0.0 else (sx, sy)
        nxx = nxy = nyy = 0.0
        if not inside and dist > 0.0:                 # at a vertex the normal turns with the point
            nxx, nxy, nyy = (1.0 - nx * nx) / dist, -nx * ny / dist, (1.0 - ny * ny) / dist
        values = _tangent(vx, vy, nx, ny, nxx, nxy, nyy, dist, radius, factor * stiff, factor * damp, friction,
                          v_reg)
        for k in range(10):
            out[k] += values[k]
        active = True
    return active, nearest


@njit(cache=True, error_model="numpy")
def midpoint_spacing(vertices):  # pragma: no cover (compiled)
    """An upper bound of the distance between the midpoints of two neighbouring facets: the longest facet.

    Parameters
    ----------
    vertices : ndarray, shape (K + 1, 2)

    Returns
    -------
    float
        ``max_i |v_(i+1) - v_i|``, enlarged by a relative 1e-9 against rounding (:func:`nearest_facet`'s bound).
    """
    longest = 0.0
    for i in range(vertices.shape[0] - 1):
        ex, ey = vertices[i + 1, 0] - vertices[i, 0], vertices[i + 1, 1] - vertices[i, 1]
        longest = max(longest, ex * ex + ey * ey)
    return math.sqrt(longest) * (1.0 + 1e-9)


@njit(cache=True, error_model="numpy", inline="always")
def _midpoint_distance2(vertices, i, px, py):
    """The squared distance of the point to facet i's midpoint (the reference's expression)."""
    mx = 0.5 * (vertices[i, 0] + vertices[i + 1, 0]) - px
    my = 0.5 * (vertices[i, 1] + vertices[i + 1, 1]) - py
    return mx * mx + my * my


CHUNK = 16      # facets per block of nearest_facet's search


@njit(cache=True, error_model="numpy")
def nearest_facet(vertices, px, py, guess, spacing):  # pragma: no cover (compiled)
    """The facet whose midpoint is nearest to the point (the first of equals), without testing every facet.

    The midpoints of facets i and i' lie at most ``|i - i'| spacing`` apart, so a block of :data:`CHUNK` facets
    whose first midpoint lies farther than ``bound + (CHUNK - 1) spacing`` holds no facet nearer than ``bound``,
    the distance of a midpoint known (the facet ``guess``: the previous station's nearest; without one, the
    best of the blocks' first facets). The search tests each block's first facet and searches in full, in index
    order, only the blocks that pass; those hold every facet as near as the nearest, so its answer is the full
    search's (``argmin``, first of equals).

    Parameters
    ----------
    vertices : ndarray, shape (K + 1, 2)
    px, py : float
        The point.
    guess : int
        A facet expected near the answer, or -1 for none.
    spacing : float
        :func:`midpoint_spacing` of ``vertices``.

    Returns
    -------
    int
    """
    n_facets = vertices.shape[0] - 1
    if guess >= 0:
        bound2 = _midpoint_distance2(vertices, min(guess, n_facets - 1), px, py)
    else:
        bound2 = np.inf
        for i in range(0, n_facets, CHUNK):
            bound2 = min(bound2, _midpoint_distance2(vertices, i, px, py))
    reach = (math.sqrt(bound2) + (CHUNK - 1) * spacing) * (1.0 + 1e-12)
    reach2 = reach * reach * (1.0 + 1e-12)
    nearest, best = 0, np.inf
    for first in range(0, n_facets, CHUNK):
        if _midpoint_distance2(vertices, first, px, py) > reach2:
            continue
        for i in range(first, min(first + CHUNK, n_facets)):
            d2 = _midpoint_distance2(vertices, i, px, py)
            if d2 < best:
                nearest, best = i, d2
    return nearest
