"""The Exudyn engine's held loads (exudyn_model/held_loads.py) and lean body: one Python call per step, no Python
at Newton's iterations, the hold's error against the exact per-iteration laws bounded on small and large
deformation, the inertia invariants handed to Exudyn equal to those of the body's point cloud and its mass matrix
the standalone one, and a user's own scene holding its loads."""
import exudyn as exu
import numpy as np
import pytest
import scipy.sparse as sp
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

import exu_floatbeam as fb
from exu_floatbeam.discretization import build_body
from exu_floatbeam.exudyn_model import add_float_beam, add_path_following, add_plane_friction, build_system, integrate
from exu_floatbeam.exudyn_model import simulate as exudyn_simulate
from exu_floatbeam.exudyn_model.body import PLANE, ffrf_invariants
from exu_floatbeam.exudyn_model.solver import integrate_trusted, simulation_settings
from exu_floatbeam.exudyn_model.user_functions import USER_FUNCTION_CALLS

ACCURATE = dict(basis="krylov", elastic="exact_strain", head_feedback="section", shape_feedback="nodal")


def _accurate(offset, angle, n=2, t_end=2.0, **kwargs):
    sc = fb.paper_scenario(deformation="dynamic", n_modes=n, t_end=t_end, output_step=0.25,
                           initial_head_offset=(0.0, offset), initial_angle_offset=angle, rtol=1e-11, atol=1e-13,
                           **kwargs)
    return sc.replace(**ACCURATE)


def _coordinates(solution):
    return np.column_stack([solution.head, solution.theta, solution.modal])


def _python_functions(mbs):
    """Every Python user function the system holds (objects, loads, step functions)."""
    found = []
    for i in range(mbs.systemData.NumberOfObjects()):
        item = mbs.GetObject(i)
        found += [(item["objectType"], k) for k, v in item.items() if k.endswith("UserFunction") and callable(v)]
    for i in range(mbs.systemData.NumberOfLoads()):
        item = mbs.GetLoad(i)
        found += [(item["loadType"], k) for k, v in item.items() if k.endswith("UserFunction") and callable(v)]
    for stage in ("PreStep", "PostStep"):
        if callable(getattr(mbs, f"Get{stage}UserFunction")()):
            found.append(("system", stage))
    return found


CONFORMING_SECTION = dict(orientation_target=fb.MeanAxis(acceleration_feedforward=1.0), curvature_feedforward=1.0,
                          spring_reaction=True, head_feedback="section")


def _conforming_section(offset, angle, n=2, t_end=2.0):
    return fb.paper_scenario(deformation="dynamic", n_modes=n, t_end=t_end, output_step=0.25,
                             initial_head_offset=(0.0, offset), initial_angle_offset=angle,
                             **CONFORMING_SECTION).replace(basis="curvature")


@pytest.mark.parametrize("make", [_accurate, _conforming_section], ids=["accurate", "conforming-section"])
def test_the_accurate_variant_calls_python_once_per_step(make):
    """Also the conforming controller on the section head: its mean-axis target and feedforward are compiled."""
    sc = make(0.2, 0.3)
    system = build_system(sc, implicit_step=0.01)
    assert system.held is not None and system.held.per_iteration == ()
    assert system.held.evaluator.compiled                    # target and closest points in the kernel's one call
    assert _python_functions(system.mbs) == []             # no forceUserFunction, no load user function
    USER_FUNCTION_CALLS.clear()
    integrate_trusted(system.mbs, system.items, sc.output_times(), 0.0, 0.01, "GeneralizedAlpha", 20_000,
                      held=system.held)
    held, steps = system.held, round(sc.t_end / 0.01)
    assert held.steps == steps and held.calls == steps + held.corrections
    assert sum(USER_FUNCTION_CALLS.values()) == held.calls == USER_FUNCTION_CALLS["post-Newton"]
    assert held.corrections < steps and 0.0 < held.max_error <= held.tolerance


@pytest.mark.parametrize("geometry", ["exact", "facets"])
def test_held_contact_calls_python_once_per_step(geometry):
    """The substrate contact held with the accurate variant's loads: no GeneralContact, no user function but the
    post-Newton one, one call per step beyond the check's repeats (measured in 200 steps: 2 on the exact curve,
    27 on facets, whose corners kink the law)."""
    contact = fb.Contact(stiffness=1e3, radius=0.05, friction=0.2, segment_length=0.05, geometry=geometry)
    sc = _accurate(0.05, 0.0, gravity=1.0, gap=(0.0, -0.05), contact=contact, gains=fb.ControlGains(shape_gain=0.0))
    system = build_system(sc, implicit_step=0.01)
    held = system.held
    assert held is not None and held.per_iteration == () and held.contact is system.loads[-1].law
    assert held.contact.geometry == geometry
    assert system.mbs.NumberOfGeneralContacts() == 0 and _python_functions(system.mbs) == []
    USER_FUNCTION_CALLS.clear()
    integrate_trusted(system.mbs, system.items, sc.output_times(), 0.0, 0.01, "GeneralizedAlpha", 20_000, held=held)
    steps = round(sc.t_end / 0.01)
    assert held.steps == steps and held.calls == steps + held.corrections and held.corrections < 0.25 * steps
    assert sum(USER_FUNCTION_CALLS.values()) == held.calls == USER_FUNCTION_CALLS["post-Newton"]
    assert system.loads[-1].state(system.mbs).active.any()         # it rests on the path at the end


