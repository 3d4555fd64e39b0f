"""The Exudyn FFRF model and the standalone solver solve the same discrete model.

Both integrate with tight tolerances (Exudyn DOPRI5 at 1e-11, scipy DOP853 at
rtol 1e-11), so they must agree far below the issue's bounds (head and angle
1e-6, modal coordinates 1e-5 of their peak); shortened runs here, the full
t in [0, 500] runs are in validation/exudyn_crosscheck.py.
"""

import exudyn as exu
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement
from exu_floatbeam.exudyn_model import add_float_beam, integrate
from exu_floatbeam.exudyn_model import simulate as exudyn_simulate
from exu_floatbeam.galerkin import GalerkinModel

TIGHT = dict(rtol=1e-11, atol=1e-12)


def both(scenario, tolerance=1e-11):
    # exact closest points at every stage (the standalone solver's model, not the engine's C++-side default) and
    # the explicit DOPRI5 at a tight tolerance (not the second-order implicit default of the stiff section variant)
    return fb.simulate(scenario, "galerkin"), exudyn_simulate(scenario, tolerance=tolerance, closest_points="stage",
                                                              solver="DOPRI5")


@pytest.mark.parametrize("kwargs", [
    dict(n_modes=1),
    dict(n_modes=3, t_end=10.0),
    dict(n_modes=1, initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3),
    dict(n_modes=2, shape_feedback="nodal", initial_head_offset=(0.0, 0.05)),
])
def test_paper_scenario_variants_agree(kwargs):
    args = dict(deformation="dynamic", t_end=20.0, output_step=0.5) | TIGHT | kwargs
    a, b = both(fb.paper_scenario(**args))
    agree = agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    assert np.abs(a.modal).max() > 1e-5  # the feedback did deform the body


@pytest.mark.parametrize("kwargs", [
    dict(n_modes=2, shape_feedback="modal", initial_head_offset=(0.0, 0.05), initial_angle_offset=0.05),
    dict(n_modes=1, shape_feedback="nodal", initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3),
])
def test_section_head_feedback_agrees(kwargs):
    # the section PD makes the system stiff (a real pole near -1e4): explicit DOPRI5 needs ~1e-4 steps,
    # hence the short run; the standalone side switches to Radau
    args = dict(deformation="dynamic", t_end=1.0, output_step=0.25, head_feedback="section") | TIGHT | kwargs
    a, b = both(fb.paper_scenario(**args), tolerance=1e-9)
    agree = agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    assert np.abs(a.modal).max() > 1e-5  # the feedback did deform the body


def test_free_spin_with_modal_excitation_agrees():
    beam = fb.BeamParameters.nondimensional(alpha1=3.12, alpha2=1 / 400)
    n = 2
    basis = fb.modal_basis(beam, n)
    rng = np.random.default_rng(5)
    q0, q0_t = 2e-3 * rng.standard_normal(3 * n), 2e-3 * rng.standard_normal(3 * n)
    t = np.linspace(0.0, 10.0, 21)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, basis, position=(0.3, -0.2), angle=0.4, velocity=(0.05, -0.02),
                           angular_velocity=0.8, modal_coordinates=q0, modal_velocities=q0_t)
    mbs.Assemble()
    ex = integrate(mbs, items, t, tolerance=1e-12)
    no_gains = fb.ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0, angular_velocity_gain=0.0,
                               shape_gain=0.0)
    model = GalerkinModel(fb.Scenario(beam=beam, gains=no_gains, n_modes=n, deformation="dynamic",
                                      **TIGHT))
    y0 = np.concatenate([[0.3, -0.2, 0.4], q0, [0.05, -0.02, 0.8], q0_t])
    ref = model.integrate(y0, t)
    np.testing.assert_allclose(ex, ref, rtol=0, atol=1e-9)
    assert abs(ref[-1, 2] - ref[0, 2]) > 5.0


