"""Every variant the standalone solver runs, on the compiled path equal to the numpy path, or on numpy with a
warning naming it (and refused by ``backend="compiled"``).

:data:`CASES` lists every choice of every Scenario field (``galerkin.SUPPORTED_VARIANTS``; the test fails when a
declared choice has no case here), :data:`SUBSTRATES` every substrate and :data:`USERS` a user's own variant of
each kind. A compiled case: ``backend="auto"`` picks the kernels, and their right-hand side equals the numpy
reference's at random states to 1e-10 of its largest entry (they sum the same terms in another order).
"""
import warnings

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import CircularArc, PaperPath, ParameterError, SplineCurve, StraightLine
from exu_floatbeam.errors import PerformanceWarning
from exu_floatbeam.galerkin import SUPPORTED_VARIANTS, GalerkinModel, GalerkinOptions
from exu_floatbeam.kernels import COMPILED_VARIANTS
from exu_floatbeam.model.basis import BasisFamily
from exu_floatbeam.model.elastic import ElasticLaw, LinearElasticForce
from exu_floatbeam.model.loads import BodyLoad
from exu_floatbeam.model.loads.facets import facet_contacts
from exu_floatbeam.model.modes import modal_basis
from exu_floatbeam.model.stations import station_motion
from exu_floatbeam.model.target import MeanAxis
from exu_floatbeam.variant_choices import USER_DEFINED

AGREEMENT = 1e-10
BASE = dict(deformation="dynamic", n_modes=2, t_end=1.0, gap=(0.02, -0.01))


class _MyFamily(BasisFamily):
    """A user's basis family (the free-free modes under another name)."""

    name = "my_family_variants_test"
    listed = False

    def build(self, beam, n_modes):
        return modal_basis(beam, n_modes)


class _Softer(ElasticLaw):
    name = "softer_variants_test"
    listed = False

    def bind(self, body):
        return LinearElasticForce(0.9 * body.stiffness)


class _Drag(BodyLoad):
    name = "drag"

    def generalized_force(self, t, zeta, zeta_dot):
        return -0.1 * zeta_dot


class _MyPath(PaperPath):
    """A user's curve (the paper's path under another class: no closed form in the kernels)."""


CASES = {
    ("deformation", "quasi_static"): dict(deformation="quasi_static"),
    ("deformation", "dynamic"): {},
    ("head_feedback", "frame"): dict(head_feedback="frame"),
    ("head_feedback", "section"): dict(head_feedback="section"),
    ("shape_feedback", "modal"): dict(shape_feedback="modal"),
    ("shape_feedback", "nodal"): dict(shape_feedback="nodal"),
    ("basis", "free_free"): dict(basis="free_free"),
    ("basis", "curvature"): dict(basis="curvature"),
    ("basis", "attachment"): dict(basis="attachment"),
    ("basis", "krylov"): dict(basis="krylov"),
    ("basis", "custom"): dict(basis=modal_basis(fb.paper_beam(), 2)),
    ("basis", USER_DEFINED): dict(basis=_MyFamily()),
    ("elastic", "linear"): dict(elastic="linear"),
    ("elastic", "exact_strain"): dict(elastic="exact_strain"),
    ("elastic", USER_DEFINED): dict(elastic=_Softer()),
    ("orientation_target", "head_tangent"): dict(orientation_target="head_tangent"),
    ("orientation_target", "mean_axis"): dict(orientation_target="mean_axis"),
    ("orientation_target", USER_DEFINED): None,         # no user target class in the package's tests
    ("head_feedback", USER_DEFINED): None,
    ("shape_feedback", USER_DEFINED): None,
    ("curvature_feedforward", "off"): dict(curvature_feedforward=0.0),
    ("curvature_feedforward", "on"): dict(curvature_feedforward=0.5),
    ("spring_reaction", "off"): dict(spring_reaction=False),
    ("spring_reaction", "on"): dict(spring_reaction=True),
    ("gravity", "off"): dict(gravity=0.0),
    ("gravity", "on"): dict(gravity=0.7, gravity_direction=(0.3, -1.0)),
    ("contact", "off"): dict(contact=None),
    ("contact", "on"): dict(contact=fb.Contact(stiffness=1e3), gravity=0.5, initial_head_offset=(0.0, 0.3)),
    ("plane_friction", "off"): dict(plane_friction=None),
    ("plane_friction", "on"): dict(plane_friction=fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.2)),
    ("modal_damping", "off"): dict(modal_damping=0.0),
    ("modal_damping", "on"): dict(modal_damping=0.03),
    ("muscle_torques", "off"): dict(muscle_torques=None),
    ("muscle_torques", "on"): dict(muscle_torques=fb.MuscleTorques(coefficients=(1e-3, 2e-3, 3e-3, 1e-3, 2e-3),
                                                                   period=4.0, wave_number=5.0, phase=0.3,
                                                                   ramp_time=20.0)),
    ("rotation_damping", "off"): dict(rotation_damping=0.0),
    ("rotation_damping", "on"): dict(rotation_damping=3.0),
    ("path_following", "on"): dict(path_following=True),
    ("path_following", "off"): dict(path_following=False, gravity=0.4),
    ("head_ramp", "off"): dict(head_ramp=0.0),
    ("head_ramp", "on"): dict(head_ramp=40.0),      # the random times lie inside the ramp
}
"""Scenario changes of BASE for each (field, choice); None: a user's own class of that family, which the
kernels cannot compile and which tests/unit/test_galerkin.py and the exudyn tests exercise."""

