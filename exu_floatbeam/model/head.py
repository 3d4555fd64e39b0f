"""Where the head feedback (10a), (10b) measures and acts: the head-feedback variants.

* :class:`FrameHead` (``"frame"``, the paper): measured at the reference frame,
  the undeformed head point ``p(1) = d`` and the angle ``theta``, and applied to
  it: the force on the d-rows (d has global components), the torque on the
  theta-row;
* :class:`SectionHead` (``"section"``): measured at the head cross-section, its
  axis point ``x_h = d + A (u(1), w(1))`` and section angle ``theta + psi(1)``,
  and applied there. The PD then acts on the section's small rotary inertia: a
  closed-loop pole near -1e4 for the paper's beam (``stiff``).

A new head feedback is a subclass here plus one adapter in the Exudyn engine
(:mod:`exu_floatbeam.exudyn_model.feedback`); the standalone solver uses
:meth:`HeadFeedback.measure` and :meth:`HeadFeedback.generalized_force` as they are.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .variants import Variant

if TYPE_CHECKING:
    from .body import FloatingBody


@dataclass(frozen=True)
class HeadMeasurement:
    """What (10a), (10b) measure.

    Attributes
    ----------
    position, velocity : ndarray, shape (2,)
        Measured head point and its velocity (global).
    angle, angular_velocity : float
        Measured angle [rad] and its rate.
    """

    position: np.ndarray
    velocity: np.ndarray
    angle: float
    angular_velocity: float

    def __iter__(self):
        """Unpacks as ``position, velocity, angle, angular_velocity`` (the tuple ``head_state`` returned before)."""
        return iter((self.position, self.velocity, self.angle, self.angular_velocity))


class HeadFeedback(Variant):
    """A head-feedback variant (``Scenario(head_feedback=...)``).

    Attributes
    ----------
    stiff : bool
        The closed loop has a fast real pole (the standalone solver's ``integrator="auto"`` goes implicit).
    quasi_static : bool
        Usable with the quasi-static deformation (it reads and loads the frame only).
    """

    _registry: ClassVar[dict] = {}
    stiff: ClassVar[bool] = False
    quasi_static: ClassVar[bool] = False

    @abc.abstractmethod
    def measure(self, body: FloatingBody, zeta: np.ndarray, zeta_dot: np.ndarray) -> HeadMeasurement:
        """The measured head state.

        Parameters
        ----------
        body : FloatingBody
        zeta, zeta_dot : ndarray, shape (3+m,)
            Generalized coordinates and velocities (``quasi_static`` variants read only the first three).

        Returns
        -------
        HeadMeasurement
        """

    @abc.abstractmethod
    def generalized_force(self, body: FloatingBody, zeta: np.ndarray, force: np.ndarray,
                          torque: float) -> np.ndarray:
        """Generalized forces of the head force (global) and torque applied where the variant acts.

        Parameters
        ----------
        body : FloatingBody
        zeta : ndarray, shape (3+m,)
        force : ndarray, shape (2,)
            Global components.
        torque : float

        Returns
        -------
        ndarray, shape (3+m,)
        """


class FrameHead(HeadFeedback):
    """(10a), (10b) at the reference frame (the paper)."""

    name = "frame"
    quasi_static = True

    def measure(self, body, zeta, zeta_dot) -> HeadMeasurement:
        """``(d, d_dot, theta, theta_dot)``.

        Parameters
        ----------
        body : FloatingBody
        zeta, zeta_dot : ndarray, shape (3+m,) or (3,)

        Returns
        -------
        HeadMeasurement
        """
        return HeadMeasurement(zeta[:2], zeta_dot[:2], zeta[2], zeta_dot[2])

    def generalized_force(self, body, zeta, force, torque) -> np.ndarray:
        """The force on the d-rows (global components), the torque on the theta-row.

        Parameters
        ----------
        body : FloatingBody
        zeta : ndarray, shape (3+m,)
        force : ndarray, shape (2,)
        torque : float

        Returns
        -------
        ndarray, shape (3+m,)
        """
        out = np.zeros(body.n_coordinates)
        out[:2] = force
        out[2] = torque
        return out


class SectionHead(HeadFeedback):
    """(10a), (10b) at the head cross-section (X1 = 1)."""

    name = "section"
    stiff = True

    def measure(self, body, zeta, zeta_dot) -> HeadMeasurement:
        """The head axis point, its velocity, the section angle ``theta + psi(1)`` and its rate.

        Parameters
        ----------
        body : FloatingBody
        zeta, zeta_dot : ndarray, shape (3+m,)

        Returns
        -------
        HeadMeasurement
        """
        q, q_dot = zeta[3:], zeta_dot[3:]
        c, s = np.cos(zeta[2]), np.sin(zeta[2])
        local = body.head_shape @ q
        position = zeta[:2] + np.array([c * local[0] - s * local[1], s * local[0] + c * local[1]])
        velocity = body.point_jacobian(zeta, np.zeros(2), body.head_shape) @ zeta_dot
        return HeadMeasurement(position, velocity, zeta[2] + body.head_rotation @ q,
                               zeta_dot[2] + body.head_rotation @ q_dot)

    def generalized_force(self, body, zeta, force, torque) -> np.ndarray:
        """The force at the head axis point, the torque on the section angle ``theta + psi(1)``.

        Parameters
        ----------
        body : FloatingBody
        zeta : ndarray, shape (3+m,)
        force : ndarray, shape (2,)
        torque : float

        Returns
        -------
        ndarray, shape (3+m,)
        """
        out = body.point_jacobian(zeta, np.zeros(2), body.head_shape).T @ force
        out[2] += torque
        out[3:] += body.head_rotation * torque
        return out
