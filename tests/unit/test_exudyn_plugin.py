"""The Exudyn plug-in as a user's script sees it: items added to the user's mbs, bad input refused before
anything is added, pre-step functions chained, step budgets, several bodies in one system."""
import exudyn as exu
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.exudyn_model import add_float_beam, add_path_following, integrate
from exu_floatbeam.exudyn_model import simulate as exudyn_simulate
from exu_floatbeam.galerkin import GalerkinModel


def test_two_bodies_in_one_system_do_not_interact():
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 1)
    t = np.linspace(0.0, 2.0, 5)
    free = dict(position=(0.0, 3.0), angle=np.pi / 2, angular_velocity=0.2, modal_coordinates=[0.0, 1e-3, 1e-3])
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    a = add_float_beam(mbs, beam, basis, position=(0.0, 0.0), angle=0.0, velocity=(0.1, 0.0))
    b = add_float_beam(mbs, beam, basis, **free)
    add_path_following(mbs, a, fb.StraightLine((0.0, 0.0), (10.0, 0.0)), fb.ControlGains(), 0.05)
    mbs.Assemble()
    together = integrate(mbs, b, t, tolerance=1e-11)
    assert a.coordinates(mbs)[0][0] > 0.1  # the controlled body moved along the line
    SC_alone = exu.SystemContainer()  # keep the container alive while its system is used
    mbs_alone = SC_alone.AddSystem()
    alone_items = add_float_beam(mbs_alone, beam, basis, **free)
    mbs_alone.Assemble()
    alone = integrate(mbs_alone, alone_items, t, tolerance=1e-11)
    np.testing.assert_allclose(together, alone, rtol=0, atol=1e-9)


def test_free_free_eigenvalues_are_the_analytic_frequencies():
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 5)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    add_float_beam(mbs, beam, basis)
    mbs.Assemble()
    ev, _ = mbs.ComputeODE2Eigenvalues()
    omega = np.sqrt(np.abs(np.asarray(ev)))
    for target in np.concatenate([basis.axial_frequencies, basis.bending_frequencies]):
        assert np.min(np.abs(omega / target - 1.0)) <= 1e-6, target


def test_bad_input():
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 1)
    with pytest.raises(fb.ParameterError, match="mbs must be an exudyn MainSystem"):
        add_float_beam(object(), beam, basis)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    other = fb.modal_basis(fb.BeamParameters.nondimensional(alpha1=2.0, alpha2=0.01), 1)
    with pytest.raises(fb.ParameterError, match="basis was built for alpha1=2.0"):
        add_float_beam(mbs, beam, other)
    with pytest.raises(fb.ParameterError, match="modal_coordinates must be 3 finite values"):
        add_float_beam(mbs, beam, basis, modal_coordinates=[0.0, 1.0])
    items = add_float_beam(mbs, beam, basis)
    with pytest.raises(fb.ParameterError, match="head_feedback must be one of"):
        add_path_following(mbs, items, fb.PaperPath(), fb.ControlGains(), 0.03, head_feedback="tail")
    with pytest.raises(fb.ParameterError, match="items must be a FloatBeamItems"):
        add_path_following(mbs, "items", fb.PaperPath(), fb.ControlGains(), 0.03)
    with pytest.raises(fb.ParameterError, match="supports deformation='dynamic' only"):
        fb.simulate(fb.paper_scenario(), "exudyn")
    with pytest.raises(fb.ParameterError, match="engine must be one of"):
        fb.simulate(fb.paper_scenario(), "ansys")
    with pytest.raises(fb.ParameterError,
                       match="solver must be one of 'auto', 'DOPRI5', 'ODE23', 'GeneralizedAlpha', got 'RK4'"):
        exudyn_simulate(fb.paper_scenario(deformation="dynamic", t_end=1.0), solver="RK4")


def test_closest_points_step_detects_an_unhooked_pre_step_function():
    """A pre-step function set after add_path_following replaces the refresh: an error, not stale loads."""
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=(0.0, 0.0), angle=0.0)
    add_path_following(mbs, items, fb.StraightLine((0.0, 0.0), (50.0, 0.0)), fb.ControlGains(), 0.05,
                       closest_points="step")
    mbs.SetPreStepUserFunction(lambda mbs_, t: True)
    mbs.Assemble()
    with pytest.raises(fb.SolverError, match="not refreshed for 20000 force evaluations"):
        integrate(mbs, items, np.linspace(0.0, 600.0, 3))


