"""The feedback (10a)-(10c) as Exudyn loads: :func:`add_path_following`.

The laws are those of :class:`~exu_floatbeam.model.feedback.FeedbackLoads`
(one implementation for both engines); this module only wires them into
Exudyn. Each head-feedback variant has an adapter (:data:`HEAD_ADAPTERS`) that
adds its loads; each shape-feedback variant has a force contribution
(:data:`SHAPE_ADAPTERS`) registered on the body's
:class:`~exu_floatbeam.exudyn_model.body.ForceComposer`.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from .._compat import deprecated_attribute
from .._validate import choice, instance, positive, vector2
from ..errors import ParameterError, SolverError
from ..model.body import rotation
from ..model.feedback import FeedbackLoads
from ..model.head import FrameHead, HeadFeedback, SectionHead
from ..model.shape import FrozenModalFeedback, ModalShape, NodalShape, ShapeFeedback, TangentLineProjector
from ..parameters import ControlGains
from ..substrate import Curve
from .body import OVT, PLANE, FloatBeamItems, check_mbs
from .solver import chain_pre_step
from .symbolic import add_symbolic_head, has_closed_form

HEAD_LOADS = ("auto", "python", "symbolic")
CLOSEST_POINTS = ("auto", "stage", "step")
# closest_points="step": more force evaluations than this without a pre-step refresh mean it was unhooked
# (an explicit step takes at most 13 stages, an implicit one a few Newton iterations with a Jacobian)
STALE_EVALUATIONS = 20_000


class StateCache:
    """Reads ``(zeta, zeta_dot)`` of the body once per solver stage and shares it among the Python user functions.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    """

    def __init__(self, mbs, items: FloatBeamItems):
        self.mbs, self.items = mbs, items
        self.key, self.value = None, None

    def get(self, t: float):
        """The state at the current stage.

        Parameters
        ----------
        t : float
            The stage's time (part of the cache key).

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (3 + m,)
        """
        mbs, it = self.mbs, self.items
        c = mbs.GetNodeOutput(it.rigid_node, OVT.Coordinates)
        q = mbs.GetNodeOutput(it.modal_node, OVT.Coordinates)
        c_t = mbs.GetNodeOutput(it.rigid_node, OVT.Coordinates_t)
        q_t = mbs.GetNodeOutput(it.modal_node, OVT.Coordinates_t)
        key = (t, c.tobytes(), q.tobytes(), c_t.tobytes(), q_t.tobytes())
        if key != self.key:
            self.key = key
            self.value = (np.concatenate([c[list(PLANE)], q]), np.concatenate([c_t[list(PLANE)], q_t]))
        return self.value


class HeadLaw:
    """(10a), (10b) of the current state, computed once per stage for the force and the torque loads.

    Parameters
    ----------
    feedback : FeedbackLoads
    state : StateCache
    """

    def __init__(self, feedback: FeedbackLoads, state: StateCache):
        self.feedback, self.state = feedback, state
        self._key, self._value = None, None

    def __call__(self, t: float):
        """Head force (global, (2,)) and torque at ``t``.

        Parameters
        ----------
        t : float

        Returns
        -------
        force : ndarray, shape (2,)
        torque : float
        """
        zeta, zeta_dot = self.state.get(t)
        if self._key is not self.state.value:
            self._key, self._value = self.state.value, self.feedback.head_force_torque(t, zeta, zeta_dot)
        return self._value


def _force_vector_load(mbs, marker: int, function) -> int:
    return mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                                           loadVectorUserFunction=function))


class FrameHeadAdapter:
    """The frame head feedback: force and torque on the frame's rigid marker (Python), or symbolic connectors."""

    symbolic_capable = True

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, law: HeadLaw, symbolic: bool):
        self.loads, self.connectors, self.functions = (), (), ()
        if symbolic:
            self.connectors, self.functions = add_symbolic_head(mbs, items, feedback.substrate, feedback.gains,
                                                                feedback.speed)
            return
        force = _force_vector_load(mbs, items.rigid_marker, lambda mbs_, t, v: [*law(t)[0], 0.0])
        torque = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=items.rigid_marker, loadVector=[0.0, 0.0, 0.0],
                                                  loadVectorUserFunction=lambda mbs_, t, v: [0.0, 0.0, law(t)[1]]))
        self.loads = (force, torque)


