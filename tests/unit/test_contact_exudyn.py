"""Contact, gravity, modal damping and plane friction in the Exudyn plug-in: wiring, read-back, bad input."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.errors import ParameterError, SolverError
from exu_floatbeam.model.loads.contact import Contact

exu = pytest.importorskip("exudyn")
from exu_floatbeam.exudyn_model import (  # noqa: E402
    add_float_beam,
    add_gravity,
    add_plane_friction,
    add_substrate_contact,
    integrate,
    set_modal_damping,
)
from exu_floatbeam.exudyn_model.environment import strip_triangles  # noqa: E402

R, K = 0.05, 1e4
LINE = fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0))


def _robot(height=R - 1e-4, n=2):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    beam = fb.paper_beam()
    return sc, mbs, add_float_beam(mbs, beam, fb.modal_basis(beam, n), position=(0.0, height), angle=0.0)


def test_triangle_normals_point_to_the_bodys_side():
    vertices = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.5]])
    for sign in (1.0, -1.0):
        points, triangles = strip_triangles(vertices, sign)
        p = points[triangles]
        normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        assert np.all(sign * normals[:2, 1] > 0.0) and np.allclose(normals[:, 2], 0.0)


def test_resting_body_reads_back_its_contact_forces_per_station_and_in_total():
    sc, mbs, robot = _robot()
    add_gravity(mbs, robot, 1.0)
    contact = add_substrate_contact(mbs, robot, LINE, stiffness=K, radius=R, friction=0.3)
    mbs.Assemble()
    integrate(mbs, robot, np.array([0.0, 0.2]), tolerance=1e-12, max_step=0.01)
    state = contact.state(mbs)
    np.testing.assert_allclose(state.total_force, [0.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(state.normal_force, robot.body.weights, rtol=1e-8)
    # Exudyn's own generalized contact forces: the model law's on the same facets
    generalized = contact.generalized_forces(mbs)
    mine = contact.law.generalized_force(0.0, *robot.coordinates(mbs))
    np.testing.assert_allclose(generalized, mine, atol=1e-9)


def test_each_environment_load_is_added_once_and_checked():
    sc, mbs, robot = _robot()
    add_substrate_contact(mbs, robot, LINE, stiffness=K, radius=R)
    with pytest.raises(ParameterError, match="already has substrate contact"):
        add_substrate_contact(mbs, robot, LINE, stiffness=K, radius=R)
    add_gravity(mbs, robot, 1.0)
    with pytest.raises(ParameterError, match="already has gravity"):
        add_gravity(mbs, robot, 1.0)
    sc2, mbs2, robot2 = _robot()
    with pytest.raises(ParameterError, match="stiffness must be finite and > 0"):
        add_substrate_contact(mbs2, robot2, LINE, stiffness=-1.0)
    with pytest.raises(ParameterError, match="friction must be finite and >= 0"):
        add_substrate_contact(mbs2, robot2, LINE, friction=-0.2)
    with pytest.raises(ParameterError, match="segment_length must be <= the substrate's length"):
        add_substrate_contact(mbs2, robot2, LINE, segment_length=50.0)
    sc3, mbs3, robot3 = _robot(height=0.0)
    with pytest.raises(ParameterError, match="starts inside the substrate"):
        add_substrate_contact(mbs3, robot3, LINE, radius=R)
    with pytest.raises(ParameterError, match="gravity must be finite and >= 0"):
        add_gravity(mbs3, robot3, -1.0)
    with pytest.raises(ParameterError, match="lateral must be finite and >= 0"):
        add_plane_friction(mbs3, robot3, forward=0.1, backward=0.1, lateral=-1.0)
    assert mbs2.systemData.NumberOfObjects() == mbs3.systemData.NumberOfObjects()   # nothing added on errors


def test_modal_damping_decays_a_vibration_at_its_ratio():
    sc, mbs, robot = _robot(height=3.0, n=1)
    set_modal_damping(mbs, robot, 0.02)
    lay = robot.body.layout
    q0 = np.zeros(robot.body.n_elastic)
    q0[lay.u] = 1e-3
    mbs.SetNodeParameter(robot.modal_node, "initialCoordinates", list(q0))
    mbs.Assemble()
    omega = fb.axial_frequencies(fb.paper_beam(), 1)[0]
    period = 2 * np.pi / omega
    states = integrate(mbs, robot, np.array([0.0, 10 * period]), tolerance=1e-12, max_step=0.01)
    amplitude = states[-1, 3 + lay.u.start]
    assert amplitude / 1e-3 == pytest.approx(np.exp(-0.02 * omega * 10 * period) * np.cos(
        np.sqrt(1 - 0.02 ** 2) * omega * 10 * period) + 0.02 / np.sqrt(1 - 0.02 ** 2) * np.exp(
        -0.02 * omega * 10 * period) * np.sin(np.sqrt(1 - 0.02 ** 2) * omega * 10 * period), abs=1e-6)


def test_a_contact_run_too_stiff_for_the_explicit_solver_names_the_step_needed():
    sc = fb.Scenario(deformation="dynamic", n_modes=1, substrate=LINE, path_following=False, gravity=1.0,
                     contact=Contact(stiffness=1e8, radius=R, friction=0.5, regularization_velocity=1e-6),
                     initial_head_offset=(0.0, R - 1e-8), t_end=1.0, output_step=0.5)
    with pytest.raises(SolverError, match=r"explicit solver needs steps below h = 5\.6e-06"):
        fb.simulate(sc, "exudyn", solver="DOPRI5", max_steps_per_interval=200)
    with pytest.raises(SolverError, match=r"explicit solver needs steps below h = 5\.6e-06"):
        fb.simulate(sc, max_evaluations_per_interval=2000)


def test_a_stiff_contact_rests_at_its_penalty_depth_on_the_implicit_default():
    # Exudyn's default for contact (generalized-alpha, the contact held) has no explicit step bound: the body
    # rests on the line sunk by its weight over the stiffness, g / k = 1e-8 (stations weighted by their length)
    sc = fb.Scenario(deformation="dynamic", n_modes=1, substrate=LINE, path_following=False, gravity=1.0,
                     contact=Contact(stiffness=1e8, radius=R, friction=0.5, regularization_velocity=1e-6),
                     initial_head_offset=(0.0, R - 1e-8), t_end=1.0, output_step=0.5)
    solution = fb.simulate(sc, "exudyn")
    assert solution.info.details["held_contact"] == "exact"
    assert solution.head[:, 1] == pytest.approx(R - 1e-8, abs=2e-9)
    assert np.abs(solution.theta).max() < 1e-6