SUBSTRATES = {
    "PaperPath": (PaperPath(), True),
    "StraightLine": (StraightLine((-1.0, 2.0), (14.0, -1.5)), True),
    "CircularArc": (CircularArc((5.0, -3.0), 6.0, 2.4, -1.9), True),
    "SplineCurve": (SplineCurve(np.column_stack([np.linspace(0, 6, 13), 0.3 * np.sin(np.linspace(0, 6, 13))])),
                    False),
    "_MyPath": (_MyPath(), False),
}


def _compiled(field, choice):
    return choice in COMPILED_VARIANTS[field]


def _rhs_agree(scenario, loads=()):
    """The compiled model's rate equals the numpy reference's at random states (and both are finite)."""
    fast = GalerkinModel(scenario, loads=loads)
    reference = GalerkinModel(scenario, loads=loads, options=GalerkinOptions(backend="numpy"))
    assert fast.backend == "compiled" and reference.backend == "numpy"
    rng = np.random.default_rng(21)
    y0 = fast.initial_state()
    for _ in range(10):
        y = y0 + np.concatenate([1e-2 * rng.standard_normal(3), 2e-2 * rng.standard_normal(len(y0) - 3)])
        t = rng.uniform(0.0, 30.0)
        a, b = fast.compiled.rhs(t, y), reference.rows.rhs(t, y)
        assert np.all(np.isfinite(b))
        np.testing.assert_allclose(a, b, rtol=0, atol=AGREEMENT * np.abs(b).max())


def _falls_back(scenario, what, loads=()):
    """A PerformanceWarning naming ``what`` (once per process), the numpy path; backend="compiled" refuses."""
    from exu_floatbeam.kernels import packing

    packing._WARNED.clear()
    with pytest.warns(PerformanceWarning, match=what):
        model = GalerkinModel(scenario, loads=loads)
    assert model.backend == "numpy"
    with warnings.catch_warnings():
        warnings.simplefilter("error", PerformanceWarning)        # the second time: silent
        GalerkinModel(scenario, loads=loads)
    with pytest.raises(ParameterError, match=f"backend='compiled' does not cover .*{what}"):
        GalerkinModel(scenario, loads=loads, options=GalerkinOptions(backend="compiled"))


def test_every_declared_choice_has_a_case():
    declared = {(field, choice) for field, choices in SUPPORTED_VARIANTS.items() for choice in choices}
    assert declared == set(CASES), f"cases missing: {sorted(declared - set(CASES))}, " \
                                   f"undeclared: {sorted(set(CASES) - declared)}"


@pytest.mark.parametrize("field,choice", [key for key, change in CASES.items() if change is not None],
                         ids=lambda v: str(v))
def test_every_variant_runs_compiled_equal_to_numpy_or_warns(field, choice):
    change = dict(CASES[(field, choice)])
    if field in ("curvature_feedforward", "spring_reaction") and choice == "on":
        change["shape_feedback"] = "modal"
    scenario = fb.paper_scenario(**{**BASE, **change})
    assert scenario.variant_choices()[field] == choice
    if _compiled(field, choice):
        _rhs_agree(scenario)
    else:
        what = {"orientation_target": "mean_axis", "elastic": "_Softer"}.get(field, f"{field}='{choice}'")
        _falls_back(scenario, what)


