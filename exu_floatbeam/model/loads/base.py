"""The base of every load on the discrete body beyond the path-following feedback: :class:`BodyLoad`.

A :class:`BodyLoad` gives its generalized forces on ``zeta = (d1, d2, theta, q)``
at a state. The standalone solver adds them to the right-hand side; the Exudyn
engine adds each through the adapter of its type, or else through a generic
contribution to the FFRF object's force user function
(:func:`exu_floatbeam.exudyn_model.add_body_load`). A Scenario's loads are built by
:func:`~exu_floatbeam.discretization.scenario_loads`; a user's own load is a subclass.
"""

from __future__ import annotations

import abc

import numpy as np


class BodyLoad(abc.ABC):
    """A load on one body, as generalized forces (subclass it for a new kind of load).

    Attributes
    ----------
    name : str
        What it is, e.g. ``"gravity"``; a body takes one load of a name.
    """

    name: str = "load"

    @abc.abstractmethod
    def generalized_force(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The load's generalized forces at a state.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3 + m,)
            Generalized coordinates and velocities.

        Returns
        -------
        ndarray, shape (3 + m,)
        """
