"""Contact, gravity, modal damping and plane friction in the model layer: exact properties and bad input."""
import math

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.discretization import contact_step_hint, discrete_model
from exu_floatbeam.errors import ParameterError, SolutionFileError
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.loads.body_forces import Gravity, ModalDamping, PlaneFriction, PlaneFrictionLaw
from exu_floatbeam.model.loads.contact import Contact, SubstrateContact
from exu_floatbeam.model.loads.facets import Facets, facet_contacts
from exu_floatbeam.model.stations import station_generalized_force, station_motion

R, K = 0.05, 1e4


@pytest.fixture(scope="module")
def body():
    beam = fb.paper_beam()
    return make_body(beam, fb.modal_basis(beam, 3))


def _state(body, seed=3):
    rng = np.random.default_rng(seed)
    zeta = np.concatenate([[0.3, -0.2, 0.4], 0.01 * rng.normal(size=body.n_elastic)])
    return zeta, rng.normal(size=body.n_coordinates)


def test_station_forces_map_like_the_point_jacobian(body):
    zeta, zeta_dot = _state(body)
    forces = np.random.default_rng(5).normal(size=(len(body.stations), 2))
    _, velocities, local = station_motion(body, zeta, zeta_dot)
    expected = sum(forces[j] @ body.point_jacobian(zeta, np.array([x - 1.0, 0.0]), body.axis_shapes[j])
                   for j, x in enumerate(body.stations))
    np.testing.assert_allclose(station_generalized_force(body, zeta[2], local, forces), expected, atol=1e-12)
    jac = [body.point_jacobian(zeta, np.array([x - 1.0, 0.0]), body.axis_shapes[j])
           for j, x in enumerate(body.stations)]
    np.testing.assert_allclose(velocities, np.array([j @ zeta_dot for j in jac]), atol=1e-12)


def test_gravity_is_the_gradient_of_its_potential_and_the_point_cloud_sum(body):
    load = Gravity(body, 0.7, (0.3, -1.0))
    zeta, zeta_dot = _state(body)
    h = 1e-6
    gradient = np.array([(load.potential(zeta + h * e) - load.potential(zeta - h * e)) / (2 * h)
                         for e in np.eye(len(zeta))])
    np.testing.assert_allclose(load.generalized_force(0.0, zeta, zeta_dot), -gradient, atol=1e-8)
    cloud = sum(m * load.vector @ body.point_jacobian(zeta, u0, s)
                for m, u0, s in zip(body.point_mass, body.local_positions, body.shapes))
    np.testing.assert_allclose(load.generalized_force(0.0, zeta, zeta_dot), cloud, atol=1e-12)


def test_modal_damping_gives_each_mode_its_ratio(body):
    from scipy.linalg import eigh
    damping = ModalDamping(body, 0.03)
    values, vectors = eigh(body.stiffness, body.modal_mass)
    np.testing.assert_allclose(vectors.T @ damping.matrix @ vectors, np.diag(0.06 * np.sqrt(values)), atol=1e-10)


def test_isotropic_plane_friction_is_the_regularized_coulomb_law(body):
    law = PlaneFrictionLaw(forward=0.3, backward=0.3, lateral=0.3, gravity=2.0, regularization_velocity=1e-2)
    zeta, zeta_dot = _state(body)
    forces = PlaneFriction(body, law).station_forces(zeta, zeta_dot)
    _, v, _ = station_motion(body, zeta, zeta_dot)
    speed = np.linalg.norm(v, axis=1)
    expected = -0.3 * 2.0 * body.weights[:, None] * v / np.maximum(speed, 1e-2)[:, None]
    np.testing.assert_allclose(forces, expected, atol=1e-13)


def test_anisotropic_friction_uses_the_direction_of_the_section(body):
    law = PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5, gravity=1.0)
    zeta = np.zeros(body.n_coordinates)
    zeta[2] = 0.5
    e = np.array([math.cos(0.5), math.sin(0.5)])
    for velocity, mu in ((e, 0.1), (-e, 0.3), (np.array([-e[1], e[0]]), 0.5)):
        zeta_dot = np.zeros(body.n_coordinates)
        zeta_dot[:2] = velocity
        total = PlaneFriction(body, law).station_forces(zeta, zeta_dot).sum(axis=0)
        np.testing.assert_allclose(total, -mu * velocity, atol=1e-12)


def _resting(body, depth=1e-4, geometry="exact"):
    line = fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0))
    load = SubstrateContact(body, line, Contact(stiffness=K, radius=R, friction=0.4, geometry=geometry))
    zeta = np.zeros(body.n_coordinates)
    zeta[1] = R - depth
    return load, zeta


@pytest.mark.parametrize("geometry", ["exact", "facets"])
def test_uniform_penetration_carries_the_weight_on_every_station(body, geometry):
    load, zeta = _resting(body, geometry=geometry)
    state = load.state(zeta, np.zeros_like(zeta))
    np.testing.assert_allclose(state.normal_force, K * 1e-4 * body.weights, rtol=1e-10)
    np.testing.assert_allclose(state.total_force, [0.0, 1.0], atol=1e-10)
    generalized = load.generalized_force(0.0, zeta, np.zeros_like(zeta))
    np.testing.assert_allclose(generalized[[1, 2]], [1.0, -0.5], atol=1e-10)   # the reaction acts at the centre
    np.testing.assert_allclose(generalized[3:], 0.0, atol=1e-10)                # no bending (free-free modes)


