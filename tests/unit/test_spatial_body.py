"""The spatial floating body: its point cloud, mass matrix and quadratic-velocity forces.

The equations are proven by what they must conserve: at random states (large rotations, deformation, velocities)
the instantaneous rates of the energy, the linear momentum and the angular momentum of the free body vanish, and
on motions in the e1-e2 plane the body is the planar one (whose equations tests/unit/test_lagrangian.py checks
against Lagrange's equations by sympy).
"""
import numpy as np
import pytest

from exu_floatbeam.galerkin.engine import GalerkinOptions
from exu_floatbeam.galerkin.spatial_engine import SpatialGalerkinModel
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.rotations import exp_so3, quaternion_to_matrix, rotation_vector_to_quaternion, skew
from exu_floatbeam.model.spatial_beam import SpatialBeamParameters
from exu_floatbeam.model.spatial_body import make_spatial_body
from exu_floatbeam.spatial_scenario import spatial_scenario

BEAM = SpatialBeamParameters.nondimensional(alpha1=3.12, alpha2=1.0 / 300.0, alpha3=1.0 / 180.0,
                                            torsional_stiffness=0.004)


@pytest.fixture(scope="module")
def body():
    return make_spatial_body(BEAM, 2)


def _state(body, rng, amplitude=0.05):
    m = body.n_elastic
    return exp_so3(rng.normal(size=3)), amplitude * rng.normal(size=m), rng.normal(size=6 + m)


def test_the_cloud_has_the_section_moments(body):
    x1, x2, x3 = body.local_positions.T.copy()
    for k, station in enumerate(body.stations):
        at = np.isclose(x1, station - 1.0)
        mass, a, b = body.point_mass[at], x2[at], x3[at]
        assert mass.sum() == pytest.approx(body.weights[k])
        assert mass @ a == pytest.approx(0.0, abs=1e-18) and mass @ b == pytest.approx(0.0, abs=1e-18)
        assert mass @ a ** 2 == pytest.approx(BEAM.alpha2 * body.weights[k])
        assert mass @ b ** 2 == pytest.approx(BEAM.alpha3 * body.weights[k])
        assert mass @ (a * b) == pytest.approx(0.0, abs=1e-18)


def test_mass_matrix_is_the_point_sum_and_accelerations_solve_it(body):
    rng = np.random.default_rng(0)
    rotation, q, _ = _state(body, rng)
    ubar = body.local_positions + body.shapes @ q
    jac = np.zeros((len(ubar), 3, body.n_velocities))
    jac[:, :, :3] = np.eye(3)
    jac[:, :, 3:6] = -rotation @ skew(ubar)
    jac[:, :, 6:] = rotation @ body.shapes
    direct = np.einsum("p,pia,pib->ab", body.point_mass, jac, jac)
    mass = body.mass_matrix(rotation, q)
    assert np.allclose(mass, direct, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(mass) > 0.0)
    force = rng.normal(size=body.n_velocities)
    assert np.allclose(body.accelerations(rotation, q, force), np.linalg.solve(mass, force), rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("elastic", ("linear", "exact_strain"))
def test_free_body_conserves_energy_and_momenta_instantaneously(elastic):
    """d/dt of E, P, H along the exact rate at random states: every term of Q_v and M enters."""
    model = SpatialGalerkinModel(spatial_scenario(path_following=False, elastic=elastic, beam=BEAM),
                                 GalerkinOptions(backend="numpy"))
    b, m = model.body, model.m
    rng = np.random.default_rng(5)

    def invariants(y):
        r, q, nu = quaternion_to_matrix(y[3:7]), y[7:7 + m], y[7 + m:]
        return np.concatenate([[model.energy(y)], b.linear_momentum(r, q, nu),
                               b.angular_momentum(y[:3], r, q, nu)])

    for _ in range(4):
        y = model.initial_state()
        y[:3] = rng.normal(size=3)
        y[3:7] = rotation_vector_to_quaternion(rng.normal(size=3) * 1.5)
        y[7:7 + m] = 0.05 * rng.normal(size=m)
        y[7 + m:] = rng.normal(size=6 + m)
        rate = model.reference_rhs(0.0, y)
        h = 1e-5
        change = (invariants(y + h * rate) - invariants(y - h * rate)) / (2 * h)
        scale = np.abs(invariants(y)).max() + np.abs(rate).max()
        assert np.abs(change).max() < 1e-7 * scale, change


def test_motion_in_the_plane_is_the_planar_body(body):
    planar = make_body(BEAM.planar, 2)
    lay = body.layout
    rng = np.random.default_rng(7)
    theta = 0.8
    q = np.zeros(body.n_elastic)
    q[lay.planar] = 0.05 * rng.normal(size=planar.n_elastic)
    nu = np.zeros(body.n_velocities)
    nu[:2], nu[5], nu[6:6 + planar.n_elastic] = rng.normal(size=2), rng.normal(), rng.normal(size=planar.n_elastic)
    rotation = exp_so3(np.array([0.0, 0.0, theta]))
    rows = [0, 1, 5] + list(range(6, 6 + planar.n_elastic))
    m3 = body.mass_matrix(rotation, q)[np.ix_(rows, rows)]
    assert np.allclose(m3, planar.mass_matrix(theta, q[lay.planar]), atol=1e-14)
    qv = body.quadratic_velocity(rotation, q, nu[3:6], nu[6:])
    planar_qv = planar.quadratic_velocity(theta, q[lay.planar], nu[5], nu[6:6 + planar.n_elastic])
    assert np.allclose(qv[rows], planar_qv, atol=1e-13)
    assert np.allclose(np.delete(qv, rows), 0.0, atol=1e-14)          # no out-of-plane force


def test_the_equations_do_not_depend_on_the_global_orientation(body):
    rng = np.random.default_rng(9)
    rotation, q, nu = _state(body, rng)
    turn = exp_so3(np.array([0.3, -1.2, 2.0]))
    force = body.quadratic_velocity(rotation, q, nu[3:6], nu[6:])
    turned_force = body.quadratic_velocity(turn @ rotation, q, nu[3:6], nu[6:])
    assert np.allclose(turned_force[:3], turn @ force[:3]) and np.allclose(turned_force[3:], force[3:])
    acc = body.accelerations(rotation, q, force)
    turned = body.accelerations(turn @ rotation, q, turned_force)
    assert np.allclose(turned[:3], turn @ acc[:3], atol=1e-12) and np.allclose(turned[3:], acc[3:], atol=1e-12)
