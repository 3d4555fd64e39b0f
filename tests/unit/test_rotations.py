"""The SO(3) tools of the spatial model: exponential and logarithm, quaternions, tangent operators."""
import numpy as np
import pytest

from exu_floatbeam.model.rotations import (
    exp_so3,
    left_jacobian,
    log_so3,
    material_curvature,
    matrix_to_quaternion,
    quaternion_multiply,
    quaternion_rate,
    quaternion_to_matrix,
    rotation_vector_to_quaternion,
    skew,
    tangent_coefficients,
    vee,
)

ANGLES = (0.0, 1e-9, 1e-4, 0.3, 0.999, 1.001, 2.0, 3.0, np.pi - 1e-7)


def _vectors(rng, angle):
    v = rng.normal(size=3)
    return angle * v / np.linalg.norm(v)


@pytest.mark.parametrize("angle", ANGLES)
def test_exp_is_a_rotation_and_log_inverts_it(angle):
    theta = _vectors(np.random.default_rng(1), angle)
    r = exp_so3(theta)
    assert np.allclose(r.T @ r, np.eye(3), atol=1e-15) and np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)
    assert np.allclose(log_so3(r), theta, atol=1e-12 * max(1.0, angle) + (1e-6 if angle > 3.1 else 0.0))
    # exp of the skew matrix by its series
    series, term = np.eye(3), np.eye(3)
    for k in range(1, 40):
        term = term @ skew(theta) / k
        series = series + term
    assert np.allclose(r, series, atol=1e-14)


def test_quaternions_and_matrices_agree():
    rng = np.random.default_rng(2)
    for angle in ANGLES:
        theta = _vectors(rng, angle)
        p = rotation_vector_to_quaternion(theta)
        assert np.linalg.norm(p) == pytest.approx(1.0, abs=1e-15)
        assert np.allclose(quaternion_to_matrix(p), exp_so3(theta), atol=1e-14)
        assert np.allclose(matrix_to_quaternion(exp_so3(theta)), p, atol=1e-12)
    a, b = _vectors(rng, 0.7), _vectors(rng, 2.1)
    product = quaternion_multiply(rotation_vector_to_quaternion(a), rotation_vector_to_quaternion(b))
    assert np.allclose(quaternion_to_matrix(product), exp_so3(a) @ exp_so3(b), atol=1e-14)


def test_quaternion_rate_is_the_body_angular_velocity():
    rng = np.random.default_rng(3)
    p = rotation_vector_to_quaternion(_vectors(rng, 1.3))
    omega = rng.normal(size=3)
    h = 1e-6
    r_dot = (quaternion_to_matrix(p + h * quaternion_rate(p, omega)) - quaternion_to_matrix(p - h * quaternion_rate(
        p, omega))) / (2 * h)
    assert np.allclose(quaternion_to_matrix(p).T @ r_dot, skew(omega), atol=1e-8)


@pytest.mark.parametrize("angle", (1e-6, 0.5, 0.99, 1.01, 2.9))
def test_left_jacobian_and_material_curvature_are_the_derivatives_of_exp(angle):
    rng = np.random.default_rng(4)
    theta, direction = _vectors(rng, angle), rng.normal(size=3)
    h = 1e-6
    derivative = (exp_so3(theta + h * direction) - exp_so3(theta - h * direction)) / (2 * h)
    r = exp_so3(theta)
    assert np.allclose(vee(derivative @ r.T), left_jacobian(theta) @ direction, atol=1e-8)
    assert np.allclose(vee(r.T @ derivative), material_curvature(theta, direction), atol=1e-8)


def test_tangent_coefficients_are_smooth_across_the_series_switch():
    a = np.linspace(0.9, 1.1, 2001)
    for values in tangent_coefficients(a):
        second = np.diff(values, 2)
        assert np.abs(second).max() < 1e-6, "a jump at the switch from the series to the closed forms"
    exact = tangent_coefficients(np.array([0.5, 2.0]))
    x = np.array([0.5, 2.0])
    assert np.allclose(exact[1], (1 - np.cos(x)) / x ** 2, rtol=1e-14)
    assert np.allclose(exact[2], (x - np.sin(x)) / x ** 3, rtol=1e-13)
    h = 1e-5        # d1 = c1'/a, d2 = c2'/a
    for k, deriv in ((1, 3), (2, 4)):
        slope = (tangent_coefficients(x + h)[k] - tangent_coefficients(x - h)[k]) / (2 * h)
        assert np.allclose(exact[deriv], slope / x, rtol=1e-8)
