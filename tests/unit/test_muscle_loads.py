"""The continuum snake's loads: muscle couples (MuscleTorques), the section-rotation damper, the friction's kinetic
dead zone, and the approximate Jacobian of the implicit loop."""
import math
from dataclasses import replace

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import ParameterError
from exu_floatbeam.discretization import build_body, scenario_loads
from exu_floatbeam.model.loads.body_forces import PlaneFrictionLaw, kinetic_weight, plane_friction_forces
from exu_floatbeam.model.loads.muscle import MuscleCouple, MuscleTorques, RotationDamping, spline_amplitude
from validation._lib.snake_case import ModelChoice, SnakeCase, package_scenario

COEFFICIENTS = (3.4e-3, 3.3e-3, 4.2e-3, 2.6e-3, 3.6e-3, 3.5e-3)


@pytest.fixture(scope="module")
def body():
    scenario = fb.paper_scenario(deformation="dynamic", n_modes=3, basis=fb.Attachment(points=(0.0, 1.0)),
                                 path_following=False)
    return build_body(scenario)


def test_the_amplitude_is_a_clamped_cubic_spline_through_its_end_coefficients():
    spline = spline_amplitude(COEFFICIENTS)
    assert spline(0.0) == pytest.approx(COEFFICIENTS[0], rel=1e-12)
    assert spline(1.0) == pytest.approx(COEFFICIENTS[-1], rel=1e-12)
    assert np.allclose(spline_amplitude((2.0,) * 6)(np.linspace(0, 1, 9)), 2.0, rtol=1e-12)   # partition of unity
    assert np.isnan(spline(1.5))                                                               # no extrapolation


def test_the_muscle_force_is_the_virtual_work_of_the_couple_field(body):
    """Q_q = int M(X, t) psibar'(X) dX, here by a fine midpoint rule on the law's own couple field."""
    law = MuscleTorques(coefficients=COEFFICIENTS, period=3.0, wave_number=2.0 * math.pi, phase=0.4, ramp_time=6.0)
    load = MuscleCouple(body, law)
    x = (np.arange(20000) + 0.5) / 20000
    rows = np.zeros((len(x), body.n_elastic))
    rows[:, body.layout.psi] = body.basis.psi(x, 1)
    for t in (0.7, 4.1, 9.3):
        expected = (law.couple(x, t) @ rows) / len(x)
        force = load.generalized_force(t, np.zeros(body.n_coordinates), np.zeros(body.n_coordinates))
        np.testing.assert_allclose(force[:3], 0.0, atol=0.0)               # internal: no net force or moment
        np.testing.assert_allclose(force[3:], expected, rtol=0, atol=1e-7 * np.abs(expected).max())


def test_the_muscles_ramp_up_linearly_over_the_ramp_time(body):
    law = MuscleTorques(coefficients=COEFFICIENTS, period=2.0, ramp_time=8.0)
    load = MuscleCouple(body, law)
    z = np.zeros(body.n_coordinates)
    full = law.angular_frequency * 4.0
    np.testing.assert_allclose(load.generalized_force(0.0, z, z), 0.0, atol=0.0)
    # at t = 4 (half the ramp, a whole number of periods) the wave is at its phase 0 and half strength
    half = load.generalized_force(4.0, z, z)
    np.testing.assert_allclose(half, 0.5 * (math.sin(full) * load.sin_force + math.cos(full) * load.cos_force),
                               rtol=1e-12, atol=1e-15)
    assert law.ramp(20.0) == 1.0 and MuscleTorques(period=3.0).ramp_time == 3.0


def test_a_rigid_spin_loses_power_at_the_damping_rate(body):
    """P = -zeta_dot . D zeta_dot = -alpha2 c int phi_dot^2 dX = -alpha2 c omega^2 for a rigid spin."""
    damper = RotationDamping(body, 7.45)
    spin = np.zeros(body.n_coordinates)
    spin[2] = 0.3
    power = spin @ damper.generalized_force(0.0, np.zeros_like(spin), spin)
    assert power == pytest.approx(-body.basis.alpha2 * 7.45 * 0.09, rel=1e-12)
    assert np.all(np.linalg.eigvalsh(damper.matrix) >= -1e-14 * np.abs(damper.matrix).max())
    translation = np.zeros(body.n_coordinates)
    translation[:2] = (1.0, -2.0)
    np.testing.assert_allclose(damper.generalized_force(0.0, translation, translation), 0.0, atol=0.0)


def test_the_dead_zone_scales_each_component_by_its_kinetic_weight():
    assert np.allclose(kinetic_weight([0.0, 0.5e-3, 1e-3, 1.5e-3, 2e-3, 5e-3], 1e-3), [0, 0, 0, 0.5, 1, 1])
    plain = PlaneFrictionLaw(forward=0.1, backward=0.15, lateral=0.2, regularization_velocity=1e-6)
    zone = PlaneFrictionLaw(forward=0.1, backward=0.15, lateral=0.2, regularization_velocity=1e-6,
                            slip_tolerance=1e-3)
    angles = np.zeros(3)
    velocities = np.array([[5e-3, 1.5e-3], [0.5e-3, 0.8e-3], [-3e-3, 4e-3]])
    a, b = plane_friction_forces(plain, np.ones(3), angles, velocities), \
        plane_friction_forces(zone, np.ones(3), angles, velocities)
    np.testing.assert_allclose(b[0], [a[0, 0], 0.5 * a[0, 1]], rtol=1e-12)     # sideways at 1.5 tol: half
    np.testing.assert_allclose(b[1], 0.0, atol=0.0)                              # below tol: no friction
    np.testing.assert_allclose(b[2], a[2], rtol=1e-12)                           # above 2 tol: the plain law


