"""The spatial feedback as Exudyn loads: :func:`add_spatial_path_following`.

The laws are those of :class:`~exu_floatbeam.model.loads.spatial_feedback.SpatialFeedbackLoads` (one
implementation for both engines). In Exudyn the head PD (force and torque, frame or section) and the distributed
springs (modal or nodal) are one contribution to the body's ``forceUserFunction``
(:class:`~exu_floatbeam.exudyn_model.body.ForceComposer`): the Lie-group node's coordinates are the spatial
body's (:mod:`~exu_floatbeam.exudyn_model.spatial_body`), so the generalized forces are added as they are.
On a substrate with a closed form (a line, a helix, a closed-form planar curve in z = 0) they come from the
compiled kernel (:mod:`exu_floatbeam.kernels.spatial_loads`, one Python call per solver stage whose body is
compiled: the same numbers as the standalone engine's kernel); on a spline or a curve on a cylinder from the
numpy reference with exact closest points at every stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validate import instance, nonnegative, positive, real_vector
from ..errors import ParameterError
from ..model.head import HeadFeedback
from ..model.loads.spatial_feedback import HEADS, SHAPES, SpatialFeedbackLoads, roll_inertia_ratio
from ..model.rotations import exp_so3
from ..model.shape import ShapeFeedback
from ..parameters import ControlGains
from ..substrate.space_curves import SpaceCurve
from .spatial_body import SpatialFloatBeamItems


@dataclass(frozen=True)
class SpatialPathFollowingItems:
    """What :func:`add_spatial_path_following` added.

    Attributes
    ----------
    feedback : SpatialFeedbackLoads
        The shared implementation of the laws.
    compiled : bool
        The loads come from the compiled kernel (else from the numpy reference).
    """

    feedback: SpatialFeedbackLoads
    compiled: bool


def _compiled_loads(items: SpatialFloatBeamItems, feedback: SpatialFeedbackLoads):
    """The compiled loads of a closed-form substrate, or None (no numba, or no closed form)."""
    try:
        from ..kernels.space_curves import space_curve_spec
        from ..kernels.spatial_packing import CompiledSpatialLoads
    except ImportError:
        return None
    if space_curve_spec(feedback.substrate) is None:
        return None
    return CompiledSpatialLoads(items.body, feedback=feedback)


def add_spatial_path_following(mbs, items: SpatialFloatBeamItems, substrate: SpaceCurve, gains: ControlGains,
                               speed: float, *, head_feedback="frame", shape_feedback="modal", gap=(0.0, 0.0, 0.0),
                               roll_gain_scale="inertia") -> SpatialPathFollowingItems:
    """Add the spatial feedback (head PD on position and orientation, distributed springs) as Exudyn loads.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : SpatialFloatBeamItems
        From :func:`~exu_floatbeam.exudyn_model.spatial_body.add_spatial_float_beam` on the same ``mbs``.
    substrate : SpaceCurve
    gains : ControlGains
    speed : float
        Forward speed of the target (``s = speed t``).
    head_feedback : {"frame", "section"}
    shape_feedback : {"modal", "nodal"}
    gap : (float, float, float)
        The gap vector in body-frame components.
    roll_gain_scale : "inertia" or float
        The factor of the orientation gains about the tangent (as
        :class:`~exu_floatbeam.spatial_scenario.SpatialScenario`).

    Returns
    -------
    SpatialPathFollowingItems
    """
    instance("items", items, SpatialFloatBeamItems, "SpatialFloatBeamItems of add_spatial_float_beam")
    if items.forces.mbs is not mbs:
        raise ParameterError("items belong to another MainSystem than mbs")
    instance("substrate", substrate, SpaceCurve, "SpaceCurve (exu_floatbeam.substrate.space_curves)")
    instance("gains", gains, ControlGains)
    head = HeadFeedback.resolve("head_feedback", head_feedback).name
    shape = ShapeFeedback.resolve("shape_feedback", shape_feedback).name
    if head not in HEADS or shape not in SHAPES:
        raise ParameterError(f"the spatial feedback has head_feedback in {HEADS} and shape_feedback in {SHAPES}, got "
                             f"{head!r}, {shape!r}")
    if isinstance(roll_gain_scale, str):
        if roll_gain_scale != "inertia":
            raise ParameterError(f"roll_gain_scale must be 'inertia' or a number >= 0, got {roll_gain_scale!r}")
        scale = roll_inertia_ratio(items.body)
    else:
        scale = nonnegative("roll_gain_scale", roll_gain_scale)
    feedback = SpatialFeedbackLoads(items.body, substrate, gains, positive("speed", speed), head=head, shape=shape,
                                    gap=real_vector("gap", gap, 3), roll_scale=scale)
    return add_spatial_feedback_trusted(items, feedback)


def add_spatial_feedback_trusted(items: SpatialFloatBeamItems, feedback: SpatialFeedbackLoads
                                 ) -> SpatialPathFollowingItems:
    """:func:`add_spatial_path_following` of a built feedback (the engine's own path).

    Parameters
    ----------
    items : SpatialFloatBeamItems
    feedback : SpatialFeedbackLoads
        On ``items.body``.

    Returns
    -------
    SpatialPathFollowingItems
    """
    items.forces.claim("path following")
    compiled = _compiled_loads(items, feedback)
    if compiled is not None:
        def _contribution(t, q, q_t, out):
            compiled.add_feedback(t, np.asarray(q, dtype=float), np.asarray(q_t, dtype=float), out)
    else:
        def _contribution(t, q, q_t, out):
            q, q_t = np.asarray(q, dtype=float), np.asarray(q_t, dtype=float)
            out += feedback.loads(t, q[:3], exp_so3(q[3:6]), q[6:], q_t)
    items.forces.add("spatial feedback", _contribution)
    return SpatialPathFollowingItems(feedback=feedback, compiled=compiled is not None)
