"""The shape feedback (10c) as Python contributions to the body's forceUserFunction (``"stage"``, ``"step"``).

``closest_points="stage"``: the feedback's generalized forces with exact
closest points at every solver stage (the standalone solver's model, the
cross-checks' setting). ``"step"``: exact closest points once per time step
(pre-step), projected onto the substrate's tangent lines during the step's
stages. The C++-side default (``"hold"``) is :mod:`~exu_floatbeam.exudyn_model.hold`.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ..model.loads.feedback import FeedbackLoads
from ..model.shape import FrozenModalFeedback, ModalShape, NodalShape, TangentLineProjector
from .body import OVT, PLANE, FloatBeamItems
from .solver import chain_pre_step, check_finite_state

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


SHAPE_ADAPTERS = {ModalShape: ModalShapeFeedbackForce, NodalShape: ShapeFeedbackForce}

