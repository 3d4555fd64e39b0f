"""Convergence of the finite-element free-free bar and Timoshenko beam frequencies.

Linear elements with consistent mass (and one-point shear for the beam) have
eigenvalue errors c2 h^2 + c4 h^4 + ...; the unextrapolated frequencies must
converge with observed order 2, and the Richardson-extrapolated ones must be
accurate (bar: exact k*pi*sqrt(alpha1)) and independent of the mesh triple.
"""
import numpy as np
import pytest

from exu_floatbeam.errors import ParameterError, SolverError
from exu_floatbeam.model.fe import fe_axial_frequencies, fe_bending_frequencies, fe_bending_matrices

ALPHA1 = 3.12
N_MODES = 5
MESHES = np.array([50, 100, 200, 400])   # elements; h = 1 / MESHES
ORDER_BAND = (1.8, 2.2)                  # observed order, expected 2


def observed_orders(frequencies, reference):
    """Fitted order per mode from frequencies of shape (len(MESHES), N_MODES)."""
    err = np.abs(frequencies - reference) / reference
    h = 1.0 / MESHES
    return np.array([np.polyfit(np.log(h), np.log(err[:, k]), 1)[0]
                     for k in range(N_MODES)])


def test_axial_order_two_and_extrapolation_exact():
    exact = np.arange(1, N_MODES + 1) * np.pi * np.sqrt(ALPHA1)
    raw = np.array([fe_axial_frequencies(ALPHA1, N_MODES, n_elements=n,
                                         extrapolate=False) for n in MESHES])
    order = observed_orders(raw, exact)
    assert np.all((order >= ORDER_BAND[0]) & (order <= ORDER_BAND[1])), order
    # Residual after removing h^2 and h^4 is O((k pi h)^6) ~ 1e-11 at h = 1/400.
    extrapolated = fe_axial_frequencies(ALPHA1, N_MODES)
    np.testing.assert_allclose(extrapolated, exact, rtol=1e-8, atol=0)


def test_bending_euler_bernoulli_limit():
    alpha2 = 1e-8
    a = np.array([4.730040745, 7.853204624, 10.99560784, 14.13716549, 17.27875966])
    ratio = fe_bending_frequencies(ALPHA1, alpha2, N_MODES) / np.sqrt(ALPHA1 * alpha2)
    rel = ratio / a**2 - 1.0
    # Rotary inertia and shear flexibility lower omega at O(alpha2): by the
    # Rayleigh quotient, rel = -(alpha2/2) (int w'^2/int w^2
    # + alpha1 int w'''^2/int w''^2) ~ -(a^2/2) (1 + alpha1) alpha2 for large a
    # (boundary terms change the factor 1/2 by O(1/a)); here up to -6e-6.
    # Band: the correction is negative and at most twice the leading estimate;
    # the FE/extrapolation error (~1e-9) is negligible against it.
    leading = a**2 * (1.0 + ALPHA1) * alpha2
    assert np.all(rel < 0.0), rel
    assert np.all(np.abs(rel) <= leading), rel / leading
    assert np.all(np.abs(rel) >= 0.25 * leading), rel / leading


def test_bending_order_two_and_extrapolation_consistent():
    alpha2 = 1.0 / 400.0
    reference = fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=400)
    raw = np.array([fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=n,
                                           extrapolate=False) for n in MESHES])
    order = observed_orders(raw, reference)
    assert np.all((order >= ORDER_BAND[0]) & (order <= ORDER_BAND[1])), order
    # (N, 2N, 4N) vs (2N, 4N, 8N): both leave O(h^6), ~1e-10 at N = 100.
    coarse = fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=100)
    fine = fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=200)
    np.testing.assert_allclose(coarse, fine, rtol=1e-8, atol=0)


@pytest.mark.parametrize("slenderness", [10.0, 100.0])
def test_bending_extrapolation_above_cutoff(slenderness):
    # For L/r = 10 modes 4 and 5 lie above the cut-off 1/sqrt(alpha2) = 10.
    alpha2 = slenderness**-2
    coarse = fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=400)
    fine = fe_bending_frequencies(ALPHA1, alpha2, N_MODES, n_elements=800)
    assert np.all(np.diff(coarse) > 0)
    np.testing.assert_allclose(coarse, fine, rtol=1e-8, atol=0)


def test_bending_matrices_rigid_modes_and_layout():
    n_elements = 16
    mats = fe_bending_matrices(ALPHA1, 0.01, n_elements)
    n_dof = 2 * (n_elements + 1)
    assert mats.stiffness.shape == mats.mass.shape == (n_dof, n_dof)
    assert mats.nodes.shape == (n_elements + 1,)
    translation = np.zeros(n_dof)
    translation[0::2] = 1.0                      # w = 1, psi = 0
    rotation = np.zeros(n_dof)
    rotation[0::2] = mats.nodes - 0.5            # w = X - 1/2, psi = 1
    rotation[1::2] = 1.0
    for mode in (translation, rotation):
        np.testing.assert_allclose(mats.stiffness @ mode, 0.0, atol=1e-10)
    # Mass of the translation is the beam mass 1; rotary part of rotation is alpha2.
    assert translation @ mats.mass @ translation == pytest.approx(1.0, rel=1e-13)
    expected = 1.0 / 12.0 + 0.01
    assert rotation @ mats.mass @ rotation == pytest.approx(expected, rel=1e-13)


def test_unresolved_mode_order_raises():
    with pytest.raises(SolverError, match="matching modes by index"):
        fe_bending_frequencies(ALPHA1, 1e-4, N_MODES, n_elements=8)


@pytest.mark.parametrize("kwargs, match", [
    (dict(alpha1=-1.0), r"alpha1 must be finite and > 0, got -1\.0"),
    (dict(alpha1=float("nan")), r"alpha1 must be finite and > 0, got nan"),
    (dict(alpha1="3.12"), r"alpha1 must be a real number, got '3\.12'"),
    (dict(alpha2=0.0), r"alpha2 must be finite and > 0, got 0\.0"),
    (dict(alpha2=float("inf")), r"alpha2 must be finite and > 0, got inf"),
    (dict(n=0), r"n must be >= 1, got 0"),
    (dict(n=2.0), r"n must be an integer >= 1, got 2\.0"),
    (dict(n=True), r"n must be an integer >= 1, got True"),
    (dict(n_elements=7), r"n_elements must be >= 8, got 7"),
    (dict(n=60, n_elements=20), r"n=60 is too large for n_elements=20"),
    (dict(extrapolate="yes"), r"extrapolate must be True or False, got 'yes'"),
])
def test_bad_bending_input_raises(kwargs, match):
    args = dict(alpha1=ALPHA1, alpha2=0.01, n=3) | kwargs
    options = {key: args.pop(key) for key in ("n_elements", "extrapolate")
               if key in args}
    with pytest.raises(ParameterError, match=match):
        fe_bending_frequencies(args["alpha1"], args["alpha2"], args["n"], **options)


def test_bad_axial_and_matrix_input_raises():
    with pytest.raises(ParameterError, match=r"alpha1 must be finite and > 0, got 0"):
        fe_axial_frequencies(0, 3)
    with pytest.raises(ParameterError, match=r"n must be >= 1, got -2"):
        fe_axial_frequencies(ALPHA1, -2)
    with pytest.raises(ParameterError,
                       match=r"n_elements must be an integer >= 8, got 10\.5"):
        fe_bending_matrices(ALPHA1, 0.01, 10.5)
    with pytest.raises(ParameterError,
                       match=r"alpha2 must be finite and > 0, got -0\.01"):
        fe_bending_matrices(ALPHA1, -0.01, 16)
