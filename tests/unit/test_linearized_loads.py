"""The held loads' kernel (exu_floatbeam/kernels/linearized_loads.py): its forces are the numpy reference laws', its
Jacobians the central differences of its forces, for every variant it covers (closed-form curves and the mean-axis
target on them in the kernel, the others through the Python inputs); the compiled mean-axis target is the Python
one."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.discretization import discrete_model
from exu_floatbeam.kernels.held_inputs import HeldEvaluator, curvature_slope
from exu_floatbeam.kernels.linearized_loads import TARGET_SIZE
from exu_floatbeam.kernels.targets import mean_axis_target
from exu_floatbeam.model.loads.body_forces import PlaneFriction
from exu_floatbeam.model.loads.contact import Contact, SubstrateContact

SPLINE = fb.SplineCurve([(0.0, 0.0), (1.5, 0.4), (3.0, 0.2), (4.5, 0.9), (6.0, 0.5)])
CASES = {
    "section-nodal-exact": dict(head_feedback="section", shape_feedback="nodal", elastic="exact_strain",
                                basis="krylov", n_modes=2),
    "frame-modal-gap": dict(gap=(0.01, -0.02), n_modes=2),
    "section-modal-gap-exact": dict(head_feedback="section", gap=(0.02, 0.01), elastic="exact_strain", n_modes=1),
    "conforming": dict(orientation_target="mean_axis", curvature_feedforward=1.0, spring_reaction=True,
                       basis="curvature", n_modes=2),
    "feedforward": dict(orientation_target=fb.MeanAxis(acceleration_feedforward=1.0), n_modes=1),
    "spline-nodal-friction": dict(substrate=SPLINE, shape_feedback="nodal", n_modes=1, speed=0.3,
                                  plane_friction=fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5)),
    "spline-conforming": dict(substrate=SPLINE, orientation_target="mean_axis", curvature_feedforward=1.0,
                              spring_reaction=True, n_modes=1, speed=0.3),
    "arc-mean-axis-feedforward": dict(substrate=fb.CircularArc((0.0, -3.0), 3.0, 1.2, 1.5), head_feedback="section",
                                      orientation_target=fb.MeanAxis(acceleration_feedforward=0.7), n_modes=1),
    "arc-section-nodal": dict(substrate=fb.CircularArc((0.0, -3.0), 3.0, 1.2, 1.5), head_feedback="section",
                              shape_feedback="nodal", n_modes=1),
}


def _model(case):
    kw = dict(CASES[case])
    sc = fb.paper_scenario(deformation="dynamic", **{k: v for k, v in kw.items() if k in ("n_modes", "speed",
                                                                                           "substrate")})
    sc = sc.replace(**{k: v for k, v in kw.items() if k not in ("n_modes", "speed", "substrate")})
    model = discrete_model(sc)
    friction = next((load for load in model.loads if isinstance(load, PlaneFriction)), None)
    return model, HeldEvaluator(model.body, model.elastic, model.feedback, friction), friction


def _state(model, seed, t):
    rng = np.random.default_rng(seed)
    sc, body = model.scenario, model.body
    target = sc.substrate.frame(sc.speed * t)
    zeta = np.concatenate([target.position + [0.02, -0.03], [target.angle + 0.05],
                           0.01 * rng.standard_normal(body.n_elastic)])
    return zeta, 0.2 * rng.standard_normal(body.n_coordinates)


def _reference(model, friction, t, zeta, zeta_dot):
    out = model.feedback.loads(t, zeta, zeta_dot) + np.concatenate([[0.0] * 3, model.elastic.nonlinear_part(zeta[3:])])
    if friction is not None:
        out = out + friction.generalized_force(t, zeta, zeta_dot)
    return out


@pytest.mark.parametrize("case", sorted(CASES))
def test_forces_are_the_reference_laws_and_jacobians_their_derivatives(case):
    model, held, friction = _model(case)
    t = 1.7
    for seed in (0, 1):
        zeta, zeta_dot = _state(model, seed, t)
        f = held.evaluate(t, zeta, zeta_dot, jacobian=True).copy()
        jq, jv = held.jq.copy(), held.jv.copy()
        ref = _reference(model, friction, t, zeta, zeta_dot)
        assert np.abs(f - ref).max() <= 1e-11 * max(1.0, np.abs(ref).max()), case
        assert np.abs(held.evaluate(t, zeta, zeta_dot, jacobian=False) - f).max() <= 1e-14 * np.abs(f).max()
        n, h = len(zeta), 1e-6
        nq, nv = np.empty((n, n)), np.empty((n, n))

        def force(z, v):
            return held.evaluate(t, z, v, False).copy()

        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            nq[:, j] = (force(zeta + e, zeta_dot) - force(zeta - e, zeta_dot)) / (2 * h)
            nv[:, j] = (force(zeta, zeta_dot + e) - force(zeta, zeta_dot - e)) / (2 * h)
        scale = max(np.abs(nq).max(), 1.0)
        assert np.abs(jq - nq).max() <= 1e-6 * scale, (case, np.unravel_index(np.abs(jq - nq).argmax(), jq.shape))
        assert np.abs(jv - nv).max() <= 1e-6 * max(np.abs(nv).max(), 1.0), case


def test_the_curvature_slope_does_not_straddle_a_jump():
    path = fb.PaperPath()
    s = np.array([path.kink - 1e-9, path.kink + 1e-9, 0.3 * path.kink])
    slope = curvature_slope(path, s)
    h = 1e-5
    exact = (path.curvature(s + h) - path.curvature(s - h)) / (2 * h)
    assert abs(slope[1]) < 1e-6                  # beyond the kink the curvature is zero
    assert abs(slope[2] - exact[2]) < 1e-6 * abs(exact[2])
    assert abs(slope[0]) < 10.0                  # not the jump over 2e-6


@pytest.mark.parametrize("case", ["section-nodal-exact", "feedforward", "frame-modal-gap"])
def test_moving_an_evaluation_in_time_is_evaluating_at_the_other_time(case):
    """Only the head feedback depends on t: shift_time gives the forces and Jacobians of an evaluation there."""
    model, held, _ = _model(case)
    zeta, zeta_dot = _state(model, 2, 1.0)
    held.evaluate(2.31, zeta, zeta_dot, jacobian=True)
    direct = [a.copy() for a in (held.force, held.jq, held.jv)]
    held.evaluate(2.3, zeta, zeta_dot, jacobian=True)
    moved_from = held.force.copy()
    held.shift_time(2.3, 2.31, zeta, zeta_dot)
    assert np.abs(held.force - moved_from).max() > 1e-6          # the target moved
    for shifted, expected in zip((held.force, held.jq, held.jv), direct):
        np.testing.assert_allclose(shifted, expected, rtol=0, atol=1e-12 * max(1.0, np.abs(expected).max()))


CONTACT_CASES = {
    "line": (fb.StraightLine(start=(0.0, 0.0), end=(10.0, -3.0)), "exact"),
    "paper": (fb.PaperPath(), "exact"),
    "arc-inside": (fb.CircularArc((0.0, -3.0), 3.0, 1.2, 1.5), "exact"),
    "arc-right": (fb.CircularArc((0.0, -3.0), 3.0, 1.2, 1.5), "exact", "right"),
    "paper-facets": (fb.PaperPath(), "facets"),
}


def _contact_case(case, n_modes=2):
    substrate, geometry, *side = CONTACT_CASES[case]
    side = side[0] if side else "left"
    sc = fb.paper_scenario(deformation="dynamic", n_modes=n_modes)
    model = discrete_model(sc)
    contact = Contact(stiffness=1e3, radius=0.05, friction=0.3, damping_ratio=0.4, side=side, geometry=geometry,
                      segment_length=0.05 if geometry == "facets" else None)
    load = SubstrateContact(model.body, substrate, contact)
    return model, load, HeldEvaluator(model.body, model.elastic, contact=load)


def _contact_state(substrate, load, seed, speed):
    """The body along the substrate's tangent at the middle of its length, the head 0.6 R off it on its side, turned
    away from it by 0.03 (the tail out of contact), slightly bent."""
    rng = np.random.default_rng(seed)
    s0 = 0.5 * (substrate.s_start + substrate.s_end) if np.isfinite(substrate.s_end) else 3.0
    frame = substrate.frame(s0)
    tangent = np.array([np.cos(frame.angle), np.sin(frame.angle)])
    normal = load.side_sign * np.array([-tangent[1], tangent[0]])
    head = frame.position + 0.5 * tangent + 0.6 * load.radius * normal
    n = load.body.n_coordinates
    zeta = np.concatenate([head, [frame.angle - 0.03 * load.side_sign], 1e-3 * rng.standard_normal(n - 3)])
    return zeta, speed * rng.standard_normal(n)


@pytest.mark.parametrize("speed", [0.2, 1e-4], ids=["sliding", "sticking"])
@pytest.mark.parametrize("case", sorted(CONTACT_CASES))
def test_the_held_contact_is_the_reference_law_and_its_tangent_the_forward_differences(case, speed):
    """The contact's force equals the numpy law (exact curve or facets), its Jacobians (penalty stiffness and
    damping, the regularized friction's tangent, beyond and within v_reg) the forward differences of the force,
    entry by entry within 1e-5 of the largest entry (the differences' own error at h = 1e-8 is ~1e-7 of it)."""
    model, load, held = _contact_case(case)
    substrate = CONTACT_CASES[case][0]
    for seed in (0, 1):
        zeta, zeta_dot = _contact_state(substrate, load, seed, speed)
        state = load.state(zeta, zeta_dot)
        assert state.active.sum() >= 3, (case, state.active.sum())
        f = held.evaluate(0.0, zeta, zeta_dot, jacobian=True).copy()
        jq, jv = held.jq.copy(), held.jv.copy()
        ref = load.generalized_force(0.0, zeta, zeta_dot)
        assert np.abs(f - ref).max() <= 1e-11 * np.abs(ref).max(), case
        n, h = len(zeta), 1e-8
        nq, nv = np.empty((n, n)), np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = h
            nq[:, j] = (held.evaluate(0.0, zeta + e, zeta_dot, False) - f) / h
            nv[:, j] = (held.evaluate(0.0, zeta, zeta_dot + e, False) - f) / h
        assert np.abs(jq - nq).max() <= 1e-5 * np.abs(nq).max(), (case, np.abs(jq - nq).max(), np.abs(nq).max())
        assert np.abs(jv - nv).max() <= 1e-5 * np.abs(nv).max(), (case, np.abs(jv - nv).max(), np.abs(nv).max())


@pytest.mark.parametrize("case", ["conforming", "feedforward", "arc-mean-axis-feedforward"])
def test_the_compiled_mean_axis_target_is_the_python_one(case):
    """On a closed-form curve the held path's mean-axis target and feedforward are compiled (no Python per step);
    they are the reference's (model/target.py, FeedbackLoads.feedforward), from behind the curve's start (the
    stations on its start tangent) through the paper path's kink to beyond its end."""
    model, held, _ = _model(case)
    assert held.compiled and not held._python_target
    speed, end = model.scenario.speed, model.feedback.substrate.s_end
    compiled, python = np.empty(TARGET_SIZE), np.empty(TARGET_SIZE)
    largest_feedforward = 0.0
    for t in np.concatenate([[0.0, 0.37], np.linspace(0.5, 1.2 * end / speed, 23)]):
        mean_axis_target(float(t), held.target_model, compiled)
        held._fill_target(float(t), python)
        for group in ([0, 1, 4], [2, 3, 5], [6, 7, 8]):      # pose, rates, feedforward: each to its own scale
            scale = max(np.abs(python[group]).max(), 1e-9)
            assert np.abs(compiled[group] - python[group]).max() <= 1e-10 * scale, (case, t, compiled - python)
        largest_feedforward = max(largest_feedforward, np.abs(python[6:]).max())
    feedforward = model.feedback.orientation.acceleration_feedforward > 0.0
    assert (largest_feedforward > 1e-6) == feedforward          # the feedforward, where on, is not trivial


def test_a_mean_axis_target_on_a_curve_without_closed_form_stays_python():
    _, held, _ = _model("spline-conforming")
    assert held._python_target and not held.compiled
