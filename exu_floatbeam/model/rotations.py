"""Rotations in space: the SO(3) exponential and logarithm, unit quaternions and the tangent operators.

Conventions (used by the spatial model, :mod:`~exu_floatbeam.model.spatial_body`):

* a rotation vector ``theta`` (axis times angle, ``a = |theta|``) maps to ``exp([theta]x)`` (Rodrigues);
  :func:`log_so3` is its inverse with ``a`` in ``[0, pi]``;
* a unit quaternion ``p = (p0, p1, p2, p3)`` (scalar first) is the rotation ``R(p)``; its rate for the
  body-frame angular velocity ``omega`` is ``p_dot = 1/2 p (x) (0, omega)`` (:func:`quaternion_rate`);
* the left tangent operator ``T(theta)`` (the left Jacobian of ``exp``) gives the variation
  ``delta exp([theta]x) = [T(theta) delta_theta]x exp([theta]x)``; the right one is ``T(-theta)`` =
  ``T(theta)^T``, and the material curvature of ``Lambda(X) = exp([theta(X)]x)`` is
  ``K = T(-theta) theta'`` (``[K]x = Lambda^T Lambda'``):

      T(theta) = I + c1(a) [theta]x + c2(a) [theta]x^2,  c1 = (1 - cos a)/a^2,  c2 = (a - sin a)/a^3,

  with the derivatives ``d1 = c1'(a)/a`` and ``d2 = c2'(a)/a`` that the exact-strain law needs; every
  coefficient switches to its Taylor series for small ``a`` (no cancellation, no division by zero).

All functions are vectorized over leading dimensions.
"""

from __future__ import annotations

import math

import numpy as np

_SERIES = 1.0      # below this angle the coefficients use their Taylor series
_TERMS = 10        # terms of each series: the first left out is below 1e-18 at a = 1


def skew(v) -> np.ndarray:
    """The cross-product matrix ``[v]x`` (``[v]x w = v x w``).

    Parameters
    ----------
    v : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def vee(m) -> np.ndarray:
    """The axial vector of the skew part of ``m``: ``vee([v]x) = v``.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    m = np.asarray(m, dtype=float)
    return 0.5 * np.stack([m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]],
                          axis=-1)


def _angle(theta):
    theta = np.asarray(theta, dtype=float)
    return theta, np.sqrt(np.sum(theta * theta, axis=-1))


def _series(a2, offset: int, derivative: bool):
    """Taylor series in ``a2 = a^2`` of ``sum (-1)^k a^(2k) / (2k + offset)!`` (or of its derivative over a)."""
    terms = range(1, _TERMS) if derivative else range(_TERMS)
    out = np.zeros_like(a2)
    for k in reversed(terms):
        coefficient = (-1.0) ** k / math.factorial(2 * k + offset) * (2 * k if derivative else 1)
        out = out * a2 + coefficient
    return out


def tangent_coefficients(a) -> tuple[np.ndarray, ...]:
    """``sin(a)/a``, ``c1 = (1 - cos a)/a^2``, ``c2 = (a - sin a)/a^3``, ``d1 = c1'/a``, ``d2 = c2'/a``.

    Below ``a = 1`` the Taylor series (to round-off), above it the closed forms (their cancellation then
    costs less than 1e-13 relative).

    Parameters
    ----------
    a : array_like
        Rotation angles >= 0.

    Returns
    -------
    tuple of ndarray
        Five arrays of the shape of ``a``.
    """
    a = np.asarray(a, dtype=float)
    small = a < _SERIES
    x = np.where(small, 1.0, a)
    a2 = a * a
    sin, cos = np.sin(x), np.cos(x)
    sinc = np.where(small, _series(a2, 1, False), sin / x)
    c1 = np.where(small, _series(a2, 2, False), (1.0 - cos) / x ** 2)
    c2 = np.where(small, _series(a2, 3, False), (x - sin) / x ** 3)
    d1 = np.where(small, _series(a2, 2, True), (x * sin - 2.0 * (1.0 - cos)) / x ** 4)
    d2 = np.where(small, _series(a2, 3, True), (3.0 * sin - x * cos - 2.0 * x) / x ** 5)
    return sinc, c1, c2, d1, d2


def exp_so3(theta) -> np.ndarray:
    """``exp([theta]x)``: the rotation of the rotation vector ``theta`` (Rodrigues).

    Parameters
    ----------
    theta : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    theta, a = _angle(theta)
    sinc, c1, _, _, _ = tangent_coefficients(a)
    k = skew(theta)
    return np.eye(3) + sinc[..., None, None] * k + c1[..., None, None] * (k @ k)


def log_so3(rotation) -> np.ndarray:
    """The rotation vector of a rotation matrix, angle in ``[0, pi]`` (inverse of :func:`exp_so3`).

    Through the unit quaternion (:func:`matrix_to_quaternion`), which stays accurate near 0 and near pi.

    Parameters
    ----------
    rotation : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)
    """
    return quaternion_to_rotation_vector(matrix_to_quaternion(rotation))


def quaternion_to_rotation_vector(p) -> np.ndarray:
    """Rotation vector of a (unit) quaternion, angle in ``[0, pi]`` (the sign of p does not matter).

    Parameters
    ----------
    p : array_like, shape (..., 4)
        Scalar first; normalized here.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    p = np.where(p[..., :1] < 0.0, -p, p)
    s = np.linalg.norm(p[..., 1:], axis=-1)
    half = np.arctan2(s, p[..., 0])                    # a / 2 in [0, pi/2]
    small = s < 1e-8
    factor = np.where(small, 2.0 / np.where(small, p[..., 0], 1.0), 2.0 * half / np.where(small, 1.0, s))
    return factor[..., None] * p[..., 1:]


