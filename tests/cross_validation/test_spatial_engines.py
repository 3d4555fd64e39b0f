"""The spatial model in Exudyn (``ObjectFFRFreducedOrder`` on a rotation-vector Lie-group node) and in the
standalone solver: the planar model as the special case, the engines' agreement in space, the free-free
frequencies of the Exudyn body against the 3D finite elements, and the meaning of the generalized forces on the
Lie-group node's rotation coordinates.

The engines integrate with tight tolerances (Exudyn DOPRI5, the standalone DOP853 or Radau), so they must agree
within the planar bounds (head and rotation 1e-6, modal coordinates 1e-5 of their peak).
"""

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.errors import ParameterError
from exu_floatbeam.exudyn_model import ExudynOptions, add_spatial_float_beam, add_spatial_path_following
from exu_floatbeam.exudyn_model.solver import integrate
from exu_floatbeam.exudyn_model.spatial_run import build_spatial_system
from exu_floatbeam.model.rotations import exp_so3
from exu_floatbeam.model.spatial_beam import SpatialBeamParameters
from exu_floatbeam.model.spatial_fe import spatial_fe_frequencies
from exu_floatbeam.model.spatial_modes import spatial_modal_basis
from exu_floatbeam.spatial_scenario import spatial_from_planar, spatial_scenario
from exu_floatbeam.substrate import CircularArc
from exu_floatbeam.substrate.space_curves import EmbeddedPlanarCurve, Helix, SpaceLine, SpaceSpline

TIGHT = dict(rtol=1e-11, atol=1e-12)
# a section whose two bending planes and torsion all differ (swapped quantities would show)
BEAM = SpatialBeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 1200.0, alpha3=1.0 / 450.0,
                                            torsional_stiffness=0.0021)


def _rotation_difference(a, b):
    """Largest entry of the difference of the two solutions' rotation matrices (about the angle between them)."""
    return float(np.abs(a.rotations - b.rotations).max())


def _modal_relative(a, b):
    """Largest modal difference relative to its coordinate's peak; a coordinate that stays below 1e-3 of the
    largest one (a field the motion hardly excites, whose difference is the integrators' absolute error of
    ~1e-10) is measured against that level."""
    peak = np.abs(a.modal).max(axis=0)
    peak = np.maximum(peak, 1e-3 * peak.max())
    return float((np.abs(a.modal - b.modal).max(axis=0) / peak).max())


PLANAR_CASES = {
    "paper's controller": (dict(), dict(tolerance=1e-11)),
    "nodal springs, exact strains, gap and offsets": (
        dict(shape_feedback="nodal", elastic="exact_strain", gap=(0.01, 0.02), initial_head_offset=(0.01, 0.02),
             initial_angle_offset=0.03), dict(tolerance=1e-11)),
    "section head (explicit, short)": (dict(head_feedback="section", t_end=1.0, output_step=0.25),
                                       dict(tolerance=1e-10, solver="DOPRI5")),
}


@pytest.mark.parametrize("case", PLANAR_CASES)
def test_exudyn_on_a_planar_curve_is_the_planar_model(case):
    overrides, options = PLANAR_CASES[case]
    planar = fb.paper_scenario(**(dict(deformation="dynamic", n_modes=2, t_end=5.0, output_step=0.5, rtol=1e-12,
                                       atol=1e-14) | overrides))
    # a second plane and torsion unlike the first: nothing of them may leak into the planar motion
    spatial = spatial_from_planar(planar, second_moment_3=2 * planar.beam.second_moment,
                                  torsion_constant=0.5 * planar.beam.second_moment, roll_gain_scale=0.7)
    a, b = fb.simulate(planar), fb.simulate(spatial, "exudyn", **options)
    assert isinstance(b, fb.SpatialSolution) and b.info.engine == "exudyn" and b.info.details["compiled_loads"]
    m2 = a.modal.shape[1]
    assert np.abs(a.head - b.head[:, :2]).max() < 1e-10 and np.abs(b.head[:, 2]).max() < 1e-14
    assert np.abs(a.modal - b.modal[:, :m2]).max() < 1e-10 and np.abs(b.modal[:, m2:]).max() < 1e-14
    assert np.abs(a.tracking_error[:, 2] - b.rotation_error[:, 2]).max() < 1e-10
    assert np.abs(a.modal).max() > 1e-5                      # the feedback did deform the body


