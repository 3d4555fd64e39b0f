"""Physics of the standalone Galerkin solver: conservation, invariance, modal frequency, rigid limit."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from exu_floatbeam import (
    BeamParameters,
    ControlGains,
    PaperPath,
    ParameterError,
    Scenario,
    SolverError,
    SplineCurve,
    paper_scenario,
)
from exu_floatbeam.galerkin import GalerkinModel, GalerkinOptions, simulate

NO_LOADS = ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0, angular_velocity_gain=0.0, shape_gain=0.0)
BEAM = BeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 400.0)


def free_model(n=2, **kw):
    sc = Scenario(beam=BEAM, gains=NO_LOADS, n_modes=n, deformation="dynamic", rtol=1e-10, atol=1e-12, **kw)
    return GalerkinModel(sc)


def excited_state(model, origin=(0.0, 0.0)):
    """Translation, spin and all modes excited (amplitudes of a few 1e-3)."""
    nc = model.n_coordinates
    zeta = np.zeros(nc)
    zeta[:3] = [origin[0] + 0.3, origin[1] - 0.2, 0.4]
    zeta_dot = np.zeros(nc)
    zeta_dot[:3] = [0.05, -0.02, 0.3]
    rng = np.random.default_rng(3)
    zeta[3:] = 3e-3 * rng.standard_normal(nc - 3)
    zeta_dot[3:] = 3e-3 * rng.standard_normal(nc - 3)
    return np.concatenate([zeta, zeta_dot])


@pytest.fixture(scope="module")
def free_run():
    model = free_model()
    t = np.linspace(0.0, 100.0, 201)
    return model, t, model.integrate(excited_state(model), t)


def test_energy_conserved_without_loads(free_run):
    model, t, y = free_run
    energy = np.array([model.energy(s) for s in y])
    assert np.max(np.abs(energy - energy[0])) / energy[0] <= 1e-7


def test_momenta_conserved_without_loads(free_run):
    model, t, y = free_run
    nc, body = model.n_coordinates, model.body
    p = np.array([body.linear_momentum(s[:nc], s[nc:]) for s in y])
    ell = np.array([body.angular_momentum(s[:nc], s[nc:]) for s in y])
    assert np.max(np.linalg.norm(p - p[0], axis=1)) / np.linalg.norm(p[0]) <= 1e-7
    assert np.max(np.abs(ell - ell[0])) / abs(ell[0]) <= 1e-7
    # and the motion is not trivial: the body turned and the modes exchanged energy
    assert abs(y[-1, 2] - y[0, 2]) > 10.0


def test_free_motion_independent_of_global_origin(free_run):
    model, t, y = free_run
    shifted = model.integrate(excited_state(model, origin=(100.0, -50.0)), t)
    moved = shifted.copy()
    moved[:, :2] -= [100.0, -50.0]
    np.testing.assert_allclose(moved, y, rtol=0, atol=1e-8)


def test_controlled_motion_independent_of_global_origin():
    s = np.linspace(0.0, 6.0, 25)
    points = np.column_stack([s, 0.4 * np.sin(0.8 * s)])
    offset = np.array([100.0, -50.0])
    runs = []
    for sub in (SplineCurve(points), SplineCurve(points + offset)):
        sc = paper_scenario(substrate=sub, n_modes=2, deformation="dynamic", t_end=20.0, output_step=1.0, speed=0.1,
                            rtol=1e-11, atol=1e-12, initial_head_offset=(0.05, 0.1), initial_angle_offset=0.1)
        runs.append(simulate(sc))
    a, b = runs
    np.testing.assert_allclose(b.head - offset, a.head, rtol=0, atol=1e-8)
    np.testing.assert_allclose(b.theta, a.theta, rtol=0, atol=1e-8)
    np.testing.assert_allclose(b.modal, a.modal, rtol=0, atol=1e-8)
    assert np.abs(a.modal).max() > 1e-4  # the shape feedback did deform the body


def zero_crossings(t, x):
    idx = np.nonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)[0]
    return t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])


@pytest.mark.parametrize("field", ["axial", "bending"])
def test_small_free_vibration_at_modal_frequency(field):
    model = free_model(n=1)
    basis = model.body.basis
    omega = basis.axial_frequencies[0] if field == "axial" else basis.bending_frequencies[0]
    y0 = np.zeros(2 * model.n_coordinates)
    if field == "axial":
        y0[3] = 1e-6
    else:
        y0[4] = y0[5] = 1e-6  # the mode is w = wbar b, psi = psibar c with b = c
    period = 2 * np.pi / omega
    t = np.linspace(0.0, 20 * period, 20 * 400 + 1)
    y = model.integrate(y0, t)
    crossings = zero_crossings(t, y[:, 3] if field == "axial" else y[:, 4])
    # zero crossings to O(dt^2) by linear interpolation: (2 pi / 400)^2 / 8 ~ 3e-5 of a
    # half period per crossing, but it cancels in the mean spacing of a pure cosine.
    measured = np.pi / np.mean(np.diff(crossings))
    assert measured == pytest.approx(omega, rel=1e-6)
    assert np.abs(y[:, :3] - y0[:3]).max() < 1e-12  # no rigid motion is excited


def rigid_reference(scenario, t_eval):
    """Rigid bar (mass 1, I_c = 1/12 + alpha2) under the head force (10a) and torque (10b), written anew."""
    g = scenario.gains
    v = scenario.speed
    a2 = scenario.beam.alpha2

    def path(s):  # the paper's path, eta = (s, 0.1 (s - 10)^2) up to s = 10, then straight
        if s <= 10.0:
            return np.array([s, 0.1 * (s - 10) ** 2]), np.array([1.0, 0.2 * (s - 10)]), np.array([0.0, 0.2])
        return np.array([s, 0.0]), np.array([1.0, 0.0]), np.zeros(2)

    def rhs(t, y):
        c, phi, c_dot, phi_dot = y[:2], y[2], y[3:5], y[5]
        e1 = np.array([np.cos(phi), np.sin(phi)])
        head = c + 0.5 * e1
        head_dot = c_dot + 0.5 * phi_dot * np.array([-np.sin(phi), np.cos(phi)])
        eta, d1, d2 = path(v * t)
        force = g.position_gain * (eta - head) + g.velocity_gain * (v * d1 - head_dot)
        angle = np.arctan2(d1[1], d1[0])
        rate = (d1[0] * d2[1] - d1[1] * d2[0]) / (d1 @ d1)
        torque = g.angle_gain * (angle - phi) + g.angular_velocity_gain * (v * rate - phi_dot)
        arm = 0.5 * e1
        moment = torque + arm[0] * force[1] - arm[1] * force[0]
        return np.concatenate([c_dot, [phi_dot], force, [moment / (1.0 / 12.0 + a2)]])

    phi0 = np.arctan(-2.0)
    c0 = np.array([0.0, 10.0]) - 0.5 * np.array([np.cos(phi0), np.sin(phi0)])
    sol = solve_ivp(rhs, (0, t_eval[-1]), np.concatenate([c0, [phi0], np.zeros(3)]), t_eval=t_eval,
                    method="DOP853", rtol=1e-11, atol=1e-12)
    c, phi = sol.y[:2].T, sol.y[2]
    return c + 0.5 * np.column_stack([np.cos(phi), np.sin(phi)]), phi


def test_zero_shape_gain_is_the_rigid_body_under_head_force_and_torque():
    sc = paper_scenario(gains=ControlGains(shape_gain=0.0), t_end=60.0, output_step=1.0, rtol=1e-11, atol=1e-12,
                        substrate=PaperPath())
    sol = simulate(sc)
    assert np.abs(sol.modal).max() == 0.0
    head, theta = rigid_reference(sc, sol.t)
    np.testing.assert_allclose(sol.head, head, rtol=0, atol=1e-8)
    np.testing.assert_allclose(sol.theta, theta, rtol=0, atol=1e-8)
    assert np.abs(sol.tracking_error).max() > 1e-4  # the head does lag the moving target


def test_solver_failure_names_the_time_reached(monkeypatch):
    from exu_floatbeam import SolverError
    sc = paper_scenario(t_end=10.0, output_step=1.0)
    model = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))   # the patch below is of the numpy objects
    real = model.loads.head_force_torque

    def blow_up(t, zeta, zeta_dot):
        force, torque = real(t, zeta, zeta_dot)
        return (force * np.nan, torque) if t > 2.5 else (force, torque)

    monkeypatch.setattr(model.loads, "head_force_torque", blow_up)
    with pytest.raises(SolverError, match=r"t = 2\.5"):
        model.integrate(model.initial_state(), np.linspace(0.0, 10.0, 11))


def test_quasi_static_refuses_physical_variants():
    from exu_floatbeam import ParameterError
    with pytest.raises(ParameterError, match="quasi_static.*supports only head_feedback='frame'"):
        GalerkinModel(paper_scenario(shape_feedback="nodal"))


def test_a_crawling_run_stops_with_the_time_reached_and_a_hint():
    from exu_floatbeam.galerkin import GalerkinOptions
    from exu_floatbeam.galerkin import simulate as galerkin_simulate
    stiff = ControlGains(position_gain=1e8, velocity_gain=1e8, angle_gain=1e8, angular_velocity_gain=1e8)
    with pytest.raises(SolverError, match=r"DOP853 took more than 2000 right-hand sides to advance by one output "
                                          r"step \(0.5\) and was stopped at t = .* use an implicit integrator"):
        galerkin_simulate(paper_scenario(gains=stiff, deformation="dynamic", t_end=5.0),
                          options=GalerkinOptions(max_evaluations_per_interval=2000))
    with pytest.raises(ParameterError, match="max_evaluations_per_interval must be >= 1, got 0"):
        GalerkinOptions(max_evaluations_per_interval=0)