def test_closest_points_step_chains_the_users_pre_step_function():
    calls = []
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mbs.SetPreStepUserFunction(lambda mbs_, t: calls.append(t) or True)
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=(0.0, 0.0), angle=0.0)
    add_path_following(mbs, items, fb.StraightLine((0.0, 0.0), (5.0, 0.0)), fb.ControlGains(), 0.05,
                       closest_points="step")
    mbs.Assemble()
    integrate(mbs, items, np.linspace(0.0, 1.0, 3))
    assert len(calls) > 5
    with pytest.raises(fb.ParameterError, match="closest_points must be one of"):
        add_path_following(mbs, items, fb.PaperPath(), fb.ControlGains(), 0.03, closest_points="never")


def test_symbolic_head_loads_where_they_do_not_apply(tmp_path):
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1))
    gains, path = fb.ControlGains(), fb.PaperPath()
    with pytest.raises(fb.ParameterError, match="head_loads must be one of"):
        add_path_following(mbs, items, path, gains, 0.03, head_loads="fortran")
    with pytest.raises(fb.ParameterError, match=r"gap=\(0.0, 0.1\)"):
        add_path_following(mbs, items, path, gains, 0.03, gap=(0.0, 0.1), head_loads="symbolic")
    csv = tmp_path / "points.csv"
    csv.write_text("x,y\n0,0\n1,0.3\n2,0.1\n3,0.5\n")
    with pytest.raises(fb.ParameterError, match="SplineCurve has no closed form"):
        add_path_following(mbs, items, fb.SplineCurve.from_csv(csv), gains, 0.03, head_loads="symbolic")
    auto = add_path_following(mbs, items, path, gains, 0.03, head_feedback="section", gap=(0.0, 0.1))
    assert auto.head_loads == "python" and auto.loads and auto.head_connectors == ()


def test_a_collapsed_step_size_stops_with_the_time_reached():
    """A step budget per output interval turns a crawling run into a SolverError (and restores the pre-step)."""
    calls = []
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    mbs.SetPreStepUserFunction(lambda mbs_, t: calls.append(t) or True)
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), angular_velocity=0.5)
    mbs.Assemble()
    with pytest.raises(fb.SolverError, match=r"more than 5 steps in the output interval ending at t = 1 .*stopped at"):
        integrate(mbs, items, np.linspace(0.0, 2.0, 3), tolerance=1e-12, max_steps_per_interval=5)
    assert 0 < len(calls) <= 5          # the user's pre-step function ran, chained
    assert callable(mbs.GetPreStepUserFunction(asDict=True)["function"])   # and is back in place
    with pytest.raises(fb.ParameterError, match="max_steps_per_interval must be"):
        integrate(mbs, items, np.linspace(0.0, 2.0, 3), max_steps_per_interval=0)


def test_coordinates_and_rates_passing_minus_one_at_tight_tolerance_run():
    """Exudyn 1.13.6 scales each error by atol + rtol max(y_new, y_old) with signed values, which vanishes where a
    coordinate passes -atol/rtol (-1.0 for equal tolerances): the step size collapsed there. The engine uses the
    absolute tolerance only, so angle, position and rate all pass through -1.0 at 1e-12 and match the free motion."""
    beam = fb.paper_beam()

    def run(position, angle, velocity, rate, solver):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=position, angle=angle,
                               velocity=velocity, angular_velocity=rate)
        mbs.Assemble()
        return integrate(mbs, items, np.linspace(0.0, 20.0, 41), tolerance=1e-12, solver=solver,
                         max_steps_per_interval=2_000)

    t = np.linspace(0.0, 20.0, 41)
    free = fb.Scenario(gains=fb.ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0,
                                             angular_velocity_gain=0.0, shape_gain=0.0),
                       deformation="dynamic", rtol=1e-12, atol=1e-13)
    model = GalerkinModel(free)
    y0 = np.zeros(2 * model.n_coordinates)
    y0[[0, 1, 2]], y0[[6, 7, 8]] = (-0.9, 0.5, -0.99), (-0.01, -1.0, -1e-3)
    reference = model.integrate(y0, t)
    for solver in ("DOPRI5", "ODE23"):
        # the angle from -0.99 through -1.0; x from -0.9 through -1.0; the head moving at -1.0 per unit time
        states = run((-0.9, 0.5), -0.99, (-0.01, -1.0), -1e-3, solver)
        assert states[:, 2].min() < -1.0 < states[:, 2].max()
        assert states[:, 0].min() < -1.0 < states[:, 0].max() and states[:, 1].min() < -1.0
        # 1e-12 per step (absolute): after the ~1e4 steps of ODE23 the modal rates (5e-8) are off by 1e-9
        np.testing.assert_allclose(states, reference, rtol=0.0, atol=3e-9)


