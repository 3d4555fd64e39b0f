"""The standalone solver's adapters of the deformation variants: their state vectors and right-hand sides.

A new :class:`~exu_floatbeam.model.deformation.Deformation` gets a :class:`DeformationRows` subclass here and an
entry in :data:`DEFORMATION_ADAPTERS` (which :data:`exu_floatbeam.galerkin.SUPPORTED_VARIANTS` reads).
"""

from __future__ import annotations

import numpy as np


class DeformationRows:
    """The standalone solver's adapter of a deformation variant: its state vector and right-hand side.

    Parameters
    ----------
    model : GalerkinModel
    """

    def __init__(self, model):
        self.model = model

    def initial_state(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The integrator state of the generalized coordinates and velocities.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        raise NotImplementedError

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state's rate.

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        raise NotImplementedError

    def coordinates(self, states: np.ndarray):
        """``(zeta, zeta_dot)`` of integrator states.

        Parameters
        ----------
        states : ndarray, shape (T, n_state)

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)
        """
        raise NotImplementedError


class DynamicRows(DeformationRows):
    """State ``y = (zeta, zeta_dot)``; the full equations of motion."""

    def initial_state(self, zeta, zeta_dot):
        """See :meth:`DeformationRows.initial_state`."""
        return np.concatenate([zeta, zeta_dot])

    def rhs(self, t, y):
        """See :meth:`DeformationRows.rhs`."""
        m, nc = self.model, self.model.n_coordinates
        zeta, zeta_dot = y[:nc], y[nc:]
        q = zeta[3:]
        force = m.body.quadratic_velocity(zeta[2], q, zeta_dot[2], zeta_dot[3:])
        if m.scenario.path_following:
            force += m.loads.loads(t, zeta, zeta_dot)
        force[3:] += m.elastic.force(q)
        if m.body_loads:
            force += m.load_forces(t, zeta, zeta_dot)
        return np.concatenate([zeta_dot, m.body.accelerations(zeta[2], q, force)])

    def coordinates(self, states):
        """See :meth:`DeformationRows.coordinates`."""
        nc = self.model.n_coordinates
        return states[:, :nc], states[:, nc:]


class QuasiStaticRows(DeformationRows):
    """State ``y = (d1, d2, theta, rates)``; the deformation is the static response (paper Sec. 5)."""

    def initial_state(self, zeta, zeta_dot):
        """See :meth:`DeformationRows.initial_state`."""
        return np.concatenate([zeta[:3], zeta_dot[:3]])

    def rhs(self, t, y):
        """See :meth:`DeformationRows.rhs`."""
        m = self.model
        rigid, rigid_dot = y[:3], y[3:]
        q = m.quasi_static.deformation(rigid)
        mass, force = m.body.rigid_rows(rigid[2], q, rigid_dot[2])
        # a quasi-static head variant reads and loads the frame only; the linear shape feedback loads the q-rows
        head_force, head_torque = m.loads.head_force_torque(t, rigid, rigid_dot)
        force[:2] += head_force
        force[2] += head_torque
        reaction = m.quasi_static.frame_reaction(rigid, q)
        if reaction is not None:       # spring_reaction=True: the springs' line load on the frame rows
            force += reaction
        return np.concatenate([rigid_dot, np.linalg.solve(mass, force)])

    def coordinates(self, states):
        """See :meth:`DeformationRows.coordinates`."""
        nc = self.model.n_coordinates
        zeta = np.column_stack([states[:, :3], self.model.quasi_static.deformations(states[:, :3])])
        # the deformation is slaved to the rigid state and has no state velocity
        zeta_dot = np.column_stack([states[:, 3:], np.full((len(states), nc - 3), np.nan)])
        return zeta, zeta_dot


DEFORMATION_ADAPTERS = {"quasi_static": QuasiStaticRows, "dynamic": DynamicRows}
"""The adapter of each deformation variant the standalone solver runs, by name."""
