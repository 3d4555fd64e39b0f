"""The conforming controller's pieces: the mean-axis target, the curvature feedforward, the constant-curvature
field and the springs' reaction on the frame (issue 15)."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

import exu_floatbeam as fb
from exu_floatbeam.discretization import discrete_model
from exu_floatbeam.kernels import unsupported
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.conform import ConformingModalLoad
from exu_floatbeam.model.curvature import SCALE, CurvatureBasis
from exu_floatbeam.model.target import ArcLength, MeanAxis, MeanAxisTarget

BEAM = fb.paper_beam()


def _body(n_modes=2):
    return make_body(BEAM, CurvatureBasis(BEAM, n_modes))


# ------------------------------------------------------------------------------------------ the Scenario fields
def test_defaults_are_the_papers():
    sc = fb.paper_scenario()
    assert sc.orientation_target == "head_tangent" and sc.curvature_feedforward == 0.0 and not sc.spring_reaction
    model = discrete_model(sc)
    assert not model.feedback.conforming and type(model.feedback.shape_load).__name__ == "ModalShapeLoad"


def test_round_trip():
    sc = fb.paper_scenario(orientation_target={"name": "mean_axis", "extend_start": True}, curvature_feedforward=0.5,
                           spring_reaction=True, basis="curvature", n_modes=2)
    back = fb.Scenario.from_dict(sc.to_dict())
    assert back == sc
    assert back.orientation_target == MeanAxis() and back.basis == "curvature"
    assert MeanAxis() == "mean_axis" and MeanAxis(extend_start=False) != "mean_axis"
    assert MeanAxis(extend_start=False).to_dict() == {"name": "mean_axis", "extend_start": False}
    assert fb.Scenario.from_dict(fb.paper_scenario(orientation_target="mean_axis").to_dict()).orientation_target \
        == "mean_axis"
    fed = fb.conforming_scenario()
    assert fed.orientation_target == fb.MeanAxis(acceleration_feedforward=1.0) != "mean_axis"
    assert fb.Scenario.from_dict(fed.to_dict()) == fed
    assert MeanAxis(acceleration_feedforward=0.0) == "mean_axis"


@pytest.mark.parametrize("changes, error, match", [
    (dict(curvature_feedforward=-0.1), fb.ParameterError, "curvature_feedforward must be finite and >= 0, got -0.1"),
    (dict(curvature_feedforward=float("nan")), fb.ParameterError, "curvature_feedforward"),
    (dict(spring_reaction=1), TypeError, "spring_reaction must be True or False, got 1"),
    (dict(orientation_target="chord"), fb.ParameterError, "orientation_target must be one of 'head_tangent', "
                                                           "'mean_axis'"),
    (dict(curvature_feedforward=1.0, shape_feedback="nodal", deformation="dynamic"), fb.ParameterError,
     "extend the modal shape feedback, got shape_feedback='nodal'"),
    (dict(orientation_target=MeanAxis(extend_start=False)), fb.ParameterError,
     r"needs substrate arc length >= 1 .* at t = 0 \(s = 0\) there is 0 behind"),
    (dict(orientation_target={"name": "mean_axis", "acceleration_feedforward": -0.5}), fb.ParameterError,
     r"acceleration_feedforward must be finite and >= 0, got -0.5"),
    (dict(orientation_target={"name": "mean_axis", "acceleration_feedforward": float("inf")}), fb.ParameterError,
     "acceleration_feedforward must be finite and >= 0, got inf"),
    (dict(orientation_target={"name": "mean_axis", "acceleration_feedforward": "1"}), TypeError,
     "acceleration_feedforward must be a real number, got '1'"),
])
def test_bad_input(changes, error, match):
    with pytest.raises(error, match=match):
        fb.paper_scenario(**changes)


# ------------------------------------------------------------------------------------------------- arc length
def test_arc_length_of_the_paper_path():
    path = fb.PaperPath()
    arc = ArcLength(path)
    s = np.array([-0.7, 0.0, 3.3, 10.0, 12.5, 15.0, 16.2])

    def exact(v):
        inside = quad(lambda u: math.hypot(1.0, float(path.derivative(u)[1])), 0.0, min(max(v, 0.0), 15.0),
                      points=[10.0], epsabs=1e-13, epsrel=1e-13, limit=200)[0]
        return inside + min(v, 0.0) * 1.0 * math.hypot(1.0, float(path.derivative(0.0)[1])) \
            + max(v - 15.0, 0.0) * math.hypot(1.0, float(path.derivative(15.0)[1]))

    want = np.array([exact(v) for v in s])
    np.testing.assert_allclose(arc.length(s), want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(arc.parameter(want), s, rtol=0, atol=1e-11)


# ----------------------------------------------------------------------------------------- mean-axis target
def test_mean_axis_accelerations_are_the_time_derivatives():
    body = _body()
    arc = fb.CircularArc(center=(0.0, 3.0), radius=3.0, start_angle=-math.pi / 2.0, sweep=5.0)
    for curve, speed, times in ((fb.PaperPath(), 0.03, (10.0, 150.0, 320.0, 360.0)), (arc, 0.2, (2.0, 7.0, 20.0))):
        target = MeanAxisTarget(curve, speed, body.stations, body.weights)
        for t in times:          # the arc at t = 2: part of the body on the start's extension
            h = 1e-4
            ahead, behind, now = target(t + h), target(t - h), target(t)
            np.testing.assert_allclose(now.acceleration, (ahead.velocity - behind.velocity) / (2 * h), rtol=0,
                                       atol=1e-9)
            assert now.angular_acceleration == pytest.approx(
                (ahead.angular_velocity - behind.angular_velocity) / (2 * h), abs=1e-9)


def test_acceleration_feedforward_is_the_rigid_inverse_dynamics():
    """The force moves the body's centre of mass, which the chord pose puts at Pbar: F = m Pbar_ddot; the torque
    about the frame origin d is J_c theta_ddot + (c - d) x F, J_c = J_d - m/4 of the straight body."""
    radius, speed = 1.3, 0.2
    arc = fb.CircularArc(center=(0.5, -0.25), radius=radius, start_angle=-0.3, sweep=2.5)
    body = _body()
    sc = fb.paper_scenario(substrate=arc, speed=speed, n_modes=2, basis="curvature",
                           orientation_target=MeanAxis(acceleration_feedforward=0.7))
    loads = discrete_model(sc).feedback
    target = loads.target(9.0)
    e1 = np.array([math.cos(target.angle), math.sin(target.angle)])
    mean = target.position - 0.5 * e1                          # the chord's mean point Pbar
    # on a circle the chord turns uniformly: Pbar moves on a circle about the centre at the angular rate
    omega = target.angular_velocity
    assert target.angular_acceleration == pytest.approx(0.0, abs=1e-15)
    mean_ddot = -omega ** 2 * (mean - np.asarray(arc.center))
    ff = loads.feedforward(target)
    np.testing.assert_allclose(ff[:2], 0.7 * body.mass * mean_ddot, rtol=1e-12, atol=1e-15)
    lever = mean - target.position
    torque = lever[0] * body.mass * mean_ddot[1] - lever[1] * body.mass * mean_ddot[0]
    assert ff[2] == pytest.approx(0.7 * torque, rel=1e-12, abs=1e-16)
    # the head loads are the PD's plus the feedforward, on the frame rows
    zeta = np.zeros(body.n_coordinates)
    zeta[:3] = [*target.position, target.angle]
    plain = discrete_model(sc.replace(orientation_target="mean_axis")).feedback
    np.testing.assert_allclose(loads.head_loads(9.0, zeta, zeta) - plain.head_loads(9.0, zeta, zeta),
                               np.r_[ff, np.zeros(body.n_elastic)], rtol=0, atol=1e-15)
    # on a straight substrate nothing accelerates: no feedforward
    line = fb.StraightLine(start=(0.0, 0.0), end=(5.0, 1.0))
    straight = discrete_model(sc.replace(substrate=line)).feedback
    np.testing.assert_allclose(straight.feedforward(straight.target(4.0)), 0.0, atol=1e-15)


def test_acceleration_feedforward_lowers_the_pd_lag():
    """The PD's along-track lag behind the accelerating chord pose is inertial: fed forward, it falls 100x and more
    (quasi-static, paper substrate; the full run: validation/shape_adaptation.py)."""
    from exu_floatbeam.analysis import conformity
    plain = fb.simulate(fb.conforming_scenario(orientation_target="mean_axis", t_end=60.0))
    fed = fb.simulate(fb.conforming_scenario(t_end=60.0))
    a, b = conformity(plain, 60.0, window=(40.0, 60.0)), conformity(fed, 60.0, window=(40.0, 60.0))
    assert a.commanded_peak[0] > 1e-5
    assert b.commanded_peak[0] < 1e-2 * a.commanded_peak[0]
    assert np.all(b.commanded_peak < a.commanded_peak)
    assert b.rms_gap < a.rms_gap


def test_mean_axis_of_a_straight_substrate_is_the_line():
    angle = 0.4
    line = fb.StraightLine(start=(1.0, -2.0), end=(1.0 + 5.0 * math.cos(angle), -2.0 + 5.0 * math.sin(angle)))
    body = _body()
    target = MeanAxisTarget(line, 0.7, body.stations, body.weights)
    for t in (0.3, 3.0, 9.0):        # the first on the start's extension, the last beyond the end
        got = target(t)
        s = 0.7 * t
        np.testing.assert_allclose(got.position, line.position(s), atol=1e-12)
        np.testing.assert_allclose(got.velocity, 0.7 * line.derivative(s), atol=1e-12)
        assert got.angle == pytest.approx(angle, abs=1e-13) and got.angular_velocity == pytest.approx(0.0, abs=1e-13)


def test_mean_axis_of_a_circular_arc_in_closed_form():
    radius, speed = 1.3, 0.2
    arc = fb.CircularArc(center=(0.5, -0.25), radius=radius, start_angle=-0.3, sweep=2.5)
    body = make_body(BEAM, CurvatureBasis(BEAM, 6))     # 46 stations: the station sums are the integrals to 1e-14
    target = MeanAxisTarget(arc, speed, body.stations, body.weights)
    t = 9.0                                             # s = 1.8: the whole body behind the target is on the arc
    got = target(t)
    # chord of the arc of length 1 behind s: its middle at polar angle phi_m; mean of the points
    # 2 R^2 sin(1/(2R)) along the radius there, direction the tangent at phi_m
    phi_m = -0.3 + (speed * t - 0.5) / radius
    radial = np.array([math.cos(phi_m), math.sin(phi_m)])
    tangent = np.array([-math.sin(phi_m), math.cos(phi_m)])
    head = np.asarray(arc.center) + 2.0 * radius ** 2 * math.sin(0.5 / radius) * radial + 0.5 * tangent
    np.testing.assert_allclose(got.position, head, atol=1e-12)
    assert got.angle == pytest.approx(phi_m + math.pi / 2.0, abs=1e-12)
    assert got.angular_velocity == pytest.approx(speed / radius, rel=1e-12)
    np.testing.assert_allclose(got.velocity, speed / radius * np.array([-head[1] + arc.center[1],
                                                                        head[0] - arc.center[0]]), atol=1e-12)


def test_mean_axis_rates_are_the_time_derivatives():
    body = _body()
    target = MeanAxisTarget(fb.PaperPath(), 0.03, body.stations, body.weights)
    for t in (10.0, 150.0, 320.0, 360.0):          # before, at and after the curvature change's influence
        h = 1e-4
        ahead, behind, now = target(t + h), target(t - h), target(t)
        np.testing.assert_allclose(now.velocity, (ahead.position - behind.position) / (2 * h), rtol=0, atol=1e-9)
        assert now.angular_velocity == pytest.approx((ahead.angle - behind.angle) / (2 * h), abs=1e-9)


# ------------------------------------------------------------------------------------- constant-curvature field
def test_curvature_field_is_pure_bending_and_free_of_rigid_motion():
    basis = CurvatureBasis(BEAM, 3)
    assert (basis.layout.n_u, basis.layout.n_w, basis.layout.n_psi) == (3, 4, 4)
    x, wq = np.polynomial.legendre.leggauss(20)
    x, wq = 0.5 * (x + 1.0), 0.5 * wq
    w, psi = basis.w(x)[:, -1], basis.psi(x)[:, -1]
    assert wq @ w == pytest.approx(0.0, abs=1e-13)                                         # translation along e2
    assert wq @ (w * (x - 1.0)) + BEAM.alpha2 * (wq @ psi) == pytest.approx(0.0, abs=1e-13)   # rotation
    assert wq @ w ** 2 == pytest.approx(1.0, rel=1e-13)
    np.testing.assert_allclose(basis.w(x, 1)[:, -1] - psi, 0.0, atol=1e-13)            # shear-free
    np.testing.assert_allclose(basis.psi(x, 1)[:, -1], SCALE, rtol=1e-15)
    np.testing.assert_allclose(basis.w(x, 2)[:, -1], SCALE, rtol=1e-15)
    np.testing.assert_allclose(basis.w(x)[:, :3], fb.modal_basis(BEAM, 3).w(x), rtol=0, atol=0)


def test_curvature_field_is_a_static_solution_under_a_uniform_moment():
    """Pure bending: with the feedforward's moment of a uniform curvature alone the static fields have psi' = that
    curvature, for any n (the field is in the span)."""
    radius = 2.0
    arc = fb.CircularArc(center=(0.0, 0.0), radius=radius, start_angle=-1.0, sweep=2.0)
    gains = fb.ControlGains(shape_gain=0.0)
    sc = fb.paper_scenario(substrate=arc, gains=gains, basis="curvature", n_modes=2, curvature_feedforward=1.0)
    model = discrete_model(sc)
    pose = np.array([*arc.position(1.2), float(arc.angle(1.2))])
    q = model.quasi_static.deformation(pose)
    x = np.linspace(0.0, 1.0, 11)
    slope = model.body.basis.psi(x, 1) @ q[model.body.layout.psi]
    np.testing.assert_allclose(slope, 1.0 / radius, rtol=1e-9)


# --------------------------------------------------------------------------------------- curvature feedforward
def _conforming(substrate, **kw):
    body = _body()
    gains = fb.ControlGains()
    load = ConformingModalLoad(body, gains, (0.0, 0.0), substrate, kw.get("feedforward", 0.8),
                               kw.get("reaction", True))
    return body, load


def test_feedforward_is_minus_the_gradient_of_its_energy():
    path = fb.PaperPath()
    body, load = _conforming(path)
    rng = np.random.default_rng(7)
    zeta = np.concatenate([[4.0, 3.7, -1.0], 1e-3 * rng.standard_normal(body.n_elastic)])
    points = load.points(zeta)
    s_bar, _ = path.project(points)
    assert np.ptp(path.curvature(s_bar)) > 1e-3            # a non-uniform curvature along the body
    psi_rows = np.arange(body.n_elastic)[body.layout.psi]
    slope = body.basis.psi(body.stations, 1)
    bending = BEAM.alpha1 * BEAM.alpha2 * (slope.T * body.weights) @ slope        # the elastic law's own part
    h = 1e-6
    for j, row in enumerate(psi_rows):
        plus, minus = zeta.copy(), zeta.copy()
        plus[3 + row] += h
        minus[3 + row] -= h
        gradient = (load.feedforward_energy(plus, s_bar) - load.feedforward_energy(minus, s_bar)) / (2 * h)
        want = -gradient + bending[j] @ zeta[3:][body.layout.psi]
        assert load.feedforward(s_bar)[j] == pytest.approx(want, rel=1e-7, abs=1e-10)


def test_feedforward_of_a_circle():
    """On a circle of radius R: Q_c,j = k alpha1 alpha2 / R (psibar_j(1) - psibar_j(0))."""
    radius, gain = 1.7, 0.6
    arc = fb.CircularArc(center=(0.0, 0.0), radius=radius, start_angle=-1.0, sweep=3.0)
    body, load = _conforming(arc, feedforward=gain)
    zeta = np.zeros(body.n_coordinates)
    zeta[:3] = *arc.position(2.0), float(arc.angle(2.0))
    out = load.force(zeta, arc)
    psi_ends = body.basis.psi(np.array([0.0, 1.0]))
    want = gain * BEAM.alpha1 * BEAM.alpha2 / radius * (psi_ends[1] - psi_ends[0])
    np.testing.assert_allclose(out[3:][body.layout.psi], want, rtol=1e-10, atol=1e-15)
    assert np.abs(want).max() > 1e-2


# ------------------------------------------------------------------------------------------- springs' reaction
def test_spring_reaction_is_the_line_load_on_the_frame():
    path = fb.PaperPath()
    body, load = _conforming(path, feedforward=0.0)
    rng = np.random.default_rng(3)
    zeta = np.concatenate([[6.0, 1.9, -0.6], 1e-3 * rng.standard_normal(body.n_elastic)])
    out = load.force(zeta, path)
    b2, _ = load.line_load(zeta, path)
    e2 = np.array([-math.sin(zeta[2]), math.cos(zeta[2])])
    forces = (body.weights * b2)[:, None] * e2                      # the line load at the undeformed points
    arms = load.points(zeta) - zeta[:2]
    np.testing.assert_allclose(out[:2], forces.sum(axis=0), atol=1e-14)
    assert out[2] == pytest.approx(np.sum(arms[:, 0] * forces[:, 1] - arms[:, 1] * forces[:, 0]), abs=1e-14)
    assert np.abs(out[:3]).max() > 1e-3
    # the w-rows are the paper's (10c)
    paper = fb.model.shape.ModalShapeLoad(body, fb.ControlGains(), (0.0, 0.0)).force(zeta, path)
    np.testing.assert_allclose(out[3:], paper[3:], rtol=0, atol=1e-15)


def test_quasi_static_deformation_balances_the_conforming_loads():
    sc = fb.paper_scenario(basis="curvature", n_modes=2, curvature_feedforward=1.0, spring_reaction=True,
                           orientation_target="mean_axis")
    model = discrete_model(sc)
    pose = np.array([5.0, 2.6, -0.75])
    q = model.quasi_static.deformation(pose)
    zeta = np.concatenate([pose, q])
    total = model.elastic.force(q) + model.feedback.shape_loads(zeta)[3:]
    np.testing.assert_allclose(total, 0.0, atol=1e-12)
    np.testing.assert_allclose(model.quasi_static.frame_reaction(pose, q), model.feedback.shape_loads(zeta)[:3],
                               atol=1e-15)


def test_the_conforming_controller_runs_compiled_equal_to_numpy():
    """Mean-axis target with its feedforward, curvature feedforward and the springs' reaction: compiled kernels."""
    from exu_floatbeam.scenario import CONFORMING_CHOICES
    sc = fb.paper_scenario(**{**CONFORMING_CHOICES, "t_end": 20.0, "rtol": 1e-10, "atol": 1e-12})
    assert unsupported(discrete_model(sc)) is None
    fast, slow = fb.simulate(sc, backend="compiled"), fb.simulate(sc, backend="numpy")
    assert fast.info.details["backend"] == "compiled" and slow.info.details["backend"] == "numpy"
    # two integrators (compiled Radau, scipy BDF) at rtol 1e-10 on positions of order 10
    np.testing.assert_allclose(fast.head, slow.head, rtol=0, atol=1e-7)
    np.testing.assert_allclose(fast.modal, slow.modal, rtol=0, atol=1e-6 * np.abs(slow.modal).max())