def _counts(mbs):
    data = mbs.systemData
    return data.NumberOfNodes(), data.NumberOfObjects(), data.NumberOfMarkers(), data.NumberOfLoads()


def test_path_following_is_added_once_per_body_and_to_its_own_mbs():
    beam = fb.paper_beam()
    basis = fb.modal_basis(beam, 1)
    SC = exu.SystemContainer()
    mbs, other = SC.AddSystem(), SC.AddSystem()
    items = add_float_beam(mbs, beam, basis)
    path, gains = fb.PaperPath(), fb.ControlGains()
    before = _counts(other)
    with pytest.raises(fb.ParameterError, match="items belong to another MainSystem"):
        add_path_following(other, items, path, gains, 0.03)
    assert _counts(other) == before
    add_path_following(mbs, items, path, gains, 0.03)
    before = _counts(mbs)
    with pytest.raises(fb.ParameterError, match="already has path following"):
        add_path_following(mbs, items, path, gains, 0.03, head_loads="python")
    assert _counts(mbs) == before               # refused before anything was added
    with pytest.raises(fb.ParameterTypeError, match="substrate must be a substrate Curve .* got str"):
        add_path_following(mbs, add_float_beam(mbs, beam, basis), "paper", gains, 0.03)


def test_bad_float_beam_input_adds_nothing():
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    before = _counts(mbs)
    for kwargs, match in [(dict(position=(0.0,)), "position must be a pair"),
                          (dict(angle=float("nan")), "angle must be finite"),
                          (dict(modal_velocities=np.ones(4)), "modal_velocities must be 3 finite values"),
                          (dict(elastic="plastic"), "elastic must be one of 'linear'")]:
        with pytest.raises(fb.ParameterError, match=match):
            add_float_beam(mbs, beam, fb.modal_basis(beam, 1), **kwargs)
    assert _counts(mbs) == before


def test_symbolic_head_loads_are_recorded_even_with_recording_switched_off():
    """exu.symbolic.SetRecording(False) before add_path_following once left the symbolic loads silently empty."""
    sc = fb.paper_scenario(deformation="dynamic", t_end=4.0, initial_head_offset=(0.0, 0.1))
    python = exudyn_simulate(sc, head_loads="python", tolerance=1e-10)
    exu.symbolic.SetRecording(False)
    try:
        symbolic = exudyn_simulate(sc, head_loads="symbolic", tolerance=1e-10)
        assert exu.symbolic.GetRecording() is False      # the user's setting is restored
    finally:
        exu.symbolic.SetRecording(True)
    assert fb.agreement(python, symbolic).head < 1e-12


def test_force_composer_sums_contributions_and_refuses_a_second_of_a_kind():
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1))

    def push(t, q, q_t, out):
        out[0] += 1.0

    items.forces.add("push", push)
    items.forces.add("second push", push)
    with pytest.raises(fb.ParameterError, match="already has a push contribution"):
        items.forces.add("push", push)
    assert items.forces.names() == ("push", "second push")
    mbs.Assemble()
    states = integrate(mbs, items, np.linspace(0.0, 1.0, 3), tolerance=1e-12)
    # a constant force 2 on a body of unit mass: x = t^2 (the frame origin is the head; no rotation)
    np.testing.assert_allclose(states[:, 0], np.linspace(0.0, 1.0, 3) ** 2, atol=1e-9)


def test_an_error_in_a_user_function_is_reported_with_its_own_message():
    beam = fb.paper_beam()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1))

    def broken(t, q, q_t, out):
        if t > 0.3:
            raise ValueError("the sensor read a negative mass")

    items.forces.add("broken", broken)
    mbs.Assemble()
    with pytest.raises(fb.SolverError, match=r"failed at t = 0\.\d+ \(of 1\) in a user function: ValueError: the "
                                             r"sensor read a negative mass$"):
        integrate(mbs, items, np.linspace(0.0, 1.0, 3))


def test_diverging_stiff_gains_stop_at_once_with_a_clear_error():
    stiff = fb.ControlGains(position_gain=1e8, velocity_gain=1e8, angle_gain=1e8, angular_velocity_gain=1e8)
    with pytest.raises(fb.SolverError, match="the motion diverged|collapsed|minimum step size"):
        exudyn_simulate(fb.paper_scenario(gains=stiff, deformation="dynamic", t_end=5.0))
