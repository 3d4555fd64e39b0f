"""The standalone engine of the spatial model: the planar model as its special case, the compiled kernel as the
numpy reference, the scenario and the solution files, the elastic laws."""
import json

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.errors import ParameterError, SolutionFileError
from exu_floatbeam.galerkin.engine import GalerkinModel, GalerkinOptions
from exu_floatbeam.galerkin.spatial_engine import SpatialGalerkinModel, simulate_spatial
from exu_floatbeam.kernels.space_curves import space_curve_spec, space_frame_at, space_project_many
from exu_floatbeam.model.elastic import ExactStrainForce
from exu_floatbeam.model.spatial_beam import SpatialBeamParameters
from exu_floatbeam.model.spatial_body import make_spatial_body
from exu_floatbeam.model.spatial_elastic import SpatialExactStrainForce
from exu_floatbeam.spatial_results import SpatialSolution
from exu_floatbeam.spatial_scenario import SpatialScenario, scenario_from_dict, spatial_from_planar, spatial_scenario
from exu_floatbeam.substrate import CircularArc, PaperPath
from exu_floatbeam.substrate.space_curves import EmbeddedPlanarCurve, Helix, SpaceLine

PLANAR_CASES = {
    "paper's controller": {},
    "section head, nodal springs, exact strains, gap and offsets": dict(
        head_feedback="section", shape_feedback="nodal", elastic="exact_strain", gap=(0.01, 0.02),
        initial_head_offset=(0.01, 0.02), initial_angle_offset=0.03),
}


def _lift(planar_state, m_planar, model):
    """A planar state (zeta, zeta_dot) as the spatial state (rotation about e3)."""
    zeta, zeta_dot = planar_state[:3 + m_planar], planar_state[3 + m_planar:]
    m = model.m
    y = np.zeros(model.n_state)
    y[:2], y[3:7], y[7:7 + m_planar] = zeta[:2], [np.cos(zeta[2] / 2), 0, 0, np.sin(zeta[2] / 2)], zeta[3:]
    y[7 + m:9 + m], y[12 + m], y[13 + m:13 + m + m_planar] = zeta_dot[:2], zeta_dot[2], zeta_dot[3:]
    return y


@pytest.mark.parametrize("case", PLANAR_CASES)
def test_on_a_planar_curve_the_spatial_model_is_the_planar_one(case):
    planar = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=5.0, output_step=0.5, rtol=1e-12, atol=1e-14,
                               **PLANAR_CASES[case])
    # a second plane and torsion unlike the first: nothing of them may leak into the planar motion
    spatial = spatial_from_planar(planar, second_moment_3=2 * planar.beam.second_moment,
                                  torsion_constant=0.5 * planar.beam.second_moment, roll_gain_scale=0.7)
    p_model, s_model = GalerkinModel(planar), SpatialGalerkinModel(spatial)
    rng = np.random.default_rng(0)
    zeta, zeta_dot = p_model.model.initial_coordinates()
    m2 = len(zeta) - 3
    y_planar = np.concatenate([zeta + 0.05 * rng.normal(size=len(zeta)), 0.2 * rng.normal(size=len(zeta))])
    rate_p, rate_s = p_model.rhs(2.3, y_planar), s_model.rhs(2.3, _lift(y_planar, m2, s_model))
    m = s_model.m
    acc_p, acc_s = rate_p[3 + m2:], rate_s[7 + m:]
    scale = np.abs(acc_p).max()
    assert np.allclose(acc_s[[0, 1, 5]], acc_p[:3], atol=1e-13 * scale)
    assert np.allclose(acc_s[6:6 + m2], acc_p[3:], atol=1e-13 * scale)
    assert np.allclose(acc_s[[2, 3, 4]], 0.0, atol=1e-13 * scale) and np.allclose(acc_s[6 + m2:], 0.0,
                                                                                  atol=1e-13 * scale)
    a, b = fb.simulate(planar), simulate_spatial(spatial)
    assert np.abs(a.head - b.head[:, :2]).max() < 1e-10 and np.abs(b.head[:, 2]).max() < 1e-14
    assert np.abs(a.modal - b.modal[:, :m2]).max() < 1e-10 and np.abs(b.modal[:, m2:]).max() < 1e-14
    assert np.abs(a.tracking_error[:, 0] - b.position_error[:, 0]).max() < 1e-10
    assert np.abs(a.tracking_error[:, 1] - b.position_error[:, 1]).max() < 1e-10
    assert np.abs(a.tracking_error[:, 2] - b.rotation_error[:, 2]).max() < 1e-10