class SectionHeadAdapter:
    """The section head feedback: the force on the head axis point, the torque as a couple on the head nodes.

    The torque tau on the section angle theta + psi(1) is the couple +-f e1 on
    the nodes at X2 = -r, +r: its virtual work is 2 r f (d theta + psibar(1) . dc),
    so f = tau / (2 r).
    """

    symbolic_capable = False

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, law: HeadLaw, symbolic: bool):
        self.connectors, self.functions = (), ()
        arm = 2.0 * items.body.radius

        def _couple(sign):
            def _user_function(mbs_, t, load_vector):
                e1 = rotation(law.state.value[0][2])[:, 0]
                f = sign * law(t)[1] / arm
                return [f * e1[0], f * e1[1], 0.0]
            return _user_function

        force = _force_vector_load(mbs, items.head_marker, lambda mbs_, t, v: [*law(t)[0], 0.0])
        self.loads = (force,) + tuple(_force_vector_load(mbs, mk, _couple(sign))
                                      for mk, sign in zip(items.head_node_markers, (1.0, -1.0)))


HEAD_ADAPTERS = {FrameHead: FrameHeadAdapter, SectionHead: SectionHeadAdapter}


class ShapeFeedbackForce:
    """The shape feedback as a contribution to the body's forceUserFunction.

    ``closest_points="stage"``: the feedback's generalized forces with exact
    closest points at every solver stage. ``"step"``: the closest points are
    refreshed once per time step in a pre-step user function, and projected on
    the substrate's tangent lines there during the step's stages.
    """

    default_closest_points = "stage"

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, closest_points: str):
        self.items, self.feedback, self.closest_points = items, feedback, closest_points
        self.unrefreshed = 0
        if closest_points == "step":
            self.projector = TangentLineProjector(feedback.substrate)
            feedback.projector = self.projector
            chain_pre_step(mbs, self.refresh)

    def refresh(self, mbs, t) -> bool:
        """Pre-step: exact closest points at the state at the start of the step.

        Parameters
        ----------
        mbs : exudyn.MainSystem
        t : float

        Returns
        -------
        bool
            True (the solver goes on).
        """
        self.unrefreshed = 0
        zeta, _ = self.items.coordinates(mbs)
        _check_finite(zeta, t)
        self.projector.refresh(self.feedback.shape_points(zeta))
        return True

    def check_refreshed(self, t: float) -> None:
        """Stop the run if the per-step refresh no longer happens (its pre-step function was replaced).

        Parameters
        ----------
        t : float
        """
        self.unrefreshed += 1
        if self.unrefreshed > STALE_EVALUATIONS:
            raise SolverError(
                f"closest_points='step': the closest substrate points were not refreshed for {STALE_EVALUATIONS} "
                f"force evaluations (t = {t:.6g}). Either the pre-step user function that add_path_following "
                f"chained was replaced (set your own before add_path_following, it is chained, or use "
                f"closest_points='stage'), or the solver keeps rejecting its step")

    def __call__(self, t, q, q_t, out) -> None:
        if self.closest_points == "step":
            self.check_refreshed(t)
        qa = np.asarray(q)
        gen = self.feedback.shape_loads(np.concatenate([qa[list(PLANE)], qa[6:]]))
        out[0] += gen[0]
        out[1] += gen[1]
        out[5] += gen[2]
        out[6:] += gen[3:]


class ModalShapeFeedbackForce(ShapeFeedbackForce):
    """The modal shape feedback; with ``"step"`` the closed form of :class:`FrozenModalFeedback` per stage.

    For the modal feedback "step" is the default: at the default tolerance it is
    as accurate as "stage" against a tight reference and about 4x faster
    (``bench/bench_exudyn.py``).
    """

    default_closest_points = "step"

    def __init__(self, mbs, items, feedback, closest_points):
        super().__init__(mbs, items, feedback, closest_points)
        self.frozen = FrozenModalFeedback(feedback.shape_load, self.projector) if closest_points == "step" else None
        self.rows = slice(6 + items.body.layout.w.start, 6 + items.body.layout.w.stop)

    def refresh(self, mbs, t) -> bool:
        """Pre-step: the frozen closed form at the frame pose at the start of the step (all it needs).

        Parameters
        ----------
        mbs : exudyn.MainSystem
        t : float

        Returns
        -------
        bool
        """
        self.unrefreshed = 0
        pose = mbs.GetNodeOutput(self.items.rigid_node, OVT.Coordinates)[list(PLANE)]
        _check_finite(pose, t)
        self.frozen.refresh(pose)
        return True

    def __call__(self, t, q, q_t, out) -> None:
        if self.frozen is None:
            return super().__call__(t, q, q_t, out)
        self.check_refreshed(t)
        if self.frozen.coefficients is None:      # called before the first step (initial accelerations)
            self.frozen.refresh([q[0], q[1], q[5]])
        out[self.rows] += self.frozen.generalized_force(q[0], q[1], q[5], q[self.rows])