def test_closest_points_once_per_step_is_a_small_approximation():
    # the tangent-line update within a step errs by O(curvature (speed h)^2): measured 1e-7 in the head and
    # 1.5e-5 of the modal peaks for the nodal springs from a perturbed start at tolerance 1e-10 (2e-6 from
    # the paper start at 1e-11) -- inside the head/angle cross-check bounds, at the modal one
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=15.0, shape_feedback="nodal",
                           initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3)
    exact = exudyn_simulate(sc, tolerance=1e-10, closest_points="stage")
    cheap = exudyn_simulate(sc, tolerance=1e-10, closest_points="step")
    agree = agreement(exact, cheap)
    assert agree.within(head=1e-6, theta=1e-6, modal=3e-5), agree
    assert agree.modal_absolute > 0.0  # it is an approximation, not the same computation


@pytest.mark.parametrize("shape", ["modal", "nodal"])
def test_engine_default_keeps_the_shape_feedback_on_the_cxx_side(shape):
    """closest_points="auto": the C++-side hold for both shape feedbacks, as accurate as the exact Python path."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=15.0, initial_head_offset=(0.0, 0.2),
                           initial_angle_offset=0.3, shape_feedback=shape)
    default = exudyn_simulate(sc, tolerance=1e-10)
    exact = exudyn_simulate(sc, tolerance=1e-10, closest_points="stage")
    assert default.info.details["closest_points"] == "hold" and exact.info.details["closest_points"] == "stage"
    assert default.info.details["hold_refreshes"] > 10
    agree = agreement(exact, default)
    # the hold's windows keep its expansion within hold_tolerance = 1e-7 of the exact forces: measured head 5e-13
    # (modal) and 1e-9 (nodal), modal coordinates 1.4e-6 (peak 7e-4) and 1.5e-7 (peak 1e-2) of their largest peak
    largest_peak = np.abs(exact.modal).max()
    assert agree.head < 1e-8 and agree.theta < 1e-8, agree
    assert 0.0 < agree.modal_absolute < 1e-5 * largest_peak, (agree, largest_peak)
    with pytest.raises(fb.ParameterError,
                       match="closest_points must be one of 'auto', 'hold', 'stage', 'step', got 'x'"):
        exudyn_simulate(sc.replace(t_end=0.5), closest_points="x")


@pytest.mark.parametrize("substrate, t_end", [
    (fb.PaperPath(s_end=3.0, kink=0.3, coefficient=0.4), 15.0),   # the target crosses the kink at t = 10
    (fb.StraightLine((0.0, 1.0), (6.0, -1.0)), 5.0),
    (fb.CircularArc((0.0, -3.0), 3.0, 1.2, 1.5), 5.0),
], ids=["paper-kink", "line", "arc"])
def test_symbolic_head_loads_equal_python_ones(substrate, t_end):
    """The C++ (symbolic) head force and torque are the Python ones: the same run to round-off."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=t_end, substrate=substrate,
                           initial_head_offset=(0.0, 0.1),
                           initial_angle_offset=0.1)
    python = exudyn_simulate(sc, tolerance=1e-10, head_loads="python")
    symbolic = exudyn_simulate(sc, tolerance=1e-10, head_loads="symbolic")
    assert (python.info.details["head_loads"], symbolic.info.details["head_loads"]) == ("python", "symbolic")
    agree = agreement(python, symbolic)
    assert agree.head <= 1e-12 and agree.theta <= 1e-12 and agree.modal_absolute <= 1e-12, agree
    assert np.abs(python.tracking_error[-1]).max() < np.abs(python.tracking_error[0]).max()  # it did steer


def test_ode23_solver_agrees():
    """The cheaper explicit solver (the stability-bound lever of bench/bench_exudyn.py) solves the same model."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=10.0, **TIGHT)
    a = fb.simulate(sc, "galerkin")
    b = exudyn_simulate(sc, tolerance=1e-11, solver="ODE23", closest_points="stage")
    assert b.info.method == "ODE23"
    agree = agreement(a, b)
    # third order: at 1e-11 the worst coordinate (a tiny axial amplitude) is off by 1.6e-4 of its peak, 5e-11 absolute
    assert agree.within(head=1e-7, theta=1e-7, modal=1e-3) and agree.modal_absolute <= 1e-9, agree
