"""The feedback (10a)-(10c) as Exudyn loads: :func:`add_path_following`.

The laws are those of :class:`~exu_floatbeam.model.loads.feedback.FeedbackLoads`
(one implementation for both engines); this module only wires them into
Exudyn. Each head-feedback variant has an adapter (:data:`HEAD_ADAPTERS`) that
adds its loads (symbolic C++ items where they apply,
:mod:`~exu_floatbeam.exudyn_model.symbolic_head`). Each shape-feedback variant
has an exact Python contribution to the body's
:class:`~exu_floatbeam.exudyn_model.body.ForceComposer` (:data:`SHAPE_ADAPTERS`):
``closest_points="stage"``, exact closest points at every solver stage (the
standalone solver's model, the cross-checks' setting), or ``"step"``, exact
once per time step (pre-step) and projected onto the substrate's tangent lines
during the step's stages; and it may have a C++-side hold refreshed per time
window (:mod:`~exu_floatbeam.exudyn_model.shape_hold`, ``closest_points="hold"``,
the default where it exists). Which variants there are adapters for is declared
in :data:`~exu_floatbeam.exudyn_model.supported.SUPPORTED_VARIANTS`.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from .._validate import choice, instance, positive, vector2
from ..errors import ParameterError, SolverError
from ..model.body import rotation
from ..model.head import HeadFeedback
from ..model.loads.feedback import FeedbackLoads, conforming_terms
from ..model.shape import FrozenModalFeedback, ShapeFeedback, TangentLineProjector
from ..model.target import OrientationTarget
from ..parameters import ControlGains
from ..substrate import Curve
from .body import OVT, PLANE, FloatBeamItems, check_items
from .graphics import add_path_graphics
from .held_loads import held_loads_of
from .options import CHECK_TOLERANCE, CLOSEST_POINTS, HEAD_LOADS, HOLD_TOLERANCE, LOADS
from .shape_hold import HOLD_ADAPTERS, ShapeHold, hold_schedule
from .supported import check_supported
from .symbolic_head import TargetPiece, add_symbolic_head, has_closed_form
from .user_functions import chain_pre_step, check_finite_state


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
    piece : TargetPiece
        The target's side of a curvature jump in each ``SolveSteps`` call (the symbolic head loads use it too).
    """

    def __init__(self, feedback: FeedbackLoads, state: StateCache, piece: TargetPiece):
        self.feedback, self.state, self.piece = feedback, state, piece
        self._key, self._side, self._value = None, None, None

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
        # keyed on the target's side too: DOPRI5's last stage and the next call's first one share time and state,
        # but not the side of a jump between them
        side = self.piece.time(t)
        if self._key is not self.state.value or self._side != side:
            self._key, self._side = self.state.value, side
            self._value = self.feedback.head_force_torque(t, zeta, zeta_dot, branch_time=side)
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
            self.connectors, self.functions, self.loads = add_symbolic_head(
                mbs, items, feedback.substrate, feedback.gains, feedback.speed, law.piece)
            return
        force = _force_vector_load(mbs, items.rigid_marker, lambda mbs_, t, v: [*law(t)[0], 0.0])
        torque = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=items.rigid_marker, loadVector=[0.0, 0.0, 0.0],
                                                  loadVectorUserFunction=lambda mbs_, t, v: [0.0, 0.0, law(t)[1]]))
        self.loads = (force, torque)


class SectionHeadAdapter:
    """The section head feedback: the force on the head axis point, the torque on the section angle.

    Symbolic: a Cartesian connector on the head axis point and the torque's
    linear part as a GenericODE2 (:func:`add_symbolic_head` with ``section=True``).
    Python: a ``LoadForceVector`` on the head axis point and the torque tau as
    the couple +-f e1 on the nodes at X2 = -r, +r: its virtual work is
    2 r f (d theta + psibar(1) . dc), so f = tau / (2 r).
    """

    symbolic_capable = True

    def __init__(self, mbs, items: FloatBeamItems, feedback: FeedbackLoads, law: HeadLaw, symbolic: bool):
        self.connectors, self.functions = (), ()
        if symbolic:
            self.connectors, self.functions, self.loads = add_symbolic_head(
                mbs, items, feedback.substrate, feedback.gains, feedback.speed, law.piece, section=True)
            return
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


# head_feedback name -> its adapter; shape_feedback name -> its Python contribution (SUPPORTED_VARIANTS)
HEAD_ADAPTERS = {"frame": FrameHeadAdapter, "section": SectionHeadAdapter}


