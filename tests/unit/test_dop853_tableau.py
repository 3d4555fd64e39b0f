"""The package's DOP853 tableau (exu_floatbeam/galerkin/dop853_tableau.py): order conditions, scipy's values, and
the order observed on smooth problems.

The sums are taken with math.fsum, so that what is left is the rounding of the 30-digit constants to doubles
(a few ulps of the largest entry of a row), not the rounding of the summation.
"""
import math

import numpy as np
import pytest
from scipy.integrate import DOP853

from exu_floatbeam.galerkin import dop853_tableau as tableau

A, B, C, E3, E5 = tableau.A, tableau.B, tableau.C, tableau.E3, tableau.E5
EPS = np.finfo(float).eps


def test_shapes_and_the_explicit_structure():
    n = tableau.N_STAGES
    assert A.shape == (n, n) and B.shape == C.shape == (n,) and E3.shape == E5.shape == (n + 1,)
    assert np.all(np.triu(A) == 0.0), "an explicit method: a_ij = 0 for j >= i"
    assert C[0] == 0.0 and C[-1] == 1.0
    assert E3[-1] == E5[-1] == 0.0, "the first-same-as-last stage has no weight in the estimates"


def test_the_rows_sum_to_the_nodes():
    for i in range(tableau.N_STAGES):
        assert abs(math.fsum(A[i]) - C[i]) <= 4 * EPS * max(1.0, np.abs(A[i]).max()), i


@pytest.mark.parametrize("k", range(8))
def test_the_weights_integrate_polynomials_up_to_degree_7(k):
    # b . c^k = 1/(k+1): the quadrature conditions of order 8
    assert abs(math.fsum(B * C ** k) - 1.0 / (k + 1)) <= 4 * EPS * np.abs(B).max()


def test_the_weights_do_not_integrate_degree_8():
    # the method is of order 8, not more: the first condition beyond fails by far more than rounding
    assert abs(math.fsum(B * C ** 8) - 1.0 / 9.0) > 1e-6


def test_the_error_estimates_weigh_to_zero_and_embed_orders_5_and_3():
    assert abs(math.fsum(E5)) <= 4 * EPS * np.abs(E5).max()
    assert abs(math.fsum(E3)) <= 4 * EPS * np.abs(E3).max()
    fifth, third = B - E5[:-1], B - E3[:-1]          # the embedded solutions' weights
    for k in range(5):
        assert abs(math.fsum(fifth * C ** k) - 1.0 / (k + 1)) <= 8 * EPS * np.abs(fifth).max(), k
    for k in range(3):
        assert abs(math.fsum(third * C ** k) - 1.0 / (k + 1)) <= 4 * EPS, k
    assert abs(math.fsum(third * C ** 3) - 0.25) > 1e-3


@pytest.mark.parametrize("name", ["A", "B", "C", "E3", "E5"])
def test_the_values_are_scipys(name):
    ours, theirs = getattr(tableau, name), np.asarray(getattr(DOP853, name))
    assert ours.shape == theirs.shape
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-15)


def _fixed_steps(f, y0, t0, t1, n):
    """n steps of the tableau's 8th-order solution."""
    h, y, t = (t1 - t0) / n, np.array(y0, dtype=float), t0
    k = np.zeros((tableau.N_STAGES, len(y)))
    for _ in range(n):
        for s in range(tableau.N_STAGES):
            k[s] = f(t + C[s] * h, y + h * (A[s, :s] @ k[:s]))
        y, t = y + h * (B @ k), t + h
    return y


@pytest.mark.parametrize("problem", ["exp_sin", "pendulum"])
def test_the_observed_order_is_8(problem):
    if problem == "exp_sin":         # y' = y cos t: y = exp(sin t)
        f, y0, t1, exact = (lambda t, y: y * math.cos(t)), [1.0], 4.0, np.array([math.exp(math.sin(4.0))])
        steps = (8, 16, 32)
    else:                            # the nonlinear pendulum against a fine run of the same method
        f, y0, t1 = (lambda t, y: np.array([y[1], -math.sin(y[0])])), [1.0, 0.0], 6.0
        exact, steps = _fixed_steps(f, y0, 0.0, t1, 1000), (12, 24, 48)
    errors = [np.abs(_fixed_steps(f, y0, 0.0, t1, n) - exact).max() for n in steps]
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:])]
    assert all(7.5 < p < 8.6 for p in orders), (errors, orders)
