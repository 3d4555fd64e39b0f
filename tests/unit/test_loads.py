"""The feedback loads on the discrete body: the frozen closed form of the modal shape feedback."""

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.loads.feedback import FeedbackLoads
from exu_floatbeam.model.shape import FrozenModalFeedback, ShapeFeedback, TangentLineProjector


def _feedback(n, gap=(0.0, 0.0), shape_feedback="modal", substrate=None):
    beam = fb.paper_beam()
    body = make_body(beam, n)
    return FeedbackLoads(body, substrate or fb.PaperPath(), fb.ControlGains(), 0.03, gap=gap,
                         shape_feedback=ShapeFeedback.resolve("shape_feedback", shape_feedback))


@pytest.mark.parametrize("n, gap, substrate", [(1, (0.0, 0.0), fb.PaperPath()),
                                               (3, (0.1, -0.05), fb.PaperPath()),
                                               (2, (0.0, 0.02), fb.CircularArc((0.0, 0.0), 2.0, -2.0, 2.5))])
def test_frozen_modal_feedback_equals_the_tangent_line_loads(n, gap, substrate):
    """C m(d, theta) - kb (g2 W^T l + W^T diag(l) W b) is the quadrature sum of (10c) with the frozen tangent lines."""
    feedback = _feedback(n, gap, substrate=substrate)
    projector = TangentLineProjector(feedback.substrate)
    feedback.projector = projector
    frozen = FrozenModalFeedback(feedback.shape_load, projector)
    rng = np.random.default_rng(n)
    head = feedback.substrate.position(1.2)
    angle = float(feedback.substrate.angle(1.2))
    zeta0 = np.concatenate([head + [0.01, -0.02], [angle + 0.05], 1e-3 * rng.standard_normal(3 * n)])
    frozen.refresh(zeta0)
    w = slice(3 + n, 3 + 2 * n)
    for _ in range(6):   # poses within and beyond a solver step from the refresh
        zeta = zeta0 + np.concatenate([0.05 * rng.standard_normal(3), 1e-2 * rng.standard_normal(3 * n)])
        want = feedback.shape_loads(zeta)
        got = frozen.generalized_force(*zeta[:3], zeta[w])
        assert np.max(np.abs(want[w])) > 1e-3
        np.testing.assert_allclose(got, want[w], rtol=0.0, atol=1e-13)
        assert not np.any(want[:3 + n]) and not np.any(want[3 + 2 * n:])   # only the w-amplitudes are loaded
    # at the refresh pose the tangent lines touch the substrate: the exact closest points give the same load
    exact = _feedback(n, gap, substrate=substrate).shape_loads(zeta0)[w]
    np.testing.assert_allclose(frozen.generalized_force(*zeta0[:3], zeta0[w]), exact, rtol=0.0, atol=1e-13)


def test_frozen_modal_feedback_refuses_the_nodal_variant():
    feedback = _feedback(1, shape_feedback="nodal")
    with pytest.raises(fb.ParameterError, match="needs the modal shape feedback, got NodalShapeLoad"):
        FrozenModalFeedback(feedback.shape_load, TangentLineProjector(feedback.substrate))
