"""The feedback laws (10a)-(10c) on the discrete body: physical loads and generalized forces.

One implementation for both engines. The standalone solver uses the
generalized forces on ``zeta = (d1, d2, theta, q)``; the Exudyn plug-in applies
the head force and torque through Exudyn markers (so Exudyn maps them to
generalized forces itself) and the shape feedback through the FFRF object's
force user function. Where the head feedback measures and acts is a
:class:`~exu_floatbeam.model.head.HeadFeedback`, the shape feedback a
:class:`~exu_floatbeam.model.shape.ShapeFeedback`, the pose the head tracks an
:class:`~exu_floatbeam.model.target.OrientationTarget`.
"""

from __future__ import annotations

import numpy as np

from ..._validate import nonnegative
from ...errors import ParameterError, ParameterTypeError
from ...parameters import ControlGains
from ...substrate import Curve
from ..body import FloatingBody, J, rotation
from ..conform import ConformingModalLoad
from ..control import Target, head_force, head_ramp, head_torque, target_state
from ..head import FrameHead, HeadFeedback, HeadMeasurement
from ..shape import ModalShape, ShapeFeedback
from ..target import HeadTangent, OrientationTarget


def conforming_terms(curvature_feedforward, spring_reaction, shape_feedback: ShapeFeedback) -> tuple[float, bool]:
    """The conforming terms checked (a Scenario's and :func:`~exu_floatbeam.exudyn_model.add_path_following`'s).

    Parameters
    ----------
    curvature_feedforward : float
        Gain >= 0 of the preferred curvature.
    spring_reaction : bool
        The modal spring line load on the frame rows too.
    shape_feedback : ShapeFeedback
        Either term extends the modal shape feedback only.

    Returns
    -------
    curvature_feedforward : float
    spring_reaction : bool
    """
    gain = nonnegative("curvature_feedforward", curvature_feedforward)
    if not isinstance(spring_reaction, bool):
        raise ParameterTypeError(f"spring_reaction must be True or False, got {spring_reaction!r}")
    if (gain > 0.0 or spring_reaction) and not isinstance(shape_feedback, ModalShape):
        raise ParameterError(f"curvature_feedforward and spring_reaction extend the modal shape feedback, got "
                             f"shape_feedback={shape_feedback.name!r} (its springs already load the frame); use "
                             f"shape_feedback='modal'")
    return gain, spring_reaction


