"""The research seams: a user's basis (with per-field counts) and a user's elastic law plug into the Scenario and
give the same motion in both engines; the standalone solver conserves the law's energy."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.galerkin import GalerkinModel
from exu_floatbeam.model.basis import Basis, FieldLayout
from exu_floatbeam.model.elastic import ElasticForce, ElasticLaw
from exu_floatbeam.model.loads import BodyLoad

TIGHT = dict(rtol=1e-11, atol=1e-12)


class SubsetBasis(Basis):
    """Some of the free-free fields: 1 axial, 2 transverse, 3 rotation amplitudes (n_modes = 2)."""

    def __init__(self, beam):
        self.modes = fb.modal_basis(beam, 3)
        self.alpha1, self.alpha2, self.n_modes = beam.alpha1, beam.alpha2, 2
        self.layout = FieldLayout(1, 2, 3)

    def u(self, x, derivative=0):
        return self.modes.u(x, derivative)[:, :1]

    def w(self, x, derivative=0):
        return self.modes.w(x, derivative)[:, :2]

    def psi(self, x, derivative=0):
        return self.modes.psi(x, derivative)[:, :3]


class CubicForce(ElasticForce):
    def __init__(self, stiffness, c):
        self.stiffness, self.c = stiffness, c

    def force(self, q):
        return -(self.stiffness @ q) - self.c * (q @ q) * q

    def energy(self, q):
        return 0.5 * q @ self.stiffness @ q + 0.25 * self.c * (q @ q) ** 2


class CubicLaw(ElasticLaw):
    """Kbar q plus a hardening cubic term: a nonlinear law through the elastic-force protocol."""

    name = "cubic_test"

    def bind(self, body):
        return CubicForce(body.stiffness, 2e4)


def test_a_users_basis_with_other_field_counts_runs_in_both_engines():
    beam = fb.paper_beam()
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=10.0, basis=SubsetBasis(beam),
                           initial_head_offset=(0.0, 0.05), **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", tolerance=1e-11, closest_points="stage")
    assert a.modal.shape == (len(a.t), 6)
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    assert np.abs(a.modal[:, 1:3]).max() > 1e-4           # the w-amplitudes were loaded


def test_a_users_nonlinear_elastic_law_runs_in_both_engines():
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1, t_end=10.0, elastic=CubicLaw(),
                           initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3, **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", tolerance=1e-11, closest_points="stage")
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    linear = fb.simulate(sc.replace(elastic="linear"))
    assert np.abs(linear.modal - a.modal).max() > 1e-3 * np.abs(linear.modal).max()   # the law matters


def test_the_standalone_solver_conserves_the_nonlinear_laws_energy():
    no_loads = fb.ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0, angular_velocity_gain=0.0,
                               shape_gain=0.0)
    model = GalerkinModel(fb.Scenario(gains=no_loads, deformation="dynamic", elastic=CubicLaw(), **TIGHT))
    y0 = np.zeros(2 * model.n_coordinates)
    y0[3:6] = (2e-3, 5e-3, 1e-3)
    y0[8] = 0.3
    y = model.integrate(y0, np.linspace(0.0, 20.0, 41))
    energy = np.array([model.energy(s) for s in y])
    assert np.abs(energy - energy[0]).max() < 1e-9 * energy[0]
    q0 = y0[3:6]
    quartic, quadratic = 0.25 * 2e4 * (q0 @ q0) ** 2, 0.5 * q0 @ model.body.stiffness @ q0
    assert quartic > 1e-2 * quadratic          # the nonlinear part holds a fair share of the strain energy


def test_a_basis_for_another_beam_or_n_is_refused():
    beam = fb.paper_beam()
    with pytest.raises(fb.ParameterError, match="basis was built for n=2 modes per field, the scenario has n_modes=3"):
        fb.simulate(fb.paper_scenario(deformation="dynamic", n_modes=3, basis=SubsetBasis(beam), t_end=1.0))
    other = fb.BeamParameters.nondimensional(alpha1=3.0, alpha2=0.002)
    with pytest.raises(fb.ParameterError, match="basis was built for alpha1=3.12"):
        fb.simulate(fb.paper_scenario(beam=other, deformation="dynamic", n_modes=2, basis=SubsetBasis(beam),
                                      t_end=1.0))
    with pytest.raises(fb.ParameterError, match="quasi_static.*elastic='cubic_test'"):
        fb.paper_scenario(elastic=CubicLaw())


class Drag(BodyLoad):
    """A linear drag on every cloud point: F_i = -c m_i v_i (a user's load through the load seam)."""

    name = "drag"

    def __init__(self, body, c):
        self.body, self.c = body, c

    def generalized_force(self, t, zeta, zeta_dot):
        b = self.body
        velocities = b.point_velocities(zeta, zeta_dot)
        out = np.zeros(b.n_coordinates)
        for local, shape, m, v in zip(b.local_positions, b.shapes, b.point_mass, velocities):
            out += b.point_jacobian(zeta, local, shape).T @ (-self.c * m * v)
        return out


def test_a_users_load_runs_in_both_engines():
    import exudyn as exu

    from exu_floatbeam.discretization import build_body
    from exu_floatbeam.exudyn_model import add_body_load, add_float_beam, integrate

    sc = fb.Scenario(gains=fb.ControlGains(position_gain=0.0, velocity_gain=0.0, angle_gain=0.0,
                                           angular_velocity_gain=0.0, shape_gain=0.0),
                     deformation="dynamic", n_modes=1, **TIGHT)
    body = build_body(sc)
    drag = Drag(body, 0.3)
    model = GalerkinModel(sc, body, loads=(drag,))
    y0 = np.zeros(2 * model.n_coordinates)
    y0[[6, 7, 8, 10]] = 0.5, -0.2, 0.4, 0.01
    t = np.linspace(0.0, 5.0, 11)
    reference = model.integrate(y0, t)
    # a drag proportional to mass and velocity slows the linear momentum by the factor exp(-c t)
    nc = model.n_coordinates
    momentum = [body.linear_momentum(y[:nc], y[nc:]) for y in (reference[0], reference[-1])]
    np.testing.assert_allclose(momentum[1], momentum[0] * np.exp(-0.3 * 5.0), rtol=1e-8)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    items = add_float_beam(mbs, sc.beam, body.basis, velocity=(0.5, -0.2), angular_velocity=0.4,
                           modal_velocities=[0.0, 0.01, 0.0])
    add_body_load(mbs, items, drag)
    with pytest.raises(fb.ParameterError, match="already has a drag contribution"):
        add_body_load(mbs, items, drag)
    mbs.Assemble()
    np.testing.assert_allclose(integrate(mbs, items, t, tolerance=1e-12), reference, rtol=0.0, atol=1e-9)
    with pytest.raises(fb.ParameterError, match="the loads drag need deformation='dynamic'"):
        GalerkinModel(sc.replace(deformation="quasi_static"), loads=(drag,))


class RigidRotationBasis(SubsetBasis):
    """A basis whose last w and psi fields are the rigid rotation (w = X1 - 1, psi = 1): a singular FFRF mass."""

    def w(self, x, derivative=0):
        rot = np.ones_like(x) if derivative == 1 else (x - 1.0 if derivative == 0 else np.zeros_like(x))
        return np.column_stack([self.modes.w(x, derivative)[:, :1], rot])

    def psi(self, x, derivative=0):
        rot = np.ones_like(x) if derivative == 0 else np.zeros_like(x)
        return np.column_stack([self.modes.psi(x, derivative)[:, :2], rot])


def test_a_basis_that_repeats_a_rigid_motion_is_refused():
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=1.0, basis=RigidRotationBasis(fb.paper_beam()))
    with pytest.raises(fb.ParameterError, match="basis makes the FFRF mass matrix singular"):
        fb.simulate(sc)