# closest_points="step": more force evaluations than this without a pre-step refresh mean it was unhooked
# (an explicit step takes at most 13 stages, an implicit one a few Newton iterations with a Jacobian)
STALE_EVALUATIONS = 20_000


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
        check_finite_state(zeta, t)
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
    """The modal shape feedback; with ``"step"`` the closed form of :class:`FrozenModalFeedback` per stage."""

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
        check_finite_state(pose, t)
        self.frozen.refresh(pose)
        return True

    def __call__(self, t, q, q_t, out) -> None:
        if self.frozen is None:
            return super().__call__(t, q, q_t, out)
        self.check_refreshed(t)
        if self.frozen.coefficients is None:      # called before the first step (initial accelerations)
            self.frozen.refresh([q[0], q[1], q[5]])
        out[self.rows] += self.frozen.generalized_force(q[0], q[1], q[5], q[self.rows])


SHAPE_ADAPTERS = {"modal": ModalShapeFeedbackForce, "nodal": ShapeFeedbackForce}


@dataclass(frozen=True)
class PathFollowingItems:
    """What :func:`add_path_following` added.

    Attributes
    ----------
    feedback : FeedbackLoads
        The shared feedback implementation (measurement, force and torque laws).
    head_loads : {"python", "symbolic", "held"}
        How the head force and torque were added ("held": :mod:`~exu_floatbeam.exudyn_model.held_loads`).
    closest_points : {"hold", "stage", "step", "held"}
        How the shape feedback finds its closest substrate points.
    loads : tuple of int
        "python": the head's ``LoadForceVector``/``LoadTorqueVector`` items; "symbolic" at the head section: the
        ``LoadCoordinate`` items of the torque's target part.
    head_connectors : tuple of int
        "symbolic": the ``ObjectConnectorCartesianSpringDamper`` (head force), then the
        ``ObjectConnectorCoordinateSpringDamper`` on theta (frame) or the ``ObjectGenericODE2`` of the torque's
        linear part (section).
    symbolic_functions : tuple
        The symbolic user functions; they must live as long as ``mbs`` (this object keeps them).
    shape_force : ShapeFeedbackForce, ShapeHold or None
        The shape feedback: its forceUserFunction contribution ("stage", "step"), its C++-side hold ("hold"), or
        None for ``shape_gain = 0``.
    target_piece : TargetPiece or None
        Which side of a curvature jump the head loads' target takes in each ``SolveSteps`` call
        (:class:`~exu_floatbeam.exudyn_model.symbolic_head.TargetPiece`; None for held loads).
    """

    feedback: FeedbackLoads
    head_loads: str
    closest_points: str
    loads: tuple = ()
    head_connectors: tuple = ()
    symbolic_functions: tuple = ()
    shape_force: ShapeFeedbackForce | ShapeHold | None = None
    target_piece: TargetPiece | None = None

    @property
    def hold(self) -> ShapeHold | None:
        """The C++-side shape feedback (``closest_points="hold"``), else None."""
        return self.shape_force if isinstance(self.shape_force, ShapeHold) else None

    @property
    def watchers(self) -> tuple:
        """What :func:`~exu_floatbeam.exudyn_model.solver.integrate` must ``watch``: the C++-side hold (checked
        after each ``SolveSteps`` call) and the head loads' side of a curvature jump (set before each)."""
        return tuple(w for w in (self.hold, self.target_piece) if w is not None)


def _resolve_head_loads(head_loads: str, feedback: FeedbackLoads, adapter) -> str:
    """The head-load implementation to use: "symbolic" where it applies for "auto"."""
    if head_loads == "python":
        return "python"
    reason = None
    if not adapter.symbolic_capable:
        reason = f"head_feedback={feedback.head.name!r} (Python only)"
    elif feedback.orientation != "head_tangent":
        reason = (f"orientation_target={feedback.orientation.name!r} (the symbolic laws carry the target point "
                  f"and its tangent in closed form: Python only)")
    elif np.any(feedback.gap != 0.0):
        gap = tuple(float(v) for v in feedback.gap)
        reason = f"gap={gap} (a nonzero gap makes the force depend on theta: Python only)"
    elif not has_closed_form(feedback.substrate):
        reason = f"the substrate {type(feedback.substrate).__name__} has no closed form (frame_expressions)"
    if reason is None:
        return "symbolic"
    if head_loads == "symbolic":
        raise ParameterError(f"head_loads='symbolic' needs orientation_target='head_tangent', a zero gap and a "
                             f"substrate in closed form (PaperPath, StraightLine, CircularArc); got {reason}")
    return "python"


