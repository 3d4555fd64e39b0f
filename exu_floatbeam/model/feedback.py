"""The feedback laws (10a)-(10c) on the discrete body: physical loads and generalized forces.

One implementation for both engines. The standalone solver uses the
generalized forces on ``zeta = (d1, d2, theta, q)``; the Exudyn plug-in applies
the head force and torque through Exudyn markers (so Exudyn maps them to
generalized forces itself) and the shape feedback through the FFRF object's
force user function. Where the head feedback measures and acts is a
:class:`~exu_floatbeam.model.head.HeadFeedback`, the shape feedback a
:class:`~exu_floatbeam.model.shape.ShapeFeedback`.
"""

from __future__ import annotations

import numpy as np

from .._validate import instance, positive, vector2
from ..parameters import ControlGains
from ..substrate import Curve
from .body import FloatingBody, J, rotation
from .control import Target, head_force, head_torque, target_state
from .head import HeadFeedback, HeadMeasurement
from .shape import ShapeFeedback


class FeedbackLoads:
    """Feedback (10a)-(10c) on a :class:`~exu_floatbeam.model.body.FloatingBody`.

    Parameters
    ----------
    body : FloatingBody
    substrate : Curve
    gains : ControlGains
    speed : float
        Forward speed of the target, ``s = speed * t``.
    head_feedback : {"frame", "section"} or HeadFeedback
    shape_feedback : {"modal", "nodal"} or ShapeFeedback
    gap : (float, float)
        The gap vector g in body-frame components.

    Attributes
    ----------
    head : HeadFeedback
    shape : ShapeFeedback
    shape_load : ShapeLoad
        The shape feedback bound to ``body``.
    projector : Curve or TangentLineProjector
        Where the shape feedback's closest points come from (default: the substrate, exact).
    """

    def __init__(self, body: FloatingBody, substrate: Curve, gains: ControlGains, speed: float, *,
                 head_feedback="frame", shape_feedback="modal", gap=(0.0, 0.0)):
        self.body = instance("body", body, FloatingBody)
        self.substrate = instance("substrate", substrate, Curve, "substrate Curve")
        self.gains = instance("gains", gains, ControlGains)
        self.speed = positive("speed", speed)
        self.head = HeadFeedback.resolve("head_feedback", head_feedback)
        self.shape = ShapeFeedback.resolve("shape_feedback", shape_feedback)
        self.gap = np.array(vector2("gap", gap))
        self.shape_load = self.shape.bind(body, gains, self.gap)
        self.projector = substrate
        self._target: tuple = (None, None)    # (t, Target): implicit solvers repeat t

    def target(self, t: float) -> Target:
        """The moving target at ``t`` (:func:`~exu_floatbeam.model.control.target_state`), memoized for the last ``t``.

        Parameters
        ----------
        t : float

        Returns
        -------
        Target
        """
        if self._target[0] != t:
            self._target = (t, target_state(self.substrate, self.speed, t))
        return self._target[1]

    def head_state(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> HeadMeasurement:
        """The head state the variant measures.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3+m,)

        Returns
        -------
        HeadMeasurement
        """
        return self.head.measure(self.body, zeta, zeta_dot)

    def head_force_torque(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray):
        """Head force (10a), global, and torque (10b) at time ``t``.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3+m,)
            For a ``quasi_static`` head variant only the frame part ``[:3]`` is read.

        Returns
        -------
        force : ndarray, shape (2,)
        torque : float
        """
        target = self.target(t)
        m = self.head.measure(self.body, zeta, zeta_dot)
        gap = rotation(zeta[2]) @ self.gap
        gap_rate = zeta_dot[2] * (J @ gap)
        force = head_force(self.gains, target, m.position, m.velocity, gap, gap_rate)
        return force, head_torque(self.gains, target, m.angle, m.angular_velocity)

    def head_loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """Generalized forces of the head force and torque.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (3+m,)
        """
        force, torque = self.head_force_torque(t, zeta, zeta_dot)
        return self.head.generalized_force(self.body, zeta, force, torque)

    def shape_points(self, zeta: np.ndarray) -> np.ndarray:
        """The points the shape feedback projects onto the substrate.

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (N, 2)
        """
        return self.shape_load.points(zeta)

    def shape_loads(self, zeta: np.ndarray) -> np.ndarray:
        """Generalized forces of the shape feedback (zero for ``shape_gain = 0``).

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (3+m,)
        """
        if self.gains.shape_gain == 0.0:
            return np.zeros(self.body.n_coordinates)
        return self.shape_load.force(zeta, self.projector)

    def loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """All feedback generalized forces.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (3+m,)
        """
        return self.head_loads(t, zeta, zeta_dot) + self.shape_loads(zeta)