@pytest.mark.parametrize("head,shape", [("frame", "modal"), ("section", "nodal")])
@pytest.mark.parametrize("name", sorted(SUBSTRATES))
def test_every_substrate_runs_compiled_equal_to_numpy_or_warns(name, head, shape):
    curve, compiled = SUBSTRATES[name]
    scenario = fb.paper_scenario(**{**BASE, "substrate": curve, "head_feedback": head, "shape_feedback": shape})
    if compiled:
        _rhs_agree(scenario)
    else:
        _falls_back(scenario, f"the substrate {name}")


def test_the_loads_together_with_the_accurate_model_agree():
    """Gravity, damping and friction at once on the Krylov basis with the exact strains, both deformations' heads."""
    scenario = fb.paper_scenario(**{**BASE, "basis": "krylov", "elastic": "exact_strain", "head_feedback": "section",
                                    "shape_feedback": "nodal", "gravity": 0.3, "modal_damping": 0.02,
                                    "plane_friction": fb.PlaneFrictionLaw(forward=0.2, lateral=0.4)})
    _rhs_agree(scenario)


def test_the_snake_loads_together_agree():
    """Muscle couples, rotation damping and the dead-zone friction at once (a continuum snake's loads)."""
    law = fb.PlaneFrictionLaw(forward=0.1, backward=0.15, lateral=0.2, regularization_velocity=1e-5,
                              slip_tolerance=2e-3)
    scenario = fb.paper_scenario(**{**BASE, "basis": fb.Attachment(points=(0.0, 1.0), axial_modes=2),
                                    "elastic": "exact_strain", "path_following": False, "plane_friction": law,
                                    "muscle_torques": fb.MuscleTorques(coefficients=(3e-3, 1e-3, 2e-3, 4e-3),
                                                                       period=3.0),
                                    "rotation_damping": 5.0})
    _rhs_agree(scenario)


def test_a_users_body_load_runs_on_numpy_with_a_warning_naming_it():
    _falls_back(fb.paper_scenario(**BASE), "the user-defined body load _Drag", loads=(_Drag(),))


def test_a_compiled_run_equals_the_numpy_run():
    """Integrated: the compiled loop with the compiled loads against scipy on numpy (tight tolerances)."""
    scenario = fb.paper_scenario(**{**BASE, "t_end": 3.0, "gravity": 0.3, "modal_damping": 0.02,
                                    "orientation_target": "head_tangent", "rtol": 1e-10, "atol": 1e-12})
    fast, slow = fb.simulate(scenario), fb.simulate(scenario, backend="numpy")
    assert fast.info.details["backend"] == "compiled"
    np.testing.assert_allclose(fast.head, slow.head, rtol=0, atol=1e-8)
    # two integrators at rtol 1e-10 on amplitudes of 1e-4: they agree to ~1e-8 of the peak
    np.testing.assert_allclose(fast.modal, slow.modal, rtol=0, atol=1e-7 * np.abs(slow.modal).max())


@pytest.mark.parametrize("name", ["PaperPath", "StraightLine", "CircularArc"])
@pytest.mark.parametrize("deformation", ["dynamic", "quasi_static"])
def test_the_mean_axis_target_with_its_feedforward_agrees(name, deformation):
    """The chord pose (with the rigid inverse dynamics of its accelerations) on every closed-form curve."""
    scenario = fb.paper_scenario(**{**BASE, "substrate": SUBSTRATES[name][0], "deformation": deformation,
                                    "orientation_target": MeanAxis(acceleration_feedforward=0.8)})
    _rhs_agree(scenario)


@pytest.mark.parametrize("name", ["PaperPath", "CircularArc"])
@pytest.mark.parametrize("deformation", ["dynamic", "quasi_static"])
def test_the_conforming_terms_together_agree(name, deformation):
    """Curvature feedforward and the springs' reaction at once (curved substrates), both deformations."""
    scenario = fb.paper_scenario(**{**BASE, "substrate": SUBSTRATES[name][0], "deformation": deformation,
                                    "shape_feedback": "modal", "curvature_feedforward": 0.7,
                                    "spring_reaction": True})
    _rhs_agree(scenario)