VARIANTS = {
    "frame/modal": {},
    "section/modal, roll 0.3": dict(head_feedback="section", roll_gain_scale=0.3),
    "frame/nodal": dict(shape_feedback="nodal"),
    "section/nodal/exact strains": dict(elastic="exact_strain", head_feedback="section", shape_feedback="nodal"),
    "krylov with a gap, roll 1": dict(gap=(0.01, 0.02, -0.03), basis="krylov", roll_gain_scale=1.0),
    "line": dict(substrate=SpaceLine(start=(0, 0, 0), end=(3, 1, 2), twist_rate=0.2)),
    "planar arc": dict(substrate=EmbeddedPlanarCurve(curve=CircularArc(center=(0, 5), radius=5.0,
                                                                     start_angle=-np.pi / 2, sweep=np.pi))),
}


@pytest.mark.parametrize("case", VARIANTS)
def test_compiled_kernel_is_the_numpy_reference(case):
    model = SpatialGalerkinModel(spatial_scenario(**VARIANTS[case]))
    assert model.backend == "compiled"
    rng = np.random.default_rng(3)
    for t in (0.0, 3.7, 50.0):
        y = model.initial_state()
        m = model.m
        y[:3] += 0.05 * rng.normal(size=3)
        y[3:7] += 0.05 * rng.normal(size=4)
        y[7:7 + m] += 0.02 * rng.normal(size=m)
        y[7 + m:] = 0.2 * rng.normal(size=6 + m)
        reference = model.reference_rhs(t, y)
        assert np.allclose(model.compiled.rhs(t, y), reference, rtol=0.0, atol=1e-13 * np.abs(reference).max())


@pytest.mark.parametrize("curve", (Helix(radius=2.0, pitch=3.0, turns=1.5, twist_rate=0.1),
                                   SpaceLine(start=(1, 0, 0), end=(0, 2, 3), normal=(1, 1, 0), twist_rate=-0.3),
                                   EmbeddedPlanarCurve(curve=PaperPath())), ids=("helix", "line", "paper path"))
def test_compiled_curves_are_the_numpy_curves(curve):
    spec = space_curve_spec(curve)
    rng = np.random.default_rng(4)
    s = rng.uniform(curve.s_start - 1.0, curve.s_end + 1.0, 40)
    points = curve.position(s) + 0.3 * rng.normal(size=(40, 3))
    out = np.empty((40, 4))
    space_project_many(spec.kind, spec.parameters, points, out)
    s_bar, feet = curve.project(points)
    assert np.allclose(out[:, 0], s_bar, atol=1e-9) and np.allclose(out[:, 1:], feet, atol=1e-9)
    frame = np.empty(18)
    for value in s:
        space_frame_at(spec.kind, spec.parameters, float(value), frame)
        f = curve.frame(value)
        assert np.allclose(frame[:3], f.position, atol=1e-12) and np.allclose(frame[3:6], f.derivative, atol=1e-12)
        assert np.allclose(frame[6:15].reshape(3, 3), f.rotation, atol=1e-12)
        assert np.allclose(frame[15:], f.angular_rate, atol=1e-12)


def test_compiled_and_numpy_runs_agree_on_the_helix():
    sc = spatial_scenario(t_end=3.0, output_step=0.5, rtol=1e-10, atol=1e-12)
    a = simulate_spatial(sc)
    b = simulate_spatial(sc, options=GalerkinOptions(backend="numpy"))
    assert a.info.details["backend"] == "compiled" and b.info.details["backend"] == "numpy"
    assert np.abs(a.head - b.head).max() < 1e-9 and np.abs(a.modal - b.modal).max() < 1e-8
    # the body starts straight along the target frame and the head tracks the helix closely
    assert np.abs(a.position_error[0]).max() == 0.0 and np.abs(a.position_error).max() < 0.05