SHAPE_ADAPTERS = {ModalShape: ModalShapeFeedbackForce, NodalShape: ShapeFeedbackForce}


def _check_finite(state, t: float) -> None:
    if not np.all(np.isfinite(state)):
        raise SolverError(f"the body's state became non-finite by t = {t:.6g}: the motion diverged (feedback gains "
                          f"too stiff for an explicit solver at this tolerance, or an unstable setting)")


@dataclass(frozen=True)
class PathFollowingItems:
    """What :func:`add_path_following` added.

    Attributes
    ----------
    feedback : FeedbackLoads
        The shared feedback implementation (measurement, force and torque laws).
    head_loads : {"python", "symbolic"}
        How the head force and torque were added.
    closest_points : {"stage", "step"}
        How the shape feedback finds its closest substrate points.
    loads : tuple of int
        The head's ``LoadForceVector``/``LoadTorqueVector`` items ("python").
    head_connectors : tuple of int
        "symbolic": the ``ObjectConnectorCartesianSpringDamper`` (head force) and
        ``ObjectConnectorCoordinateSpringDamper`` (torque on theta).
    symbolic_functions : tuple
        The symbolic user functions; they must live as long as ``mbs`` (this object keeps them).
    shape_force : ShapeFeedbackForce or None
        The shape feedback's forceUserFunction contribution (None for ``shape_gain = 0``).
    """

    feedback: FeedbackLoads
    head_loads: str
    closest_points: str
    loads: tuple = ()
    head_connectors: tuple = ()
    symbolic_functions: tuple = ()
    shape_force: ShapeFeedbackForce | None = None

    head_force_load = deprecated_attribute("head_force_load", "PathFollowingItems.loads",
                                           lambda self: self.loads[0] if self.loads else None)
    head_torque_load = deprecated_attribute(
        "head_torque_load", "PathFollowingItems.loads",
        lambda self: self.loads[1] if self.loads and self.feedback.head == "frame" else None)
    head_couple_loads = deprecated_attribute(
        "head_couple_loads", "PathFollowingItems.loads",
        lambda self: tuple(self.loads[1:]) if self.feedback.head == "section" else ())


def _resolve_head_loads(head_loads: str, feedback: FeedbackLoads, adapter) -> str:
    """The head-load implementation to use: "symbolic" where it applies for "auto"."""
    choice("head_loads", head_loads, HEAD_LOADS)
    if head_loads == "python":
        return "python"
    reason = None
    if not adapter.symbolic_capable:
        reason = f"head_feedback={feedback.head.name!r} (Python only)"
    elif np.any(feedback.gap != 0.0):
        gap = tuple(float(v) for v in feedback.gap)
        reason = f"gap={gap} (a nonzero gap makes the force depend on theta: Python only)"
    elif not has_closed_form(feedback.substrate):
        reason = f"the substrate {type(feedback.substrate).__name__} has no closed form (frame_expressions)"
    if reason is None:
        return "symbolic"
    if head_loads == "symbolic":
        raise ParameterError(f"head_loads='symbolic' needs head_feedback='frame', a zero gap and a substrate in "
                             f"closed form (PaperPath, StraightLine, CircularArc); got {reason}")
    return "python"