@pytest.mark.parametrize("offset, angle, bound", [(0.02, 0.03, 5e-7), (0.2, 0.3, 1e-5)], ids=["small", "large"])
def test_the_hold_error_against_the_per_iteration_laws_is_bounded(offset, angle, bound):
    """Measured (n = 2, h = 0.01, t in [0, 2], Newton converged to 1e-11 so that its own error does not hide the
    hold's): held vs per-iteration ~e-7 / 4.8e-6 (small / large start), the step's own error against the
    standalone 2.3e-5 / 2.4e-4: the hold adds a few per cent of the step's error."""
    sc = _accurate(offset, angle)
    reference = _coordinates(fb.simulate(sc))
    held = exudyn_simulate(sc, implicit_step=0.01, newton_tolerance=1e-11)
    exact = exudyn_simulate(sc, implicit_step=0.01, loads="per_iteration", newton_tolerance=1e-11)
    assert held.info.details["loads"] == "held" and exact.info.details["loads"] == "per_iteration"
    hold_error = np.abs(_coordinates(held) - _coordinates(exact)).max()
    step_error = np.abs(_coordinates(exact) - reference).max()
    assert 0.0 < hold_error <= bound and hold_error <= 0.05 * step_error, (hold_error, step_error)


def test_plane_friction_is_held_with_its_check():
    """The friction law's kinks (v_t = 0) make the check repeat steps; held and exact agree far below the step's
    error."""
    law = fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5)
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=3.0, output_step=0.25, head_feedback="section",
                           shape_feedback="nodal", initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3,
                           plane_friction=law)
    held = exudyn_simulate(sc, implicit_step=0.01)
    exact = exudyn_simulate(sc, implicit_step=0.01, loads="per_iteration")
    assert held.info.details["hold_corrections"] > 0
    assert np.abs(_coordinates(held) - _coordinates(exact)).max() < 1e-5
    np.testing.assert_allclose(held.outputs["friction_total_force"], exact.outputs["friction_total_force"],
                               rtol=0, atol=1e-3 * np.abs(exact.outputs["friction_total_force"]).max())


