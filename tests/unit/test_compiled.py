"""The compiled (numba) path against the numpy reference: kernels, closest points, plane friction, fallbacks,
errors, and the declarations of what the engines run.

Agreement is asked to 1e-12 relative to the largest entry of each compared vector: the kernels sum the
same terms in another order, so they differ from numpy by a few ulps of the largest term.
"""
import dataclasses

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import (
    CircularArc,
    PaperPath,
    ParameterError,
    ParameterTypeError,
    SolverError,
    SplineCurve,
    StraightLine,
)
from exu_floatbeam.galerkin import SUPPORTED_VARIANTS, GalerkinModel, GalerkinOptions
from exu_floatbeam.kernels import COMPILED_VARIANTS, compile_model, unsupported
from exu_floatbeam.kernels.curves import curve_spec, project_many
from exu_floatbeam.kernels.plane_friction import CompiledPlaneFriction, compiled_load
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.elastic import ElasticForce, ElasticLaw
from exu_floatbeam.model.loads import BodyLoad
from exu_floatbeam.model.loads.body_forces import PlaneFriction, PlaneFrictionLaw

RTOL = 1e-12
CURVES = {"paper": PaperPath(), "line": StraightLine((-1.0, 2.0), (14.0, -1.5)),
          "arc": CircularArc((5.0, -3.0), 6.0, 2.4, -1.9)}


def _close(a, b, rtol=RTOL):
    np.testing.assert_allclose(b, a, rtol=0, atol=rtol * np.abs(a).max())


def _random_state(model, rng):
    nc = model.n_coordinates
    zeta = np.concatenate([[rng.uniform(0.0, 15.0), rng.uniform(-2.0, 3.0), rng.uniform(-1.0, 1.0)],
                           1e-2 * rng.standard_normal(nc - 3)])
    zeta_dot = np.concatenate([rng.standard_normal(3), 1e-2 * rng.standard_normal(nc - 3)])
    return zeta, zeta_dot


@pytest.mark.parametrize("curve", sorted(CURVES))
@pytest.mark.parametrize("head,shape", [("frame", "modal"), ("frame", "nodal"), ("section", "modal"),
                                        ("section", "nodal")])
@pytest.mark.parametrize("n", [1, 3])
def test_dynamic_rhs_and_feedback_match_numpy(curve, head, shape, n):
    sc = fb.paper_scenario(n_modes=n, deformation="dynamic", head_feedback=head, shape_feedback=shape,
                           substrate=CURVES[curve], gap=(0.03, -0.02))
    model = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))
    compiled = compile_model(model.model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        zeta, zeta_dot = _random_state(model, rng)
        t = rng.uniform(0.0, 500.0)
        y = np.concatenate([zeta, zeta_dot])
        _close(model.rows.rhs(t, y), compiled.rhs(t, y))
        _close(model.loads.loads(t, zeta, zeta_dot), compiled.feedback_loads(t, zeta, zeta_dot))


@pytest.mark.parametrize("basis", ["free_free", "attachment"])
@pytest.mark.parametrize("head,shape", [("frame", "modal"), ("section", "nodal")])
def test_exact_strains_and_the_attachment_basis_match_numpy(basis, head, shape):
    sc = fb.paper_scenario(n_modes=2, deformation="dynamic", head_feedback=head, shape_feedback=shape,
                           basis=basis, elastic="exact_strain")
    model = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))
    compiled = compile_model(model.model)
    rng = np.random.default_rng(9)
    for _ in range(20):
        zeta, zeta_dot = _random_state(model, rng)
        zeta[3:] *= 5.0                     # deformations where the exact strains differ from Kbar q
        t = rng.uniform(0.0, 500.0)
        y = np.concatenate([zeta, zeta_dot])
        _close(model.rows.rhs(t, y), compiled.rhs(t, y))
    assert GalerkinModel(sc).backend == "compiled"


@pytest.mark.parametrize("curve", sorted(CURVES))
@pytest.mark.parametrize("n", [1, 4])
def test_quasi_static_rhs_matches_numpy(curve, n):
    sc = fb.paper_scenario(n_modes=n, substrate=CURVES[curve], gap=(0.0, 0.05))
    model = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))
    compiled = compile_model(model.model)
    rng = np.random.default_rng(11)
    for _ in range(20):
        y = np.concatenate([[rng.uniform(0.0, 15.0), rng.uniform(-2.0, 3.0), rng.uniform(-1.0, 1.0)],
                            rng.standard_normal(3)])
        t = rng.uniform(0.0, 500.0)
        _close(model.rows.rhs(t, y), compiled.rhs(t, y))


