"""At ``rtol=1e-10`` the two engines, each at its own defaults (no engine option: Exudyn's solver, loads' form and
step follow the scenario -- DOPRI5 at absolute tolerance 1e-10, or generalized-alpha with held loads and
Richardson extrapolation to the accuracy 1e-6 that rtol asks), agree to 1e-6 in head, angle and modal
coordinates, in every variant the Exudyn engine declares, from the small and the large start offset. Where the
plane friction's kinks (the sliding velocity through zero) cut generalized-alpha's order below two (the large
start: 1.3-1.7 per halving, Richardson's differences falling by 2.3-2.5 instead of 16) the extrapolation needs
seven halvings of the step (h = 1.5e-4) to meet the accuracy.

The contact variant (held in Exudyn) runs from rest on the path (its own test below).

Shortened runs (n = 1, t in [0, 2]; the conforming ones t in [0, 0.5]: the standalone engine runs them on its
numpy path, 20 s per time unit at rtol 1e-10); the variants are those of bench/bench_exudyn_variants.py."""
import warnings

import numpy as np
import pytest

import exu_floatbeam as fb

FRICTION = fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5)
CONFORMING = dict(orientation_target=fb.MeanAxis(acceleration_feedforward=1.0), curvature_feedforward=1.0,
                  spring_reaction=True, basis="curvature")
SECTION_NODAL = dict(head_feedback="section", shape_feedback="nodal")
VARIANTS = {
    "paper": {},
    "frame-nodal": dict(shape_feedback="nodal"),
    "frame-krylov-exact": dict(basis="krylov", elastic="exact_strain"),
    "frame-attachment-gap": dict(basis="attachment", gap=(0.0, 0.02)),
    "section-nodal": SECTION_NODAL,
    "section-modal": dict(head_feedback="section"),
    "section-nodal-krylov-exact": dict(SECTION_NODAL, basis="krylov", elastic="exact_strain"),
    "conforming": CONFORMING,
    "conforming-section": dict(CONFORMING, head_feedback="section"),
    "section-nodal-friction": dict(SECTION_NODAL, plane_friction=FRICTION),
    "section-nodal-gravity-damping": dict(SECTION_NODAL, gravity=0.1, modal_damping=0.02),
    "frame-friction": dict(plane_friction=FRICTION),
}
STARTS = {"small": ((0.0, 0.02), 0.03), "large": ((0.0, 0.2), 0.3)}
BOUND = 1e-6


def _scenario(fields: dict, start: str) -> fb.Scenario:
    offset, angle = STARTS[start]
    t_end = 0.5 if "orientation_target" in fields else 2.0
    fields = dict(fields)
    basis, elastic = fields.pop("basis", "free_free"), fields.pop("elastic", "linear")
    return fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=t_end, output_step=0.25,
                             initial_head_offset=offset, initial_angle_offset=angle, rtol=1e-10, atol=1e-12,
                             **fields).replace(basis=basis, elastic=elastic)


@pytest.mark.slow
@pytest.mark.parametrize("start", STARTS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_the_engines_agree_at_rtol_1e10_at_their_defaults(variant, start):
    sc = _scenario(VARIANTS[variant], start)
    standalone = fb.simulate(sc)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        exudyn = fb.simulate(sc, "exudyn")
    agree = fb.agreement(standalone, exudyn)
    difference = max(agree.head, agree.theta, agree.modal_absolute)
    assert np.abs(standalone.modal).max() > 1e-6                  # the feedback did deform the body
    d = exudyn.info.details
    if exudyn.info.method != "GeneralizedAlpha":
        assert difference <= BOUND, (variant, agree)
        return
    assert d["accuracy_requested"] == pytest.approx(1e4 * sc.rtol), d
    assert d["accuracy_met"] and d["accuracy_estimate"] <= d["accuracy_requested"], d
    assert not any("above the accuracy asked" in str(w.message) for w in caught)
    assert difference <= BOUND, (variant, agree)


@pytest.mark.slow
@pytest.mark.parametrize("geometry", ["exact", "facets"])
def test_the_engines_agree_in_contact_at_rtol_1e10(geometry):
    """The contact variant (section head, nodal springs, gravity, contact with friction, resting on the paper's
    path: bench/bench_exudyn_variants.py's row) at rtol 1e-10, the contact held in Exudyn (the standalone law):
    measured 2.0e-7 (exact curve) and 8.7e-7 (facets 0.05), Exudyn's estimate 4.1e-8 / 6.8e-7 (met). A start
    dropped onto the path instead (the offsets above plus R) lands with an impact whose force jumps (the contact
    damping), cutting generalized-alpha's order: from the small offset the estimate 2.9e-6 was not met, said so,
    and the engines were 6.1e-6 apart (docs/performance.md); not asserted here."""
    radius = 0.05
    contact = fb.Contact(stiffness=1e3, radius=radius, friction=0.2, segment_length=0.05, geometry=geometry)
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=2.0, output_step=0.25, gravity=1.0,
                           head_feedback="section", shape_feedback="nodal", gains=fb.ControlGains(shape_gain=0.0),
                           gap=(0.0, -radius), contact=contact, initial_head_offset=(0.0, radius), rtol=1e-10,
                           atol=1e-12)
    standalone = fb.simulate(sc)
    exudyn = fb.simulate(sc, "exudyn")
    d = exudyn.info.details
    assert exudyn.info.method == "GeneralizedAlpha" and d["held_contact"] == geometry, d
    assert np.abs(standalone.outputs["contact_normal_force"]).max() > 0.0
    assert d["accuracy_met"] and d["accuracy_estimate"] <= d["accuracy_requested"], d
    agree = fb.agreement(standalone, exudyn)
    assert max(agree.head, agree.theta, agree.modal_absolute) <= BOUND, agree