def test_spatial_elastic_laws():
    beam = SpatialBeamParameters.nondimensional(alpha1=3.12, alpha2=1 / 300, alpha3=1 / 200, torsional_stiffness=0.004)
    body = make_spatial_body(beam, 2)
    law = SpatialExactStrainForce(body)
    rng = np.random.default_rng(2)
    q = 0.1 * rng.normal(size=body.n_elastic)
    h = 1e-6
    gradient = np.array([(law.energy(q + h * e) - law.energy(q - h * e)) / (2 * h) for e in np.eye(len(q))])
    assert np.allclose(law.force(q), -gradient, atol=1e-7 * np.abs(gradient).max())
    hessian = np.array([(law.force(h * e) - law.force(-h * e)) / (2 * h) for e in np.eye(len(q))])
    assert np.allclose(-hessian, body.stiffness, atol=1e-6 * np.abs(body.stiffness).max())     # linearization = Kbar
    planar = ExactStrainForce(fb.model.body.make_body(beam.planar, 2))
    q_planar = 0.1 * rng.normal(size=6)
    q_space = np.zeros(body.n_elastic)
    q_space[body.layout.planar] = q_planar
    assert np.allclose(law.force(q_space)[body.layout.planar], planar.force(q_planar), atol=1e-14)
    assert law.energy(q_space) == pytest.approx(planar.energy(q_planar), rel=1e-14)


def test_the_scenario_round_trips_and_refuses_what_the_model_lacks():
    sc = spatial_scenario(head_feedback="section", basis="krylov", gap=(0.0, 0.01, 0.02), roll_gain_scale=0.4)
    text = json.dumps(sc.to_dict())
    again = scenario_from_dict(json.loads(text))
    assert isinstance(again, SpatialScenario) and again.to_dict() == sc.to_dict()
    assert isinstance(scenario_from_dict(fb.paper_scenario().to_dict()), fb.Scenario)
    with pytest.raises(ParameterError, match="deformation='dynamic'"):
        spatial_scenario(deformation="quasi_static")
    with pytest.raises(ParameterError, match="roll_gain_scale must be 'inertia'"):
        spatial_scenario(roll_gain_scale="big")
    with pytest.raises(ParameterError, match="planar Basis object"):
        spatial_scenario(basis=fb.modal_basis(fb.paper_beam(), 1))
    with pytest.raises(ParameterError, match="gap must be 3 finite values"):
        spatial_scenario(gap=(0.0, 0.1))
    with pytest.raises(ParameterError, match="unknown fields"):
        spatial_scenario(speeed=1.0)
    with pytest.raises(ParameterError, match="orientation_target"):
        spatial_from_planar(fb.conforming_scenario(deformation="dynamic"))


def test_the_solution_file_round_trips(tmp_path):
    sol = simulate_spatial(spatial_scenario(t_end=2.0))
    path = sol.save(tmp_path / "helix.npz")
    again = SpatialSolution.load(path)
    for name in ("t", "head", "orientation", "position_error", "rotation_error", "modal", "velocity"):
        assert np.array_equal(getattr(again, name), getattr(sol, name))
    assert again.scenario.to_dict() == sol.scenario.to_dict() and again.info.engine == "galerkin"
    assert sol.tracking_error.shape == (len(sol.t), 3)
    axis = sol.centerline(0.0)
    head, rotation = sol.scenario.initial_placement()
    assert np.allclose(axis, head + np.outer(np.linspace(0, 1, 101) - 1.0, rotation[:, 0]), atol=1e-14)
    planar = fb.simulate(fb.paper_scenario(t_end=1.0))
    planar_path = planar.save(tmp_path / "planar.npz")
    with pytest.raises(SolutionFileError, match="holds a planar Solution"):
        SpatialSolution.load(planar_path)