def test_the_curvature_feedforward_without_springs_agrees():
    """``shape_gain = 0``: the feedforward alone still loads the psi-rows (both paths)."""
    scenario = fb.paper_scenario(**{**BASE, "shape_feedback": "modal", "curvature_feedforward": 0.7,
                                    "gains": fb.ControlGains(shape_gain=0.0)})
    _rhs_agree(scenario)


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("name", ["PaperPath", "StraightLine", "CircularArc"])
def test_the_contact_on_every_closed_form_curve_agrees(name, side):
    """The substrate contact with damping and friction on the exact curves, on either side, the body starting in
    the contact layer (the random states put some stations in contact and some out)."""
    offset = 0.02 if side == "left" else -0.02
    contact = fb.Contact(stiffness=2e3, damping_ratio=0.3, friction=0.4, regularization_velocity=1e-2, radius=0.03,
                         side=side)
    scenario = fb.paper_scenario(**{**BASE, "substrate": SUBSTRATES[name][0], "contact": contact, "gravity": 0.5,
                                    "gap": (0.0, offset), "initial_head_offset": (0.0, offset)})
    _rhs_agree(scenario)
    model = GalerkinModel(scenario, options=GalerkinOptions(backend="numpy"))
    y0 = model.initial_state()
    nc = len(y0) // 2
    (load,) = [ld for ld in model.model.loads if type(ld).__name__ == "SubstrateContact"]
    active = load.state(y0[:nc], y0[nc:]).active
    assert active.any(), "the test's start has no station in contact"


@pytest.mark.parametrize("side", ["left", "right"])
@pytest.mark.parametrize("name", ["PaperPath", "CircularArc"])
def test_the_contact_on_facets_agrees(name, side):
    """The facet geometry (full contacts inside facets, half ones at vertices: facets shorter than R) on a
    curved substrate, either side."""
    offset = 0.02 if side == "left" else -0.02
    contact = fb.Contact(stiffness=2e3, damping_ratio=0.3, friction=0.4, regularization_velocity=1e-2, radius=0.03,
                         side=side, geometry="facets", segment_length=0.02)
    scenario = fb.paper_scenario(**{**BASE, "substrate": SUBSTRATES[name][0], "contact": contact, "gravity": 0.5,
                                    "gap": (0.0, offset), "initial_head_offset": (0.0, offset)})
    _rhs_agree(scenario)
    model = GalerkinModel(scenario, options=GalerkinOptions(backend="numpy"))
    y0 = model.initial_state()
    nc = len(y0) // 2
    (load,) = [ld for ld in model.model.loads if type(ld).__name__ == "SubstrateContact"]
    rng = np.random.default_rng(21)                                    # the states of _rhs_agree
    factors = []
    for _ in range(10):
        y = y0 + np.concatenate([1e-2 * rng.standard_normal(3), 2e-2 * rng.standard_normal(len(y0) - 3)])
        rng.uniform(0.0, 30.0)
        points, _, _ = station_motion(load.body, y[:nc], y[nc:])
        factors.extend(facet_contacts(load.facets, points, load.side_sign, load.radius)[3])
    assert 0.5 in factors and 1.0 in factors, "the states do not reach both kinds of facet contact"


def test_a_compiled_contact_run_equals_the_numpy_run():
    """Integrated: the body falls under gravity onto the paper's path and slides with friction, both paths."""
    radius = 0.05
    scenario = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=3.0, gains=fb.ControlGains(shape_gain=0.0),
                                 gap=(0.0, -radius), initial_head_offset=(0.0, radius), gravity=1.0,
                                 contact=fb.Contact(stiffness=1e3, radius=radius, friction=0.2), rtol=1e-9,
                                 atol=1e-11)
    fast, slow = fb.simulate(scenario), fb.simulate(scenario, backend="numpy")
    assert fast.info.details["backend"] == "compiled" and slow.info.details["backend"] == "numpy"
    force = slow.outputs["contact_total_force"]
    assert np.abs(force[-1]).max() > 0.1                    # in contact at the end (the weight is carried)
    np.testing.assert_allclose(fast.head, slow.head, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fast.outputs["contact_total_force"], force, rtol=0, atol=1e-6 * np.abs(force).max())