def add_path_following(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float, *,
                       head_feedback="frame", shape_feedback="modal", gap=(0.0, 0.0), closest_points: str = "auto",
                       head_loads: str = "auto") -> PathFollowingItems:
    """Add the paper's feedback (10a)-(10c) as Exudyn user-function loads.

    Every argument is checked before anything is added; a body takes path following once.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
        From :func:`~exu_floatbeam.exudyn_model.add_float_beam` on the same ``mbs``.
    substrate : Curve
    gains : ControlGains
    speed : float
        Forward speed ``s_dot`` of the target point (``s = speed * t``).
    head_feedback : {"frame", "section"} or HeadFeedback
        "frame" (paper): force and torque on the frame's ``MarkerNodeRigid``,
        measured at p(1) and theta. "section": a ``LoadForceVector`` on the
        head axis point and the torque as a force couple on the two head
        nodes, measured at the head cross-section.
    shape_feedback : {"modal", "nodal"} or ShapeFeedback
        (10c) in the object's ``forceUserFunction`` (one vectorized call for all
        stations): a generalized force on the w-amplitudes ("modal", paper) or
        springs at the stations' axis points pulling toward the substrate ("nodal").
    gap : (float, float)
        The gap vector g in body-frame components.
    closest_points : {"auto", "stage", "step"}
        "stage": exact closest substrate points at every solver stage.
        "step": exact once per time step (in a pre-step user function, chained
        to any the user set before; set yours before this call), projected onto
        the tangent lines there during the step's stages: cheaper, with an
        error O(curvature * (speed * step)^2) in the gaps
        (``bench/bench_exudyn.py`` measures both); for "modal" the stages then
        evaluate the closed form of
        :class:`~exu_floatbeam.model.shape.FrozenModalFeedback`. If the
        pre-step function is replaced later, the run stops with a SolverError
        after 20 000 force evaluations without a refresh. "auto" (default):
        "step" for the modal feedback (as accurate at the default tolerance,
        about 4x faster), "stage" for the nodal one (whose gaps the tangent
        lines move by 1.5e-5 of the modal peaks).
    head_loads : {"auto", "python", "symbolic"}
        "python": Python load user functions. "symbolic": the same laws (10a),
        (10b) as symbolic user functions evaluated in C++, on an
        ``ObjectConnectorCartesianSpringDamper`` (ground origin to the frame
        origin) and an ``ObjectConnectorCoordinateSpringDamper`` (on theta),
        with the target in closed form; it needs head_feedback="frame", a zero
        gap and a PaperPath, StraightLine or CircularArc. "auto" (default):
        "symbolic" where it applies.

    Returns
    -------
    PathFollowingItems
    """
    check_mbs(mbs)
    instance("items", items, FloatBeamItems, "FloatBeamItems of add_float_beam")
    if items.forces.mbs is not mbs:
        raise ParameterError("items belong to another MainSystem than mbs: pass the mbs that add_float_beam "
                             "added them to")
    instance("substrate", substrate, Curve, "substrate Curve (e.g. exu_floatbeam.PaperPath())")
    instance("gains", gains, ControlGains)
    head = HeadFeedback.resolve("head_feedback", head_feedback)
    shape = ShapeFeedback.resolve("shape_feedback", shape_feedback)
    head_adapter, shape_adapter = HEAD_ADAPTERS.get(type(head)), SHAPE_ADAPTERS.get(type(shape))
    if head_adapter is None or shape_adapter is None:
        raise ParameterError(f"the Exudyn engine has no adapter for head_feedback={head!r} or "
                             f"shape_feedback={shape!r}")
    choice("closest_points", closest_points, CLOSEST_POINTS)
    closest = shape_adapter.default_closest_points if closest_points == "auto" else closest_points
    feedback = FeedbackLoads(items.body, substrate, gains, positive("speed", speed), head_feedback=head,
                             shape_feedback=shape, gap=vector2("gap", gap))
    how = _resolve_head_loads(head_loads, feedback, head_adapter)
    items.forces.claim("path following")
    state = StateCache(mbs, items)
    head_items = head_adapter(mbs, items, feedback, HeadLaw(feedback, state), how == "symbolic")
    shape_force = None
    if gains.shape_gain != 0.0:
        shape_force = shape_adapter(mbs, items, feedback, closest)
        items.forces.add("shape feedback", shape_force)
    return PathFollowingItems(feedback=feedback, head_loads=how, closest_points=closest, loads=head_items.loads,
                              head_connectors=head_items.connectors, symbolic_functions=head_items.functions,
                              shape_force=shape_force)

