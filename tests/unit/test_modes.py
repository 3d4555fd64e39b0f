"""Free-free Timoshenko modes: limits, the FE cross-check, orthogonality, boundary conditions."""
import numpy as np
import pytest

from exu_floatbeam import BeamParameters, ParameterError, axial_frequencies, bending_frequencies, modal_basis
from exu_floatbeam.model.fe import fe_bending_frequencies
from exu_floatbeam.model.modes import euler_bernoulli_roots

ALPHA1 = 3.12
EB_ROOTS = np.array([4.730040745, 7.853204624, 10.99560784])
SLENDERNESS = (10, 20, 50, 100)


def beam(slenderness, alpha1=ALPHA1):
    return BeamParameters.nondimensional(alpha1=alpha1, alpha2=1.0 / slenderness ** 2)


def gauss(n=240):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def test_euler_bernoulli_roots_of_cos_cosh():
    np.testing.assert_allclose(euler_bernoulli_roots(3), EB_ROOTS, rtol=0, atol=1e-8)


def test_timoshenko_tends_to_euler_bernoulli_limit():
    # The Timoshenko correction is O(a^2 (1 + alpha1) alpha2): below 1e-11 at alpha2 = 1e-14.
    b = BeamParameters.nondimensional(alpha1=ALPHA1, alpha2=1e-14)
    a = np.sqrt(bending_frequencies(b, 3) / np.sqrt(b.alpha1 * b.alpha2))
    np.testing.assert_allclose(a, EB_ROOTS, rtol=0, atol=1e-8)


@pytest.mark.parametrize("slenderness", SLENDERNESS)
def test_analytic_frequencies_match_extrapolated_fe(slenderness):
    b = beam(slenderness)
    analytic = bending_frequencies(b, 5)
    fe = fe_bending_frequencies(b.alpha1, b.alpha2, 5)
    np.testing.assert_allclose(analytic, fe, rtol=1e-6)
    # the root count agrees too: FE finds no mode below analytic[-1] that the scan missed
    fe6 = fe_bending_frequencies(b.alpha1, b.alpha2, 6, extrapolate=False, n_elements=400)
    assert np.count_nonzero(fe6 < analytic[-1] * (1 - 1e-4)) == 4


def test_modes_above_cut_off_are_found():
    b = beam(10)  # cut-off 1/sqrt(alpha2) = 10
    omega = bending_frequencies(b, 5)
    assert np.count_nonzero(omega > 1.0 / np.sqrt(b.alpha2)) >= 2


def test_axial_frequencies():
    b = beam(20, alpha1=2.5)
    np.testing.assert_allclose(axial_frequencies(b, 4), np.pi * np.arange(1, 5) * np.sqrt(2.5), rtol=1e-15)


@pytest.mark.parametrize("slenderness", SLENDERNESS)
def test_orthonormal_in_kinetic_energy_product(slenderness):
    b = beam(slenderness)
    basis = modal_basis(b, 6)
    x, w = gauss()
    wv, pv, uv = basis.w(x), basis.psi(x), basis.u(x)
    gram = (wv * w[:, None]).T @ wv + b.alpha2 * (pv * w[:, None]).T @ pv
    np.testing.assert_allclose(gram, np.eye(6), atol=1e-10)
    np.testing.assert_allclose((uv * w[:, None]).T @ uv, np.eye(6), atol=1e-10)
    # orthogonal to the rigid modes: translation (w = 1) and rotation (w = X1 - 1/2, psi = 1)
    np.testing.assert_allclose(w @ wv, 0.0, atol=1e-10)
    np.testing.assert_allclose(w @ (wv * (x[:, None] - 0.5)) + b.alpha2 * (w @ pv), 0.0, atol=1e-10)
    np.testing.assert_allclose(w @ uv, 0.0, atol=1e-10)


@pytest.mark.parametrize("slenderness", SLENDERNESS)
def test_free_end_conditions_and_strong_form(slenderness):
    b = beam(slenderness)
    basis = modal_basis(b, 6)
    ends = np.array([0.0, 1.0])
    np.testing.assert_allclose(basis.w(ends, 1) - basis.psi(ends), 0.0, atol=1e-8)  # shear force
    np.testing.assert_allclose(basis.psi(ends, 1), 0.0, atol=1e-8)                 # bending moment
    np.testing.assert_allclose(basis.u(ends, 1), 0.0, atol=1e-8)                   # axial force
    x = np.linspace(0.0, 1.0, 11)
    om2 = basis.bending_frequencies ** 2
    r1 = basis.w(x, 2) - basis.psi(x, 1) + om2 * basis.w(x)
    r2 = b.alpha1 * b.alpha2 * basis.psi(x, 2) + basis.w(x, 1) - basis.psi(x) + b.alpha2 * om2 * basis.psi(x)
    np.testing.assert_allclose(r1, 0.0, atol=1e-8 * om2.max())
    np.testing.assert_allclose(r2, 0.0, atol=1e-8 * om2.max())


def test_derivatives_match_finite_differences():
    basis = modal_basis(beam(20), 4)
    x = np.linspace(0.05, 0.95, 7)
    h = 1e-5
    for f in (basis.u, basis.w, basis.psi):
        np.testing.assert_allclose(f(x, 1), (f(x + h) - f(x - h)) / (2 * h), atol=1e-6 * np.abs(f(x, 1)).max())
        np.testing.assert_allclose(f(x, 2), (f(x + h, 1) - f(x - h, 1)) / (2 * h), atol=1e-6 * np.abs(f(x, 2)).max())


def test_symmetry_flags_and_sign_convention():
    basis = modal_basis(beam(30), 4)
    x = np.linspace(0.0, 1.0, 9)
    w, w_mirror = basis.w(x), basis.w(1.0 - x)
    for k, sym in enumerate(basis.symmetric):
        np.testing.assert_allclose(w_mirror[:, k], w[:, k] if sym else -w[:, k], atol=1e-10)
    assert np.all(basis.w(np.array([1.0]))[0] > 0.0)
    assert list(basis.symmetric) == [True, False, True, False]


@pytest.mark.parametrize("call, match", [
    (lambda: bending_frequencies(beam(10), 0), "n must be >= 1, got 0"),
    (lambda: modal_basis(beam(10), 1.5), "n_modes must be an integer >= 1, got 1.5"),
    (lambda: bending_frequencies("beam", 2), "beam must be a BeamParameters, got str"),
    (lambda: modal_basis(beam(10), 2).w([0.5], derivative=3), "derivative must be 0, 1 or 2, got 3"),
    (lambda: modal_basis(beam(10), 2).w([np.nan]), "x must be a 1-D array of finite X1 values"),
])
def test_bad_input(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