def test_the_invariants_are_those_of_the_point_cloud_and_give_the_standalone_mass_matrix():
    beam = fb.paper_beam()
    body = build_body(fb.paper_scenario(deformation="dynamic", n_modes=4, basis="krylov"))
    inv = ffrf_invariants(body)
    # what Exudyn's interface forms from the same point cloud as a mesh (the package's body before)
    n_points = len(body.point_mass)
    fem = FEMinterface()
    fem.nodes = {"Position": np.column_stack([body.local_positions, np.zeros(n_points)])}
    fem.massMatrix = sp.csr_matrix(sp.diags(np.repeat(body.point_mass, 3)))
    fem.stiffnessMatrix = sp.csr_matrix((3 * n_points, 3 * n_points))
    modes = np.zeros((3 * n_points, body.n_elastic))
    modes[0::3], modes[1::3] = body.shapes[:, 0], body.shapes[:, 1]
    fem.modeBasis = {"matrix": modes, "type": "NormalModes"}
    cloud = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationRxyz)
    for name, value in [("mass", cloud.totalMass), ("inertia", cloud.inertiaLocal), ("centerOfMass", cloud.chiU),
                        ("massMatrixReduced", cloud.massMatrixReduced), ("mPsiTildePsi", cloud.mPsiTildePsi),
                        ("mPsiTildePsiTilde", cloud.mPsiTildePsiTilde), ("mPhitTPsi", cloud.mPhitTPsi),
                        ("mPhitTPsiTilde", cloud.mPhitTPsiTilde), ("mXRefTildePsi", cloud.mXRefTildePsi),
                        ("mXRefTildePsiTilde", cloud.mXRefTildePsiTilde)]:
        value = np.asarray(value)
        np.testing.assert_allclose(inv[name], value, rtol=0, atol=1e-12 * max(np.abs(value).max(), 1.0),
                                   err_msg=name)
    # Exudyn's mass matrix of the lean body (massless mesh: stations and head nodes only) at a deformed state
    rng = np.random.default_rng(3)
    q, theta = 0.01 * rng.standard_normal(body.n_elastic), 0.7
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, beam, body.basis, position=(0.3, -0.2), angle=theta, modal_coordinates=q)
    mbs.Assemble()
    solver = exu.MainSolverImplicitSecondOrder()
    solver.InitializeSolver(mbs, simulation_settings(1.0, solver="GeneralizedAlpha", max_step=0.1))
    solver.ComputeMassMatrix(mbs)
    mass = np.asarray(solver.GetSystemMassMatrix())
    solver.FinalizeSolver(mbs, simulation_settings(1.0, solver="GeneralizedAlpha", max_step=0.1))
    ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(items.object))[np.concatenate([PLANE, 6 + np.arange(len(q))])]
    expected = body.mass_matrix(theta, q)
    np.testing.assert_allclose(mass[np.ix_(ltg, ltg)], expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_a_users_scene_holds_its_loads():
    """add_path_following(loads='held') and add_plane_friction in a user's own mbs, solved by the package's
    integrate (the engine's run) and by Exudyn's SolveDynamic."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=1.0, output_step=0.25, head_feedback="section",
                           shape_feedback="nodal", initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3,
                           plane_friction=fb.PlaneFrictionLaw(forward=0.1, backward=0.3, lateral=0.5))
    engine = exudyn_simulate(sc, implicit_step=0.01)
    beam = sc.beam
    head, angle = sc.initial_placement()

    def scene():
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=head, angle=angle,
                               velocity=sc.initial_velocity)
        following = add_path_following(mbs, items, sc.substrate, sc.gains, sc.speed, head_feedback="section",
                                       shape_feedback="nodal", loads="held")
        friction = add_plane_friction(mbs, items, forward=0.1, backward=0.3, lateral=0.5)
        assert following.head_loads == "held" and items.forces.held.friction is friction.load
        assert items.forces.names() == ()
        mbs.Assemble()
        return SC, mbs, items

    SC, mbs, items = scene()
    ours = integrate(mbs, items, sc.output_times(), solver="GeneralizedAlpha", implicit_step=0.01)
    n = items.body.n_coordinates
    np.testing.assert_allclose(ours[:, :n], _coordinates(engine), rtol=0, atol=1e-12)
    with pytest.raises(fb.ParameterError, match="loads are held .* need solver='GeneralizedAlpha'"):
        integrate(*scene()[1:], sc.output_times())
    SC, mbs, items = scene()
    mbs.SolveDynamic(simulation_settings(sc.t_end, solver="GeneralizedAlpha", max_step=0.01, held=True))
    assert items.forces.held.steps == 100                     # its first step repeated: the hold was for t = 0
    # the same to Newton's tolerance (the first step's Newton path differs)
    np.testing.assert_allclose(items.coordinates(mbs)[0], _coordinates(engine)[-1], rtol=0, atol=1e-5)


def test_a_users_scene_holds_its_contact_and_keeps_general_contact_on_request():
    """add_substrate_contact after add_path_following(loads='held'): held on facets (a SplineCurve has no closed
    form), or GeneralContact when asked; form='held' needs held loads; a bad form is named."""
    from exu_floatbeam.exudyn_model import add_substrate_contact
    from exu_floatbeam.exudyn_model.environment import ContactItems, HeldContact

    spline = fb.SplineCurve([(0.0, 0.0), (1.5, 0.1), (3.0, 0.0), (4.5, 0.1), (6.0, 0.0)])
    beam = fb.paper_beam()

    def scene(held):
        mbs = exu.SystemContainer().AddSystem()
        frame = spline.frame(1.0)
        normal = np.array([-np.sin(frame.angle), np.cos(frame.angle)])
        items = add_float_beam(mbs, beam, fb.modal_basis(beam, 1), position=frame.position + 0.05 * normal,
                               angle=frame.angle)
        if held:
            add_path_following(mbs, items, spline, fb.ControlGains(shape_gain=0.0), 0.1, head_feedback="section",
                               shape_feedback="nodal", gap=(0.0, -0.05), loads="held")
        return mbs, items

    mbs, items = scene(held=True)
    contact = add_substrate_contact(mbs, items, spline, stiffness=1e3, radius=0.05, friction=0.2)
    assert isinstance(contact, HeldContact) and contact.law.geometry == "facets"
    assert items.forces.held.contact is contact.law and mbs.NumberOfGeneralContacts() == 0
    mbs, items = scene(held=True)
    general = add_substrate_contact(mbs, items, spline, stiffness=1e3, radius=0.05, form="general_contact")
    assert isinstance(general, ContactItems) and items.forces.held.contact is None
    assert mbs.NumberOfGeneralContacts() == 1
    mbs, items = scene(held=False)
    with pytest.raises(fb.ParameterError, match="form='held' .* loads are not held"):
        add_substrate_contact(mbs, items, spline, radius=0.05, form="held")
    with pytest.raises(fb.ParameterError, match="form must be one of 'auto', 'held', 'general_contact', got 'x'"):
        add_substrate_contact(mbs, items, spline, radius=0.05, form="x")