def test_sliding_friction_is_coulomb_and_sticking_is_regularized(body):
    load, zeta = _resting(body)
    for speed, factor in ((0.5, 1.0), (1e-4, 1e-4 / 1e-3)):
        zeta_dot = np.zeros_like(zeta)
        zeta_dot[0] = speed
        state = load.state(zeta, zeta_dot)
        np.testing.assert_allclose(state.total_force[0], -0.4 * factor * 1.0, rtol=1e-9)
        assert state.dissipation == pytest.approx(0.4 * factor * speed, rel=1e-9)


def test_facets_lie_within_their_sagitta_of_the_curve():
    arc = fb.CircularArc(center=(0.0, 2.0), radius=2.0, start_angle=-2.0, sweep=1.5)
    facets = Facets.from_curve(arc, 0.1)
    assert facets.sagitta == pytest.approx(0.1 ** 2 / 16.0, rel=0.01)
    mid = 0.5 * (facets.vertices[1:] + facets.vertices[:-1])
    on_arc = np.abs(np.linalg.norm(mid - np.array([0.0, 2.0]), axis=1) - 2.0)
    inner = on_arc[20:-20]                                   # the extensions beyond the ends are straight
    assert inner.max() <= facets.sagitta * (1 + 1e-6) and inner.max() > 0.9 * facets.sagitta


def test_a_sphere_in_a_concave_corner_wedge_touches_both_facets_as_generalcontact_does():
    facets = Facets(vertices=np.array([[-1.0, 0.1], [0.0, 0.0], [1.0, 0.1]]), segment_length=1.0, sagitta=0.0)
    rows, distance, normal, factor = facet_contacts(facets, np.array([[0.0, 0.04], [0.5, 0.07]]), 1.0, R)
    assert list(rows) == [0, 0, 1] and list(factor) == [1.0, 1.0, 1.0]
    convex = Facets(vertices=np.array([[-1.0, -0.1], [0.0, 0.0], [1.0, -0.1]]), segment_length=1.0, sagitta=0.0)
    rows, distance, normal, factor = facet_contacts(convex, np.array([[0.0, 0.04]]), 1.0, R)
    assert list(factor) == [0.5, 0.5] and np.allclose(distance, 0.04) and np.allclose(normal, [0.0, 1.0])


def test_bad_contact_input_is_refused_with_clear_errors(body):
    for field, value in (("stiffness", -1.0), ("friction", -0.1), ("damping_ratio", -1.0),
                         ("regularization_velocity", 0.0), ("radius", 0.0), ("segment_length", -1.0)):
        with pytest.raises(ParameterError, match=field):
            Contact(**{field: value})
    with pytest.raises(ParameterError, match="side"):
        Contact(side="above")
    with pytest.raises(ParameterError, match="segment_length must be <= the substrate's length"):
        Facets.from_curve(fb.StraightLine(start=(0.0, 0.0), end=(2.0, 0.0)), 3.0)
    load, zeta = _resting(body, depth=0.04)
    with pytest.raises(ParameterError, match="starts inside the substrate: station 0"):
        load.check_start(zeta)


def test_a_scenario_with_contact_checks_its_start_and_keeps_its_fields_in_files(tmp_path):
    line = fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0))
    contact = Contact(stiffness=K, radius=R, friction=0.2)
    with pytest.raises(ParameterError, match="starts inside the substrate"):
        discrete_model(fb.Scenario(deformation="dynamic", substrate=line, contact=contact))
    with pytest.raises(ParameterError, match="need deformation='dynamic'"):
        fb.Scenario(substrate=line, contact=contact)
    with pytest.raises(ParameterError, match="the body has substrate contact twice"):
        sc = fb.Scenario(deformation="dynamic", substrate=line, contact=contact, initial_head_offset=(0.0, R))
        discrete_model(sc, loads=(SubstrateContact(discrete_model(sc).body, line, contact),))
    sc = fb.Scenario(deformation="dynamic", n_modes=2, substrate=line, path_following=False, gravity=1.0,
                     contact=contact, plane_friction={"forward": 0.1, "backward": 0.2}, modal_damping=0.01,
                     initial_head_offset=(0.0, R - 1e-4), initial_velocity=(0.1, 0.0), t_end=0.2, output_step=0.1)
    assert fb.Scenario.from_dict(sc.to_dict()) == sc
    assert fb.paper_scenario().environment_loads() == ()
    sol = fb.simulate(sc)
    assert sol.outputs["contact_normal_force"].shape == (3, len(sol.body.stations))
    assert sol.outputs["friction_total_force"].shape == (3, 2)
    again = fb.Solution.load(sol.save(tmp_path / "run.npz"))
    assert again.scenario == sc and sorted(again.outputs) == sorted(sol.outputs)
    np.testing.assert_array_equal(again.outputs["contact_force"], sol.outputs["contact_force"])
    with pytest.raises(ParameterError, match=r"outputs\['x'\] must have shape \(3, \.\.\.\)"):
        fb.Solution.from_coordinates(sc, sol.t, np.column_stack([sol.head, sol.theta, sol.modal]), sol.velocity,
                                     sol.info, outputs={"x": np.zeros(2)})