def test_frozen_closed_form_refuses_the_conforming_terms():
    from exu_floatbeam.model.shape import FrozenModalFeedback, TangentLineProjector
    _, load = _conforming(fb.PaperPath())
    with pytest.raises(fb.ParameterError, match="no form of curvature_feedforward"):
        FrozenModalFeedback(load, TangentLineProjector(fb.PaperPath()))


# -------------------------------------------------------------------------------------------------------- metrics
def test_metrics_of_a_short_run():
    from exu_floatbeam.analysis import commanded_errors, conformity, head_point_errors
    paper = fb.simulate(fb.paper_scenario(t_end=6.0, output_step=0.5))
    # the paper's commanded pose is the target point and tangent: the PD's own errors are Fig. 1's
    np.testing.assert_allclose(commanded_errors(paper), paper.tracking_error, rtol=0, atol=1e-15)
    head = head_point_errors(paper)
    np.testing.assert_allclose(head[:, 0], np.linalg.norm(paper.scenario.substrate.position(paper.s)
                                                          - paper.head_section, axis=1))
    conf = fb.simulate(fb.conforming_scenario(t_end=6.0, output_step=0.5))
    c = conformity(conf, 6.0, window=(2.0, 6.0))
    assert c.window == (2.0, 6.0) and c.rms_gap <= c.max_gap
    np.testing.assert_allclose(c.commanded_peak, np.abs(commanded_errors(conf)[4:]).max(axis=0))
    summary = conf.summary(6.0)
    assert summary["controller"]["orientation_target"] == {"name": "mean_axis", "acceleration_feedforward": 1.0}
    assert summary["n_modes"] == 2
    # the default window [50, 330] misses a 6 s run: the peaks are over the whole run
    assert summary["rms_gap"] == pytest.approx(c.rms_gap) and summary["window"] == [0.0, 6.0]
    assert summary["rms_gap"] < 0.2 * conformity(paper, 6.0).rms_gap


def test_a_conforming_solution_file_round_trips(tmp_path):
    sol = fb.simulate(fb.conforming_scenario(t_end=1.0, output_step=0.5))
    back = fb.Solution.load(sol.save(tmp_path / "run.npz"))
    assert back.scenario == sol.scenario and back.scenario.spring_reaction
    np.testing.assert_array_equal(back.modal, sol.modal)