SPATIAL_CASES = {
    "frame/modal": (dict(), {}),
    # the Krylov basis has 40 coordinates, some with peaks of 1e-8: tighter tolerances
    "frame/nodal, exact strains, krylov, gap": (
        dict(shape_feedback="nodal", elastic="exact_strain", basis="krylov", gap=(0.01, 0.02, -0.03), rtol=1e-12,
             atol=1e-13), dict(tolerance=1e-12)),
    "line with twist, roll gain 1": (dict(substrate=SpaceLine(start=(0, 0, 0), end=(3, 1, 2), twist_rate=0.2),
                                          roll_gain_scale=1.0), {}),
    "spline (numpy loads)": (dict(substrate=SpaceSpline(points=[(0, 0, 0), (1, 0.3, 0.1), (2, 0.2, 0.5),
                                                                (3, -0.2, 0.8), (4, 0.1, 1.0)]), t_end=1.5), {}),
    # the stiff section head (a pole near -2e4) with the explicit solver, hence the short run; from a rotated start
    # Exudyn's DOPRI5 on the Lie-group node stalls at its minimum step, so the start is on the target
    "section/modal (explicit, short)": (dict(head_feedback="section", t_end=1.0, output_step=0.25,
                                             initial_rotation_offset=(0.0, 0.0, 0.0)),
                                        dict(tolerance=1e-9, solver="DOPRI5")),
}


SLOW = ("frame/nodal, exact strains, krylov, gap", "spline (numpy loads)")


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.slow) if c in SLOW else c for c in SPATIAL_CASES])
def test_the_engines_agree_in_space(case):
    overrides, options = SPATIAL_CASES[case]
    sc = spatial_scenario(**(dict(t_end=4.0, output_step=0.5, initial_head_offset=(0.0, 0.03, -0.02),
                                  initial_rotation_offset=(0.04, -0.03, 0.05)) | TIGHT | overrides))
    a = fb.simulate(sc, "galerkin")
    b = fb.simulate(sc, "exudyn", **(dict(tolerance=1e-11) | options))
    assert b.info.details["compiled_loads"] == (not case.startswith("spline"))
    assert np.linalg.norm(a.head - b.head, axis=1).max() < 1e-6, case
    assert _rotation_difference(a, b) < 1e-6, case
    assert _modal_relative(a, b) < 1e-5, case
    assert np.abs(a.modal).max() > 1e-5 and np.abs(a.head[:, 2]).max() > 1e-3      # a deformed spatial motion


def test_the_exudyn_body_vibrates_at_the_finite_element_frequencies():
    """Exudyn's linearization of the free body (its own FFRF mass matrix of the point cloud and the reduced
    stiffness) has the free-free frequencies of torsion and both bending planes of a 3D finite-element model."""
    n = 3
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    add_spatial_float_beam(mbs, BEAM, spatial_modal_basis(BEAM, n))
    mbs.Assemble()
    values, _ = exu.solver.ComputeODE2Eigenvalues(mbs)
    values = np.sort(np.asarray(values))
    scale = values.max()
    assert np.allclose(values[:6], 0.0, atol=1e-9 * scale)               # six rigid motions
    omega = np.sqrt(values[6:])
    fe = spatial_fe_frequencies(BEAM, n)
    for family in ("axial", "torsion", "bending_2", "bending_3"):
        expected = getattr(fe, family)
        nearest = np.array([np.abs(omega - f).min() / f for f in expected])
        assert nearest.max() < 1e-10, (family, nearest)
    assert not np.allclose(fe.bending_2, fe.bending_3) and not np.allclose(fe.torsion, fe.axial)