def _project(curve, points):
    kind, p = curve_spec(curve)
    out = np.empty((len(points), 5))
    project_many(kind, p, np.ascontiguousarray(points), out)
    return out


@pytest.mark.parametrize("curve", sorted(CURVES))
def test_closest_points_match_numpy(curve):
    c = CURVES[curve]
    points = np.random.default_rng(3).uniform((-4.0, -6.0), (19.0, 12.0), size=(2000, 2))
    s, foot, derivative = c.project_derivative(points)
    out = _project(c, points)
    scale = max(np.abs(s).max(), 1.0)
    np.testing.assert_allclose(out[:, 0], s, rtol=0, atol=RTOL * scale)
    np.testing.assert_allclose(out[:, 1:3], foot, rtol=0, atol=RTOL * scale)
    np.testing.assert_allclose(out[:, 3:5], derivative, rtol=0, atol=RTOL * 10)


def test_three_root_closest_points_match_numpy():
    c = PaperPath()
    # beyond the arch's evolute (above its focus, y > 1 / (2 coefficient) = 5): the cubic has three real roots
    points = np.random.default_rng(5).uniform((6.0, 5.5), (11.0, 30.0), size=(2000, 2))
    a = 2.0 * c.coefficient ** 2
    big_p, big_q = (1.0 - 2.0 * c.coefficient * points[:, 1]) / a, (c.kink - points[:, 0]) / a
    three = 0.25 * big_q ** 2 + big_p ** 3 / 27.0 <= 0.0
    assert three.sum() > 500
    s, foot = c.project(points)
    out = _project(c, points)
    np.testing.assert_allclose(out[three, 0], s[three], rtol=0, atol=RTOL * 15.0)
    np.testing.assert_allclose(out[three, 1:3], foot[three], rtol=0, atol=RTOL * 30.0)
    on_arch = (out[three, 0] > 0.0) & (out[three, 0] < c.kink)
    assert on_arch.sum() > 100 and (~on_arch).sum() > 100     # arch roots win for some, the line or the ray for others


def test_a_short_run_agrees_with_the_numpy_backend():
    sc = fb.paper_scenario(n_modes=2, deformation="dynamic", t_end=20.0, initial_head_offset=(0.0, 0.1),
                           initial_angle_offset=0.1, rtol=1e-10, atol=1e-12)
    fast, ref = fb.simulate(sc), fb.simulate(sc, backend="numpy")
    assert (fast.info.details["backend"], ref.info.details["backend"]) == ("compiled", "numpy")
    np.testing.assert_allclose(fast.head, ref.head, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fast.modal, ref.modal, rtol=0, atol=1e-9)


class _Drag(BodyLoad):
    name = "drag"

    def generalized_force(self, t, zeta, zeta_dot):
        return -0.1 * zeta_dot


@pytest.mark.parametrize("change,what", [
    (dict(substrate=SplineCurve(np.column_stack([np.linspace(0, 6, 13), 0.3 * np.sin(np.linspace(0, 6, 13))]))),
     "substrate SplineCurve"),
])
def test_what_is_not_compiled_falls_back_to_numpy(change, what):
    sc = fb.paper_scenario(deformation="dynamic", t_end=2.0, **change)
    model = GalerkinModel(sc)
    assert model.backend == "numpy" and what in unsupported(model.model)
    with pytest.raises(ParameterError, match=f"backend='compiled' does not cover the {what}"):
        GalerkinModel(sc, options=GalerkinOptions(backend="compiled"))


class _SofterForce(ElasticForce):
    def __init__(self, stiffness):
        self.stiffness = stiffness

    def force(self, q):
        return -0.9 * (self.stiffness @ q)

    def energy(self, q):
        return 0.45 * float(q @ self.stiffness @ q)


class _Softer(ElasticLaw):
    name = "softer_compiled_test"

    def bind(self, body):
        return _SofterForce(body.stiffness)