class FeedbackLoads:
    """Feedback (10a)-(10c) on a :class:`~exu_floatbeam.model.body.FloatingBody`.

    It trusts its arguments: :func:`~exu_floatbeam.discretization.discrete_model` builds it from a checked
    Scenario, :func:`~exu_floatbeam.exudyn_model.add_path_following` from the arguments it checked.

    Parameters
    ----------
    body : FloatingBody
    substrate : Curve
    gains : ControlGains
    speed : float
        Forward speed of the target, ``s = speed * t`` (> 0).
    head_feedback : HeadFeedback, optional
        Default :class:`~exu_floatbeam.model.head.FrameHead`, the paper's.
    shape_feedback : ShapeFeedback, optional
        Default :class:`~exu_floatbeam.model.shape.ModalShape`, the paper's.
    gap : array_like, shape (2,)
        The gap vector g in body-frame components.
    orientation_target : OrientationTarget, optional
        The pose (10a), (10b) track (:mod:`~exu_floatbeam.model.target`); default
        :class:`~exu_floatbeam.model.target.HeadTangent`, the paper's target point and tangent. With
        ``acceleration_feedforward > 0`` (a :class:`~exu_floatbeam.model.target.MeanAxis` parameter) the head
        loads add :meth:`feedforward`.
    curvature_feedforward : float
        Gain >= 0 of the preferred curvature on the psi-amplitudes (:mod:`~exu_floatbeam.model.conform`);
        0 (default): off. Needs the modal shape feedback (:func:`conforming_terms`).
    spring_reaction : bool
        The modal spring line load acts on the frame rows too (:mod:`~exu_floatbeam.model.conform`).
    head_ramp : float
        Time >= 0 over which the head loads are ramped in (:func:`~exu_floatbeam.model.control.head_ramp`);
        0 (default): the paper's PD from t = 0.

    Attributes
    ----------
    head : HeadFeedback
    shape : ShapeFeedback
    orientation : OrientationTarget
    shape_load : ShapeLoad
        The shape feedback bound to ``body``.
    projector : Curve or TangentLineProjector
        Where the shape feedback's closest points come from (default: the substrate, exact).
    """

    def __init__(self, body: FloatingBody, substrate: Curve, gains: ControlGains, speed: float, *,
                 head_feedback: HeadFeedback | None = None, shape_feedback: ShapeFeedback | None = None,
                 gap=(0.0, 0.0), orientation_target: OrientationTarget | None = None,
                 curvature_feedforward: float = 0.0, spring_reaction: bool = False, head_ramp: float = 0.0):
        self.body, self.substrate, self.gains, self.speed = body, substrate, gains, float(speed)
        self.head = FrameHead() if head_feedback is None else head_feedback
        self.shape = ModalShape() if shape_feedback is None else shape_feedback
        self.gap = np.array(gap, dtype=float)
        self.orientation = HeadTangent() if orientation_target is None else orientation_target
        self.curvature_feedforward, self.spring_reaction = float(curvature_feedforward), spring_reaction
        self.head_ramp = float(head_ramp)
        if self.conforming:
            self.shape_load = ConformingModalLoad(body, gains, self.gap, substrate, self.curvature_feedforward,
                                                  spring_reaction)
        else:
            self.shape_load = self.shape.bind(body, gains, self.gap)
        self.projector = substrate
        self._commanded = self.orientation.bind(substrate, self.speed, body)
        self._rigid_q = np.zeros(body.n_elastic)     # the feedforward's undeformed body
        self._target: tuple = (None, None)    # (t, Target): implicit solvers repeat t

    @property
    def conforming(self) -> bool:
        """True when curvature feedforward or the springs' reaction is on (the shape load is conforming)."""
        return self.curvature_feedforward > 0.0 or self.spring_reaction

    @property
    def has_shape_loads(self) -> bool:
        """True when the shape feedback contributes anything (spring gain or feedforward nonzero)."""
        return self.gains.shape_gain != 0.0 or self.curvature_feedforward > 0.0

    def target(self, t: float) -> Target:
        """The commanded pose at ``t`` (of :attr:`orientation`; for the paper's the moving target point
        :func:`~exu_floatbeam.model.control.target_state`), memoized for the last ``t``.

        Parameters
        ----------
        t : float

        Returns
        -------
        Target
        """
        if self._target[0] != t:
            self._target = (t, self._commanded(t))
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

    def head_force_torque(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray, branch_time: float | None = None):
        """Head force (10a), global, and torque (10b) at time ``t``.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3+m,)
            For a ``quasi_static`` head variant only the frame part ``[:3]`` is read.
        branch_time : float, optional
            The moving target point's side of a curvature jump of the substrate at ``t``: that of this time
            (:func:`~exu_floatbeam.model.control.target_state`; default ``t``). Other orientation targets are
            continuous there and ignore it.

        Returns
        -------
        force : ndarray, shape (2,)
        torque : float
        """
        if branch_time is None or not isinstance(self.orientation, HeadTangent):
            target = self.target(t)
        else:
            target = target_state(self.substrate, self.speed, t, branch_time)
        m = self.head.measure(self.body, zeta, zeta_dot)
        gap = rotation(zeta[2]) @ self.gap
        gap_rate = zeta_dot[2] * (J @ gap)
        force = head_force(self.gains, target, m.position, m.velocity, gap, gap_rate)
        torque = head_torque(self.gains, target, m.angle, m.angular_velocity)
        if self.orientation.acceleration_feedforward > 0.0:
            ff = self.feedforward(target)
            force, torque = force + ff[:2], torque + ff[2]
        if self.head_ramp > 0.0:
            factor = head_ramp(t, self.head_ramp)
            force, torque = factor * force, factor * torque
        return force, torque

    def feedforward(self, target: Target) -> np.ndarray:
        """The acceleration feedforward of the head loads: the rigid body's inverse dynamics of the commanded motion.

        With the commanded frame pose ``(d*, theta*)``, its rates and accelerations (the target provides them),
        ``k (M_rr(theta*, 0) (d*_ddot, theta*_ddot) - Q_v,r(theta*, 0, theta*_dot))``, ``k`` the orientation
        target's ``acceleration_feedforward``: the force (global, on the d-rows) and the torque (on the theta-row)
        that move the undeformed body along the commanded motion. A function of t only; where it acts is the head
        feedback's (the frame for the paper's).

        Parameters
        ----------
        target : Target
            With ``acceleration`` and ``angular_acceleration``.

        Returns
        -------
        ndarray, shape (3,)
            ``(F1, F2, tau)``.
        """
        if target.acceleration is None or target.angular_acceleration is None:
            raise ParameterError(f"acceleration_feedforward={self.orientation.acceleration_feedforward:g} needs the "
                                 f"commanded accelerations, which orientation_target={self.orientation.name!r} "
                                 f"does not provide; use orientation_target=MeanAxis(acceleration_feedforward=...)")
        mass, centrifugal = self.body.rigid_rows(target.angle, self._rigid_q, target.angular_velocity)
        accel = np.array([target.acceleration[0], target.acceleration[1], target.angular_acceleration])
        return self.orientation.acceleration_feedforward * (mass @ accel - centrifugal)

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
        """Generalized forces of the shape feedback (zero for ``shape_gain = 0`` without feedforward).

        Parameters
        ----------
        zeta : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (3+m,)
        """
        if not self.has_shape_loads:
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
