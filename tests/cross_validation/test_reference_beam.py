"""The Exudyn reference mesh (validation/_lib/reference_beam.py): frequencies, a short controlled run, no files."""
import numpy as np
import pytest

from exu_floatbeam import ParameterError, bending_frequencies, paper_beam, paper_scenario
from exu_floatbeam.model.control import target_state
from validation._lib import reference_beam as rb


def physical(**overrides):
    """The paper scenario with the feedback variants the mesh implements."""
    return paper_scenario(head_feedback="section", shape_feedback="nodal", deformation="dynamic", **overrides)


@pytest.fixture(scope="module")
def frequencies():
    beam = paper_beam()
    analytic = bending_frequencies(beam, 5)
    mesh = {(npe, ne): rb.reference_frequencies(beam, ne, 5, nodes_per_element=npe)
            for npe, levels in ((3, (16, 32, 64)), (2, (32, 64, 128))) for ne in levels}
    return analytic, mesh


def test_quadratic_mesh_frequencies_converge_to_analytic_at_fourth_order(frequencies):
    analytic, mesh = frequencies
    levels = (16, 32, 64)
    err = np.array([np.abs(mesh[3, ne] / analytic - 1.0) for ne in levels])   # (levels, modes)
    # quadratic elements with reduced integration: eigenvalue error ~ (k h)^4, largest for mode 5
    # (k ~ 17.3); at 64 elements 17.3^4 / 64^4 / 720 ~ 7e-6 (observed 7.8e-6), so 2e-5 leaves a factor ~2.5
    # above the estimate and is still ~1000x below the linear elements' error at the same mesh
    assert err[-1].max() < 2e-5
    assert np.all(err[-1] < err[-2] / 8)
    for mode in range(5):
        order = np.polyfit(np.log(1.0 / np.array(levels)), np.log(err[:, mode]), 1)[0]
        assert 3.7 < order < 4.3, (mode, order)


def test_linear_mesh_frequencies_converge_at_second_order(frequencies):
    analytic, mesh = frequencies
    levels = (32, 64, 128)
    err = np.array([np.abs(mesh[2, ne] / analytic - 1.0) for ne in levels])
    for mode in range(5):
        order = np.polyfit(np.log(1.0 / np.array(levels)), np.log(err[:, mode]), 1)[0]
        assert 1.8 < order < 2.2, (mode, order)
    assert np.all(err[-1] > 10 * np.abs(mesh[3, 64] / analytic - 1.0))


def test_build_reference_adds_items_without_assembling():
    exu = pytest.importorskip("exudyn")
    sc = physical(initial_head_offset=(0.01, 0.02), initial_angle_offset=0.03)
    mbs = exu.SystemContainer().AddSystem()
    items = rb.build_reference(mbs, sc, n_elements=6)
    assert len(items.nodes) == 13 and len(items.elements) == 6
    assert items.material_coordinates[6] == pytest.approx(0.5) and items.middle_node == items.nodes[6]
    assert sum(items.weights) == pytest.approx(1.0)
    assert items.weights[0] == pytest.approx(items.weights[1] / 4)  # Simpson: h/6 at the end, 2h/3 mid-element
    assert not mbs.systemIsConsistent
    # the start: head at eta(0) + along * tangent + normal * left normal, the body behind it
    sub = sc.substrate
    tangent = sub.tangent(0.0)
    normal = np.array([-tangent[1], tangent[0]])
    head = np.asarray(mbs.GetNodeParameter(items.head_node, "referenceCoordinates"))
    tail = np.asarray(mbs.GetNodeParameter(items.tail_node, "referenceCoordinates"))
    np.testing.assert_allclose(head[:2], sub.position(0.0) + 0.01 * tangent + 0.02 * normal, atol=1e-14)
    angle = float(sub.angle(0.0)) + 0.03
    np.testing.assert_allclose(tail[:2], head[:2] - np.array([np.cos(angle), np.sin(angle)]), atol=1e-14)
    assert head[2] == pytest.approx(angle)