def test_a_users_elastic_law_falls_back_to_numpy():
    sc = fb.paper_scenario(deformation="dynamic", t_end=2.0, elastic=_Softer())
    model = GalerkinModel(sc)
    assert model.backend == "numpy" and unsupported(model.model) == "the user-defined elastic _Softer"
    with pytest.raises(ParameterError, match="does not cover the user-defined elastic _Softer"):
        GalerkinModel(sc, options=GalerkinOptions(backend="compiled"))


def test_extra_loads_fall_back_to_numpy():
    sc = fb.paper_scenario(deformation="dynamic", t_end=2.0)
    model = GalerkinModel(sc, loads=(_Drag(),))
    assert model.backend == "numpy" and "the user-defined body load _Drag ('drag')" in unsupported(model.model)
    with pytest.raises(ParameterError, match="does not cover the user-defined body load _Drag"):
        GalerkinModel(sc, loads=(_Drag(),), options=GalerkinOptions(backend="compiled"))


@pytest.mark.parametrize("value,error", [("fast", ParameterError), (1, ParameterTypeError)])
def test_bad_backend_is_named(value, error):
    with pytest.raises(error, match=r"backend must be one of 'auto', 'compiled', 'numpy', got"):
        GalerkinOptions(backend=value)


def test_the_compiled_loop_names_the_time_a_non_finite_rate_appeared():
    sc = fb.paper_scenario(deformation="dynamic", t_end=10.0, output_step=1.0)
    model = GalerkinModel(sc)
    packed = model.compiled.packed
    stiffness = packed.elastic.stiffness.copy()      # the body's arrays are shared by later runs: read-only
    stiffness[0, 0] = np.inf                         # an infinite stiffness entry: the first rate is inf
    model.compiled = type(model.compiled)(packed._replace(elastic=packed.elastic._replace(stiffness=stiffness)),
                                          model.compiled.n_state)
    with pytest.raises(SolverError, match=r"DOP853 failed at t = 0 \(of 10\).*non-finite"):
        model.integrate(model.initial_state(), sc.output_times())


def test_the_compiled_loop_stops_when_the_budget_is_spent():
    sc = fb.paper_scenario(deformation="dynamic", t_end=10.0, output_step=1.0, rtol=1e-13, atol=1e-15)
    model = GalerkinModel(sc, options=GalerkinOptions(max_evaluations_per_interval=200))
    with pytest.raises(SolverError, match=r"more than 200 right-hand sides .* stopped at t = "):
        model.integrate(model.initial_state(), sc.output_times())


def test_progress_is_called_at_the_output_times():
    sc = fb.paper_scenario(deformation="dynamic", t_end=4.0, output_step=1.0)
    seen = []
    fb.simulate(sc, progress=seen.append)
    assert seen == [1.0, 2.0, 3.0, 4.0]


@pytest.mark.parametrize("kw", [dict(deformation="dynamic", head_feedback="section", n_modes=2),
                                dict(deformation="quasi_static", n_modes=2)],
                         ids=["section head", "quasi-static"])
def test_the_compiled_radau_loop_agrees_with_scipy_on_numpy(kw):
    sc = fb.paper_scenario(t_end=15.0, initial_head_offset=(0.0, 0.1), initial_angle_offset=0.1, rtol=1e-10,
                           atol=1e-12, **kw)
    fast, ref = fb.simulate(sc), fb.simulate(sc, backend="numpy")
    assert fast.info.method == "Radau" and fast.info.details["jacobians"] >= 1
    np.testing.assert_allclose(fast.head, ref.head, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fast.theta, ref.theta, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fast.modal, ref.modal, rtol=0, atol=1e-8 * np.abs(ref.modal).max())


def test_the_radau_loop_interpolates_the_output_times_inside_its_steps():
    """Dense output: the slow quasi-static run takes steps longer than the output interval and agrees with the
    run that lands on every output time (with a progress callback the loop stops at each)."""
    sc = fb.paper_scenario(n_modes=2, t_end=60.0, output_step=0.5, rtol=1e-8, atol=1e-10)
    dense, landing = fb.simulate(sc), fb.simulate(sc, progress=lambda t: None)
    assert dense.info.method == "Radau"
    assert dense.info.details["n_rhs"] < 0.7 * landing.info.details["n_rhs"]
    np.testing.assert_allclose(dense.tracking_error, landing.tracking_error, rtol=0, atol=1e-8)
    np.testing.assert_allclose(dense.modal, landing.modal, rtol=0, atol=1e-8 * np.abs(landing.modal).max())