def test_a_solution_file_with_a_missing_output_is_refused(tmp_path):
    import json
    import zipfile
    sc = fb.paper_scenario(deformation="dynamic", t_end=1.0)
    sol = fb.simulate(sc)
    path = tmp_path / "bad.npz"
    with zipfile.ZipFile(sol.save(tmp_path / "ok.npz")) as src, zipfile.ZipFile(path, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "meta.npy":
                meta = np.lib.format.read_array(__import__("io").BytesIO(data))
                meta = json.loads(str(meta))
                meta["outputs"] = ["contact_force"]
                buf = __import__("io").BytesIO()
                np.lib.format.write_array(buf, np.array(json.dumps(meta)))
                data = buf.getvalue()
            dst.writestr(item, data)
    with pytest.raises(SolutionFileError, match="outputs contact_force are missing"):
        fb.Solution.load(path)


def test_the_step_hint_names_the_stable_step():
    sc = fb.Scenario(deformation="dynamic", gravity=1.0, contact=Contact(stiffness=1e6, friction=0.5,
                                                                          regularization_velocity=1e-4))
    step = min(2.8 / (1e3 * (0.5 + math.sqrt(1.25))), 2.8 / (0.5 / 1e-4))
    assert f"steps below h = {step:.3g}" in contact_step_hint(sc)
    assert contact_step_hint(fb.paper_scenario()) == ""


def test_the_command_line_runs_a_contact_scenario_from_json(tmp_path, capsys):
    import json

    from exu_floatbeam.cli import main
    sc = fb.Scenario(deformation="dynamic", n_modes=1, substrate=fb.StraightLine(start=(0.0, 0.0), end=(5.0, 0.0)),
                     path_following=False, gravity=1.0, contact=Contact(stiffness=K, radius=R),
                     initial_head_offset=(0.0, R - 1e-4), t_end=0.5, output_step=0.25)
    spec = tmp_path / "scenario.json"
    spec.write_text(json.dumps(sc.to_dict()))
    assert main(["run", str(spec), "--out", str(tmp_path / "run.npz")]) == 0
    sol = fb.Solution.load(tmp_path / "run.npz")
    assert sol.scenario == sc
    np.testing.assert_allclose(sol.outputs["contact_total_force"][-1], [0.0, 1.0], atol=1e-6)
    assert "contact force" in capsys.readouterr().out
    spec.write_text("{not json")
    assert main(["run", str(spec), "--out", str(tmp_path / "run2.npz")]) == 2
    assert "is not a JSON file of Scenario fields" in capsys.readouterr().err



@pytest.mark.parametrize("geometry", ["exact", "facets"])
def test_the_outputs_at_all_times_at_once_are_the_states_at_each(body, geometry):
    """The Solution's contact outputs (one evaluation of the stacked stations of all output times) equal the
    per-state law, on a curved substrate with states in contact, out of it and at facet vertices."""
    load = SubstrateContact(body, fb.PaperPath(), Contact(stiffness=K, radius=R, friction=0.4, geometry=geometry,
                                                          segment_length=0.02))
    rng = np.random.default_rng(8)
    times = 9
    zeta = np.zeros((times, body.n_coordinates))
    path = fb.PaperPath()
    zeta[:, 0] = np.linspace(0.5 * path.kink, path.kink + 3.0, times)          # on the arch and past the kink
    zeta[:, 1] = path.position(zeta[:, 0] - 0.5)[:, 1] + R * rng.uniform(0.3, 1.3, times)
    zeta[:, 2] = path.angle(zeta[:, 0] - 0.5)
    zeta[:, 3:] = 0.01 * rng.normal(size=(times, body.n_elastic))
    zeta_dot = rng.normal(size=(times, body.n_coordinates))
    out = load.outputs(zeta, zeta_dot)
    states = [load.state(z, zd) for z, zd in zip(zeta, zeta_dot)]
    assert any(s.active.any() for s in states) and not all(s.active.all() for s in states)
    scale = max(np.abs(s.force).max() for s in states)
    for i, s in enumerate(states):
        np.testing.assert_allclose(out["contact_normal_force"][i], s.normal_force, rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(out["contact_force"][i], s.force, rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(out["contact_total_force"][i], s.total_force, rtol=0, atol=1e-12 * scale)
        np.testing.assert_array_equal(np.isinf(out["contact_gap"][i]), ~s.active)
        np.testing.assert_allclose(out["contact_gap"][i][s.active], s.gap[s.active], rtol=0, atol=1e-15)
        np.testing.assert_allclose(out["contact_energy"][i], s.energy, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(out["contact_dissipation"][i], s.dissipation, rtol=1e-12, atol=1e-14 * scale)