def test_a_moment_on_the_rotation_coordinates_is_the_body_frame_moment():
    """The feedback adds its moments to the Lie-group node's rotation coordinates as body-frame moments: a
    constant body-frame moment given that way moves the body as Exudyn's own ``LoadTorqueVector(bodyFixed=True)``
    on the frame's marker (a tumbling, flexible body, so a wrong frame or sign would show)."""
    moment = np.array([0.02, -0.015, 0.03])
    t = np.linspace(0.0, 6.0, 13)
    runs = []
    for through_forces in (True, False):
        container = exu.SystemContainer()
        mbs = container.AddSystem()
        items = add_spatial_float_beam(mbs, BEAM, spatial_modal_basis(BEAM, 1), angular_velocity=(0.3, 0.2, -0.4),
                                       velocity=(0.1, 0.0, 0.05))
        if through_forces:
            items.forces.add("moment", lambda time, q, q_t, out: out.__setitem__(slice(3, 6), out[3:6] + moment))
        else:
            mbs.AddLoad(eii.LoadTorqueVector(markerNumber=items.rigid_marker, loadVector=list(moment),
                                             bodyFixed=True))
        mbs.Assemble()
        runs.append(integrate(mbs, items, t, tolerance=1e-11))
    assert np.abs(runs[0] - runs[1]).max() < 1e-8
    assert np.abs(runs[0][-1, 3:6] - runs[0][0, 3:6]).max() > 0.5            # it did tumble


def test_the_exudyn_engine_refuses_planar_only_options():
    sc = spatial_scenario(t_end=1.0)
    with pytest.raises(ParameterError, match="closest_points"):
        build_spatial_system(sc, ExudynOptions(closest_points="stage"))
    with pytest.raises(ParameterError, match="has no option"):
        fb.simulate(sc, "exudyn", tolernce=1e-9)
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    items = add_spatial_float_beam(mbs, BEAM, spatial_modal_basis(BEAM, 1))
    with pytest.raises(ParameterError, match="shape_feedback"):
        add_spatial_path_following(mbs, items, Helix(radius=1.0, pitch=1.0, turns=1.0), fb.ControlGains(), 0.03,
                                   shape_feedback="bogus")
    with pytest.raises(ParameterError, match="rotation must be a proper rotation"):
        add_spatial_float_beam(mbs, BEAM, spatial_modal_basis(BEAM, 1), rotation=-np.eye(3))


def test_the_embedded_arc_follows_in_exudyn():
    curve = EmbeddedPlanarCurve(curve=CircularArc(center=(0, 5), radius=5.0, start_angle=-np.pi / 2, sweep=np.pi))
    sc = spatial_scenario(substrate=curve, t_end=3.0, output_step=0.5, **TIGHT)
    a, b = fb.simulate(sc), fb.simulate(sc, "exudyn", tolerance=1e-11)
    assert np.linalg.norm(a.head - b.head, axis=1).max() < 1e-6 and np.abs(b.head[:, 2]).max() < 1e-12


def test_the_station_markers_sit_on_the_deformed_axis():
    """A station marker (the mean of the station's four section points) is the body's deformed axis point."""
    sc = spatial_scenario(t_end=2.0, output_step=1.0, initial_rotation_offset=(0.05, 0.1, -0.05))
    system = build_spatial_system(sc)
    items, mbs = system.items, system.mbs
    integrate(mbs, items, sc.output_times(), tolerance=1e-8)
    c, _ = items.coordinates(mbs)
    n = items.body.n_coordinates
    axis = items.body.axis_points(c[:3], exp_so3(c[3:6]), c[6:n])
    assert np.abs(c[6:]).max() > 1e-5                                        # deformed
    markers = np.array([mbs.GetMarkerOutput(k, exu.OutputVariableType.Position) for k in items.station_markers])
    assert np.abs(markers - axis).max() < 1e-12
    assert items.head_marker == items.station_markers[-1]