@pytest.mark.parametrize("integrator", ["DOP853", "Radau"])
def test_tight_runs_cross_the_curvature_jump(integrator):
    # The rate at the segment start is taken past the breakpoint: a left-side rate made Radau's error estimate
    # O(jump) there and shrank its step below the spacing of floats at rtol 1e-12.
    sc = fb.paper_scenario(deformation="dynamic", head_feedback="section", speed=1.0, t_end=10.5, output_step=0.5,
                           rtol=1e-12, atol=1e-14, integrator=integrator)
    if integrator == "DOP853":
        sc = sc.replace(head_feedback="frame")
    sol = fb.simulate(sc)
    assert sol.t[-1] == 10.5 and np.isfinite(sol.modal).all()


def test_the_radau_loop_names_the_time_a_non_finite_rate_appeared():
    sc = fb.paper_scenario(t_end=10.0, output_step=1.0)
    model = GalerkinModel(sc)
    assert model.integrator == "Radau"
    packed = model.compiled.packed                  # the rotary inertia I0 NaN: every rate is NaN
    model.compiled = dataclasses.replace(model.compiled, packed=packed._replace(body=packed.body._replace(
        inertia0=np.nan)))
    with pytest.raises(SolverError, match=r"Radau failed at t = 0 \(of 10\).*non-finite"):
        model.integrate(model.initial_state(), sc.output_times())


def test_the_compiled_plane_friction_is_the_numpy_law():
    beam = fb.paper_beam()
    body = make_body(beam, fb.modal_basis(beam, 3))
    load = PlaneFriction(body, PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.6, gravity=0.7,
                                                regularization_velocity=1e-2))
    compiled = compiled_load(load)
    assert type(compiled) is CompiledPlaneFriction
    for seed in range(4):
        rng = np.random.default_rng(seed)
        zeta = np.concatenate([[0.3, -0.2, 0.4], 0.01 * rng.normal(size=body.n_elastic)])
        zeta_dot = rng.normal(size=body.n_coordinates) * 10.0 ** (seed - 3)    # through the regularized zone too
        np.testing.assert_allclose(compiled.generalized_force(0.0, zeta, zeta_dot),
                                   load.generalized_force(0.0, zeta, zeta_dot), rtol=1e-12, atol=1e-15)


def test_a_plane_friction_run_uses_the_compiled_law_except_on_the_numpy_backend():
    sc = fb.Scenario(deformation="dynamic", n_modes=1, path_following=False, t_end=1.0, output_step=0.5,
                     initial_velocity=(0.3, 0.1), plane_friction={"forward": 0.1, "backward": 0.2})
    auto, reference = GalerkinModel(sc), GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))
    assert [type(load) for load in auto.body_loads] == [CompiledPlaneFriction]
    assert [type(load) for load in reference.body_loads] == [PlaneFriction]
    fast, slow = fb.simulate(sc), fb.simulate(sc, backend="numpy")
    np.testing.assert_allclose(fast.head, slow.head, rtol=0, atol=1e-9)


def _own_names(family):
    """The names the package itself registers in a variant family (test modules register their own)."""
    return [name for name, cls in family._registry.items() if cls.__module__.startswith("exu_floatbeam.")]