def rotation_vector_to_quaternion(theta) -> np.ndarray:
    """The unit quaternion (scalar first, ``p0 >= 0``) of a rotation vector.

    Parameters
    ----------
    theta : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    theta, a = _angle(theta)
    half = 0.5 * a
    sinc_half = tangent_coefficients(half)[0]
    return np.concatenate([np.cos(half)[..., None], 0.5 * sinc_half[..., None] * theta], axis=-1)


def quaternion_to_matrix(p) -> np.ndarray:
    """The rotation matrix of a quaternion (normalized here; scalar first).

    Parameters
    ----------
    p : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    w, x, y, z = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    out = np.empty(p.shape[:-1] + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    out[..., 2, 0], out[..., 2, 1], out[..., 2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return out


def matrix_to_quaternion(rotation) -> np.ndarray:
    """The unit quaternion (scalar first, ``p0 >= 0``) of a rotation matrix (Shepperd's stable branch choice).

    Parameters
    ----------
    rotation : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    r = np.asarray(rotation, dtype=float)
    shape = r.shape[:-2]
    r = r.reshape(-1, 3, 3)
    trace = r[:, 0, 0] + r[:, 1, 1] + r[:, 2, 2]
    candidates = np.stack([trace, r[:, 0, 0], r[:, 1, 1], r[:, 2, 2]], axis=1)
    branch = np.argmax(candidates, axis=1)
    out = np.empty((len(r), 4))
    for k in range(4):
        rows = branch == k
        m = r[rows]
        if not rows.any():
            continue
        if k == 0:
            q = np.stack([1.0 + trace[rows], m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0],
                          m[:, 1, 0] - m[:, 0, 1]], axis=1)
        else:
            i, j, l = k - 1, k % 3, (k + 1) % 3
            q = np.empty((len(m), 4))
            q[:, 0] = m[:, l, j] - m[:, j, l]
            q[:, 1 + i] = 1.0 + m[:, i, i] - m[:, j, j] - m[:, l, l]
            q[:, 1 + j] = m[:, j, i] + m[:, i, j]
            q[:, 1 + l] = m[:, l, i] + m[:, i, l]
        out[rows] = q
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    out = np.where(out[:, :1] < 0.0, -out, out)
    return out.reshape(shape + (4,))


def quaternion_multiply(p, r) -> np.ndarray:
    """The Hamilton product ``p (x) r`` (scalar first): the rotation ``R(p) R(r)``.

    Parameters
    ----------
    p, r : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    p, r = np.asarray(p, dtype=float), np.asarray(r, dtype=float)
    p0, pv, r0, rv = p[..., :1], p[..., 1:], r[..., :1], r[..., 1:]
    return np.concatenate([p0 * r0 - np.sum(pv * rv, axis=-1, keepdims=True),
                           p0 * rv + r0 * pv + np.cross(pv, rv)], axis=-1)


def quaternion_rate(p, omega) -> np.ndarray:
    """``p_dot = 1/2 p (x) (0, omega)`` for the body-frame angular velocity ``omega`` (``R_dot = R [omega]x``).

    Parameters
    ----------
    p : array_like, shape (..., 4)
    omega : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    omega = np.asarray(omega, dtype=float)
    zero = np.zeros(omega.shape[:-1] + (1,))
    return 0.5 * quaternion_multiply(p, np.concatenate([zero, omega], axis=-1))


def left_jacobian(theta) -> np.ndarray:
    """The left tangent operator ``T(theta)`` of the exponential map (module docstring).

    Parameters
    ----------
    theta : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    theta, a = _angle(theta)
    _, c1, c2, _, _ = tangent_coefficients(a)
    k = skew(theta)
    return np.eye(3) + c1[..., None, None] * k + c2[..., None, None] * (k @ k)


def material_curvature(theta, theta_prime) -> np.ndarray:
    """``K = T(-theta) theta'``: ``[K]x = Lambda^T Lambda'`` for ``Lambda = exp([theta]x)``.

    Parameters
    ----------
    theta, theta_prime : array_like, shape (..., 3)
        The rotation vector field and its derivative along the axis.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    theta, a = _angle(theta)
    theta_prime = np.asarray(theta_prime, dtype=float)
    _, c1, c2, _, _ = tangent_coefficients(a)
    v = np.cross(theta, theta_prime)
    return theta_prime - c1[..., None] * v + c2[..., None] * np.cross(theta, v)
