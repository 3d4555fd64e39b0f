"""The fidelity candidates of validation/frame_candidates.py are what they claim to be.

(a) the exact section rotation: mass matrix and quadratic-velocity forces equal Lagrange's equations of the
kinetic energy of the point cloud with the exact section kinematics (sympy); (b) the mean-axis frame: the
projected fields are mass-orthogonal to the rigid motions and span, with them, the same space as the basis;
the head frame reproduces the package's body (to the round-off of its sums).
"""
import numpy as np
import pytest
import sympy as sp

import exu_floatbeam as fb
from exu_floatbeam.galerkin import GalerkinModel, GalerkinOptions
from exu_floatbeam.model.body import make_body
from exu_floatbeam.model.stations import station_psi
from validation import frame_candidates as fc


@pytest.fixture(scope="module")
def beam():
    return fb.BeamParameters.nondimensional(alpha1=2.7, alpha2=0.013)


def test_head_frame_is_the_package_body():
    sc = fc.scenario(0.02, 0.03, n_modes=2, t_end=1.0).replace(basis="krylov", elastic="exact_strain")
    package = GalerkinModel(sc, options=GalerkinOptions(backend="numpy"))
    body = fc.candidate_body(sc.beam, package.body.basis, frame="head", n_stations=sc.n_stations)
    # The candidate's fields are the appended body's seen through the embedding T (0s and 1s): the same sums over
    # the stations, but of arrays of another size, which BLAS may block, and so sum, in another order. An entry
    # then moves by up to about (stations) eps times the largest term of its sum: the entry itself, or a product
    # of two fields at a station (up to max|S|^2 = 31). Measured: 22 of the 400 stiffness entries, those of size
    # 1e-11 in a matrix whose largest is 8.2e3, differ by up to 3.4e-14 on one CPU (1.8e-14 on another).
    largest_term = np.abs(package.body.shapes).max() ** 2
    for name in ("shapes", "modal_mass", "g0", "gyro", "h0", "shape_sum", "stiffness", "head_shape"):
        theirs = np.asarray(getattr(package.body, name))
        tol = len(package.body.stations) * np.finfo(float).eps * max(np.abs(theirs).max(), largest_term)
        np.testing.assert_allclose(getattr(body, name), theirs, rtol=0.0, atol=tol, err_msg=name)
    law = fc.TransformedLaw("exact_strain", body.appended, body.transform)
    candidate = GalerkinModel(sc.replace(elastic=law), body=body, options=GalerkinOptions(backend="numpy"))
    y = package.initial_state() + 1e-2 * np.random.default_rng(3).standard_normal(package.initial_state().shape)
    np.testing.assert_allclose(candidate.rhs(0.4, y), package.rhs(0.4, y), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("basis", ["free_free", "krylov"])
def test_mean_axis_fields_are_orthogonal_to_the_rigid_motions_with_the_same_span(beam, basis):
    inner = fc.scenario(0.0, 0.0, n_modes=2).replace(basis=basis).basis.build(beam, 2)
    head = make_body(beam, inner)
    body = fc.candidate_body(beam, inner, frame="mean_axis")
    assert np.abs(body.shape_sum).max() < 1e-13 and np.abs(body.g0).max() < 1e-13
    assert np.abs(head.g0).max() > 1e-4                    # the head frame is not a mean-axis frame
    pm = head.point_mass
    rigid = np.stack([np.tile([1.0, 0.0], (len(pm), 1)), np.tile([0.0, 1.0], (len(pm), 1)),
                      head.local_positions @ np.array([[0.0, 1.0], [-1.0, 0.0]])], axis=2)   # J ubar0
    span = np.concatenate([rigid, head.shapes], axis=2).reshape(-1, 3 + head.n_elastic)
    both = np.concatenate([span, body.shapes.reshape(-1, body.n_elastic)], axis=1)
    assert np.linalg.matrix_rank(both, tol=1e-10) == np.linalg.matrix_rank(span, tol=1e-10) == span.shape[1]


def test_exact_section_rotation_is_lagranges_equations(beam):
    body = fc.candidate_body(beam, make_body(beam, 1).basis, frame="mean_axis", exact_rotation=True, n_stations=4)
    nc = body.n_coordinates
    z, zd = sp.symbols(f"z0:{nc}"), sp.symbols(f"zd0:{nc}")
    rot = sp.Matrix([[sp.cos(z[2]), -sp.sin(z[2])], [sp.sin(z[2]), sp.cos(z[2])]])
    q = sp.Matrix(z[3:])
    psi_rows, r = station_psi(body), body.radius
    energy = 0
    for j, x1 in enumerate(body.stations):
        u = (sp.Matrix([body.axis_shapes[j, 0].tolist()]) * q)[0]
        w = (sp.Matrix([body.axis_shapes[j, 1].tolist()]) * q)[0]
        psi = (sp.Matrix([psi_rows[j].tolist()]) * q)[0]
        for x2 in (-r, r):
            chi = sp.Matrix(z[:2]) + rot * sp.Matrix([x1 - 1.0 + u - x2 * sp.sin(psi), w + x2 * sp.cos(psi)])
            vel = chi.jacobian(z) * sp.Matrix(zd)
            energy += 0.25 * float(body.weights[j]) * (vel.T * vel)[0]
    mass = sp.hessian(energy, zd)
    mixed = sp.Matrix([sp.diff(energy, v) for v in zd]).jacobian(z) * sp.Matrix(zd)
    qv = sp.Matrix([sp.diff(energy, v) for v in z]) - mixed
    mass_fn, qv_fn = (sp.lambdify(list(z) + list(zd), e, "numpy") for e in (mass, qv))
    rng = np.random.default_rng(5)
    for _ in range(3):
        zeta = rng.normal(size=nc) * np.array([2, 2, 2] + [0.2] * (nc - 3))
        zeta_dot = rng.normal(size=nc)
        args = list(zeta) + list(zeta_dot)
        np.testing.assert_allclose(body.mass_matrix(zeta[2], zeta[3:]), np.array(mass_fn(*args), dtype=float),
                                   rtol=1e-11, atol=1e-12)
        np.testing.assert_allclose(body.quadratic_velocity(zeta[2], zeta[3:], zeta_dot[2], zeta_dot[3:]),
                                   np.array(qv_fn(*args), dtype=float).ravel(), rtol=1e-10, atol=1e-11)
    force = rng.normal(size=nc)
    np.testing.assert_allclose(body.mass_matrix(zeta[2], zeta[3:]) @ body.accelerations(zeta[2], zeta[3:], force),
                               force, atol=1e-10)