def test_every_variant_is_declared_and_the_compiled_ones_are_a_subset():
    from exu_floatbeam.model.basis import BasisFamily
    from exu_floatbeam.model.deformation import Deformation
    from exu_floatbeam.model.elastic import ElasticLaw
    from exu_floatbeam.model.head import HeadFeedback
    from exu_floatbeam.model.shape import ShapeFeedback
    from exu_floatbeam.model.target import OrientationTarget
    from exu_floatbeam.variant_choices import ON_OFF_FIELDS, VARIANT_FIELDS

    families = {"deformation": Deformation, "head_feedback": HeadFeedback, "shape_feedback": ShapeFeedback,
                "basis": BasisFamily, "elastic": ElasticLaw, "orientation_target": OrientationTarget}
    assert set(SUPPORTED_VARIANTS) == set(COMPILED_VARIANTS) == set(VARIANT_FIELDS) == \
        set(families) | set(ON_OFF_FIELDS)
    for field, family in families.items():
        names = _own_names(family)
        assert names, field
        missing = set(names) - set(SUPPORTED_VARIANTS[field])
        assert not missing, f"{field}: {sorted(missing)} are not declared in galerkin.SUPPORTED_VARIANTS"
    for field in ON_OFF_FIELDS:
        assert set(SUPPORTED_VARIANTS[field]) <= {"off", "on"} and set(COMPILED_VARIANTS[field]) <= {"off", "on"}
    for field, choices in COMPILED_VARIANTS.items():
        assert set(choices) <= set(SUPPORTED_VARIANTS[field]), field


def test_the_declarations_are_the_engines_knowledge():
    """The kernels' kind codes and the standalone solver's adapters are keyed by the declared names."""
    from exu_floatbeam.galerkin.deformation_rows import DEFORMATION_ADAPTERS
    from exu_floatbeam.kernels import packing

    assert tuple(DEFORMATION_ADAPTERS) == SUPPORTED_VARIANTS["deformation"]
    assert set(packing.DEFORMATION_KINDS) == set(COMPILED_VARIANTS["deformation"])
    assert set(packing.HEAD_KINDS) == set(COMPILED_VARIANTS["head_feedback"])
    assert set(packing.SHAPE_KINDS) == set(COMPILED_VARIANTS["shape_feedback"])
    assert set(packing.EXACT_STRAIN) == set(COMPILED_VARIANTS["elastic"])
    assert set(packing.TARGET_KINDS) == set(COMPILED_VARIANTS["orientation_target"])


@pytest.mark.parametrize("change,reason", [
    (dict(deformation="dynamic", contact=fb.Contact(stiffness=1e3), initial_head_offset=(0.0, 0.3),
          substrate=fb.SplineCurve(np.column_stack([np.linspace(0, 6, 13), 0.3 * np.sin(np.linspace(0, 6, 13))]))),
     "the contact substrate SplineCurve"),
    (dict(substrate=fb.SplineCurve(np.column_stack([np.linspace(0, 6, 13), 0.3 * np.sin(np.linspace(0, 6, 13))]))),
     "the substrate SplineCurve"),
])
def test_what_the_declaration_leaves_out_runs_on_numpy(change, reason):
    sc = fb.paper_scenario(t_end=1.0, **change)
    model = GalerkinModel(sc)
    assert model.backend == "numpy" and unsupported(model.model) == reason
    with pytest.raises(ParameterError, match=f"backend='compiled' does not cover {reason}"):
        GalerkinModel(sc, options=GalerkinOptions(backend="compiled"))


def test_an_undeclared_deformation_is_refused_by_name():
    from exu_floatbeam.model.deformation import Dynamic

    class _Mine(Dynamic):
        name = "mine_compiled_test"
        listed = False           # not registered: the other tests see the package's names only

    with pytest.raises(ParameterError, match=r"does not run the user-defined deformation _Mine"):
        GalerkinModel(fb.paper_scenario(deformation=_Mine(), t_end=1.0))


def _writeable_copy(packed):
    """``packed`` with every array a fresh writeable copy (as a model built outside the body cache has)."""
    return type(packed)(*(v.copy() if isinstance(v, np.ndarray) else
                          _writeable_copy(v) if hasattr(v, "_fields") else v for v in packed))


def test_models_from_writeable_and_cached_arrays_share_one_numba_type():
    # numba types read-only and writeable arrays apart: without one canonical form every user basis (or a test's
    # modified array) would compile all the kernels again (minutes on two cores)
    from numba import typeof
    model = GalerkinModel(fb.paper_scenario(deformation="dynamic", t_end=1.0))
    packed = model.compiled.packed
    fresh = type(model.compiled)(_writeable_copy(packed), model.compiled.n_state)
    assert typeof(fresh.packed) == typeof(packed)
    assert all(not v.flags.writeable for v in fresh.packed.body if isinstance(v, np.ndarray))
    assert _writeable_copy(packed).body.h0.flags.writeable          # the copy was writeable before packing
