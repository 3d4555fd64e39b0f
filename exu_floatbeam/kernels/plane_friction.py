"""The anisotropic plane friction's generalized force as one compiled loop (numba): the law of
:mod:`exu_floatbeam.model.loads.body_forces` and the station kinematics of :mod:`exu_floatbeam.model.stations`,
fused, so that the law is not the run's cost in either engine (about 4 us per call against 59 us for the
numpy form with 34 stations, bench/bench_contact.py). Compiled at the first call and cached to disk;
:func:`add_plane_friction` is the same loop inlined into the standalone solver's right-hand side
(:mod:`exu_floatbeam.kernels.body_loads`).

:class:`CompiledPlaneFriction` is the load with this loop as its generalized force; :func:`compiled_loads`
puts it in place of the numpy :class:`~exu_floatbeam.model.loads.body_forces.PlaneFriction` for an engine.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..model.loads.body_forces import PlaneFriction
from ..model.stations import station_psi


@numba.njit(cache=True, error_model="numpy", inline="always")
def add_plane_friction(zeta, zeta_dot, stations, axis_shapes, psi_rows, weights, forward, backward, lateral, gravity,
                       v_reg, v_tol, out):  # pragma: no cover (compiled)
    """Adds the plane friction's generalized force to ``out`` (shape (3 + m,)); see :func:`plane_friction_force`.

    Parameters
    ----------
    zeta, zeta_dot, stations, axis_shapes, psi_rows, weights, forward, backward, lateral, gravity, v_reg, v_tol
        As for :func:`plane_friction_force`.
    out : ndarray, shape (3 + m,)
        Added to.
    """
    m = zeta.shape[0] - 3
    c, s = math.cos(zeta[2]), math.sin(zeta[2])
    omega = zeta_dot[2]
    for j in range(stations.shape[0]):
        ux, uy, rx, ry, psi = stations[j] - 1.0, 0.0, 0.0, 0.0, 0.0
        for k in range(m):
            ux += axis_shapes[j, 0, k] * zeta[3 + k]
            uy += axis_shapes[j, 1, k] * zeta[3 + k]
            rx += axis_shapes[j, 0, k] * zeta_dot[3 + k]
            ry += axis_shapes[j, 1, k] * zeta_dot[3 + k]
            psi += psi_rows[j, k] * zeta[3 + k]
        rx -= omega * uy
        ry += omega * ux
        vx = zeta_dot[0] + c * rx - s * ry
        vy = zeta_dot[1] + s * rx + c * ry
        phi = zeta[2] + psi
        ex, ey = math.cos(phi), math.sin(phi)
        vt = vx * ex + vy * ey
        vn = vy * ex - vx * ey
        scale = gravity * weights[j] / max(math.hypot(vt, vn), v_reg)
        ft = -(forward if vt > 0.0 else backward) * vt * scale
        fn = -lateral * vn * scale
        if v_tol > 0.0:                                                 # the kinetic dead zone
            ft *= min(1.0, max(0.0, abs(vt) / v_tol - 1.0))
            fn *= min(1.0, max(0.0, abs(vn) / v_tol - 1.0))
        fx, fy = ft * ex - fn * ey, ft * ey + fn * ex
        bx, by = c * fx + s * fy, -s * fx + c * fy                      # A^T F
        out[0] += fx
        out[1] += fy
        out[2] += ux * by - uy * bx
        for k in range(m):
            out[3 + k] += axis_shapes[j, 0, k] * bx + axis_shapes[j, 1, k] * by


@numba.njit(cache=True, error_model="numpy")
def plane_friction_force(zeta, zeta_dot, stations, axis_shapes, psi_rows, weights, forward, backward, lateral,
                         gravity, v_reg, v_tol):  # pragma: no cover (compiled)
    """Generalized force of the plane friction (``PlaneFriction.generalized_force``), compiled.

    Parameters
    ----------
    zeta, zeta_dot : ndarray, shape (3 + m,)
    stations : ndarray, shape (N,)
    axis_shapes : ndarray, shape (N, 2, m)
    psi_rows : ndarray, shape (N, m)
        ``psi(x_j)`` as rows on q.
    weights : ndarray, shape (N,)
    forward, backward, lateral, gravity, v_reg, v_tol : float
        The law's coefficients, g, the regularization velocity and the slip tolerance (0: no dead zone).

    Returns
    -------
    ndarray, shape (3 + m,)
    """
    out = np.zeros(zeta.shape[0])
    add_plane_friction(zeta, zeta_dot, stations, axis_shapes, psi_rows, weights, forward, backward, lateral, gravity,
                       v_reg, v_tol, out)
    return out


class CompiledPlaneFriction(PlaneFriction):
    """:class:`~exu_floatbeam.model.loads.body_forces.PlaneFriction` with the compiled generalized force.

    Parameters
    ----------
    body : FloatingBody
    law : PlaneFrictionLaw
    """

    def generalized_force(self, t, zeta, zeta_dot):
        """See :meth:`PlaneFriction.generalized_force` (the same law, :func:`plane_friction_force`).

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (3 + m,)
        """
        b, law = self.body, self.law
        return plane_friction_force(np.ascontiguousarray(zeta, dtype=float),
                                    np.ascontiguousarray(zeta_dot, dtype=float), b.stations, b.axis_shapes,
                                    station_psi(b), b.weights, law.forward, law.backward, law.lateral, law.gravity,
                                    law.regularization_velocity, law.slip_tolerance)


def compiled_load(load):
    """The compiled twin of a body load that has one (plane friction), else ``load`` itself.

    Parameters
    ----------
    load : BodyLoad

    Returns
    -------
    BodyLoad
    """
    if type(load) is PlaneFriction:
        return CompiledPlaneFriction(load.body, load.law)
    return load


def compiled_loads(loads) -> tuple:
    """:func:`compiled_load` of every load.

    Parameters
    ----------
    loads : iterable of BodyLoad

    Returns
    -------
    tuple of BodyLoad
    """
    return tuple(compiled_load(load) for load in loads)