def test_build_reference_rejects_what_the_mesh_cannot_represent():
    exu = pytest.importorskip("exudyn")
    mbs = exu.SystemContainer().AddSystem()
    with pytest.raises(ParameterError, match="head_feedback='section'"):
        rb.build_reference(mbs, paper_scenario())
    with pytest.raises(ParameterError, match="gap"):
        rb.build_reference(mbs, physical(gap=(0.0, 0.1)))
    with pytest.raises(ParameterError, match="must be even"):
        rb.build_reference(mbs, physical(), n_elements=5, nodes_per_element=2)
    with pytest.raises(ParameterError, match="solver"):
        rb.simulate_reference(physical(t_end=1.0), solver="RK45")
    with pytest.raises(ParameterError, match="needs an explicit step"):
        rb.simulate_reference(physical(t_end=1.0), solver="explicit")


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    exu = pytest.importorskip("exudyn")
    folder = tmp_path_factory.mktemp("cwd")
    saved = exu.config.outputDirectory
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(folder)
        sc = physical(t_end=3.0, output_step=0.25, initial_head_offset=(0.0, 0.02), initial_angle_offset=0.03)
        result = rb.simulate_reference(sc, n_elements=16, step=0.01)
    return sc, result, folder, saved, exu.config.outputDirectory


def test_short_controlled_run_writes_nothing(short_run):
    _, _, folder, saved, after = short_run
    assert list(folder.iterdir()) == []
    assert after == saved


def test_short_controlled_run_follows_the_target(short_run):
    sc, r, _, _, _ = short_run
    np.testing.assert_allclose(r.t, np.arange(13) * 0.25, atol=1e-12)
    for array in (r.tail, r.middle, r.head, r.head_angle):
        assert np.all(np.isfinite(array))
    assert r.step == pytest.approx(0.01) and r.n_elements == 16
    targets = [target_state(sc.substrate, sc.speed, t) for t in r.t]
    position_error = np.linalg.norm(r.head - np.array([g.position for g in targets]), axis=1)
    angle_error = np.abs(r.head_angle - np.array([g.angle for g in targets]))
    # start: 0.02 off the path and 0.03 rad off its angle. The head PD (kd = 2, kbd = 3) on the body's
    # unit mass has poles -1 and -2, so the offset decays like e^-t: ~0.02 e^-3 ~ 1e-3 at t = 3
    # (observed 1.6e-3 after a bump to 0.021 at t = 1 while the body turns); the almost massless head
    # section follows kbt phi_dot = -kt phi, decaying like e^(-0.75 t): 0.03 e^-2.25 ~ 3.2e-3 at t = 3
    assert position_error[0] == pytest.approx(0.02, abs=1e-12)
    assert position_error[-1] < 3e-3
    assert position_error[-1] < 0.25 * position_error[0]
    assert angle_error[-1] < 0.2 * angle_error[0]
    # the body stays a unit length long (axial stiffness alpha1 = 3.12, loads ~0.1: strain ~2%)
    length = np.linalg.norm(r.head - r.tail, axis=1)
    assert np.all(np.abs(length - 1.0) < 0.05)


def test_nodal_weights_are_the_shape_function_integrals():
    # quadratic elements: Simpson's 1, 4, 1 (times h_e / 6); linear and "trapezoid": h/2 at the ends, h inside
    np.testing.assert_allclose(rb.nodal_weights(2, 3), np.array([1, 4, 2, 4, 1]) / 12, rtol=1e-14)
    np.testing.assert_allclose(rb.nodal_weights(2, 3, "trapezoid"), np.array([1, 2, 2, 2, 1]) / 8, rtol=1e-14)
    np.testing.assert_allclose(rb.nodal_weights(4, 2), np.array([1, 2, 2, 2, 1]) / 8, rtol=1e-14)
    # Simpson integrates a cubic exactly, the trapezoid rule does not
    x = np.linspace(0.0, 1.0, 9)
    assert rb.nodal_weights(4, 3) @ x ** 3 == pytest.approx(0.25, rel=1e-14)
    assert abs(rb.nodal_weights(4, 3, "trapezoid") @ x ** 3 - 0.25) > 1e-3
    with pytest.raises(ParameterError, match="spring_weights"):
        rb.nodal_weights(4, 3, "gauss")


def test_step_is_reduced_to_divide_the_output_step():
    sc = physical(t_end=1.0, output_step=0.25)
    step, n_steps = rb._step_grid(sc, 0.03)
    assert step == pytest.approx(0.25 / 9) and n_steps == 36
    with pytest.raises(ParameterError, match="multiple of output_step"):
        rb._step_grid(physical(t_end=1.1, output_step=0.25), 0.01)
