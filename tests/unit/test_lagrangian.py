"""The equations of motion of body.py equal Lagrange's equations of T built from eq. (5).

DESIGN E3: the paper's C in (8a) is not used. Here sympy differentiates the
kinetic energy T = 1/2 sum m |chi_dot|^2 of the point cloud (chi from eq. (1)
with the Timoshenko displacement field, delta = 1) and the result must equal
``mass_matrix`` and ``quadratic_velocity`` at random states.
"""
import numpy as np
import pytest
import sympy as sp

from exu_floatbeam import BeamParameters
from exu_floatbeam.model.body import make_body


@pytest.fixture(scope="module")
def lagrange():
    beam = BeamParameters.nondimensional(alpha1=2.7, alpha2=0.013)
    body = make_body(beam, 1, n_stations=4)
    nc = body.n_coordinates
    z = sp.symbols(f"z0:{nc}")
    zd = sp.symbols(f"zd0:{nc}")
    th = z[2]
    rot = sp.Matrix([[sp.cos(th), -sp.sin(th)], [sp.sin(th), sp.cos(th)]])
    q = sp.Matrix(z[3:])
    qd = sp.Matrix(zd[3:])
    T = 0
    for m, u0, s in zip(body.point_mass, body.local_positions, body.shapes):
        S = sp.Matrix(s.tolist())
        ubar = sp.Matrix(u0.tolist()) + S * q
        # eq. (5): chi_dot = d_dot + A (theta_dot J ubar + S q_dot)
        local_vel = zd[2] * sp.Matrix([-ubar[1], ubar[0]]) + S * qd
        vel = sp.Matrix(zd[:2]) + rot * local_vel
        T += sp.Rational(1, 2) * float(m) * (vel.T * vel)[0]
    mass = sp.hessian(T, zd)
    dT_dzd = sp.Matrix([sp.diff(T, v) for v in zd])
    # d/dt dT/dzd = M zdd + (d/dz dT/dzd) zd ;  Q_v = dT/dz - (d/dz dT/dzd) zd
    mixed = dT_dzd.jacobian(z) * sp.Matrix(zd)
    qv = sp.Matrix([sp.diff(T, v) for v in z]) - mixed
    args = list(z) + list(zd)
    return body, sp.lambdify(args, mass, "numpy"), sp.lambdify(args, qv, "numpy")


def test_mass_matrix_and_quadratic_velocity_from_lagrangian(lagrange):
    body, mass_fn, qv_fn = lagrange
    rng = np.random.default_rng(7)
    nc = body.n_coordinates
    for _ in range(5):
        zeta = rng.normal(size=nc) * np.array([3, 3, 2] + [0.05] * (nc - 3))
        zeta_dot = rng.normal(size=nc)
        args = list(zeta) + list(zeta_dot)
        np.testing.assert_allclose(body.mass_matrix(zeta[2], zeta[3:]), np.array(mass_fn(*args), dtype=float),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(body.quadratic_velocity(zeta[2], zeta[3:], zeta_dot[2], zeta_dot[3:]),
                                   np.array(qv_fn(*args), dtype=float).ravel(), rtol=1e-11, atol=1e-11)


def test_paper_M33_is_alpha2_one_plus_psi_squared(lagrange):
    """E2: with u = w = 0 the theta-theta entry per unit length is alpha2 (1 + psi^2) + q1^2 + q2^2."""
    body, mass_fn, _ = lagrange
    nc = body.n_coordinates
    zeta = np.zeros(nc)
    zeta[5] = 0.3  # c: psi only
    m33 = body.mass_matrix(0.0, zeta[3:])[2, 2]
    psi = body.basis.psi(body.stations) @ zeta[3:][body.layout.psi]
    x1 = body.stations
    expected = body.weights @ (body.beam.alpha2 * (1.0 + psi ** 2) + (x1 - 1.0) ** 2)
    assert m33 == pytest.approx(expected, rel=1e-13)