@pytest.mark.parametrize("kwargs, match", [
    (dict(coefficients=(1.0, 2.0)), "coefficients"), (dict(coefficients=(1, 2, "x", 4)), "coefficients"),
    (dict(coefficients=(1.0, 2.0, math.nan, 4.0)), "coefficients"), (dict(period=0.0), "period"),
    (dict(wave_number=math.inf), "wave_number"), (dict(ramp_time=-1.0), "ramp_time")])
def test_bad_muscle_parameters_are_named(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        MuscleTorques(**kwargs)


def test_bad_damping_and_slip_tolerance_are_named():
    with pytest.raises(ParameterError, match="slip_tolerance"):
        PlaneFrictionLaw(slip_tolerance=-1e-3)
    with pytest.raises(ParameterError, match="rotation_damping"):
        fb.paper_scenario(deformation="dynamic", rotation_damping=-1.0)
    with pytest.raises(ParameterError, match="muscle couples need deformation='dynamic'"):
        fb.paper_scenario(muscle_torques=MuscleTorques())


def test_a_snake_scenario_round_trips_and_builds_its_loads():
    scenario = fb.paper_scenario(deformation="dynamic", path_following=False, rotation_damping=2.0,
                                 muscle_torques={"coefficients": [1e-3, 2e-3, 1e-3, 2e-3], "period": 5.0},
                                 plane_friction={"forward": 0.1, "slip_tolerance": 1e-4})
    again = fb.Scenario.from_dict(scenario.to_dict())
    assert again.muscle_torques == scenario.muscle_torques and again.rotation_damping == 2.0
    assert again.plane_friction.slip_tolerance == 1e-4
    names = [load.name for load in scenario_loads(again, build_body(again))]
    assert names == ["plane friction", "muscle couples", "rotation damping"]
    assert again.variant_choices()["muscle_torques"] == "on"


def test_the_approximate_jacobian_tends_to_the_forward_difference_one_near_rest():
    """The terms it leaves out scale with the state: its error falls in proportion to the deformation."""
    from exu_floatbeam.galerkin import GalerkinModel
    from exu_floatbeam.galerkin.loop_shared import jacobian
    from exu_floatbeam.kernels.jacobian import approximate_jacobian, covers

    law = PlaneFrictionLaw(forward=0.1, backward=0.15, lateral=0.2, regularization_velocity=1e-4)
    scenario = fb.paper_scenario(deformation="dynamic", n_modes=3, basis=fb.Krylov(points=(0.0, 1.0)),
                                 elastic="exact_strain", path_following=False, plane_friction=law,
                                 modal_damping=0.01, rotation_damping=3.0, muscle_torques=MuscleTorques())
    model = GalerkinModel(scenario)
    packed = model.compiled.packed
    assert covers(packed) and not covers(GalerkinModel(fb.paper_scenario(deformation="dynamic")).compiled.packed)
    rng = np.random.default_rng(3)
    y0 = model.initial_state()
    nc = len(y0) // 2
    errors = []
    for scale in (1e-4, 1e-5):
        y = y0 + np.concatenate([scale * rng.standard_normal(nc), 1e-2 * rng.standard_normal(nc)])
        y[nc + 2] = 0.0                        # no spin: the gyroscopic terms it leaves out vanish
        approx, exact = np.empty((2 * nc, 2 * nc)), np.empty((2 * nc, 2 * nc))
        approximate_jacobian(packed, 1.0, y, approx)
        jacobian(packed, 1.0, y, model.compiled.rhs(1.0, y), exact)
        np.testing.assert_array_equal(approx[:nc], exact[:nc].round())        # [0, I]
        errors.append(np.abs(approx[nc:] - exact[nc:]).max() / np.abs(exact[nc:]).max())
    assert errors[1] < 0.05 and errors[1] < 0.3 * errors[0], errors


def test_the_exudyn_engine_runs_the_snake_loads_like_the_standalone_one():
    """Muscles, rotation damping and plane friction through Exudyn's generic forceUserFunction path."""
    pytest.importorskip("exudyn")
    case = SnakeCase(period=2.0)
    scenario = replace(package_scenario(case, ModelChoice(n_modes=2)), t_end=10.0, output_step=1.0, rtol=1e-6,
                       atol=1e-9)
    standalone, exudyn = fb.simulate(scenario), fb.simulate(scenario, engine="exudyn")
    assert exudyn.info.engine == "exudyn"
    peak = np.abs(standalone.modal).max()
    assert peak > 1e-4                                       # the muscles bend the body
    np.testing.assert_allclose(exudyn.modal, standalone.modal, rtol=0, atol=1e-5 * peak)
    np.testing.assert_allclose(exudyn.head, standalone.head, rtol=0, atol=1e-8)