def _resolve_closest_points(closest_points: str, feedback: FeedbackLoads, shape_adapter) -> str:
    """The closest-point implementation to use: "hold" where it applies for "auto", "stage" for the conforming terms."""
    if feedback.conforming:
        if closest_points in ("hold", "step"):
            raise ParameterError(f"closest_points={closest_points!r} has no form of curvature_feedforward and "
                                 f"spring_reaction (the C++-side hold and the per-step tangent lines carry the "
                                 f"paper's (10c) only); use closest_points='stage' or 'auto'")
        return "stage"
    closest = "hold" if closest_points == "auto" else closest_points
    if closest == "hold" and feedback.shape.name not in HOLD_ADAPTERS:
        if closest_points == "hold":
            raise ParameterError(f"closest_points='hold' has no C++-side form for shape_feedback="
                                 f"{feedback.shape.name!r}; use 'stage' or 'step'")
        closest = shape_adapter.default_closest_points
    return closest


def _add_shape_feedback(mbs, items: FloatBeamItems, feedback: FeedbackLoads, closest: str, hold_tolerance: float):
    """The shape feedback's Exudyn side: a C++-side hold or a forceUserFunction contribution."""
    if closest == "hold":
        return HOLD_ADAPTERS[feedback.shape.name](mbs, items, feedback, hold_schedule(feedback, hold_tolerance))
    adapter = SHAPE_ADAPTERS[feedback.shape.name](mbs, items, feedback, closest)
    items.forces.add("shape feedback", adapter)
    return adapter


def add_path_following(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float, *,
                       head_feedback="frame", shape_feedback="modal", gap=(0.0, 0.0), closest_points: str = "auto",
                       head_loads: str = "auto", hold_tolerance: float = HOLD_TOLERANCE,
                       orientation_target="head_tangent", curvature_feedforward: float = 0.0,
                       spring_reaction: bool = False, loads: str = "auto",
                       check_tolerance: float = CHECK_TOLERANCE) -> PathFollowingItems:
    """Add the paper's feedback (10a)-(10c) as Exudyn loads.

    Every argument is checked before anything is added; a body takes path following once. For the implicit
    solver (generalized-alpha) ``loads="held"`` is the fast form: the feedback, the body's exact-strain law and
    a plane friction added later (:func:`~exu_floatbeam.exudyn_model.add_plane_friction`) are held to first order
    per step in one C++ item, refreshed by one Python call per step (:mod:`~exu_floatbeam.exudyn_model.held_loads`;
    solve with ``simulation_settings(..., solver="GeneralizedAlpha", held=True)`` or :func:`integrate`).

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
        "frame" (paper): force and torque on the frame, measured at p(1) and
        theta. "section": the force on the head axis point and the torque on
        the section angle theta + psi(1), measured at the head cross-section.
    shape_feedback : {"modal", "nodal"} or ShapeFeedback
        (10c) as a generalized force on the w-amplitudes ("modal", paper) or as
        springs at the stations' axis points pulling toward the substrate ("nodal").
    gap : (float, float)
        The gap vector g in body-frame components.
    closest_points : {"auto", "hold", "stage", "step"}
        "hold" (the default for "auto"): the shape feedback as Exudyn items
        evaluated in C++, refreshed from exact closest points in a post-step
        user function (chained to any the user set before; set yours before
        this call) once per time window, within ``hold_tolerance``
        (:mod:`~exu_floatbeam.exudyn_model.shape_hold`; no Python at the solver's
        stages; if the refreshes stop, the loads turn NaN and the run fails).
        "stage": exact closest substrate points at every solver stage, in the
        object's ``forceUserFunction`` (the cross-checks' setting). "step":
        exact once per time step in a pre-step user function, projected onto
        the tangent lines during the step's stages (for "modal" the closed form
        of :class:`~exu_floatbeam.model.shape.FrozenModalFeedback`); if the
        pre-step function is replaced later, the run stops with a SolverError
        after 20 000 force evaluations without a refresh.
    head_loads : {"auto", "python", "symbolic"}
        "python": Python load user functions. "symbolic": the same laws (10a),
        (10b) as Exudyn items with symbolic laws evaluated in C++
        (:mod:`~exu_floatbeam.exudyn_model.symbolic_head`), with the target in
        closed form; it needs a zero gap and a PaperPath, StraightLine or
        CircularArc. "auto" (default): "symbolic" where it applies.
    hold_tolerance : float
        ``closest_points="hold"``: the largest difference, at the end of a
        window, between the window's expansion and the exact feedback
        (generalized forces, nondimensional); it sets the windows.
    orientation_target : {"head_tangent", "mean_axis"} or OrientationTarget
        The pose (10a), (10b) track (:mod:`~exu_floatbeam.model.target`); "mean_axis": Python head loads.
    curvature_feedforward, spring_reaction : float, bool
        The conforming terms (:mod:`~exu_floatbeam.model.conform`); with either, the shape feedback is the
        exact Python contribution (``closest_points="stage"``; "hold" and "step" are refused), or held.
    loads : {"auto", "held", "per_iteration"}
        "auto": the forms of ``closest_points`` and ``head_loads``; "held": held (above; those two stay "auto");
        "per_iteration": the exact laws in Python at every stage (``closest_points="stage"``,
        ``head_loads="python"``).
    check_tolerance : float
        ``loads="held"``: the hold's post-Newton check (:class:`~exu_floatbeam.exudyn_model.held_loads.HeldLoads`).

    Returns
    -------
    PathFollowingItems
    """
    check_items(mbs, items)
    instance("substrate", substrate, Curve, "substrate Curve (e.g. exu_floatbeam.PaperPath())")
    instance("gains", gains, ControlGains)
    head = HeadFeedback.resolve("head_feedback", head_feedback)
    shape = ShapeFeedback.resolve("shape_feedback", shape_feedback)
    orientation = OrientationTarget.resolve("orientation_target", orientation_target)
    for field, variant in (("head_feedback", head), ("shape_feedback", shape), ("orientation_target", orientation)):
        check_supported(field, variant)
    choice("closest_points", closest_points, CLOSEST_POINTS)
    choice("head_loads", head_loads, HEAD_LOADS)
    choice("loads", loads, LOADS)
    hold_tolerance = positive("hold_tolerance", hold_tolerance)
    check_tolerance = positive("check_tolerance", check_tolerance)
    exact = closest_points in ("auto", "stage") and head_loads in ("auto", "python")
    if (loads == "held" and (closest_points, head_loads) != ("auto", "auto")) or \
            (loads == "per_iteration" and not exact):
        raise ParameterError(f"loads={loads!r} sets the form of the feedback itself; it takes no closest_points="
                             f"{closest_points!r} or head_loads={head_loads!r}")
    gain, reaction = conforming_terms(curvature_feedforward, spring_reaction, shape)
    feedback = FeedbackLoads(items.body, substrate, gains, positive("speed", speed), head_feedback=head,
                             shape_feedback=shape, gap=vector2("gap", gap), orientation_target=orientation,
                             curvature_feedforward=gain, spring_reaction=reaction)
    if loads == "held":
        return add_held_feedback(mbs, items, feedback, check_tolerance)
    if loads == "per_iteration":
        closest_points, head_loads = "stage", "python"
    return add_feedback_trusted(mbs, items, feedback, closest_points, head_loads, hold_tolerance)


