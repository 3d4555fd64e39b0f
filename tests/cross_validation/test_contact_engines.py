"""Exudyn vs the standalone solver with gravity, contact, friction and modal damping.

On the same facets the two engines solve the same discrete model and law (GeneralContact's rules, model/loads/facets.py)
and must agree to the integrators' tolerance: with the standalone solver at rtol 1e-9 / atol 1e-11 and Exudyn's
DOPRI5 at absolute 1e-11, over these short runs 1e-8 in positions. Against the exact curve the facets move each
station's rest height by at most their sagitta ds^2 / (8 rho), plus g / (2k) on concave parts, where GeneralContact
counts both facets in the wedge above a corner (docs/contact.md): the bound of the third test.
"""
import math

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.model.loads.body_forces import PlaneFrictionLaw
from exu_floatbeam.model.loads.contact import Contact

pytest.importorskip("exudyn")

R = 0.05
EXUDYN = {"solver": "DOPRI5", "tolerance": 1e-11, "max_step": 0.01}   # GeneralContact (the implicit default holds it)
SAME_MODEL = 1e-8


def _both(sc):
    return fb.simulate(sc), fb.simulate(sc, "exudyn", **EXUDYN)


def _close(a, b, bound=SAME_MODEL):
    diff = max(np.abs(a.head - b.head).max(), np.abs(a.theta - b.theta).max(), np.abs(a.modal - b.modal).max())
    assert diff < bound, diff
    return diff


def test_sliding_down_an_incline_with_friction_and_modal_damping():
    a = 0.3
    line = fb.StraightLine(start=(0.0, 0.0), end=(10 * math.cos(a), -10 * math.sin(a)))
    sc = fb.Scenario(deformation="dynamic", n_modes=2, substrate=line, path_following=False, gravity=1.0,
                     contact=Contact(stiffness=1e4, radius=R, friction=0.2, damping_ratio=0.3), modal_damping=0.05,
                     initial_head_offset=(0.0, R - math.cos(a) / 1e4), initial_velocity=(0.1, 0.0), t_end=1.0,
                     output_step=0.25, rtol=1e-9, atol=1e-11)
    galerkin, exudyn = _both(sc)
    _close(galerkin, exudyn)
    np.testing.assert_allclose(galerkin.outputs["contact_total_force"], exudyn.outputs["contact_total_force"],
                               atol=1e-6)


def test_anisotropic_plane_friction_under_a_wave_of_loads():
    law = PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.6, gravity=0.5)
    sc = fb.Scenario(deformation="dynamic", n_modes=2, path_following=False, plane_friction=law,
                     initial_velocity=(0.2, 0.1), t_end=1.0, output_step=0.25, rtol=1e-9, atol=1e-11)
    galerkin, exudyn = _both(sc)
    _close(galerkin, exudyn)
    np.testing.assert_allclose(galerkin.outputs["friction_total_force"], exudyn.outputs["friction_total_force"],
                               atol=1e-6)


def test_curved_valley_engines_agree_on_facets_and_the_exact_curve_within_the_sagitta(load_script):
    mod = load_script("validation", "contact_curved")
    ds = 0.05
    same = fb.simulate(mod.scenario(1, 0.3, ds, "facets"))
    exact = fb.simulate(mod.scenario(1, 0.3, ds))
    exudyn = fb.simulate(mod.scenario(1, 0.3, ds), "exudyn", **EXUDYN)
    _close(same, exudyn)
    # the rest height: the facets' sagitta, plus g / (2k) where the wedge above a concave corner counts twice
    bound = ds ** 2 / (8 * mod.RHO) + mod.G / (2 * mod.K)
    difference = np.abs(mod.radial(mod.probes(exact)) - mod.radial(mod.probes(exudyn))).max()
    assert 0.0 < difference <= bound + SAME_MODEL, (difference, bound)


def test_path_following_over_a_curved_substrate_under_gravity_with_contact():
    path = fb.PaperPath()
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=0.5, output_step=0.25, gravity=1.0,
                           gains=fb.ControlGains(shape_gain=0.0), gap=(0.0, -R),
                           contact=Contact(stiffness=1e3, radius=R, friction=0.2, segment_length=0.05,
                                           geometry="facets"),
                           initial_head_offset=(0.0, R), rtol=1e-9, atol=1e-11)
    assert path.s_end == 15.0
    galerkin, exudyn = _both(sc)
    _close(galerkin, exudyn)
    assert np.abs(galerkin.outputs["contact_normal_force"]).max() > 0.0


def _resting_on_the_path(geometry, **kwargs):
    """Path following over the paper's path resting on it under gravity, section head and nodal springs: the
    implicit solver, whose loads -- the contact among them -- are held (bench/bench_exudyn_variants.py's row)."""
    contact = Contact(stiffness=1e3, radius=R, friction=0.2, segment_length=0.05, geometry=geometry)
    return fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=2.0, output_step=0.25, gravity=1.0,
                             head_feedback="section", shape_feedback="nodal", gains=fb.ControlGains(shape_gain=0.0),
                             gap=(0.0, -R), contact=contact, initial_head_offset=(0.0, R), **kwargs)


@pytest.mark.parametrize("geometry", ["exact", "facets"])
def test_held_contact_is_the_standalone_law_and_general_contact_stays_available(geometry):
    """Held (the default with the implicit solver) the contact is the standalone engine's law on its geometry:
    at h = 0.01 the engines are 1.0e-5 apart (measured), the step's error; GeneralContact (asked for) sees facets
    and its spheres: 1.6e-4 (measured)."""
    sc = _resting_on_the_path(geometry)
    standalone = fb.simulate(sc)
    held = fb.simulate(sc, "exudyn", implicit_step=0.01)
    general = fb.simulate(sc, "exudyn", implicit_step=0.01, contact="general_contact")
    assert held.info.details["held_contact"] == geometry and general.info.details["held_contact"] is None
    assert held.info.details["per_iteration_loads"] == []
    assert _close(standalone, held, bound=3e-5) < 0.2 * _close(standalone, general, bound=1e-3)
    force = standalone.outputs["contact_total_force"]
    assert np.linalg.norm(force, axis=1).max() > 0.3         # part of the body's weight (1) rests on the path
    np.testing.assert_allclose(held.outputs["contact_total_force"], force, rtol=0, atol=1e-3 * np.abs(force).max())


def test_the_contact_form_is_checked():
    sc = _resting_on_the_path("exact")
    with pytest.raises(fb.ParameterError, match="contact must be one of 'auto', 'held', 'general_contact'"):
        fb.simulate(sc, "exudyn", contact="spheres")
    with pytest.raises(fb.ParameterError, match="contact='held' .* needs them held"):
        fb.simulate(sc.replace(head_feedback="frame"), "exudyn", contact="held", solver="DOPRI5")


def test_a_contact_scene_takes_the_implicit_solver_and_holds_its_contact_by_default():
    # the frame head alone would run DOPRI5, where the contact is GeneralContact's (30x slower, bench_contact)
    sc = _resting_on_the_path("exact").replace(head_feedback="frame", shape_feedback="modal", t_end=0.5)
    solution = fb.simulate(sc, "exudyn")
    assert solution.info.details["held_contact"] == "exact"
    assert _close(fb.simulate(sc), solution, bound=1e-4) > 0.0