def add_held_feedback(mbs, items: FloatBeamItems, feedback: FeedbackLoads, check_tolerance: float):
    """The feedback held with the body's other loads (:func:`add_path_following` with ``loads="held"``), trusting
    its arguments.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    feedback : FeedbackLoads
    check_tolerance : float

    Returns
    -------
    PathFollowingItems
    """
    items.forces.claim("path following")
    held_loads_of(mbs, items, check_tolerance).set_feedback(feedback)
    return PathFollowingItems(feedback=feedback, head_loads="held", closest_points="held")


def add_feedback_trusted(mbs, items: FloatBeamItems, feedback: FeedbackLoads, closest_points: str, head_loads: str,
                         hold_tolerance: float) -> PathFollowingItems:
    """:func:`add_path_following` of a built feedback that trusts its arguments (the engine's own path).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    feedback : FeedbackLoads
        On ``items.body``.
    closest_points, head_loads : str
        As for :func:`add_path_following` (checked).
    hold_tolerance : float

    Returns
    -------
    PathFollowingItems
    """
    head_adapter, shape_adapter = HEAD_ADAPTERS[feedback.head.name], SHAPE_ADAPTERS[feedback.shape.name]
    closest = _resolve_closest_points(closest_points, feedback, shape_adapter)
    how = _resolve_head_loads(head_loads, feedback, head_adapter)
    items.forces.claim("path following")
    state = StateCache(mbs, items)
    piece = TargetPiece([bp / feedback.speed for bp in feedback.substrate.breakpoints] if feedback.speed != 0.0 else ())
    head_items = head_adapter(mbs, items, feedback, HeadLaw(feedback, state, piece), how == "symbolic")
    shape_force = None
    if feedback.has_shape_loads:
        shape_force = _add_shape_feedback(mbs, items, feedback, closest, hold_tolerance)
    add_path_graphics(mbs, items.object, feedback.substrate, feedback.speed)    # for Exudyn's viewer
    return PathFollowingItems(feedback=feedback, head_loads=how, closest_points=closest, loads=head_items.loads,
                              head_connectors=head_items.connectors, symbolic_functions=head_items.functions,
                              shape_force=shape_force, target_piece=piece)
