"""Compiled (numba) rotations of the spatial kernels: quaternion to matrix, Rodrigues, the SO(3) logarithm and
the tangent coefficients (the twins of :mod:`exu_floatbeam.model.rotations`)."""

import math

from numba import njit

_SERIES = 1.0
INLINE = dict(cache=True, error_model="numpy", inline="always")


@njit(**INLINE)
def rotation_of(p, r):
    """The rotation matrix of the quaternion p (normalized here) into r (3, 3).

    Parameters
    ----------
    p : ndarray, shape (4,)
        ``(w, x, y, z)``.
    r : ndarray, shape (3, 3)
        Overwritten.
    """
    n = math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3])
    w, x, y, z = p[0] / n, p[1] / n, p[2] / n, p[3] / n
    r[0, 0], r[0, 1], r[0, 2] = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)
    r[1, 0], r[1, 1], r[1, 2] = 2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)
    r[2, 0], r[2, 1], r[2, 2] = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)


@njit(**INLINE)
def coefficients(a):
    """``sin(a)/a, c1, c2, d1, d2`` (:func:`exu_floatbeam.model.rotations.tangent_coefficients`).

    Parameters
    ----------
    a : float
        The rotation angle, >= 0 (a series below 1).

    Returns
    -------
    tuple of 5 floats
    """
    if a < _SERIES:
        a2 = a * a
        sinc = c1 = c2 = d1 = d2 = 0.0
        f1, f2, f3 = 1.0, 2.0, 6.0          # (2k+1)!, (2k+2)!, (2k+3)!
        power, previous = 1.0, 0.0
        for k in range(10):
            sign = -1.0 if k % 2 else 1.0
            sinc += sign * power / f1
            c1 += sign * power / f2
            c2 += sign * power / f3
            if k >= 1:
                d1 += sign * 2.0 * k * previous / f2
                d2 += sign * 2.0 * k * previous / f3
            previous, power = power, power * a2
            f1 *= (2 * k + 2) * (2 * k + 3)
            f2 *= (2 * k + 3) * (2 * k + 4)
            f3 *= (2 * k + 4) * (2 * k + 5)
        return sinc, c1, c2, d1, d2
    s, c = math.sin(a), math.cos(a)
    return (s / a, (1.0 - c) / (a * a), (a - s) / a ** 3, (a * s - 2.0 * (1.0 - c)) / a ** 4,
            (3.0 * s - a * c - 2.0 * a) / a ** 5)


@njit(**INLINE)
def exp_into(t0, t1, t2, r):
    """Rodrigues: ``exp([t]x)`` into r (3, 3).

    Parameters
    ----------
    t0, t1, t2 : float
        The rotation vector.
    r : ndarray, shape (3, 3)
        Overwritten.
    """
    a = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    sinc, c1, _, _, _ = coefficients(a)
    r[0, 0] = 1.0 - c1 * (t1 * t1 + t2 * t2)
    r[1, 1] = 1.0 - c1 * (t0 * t0 + t2 * t2)
    r[2, 2] = 1.0 - c1 * (t0 * t0 + t1 * t1)
    r[0, 1], r[1, 0] = -sinc * t2 + c1 * t0 * t1, sinc * t2 + c1 * t0 * t1
    r[0, 2], r[2, 0] = sinc * t1 + c1 * t0 * t2, -sinc * t1 + c1 * t0 * t2
    r[1, 2], r[2, 1] = -sinc * t0 + c1 * t1 * t2, sinc * t0 + c1 * t1 * t2


@njit(**INLINE)
def log_of(m):
    """The rotation vector of a rotation matrix (through its quaternion, Shepperd's branch), angle in [0, pi].

    Parameters
    ----------
    m : ndarray, shape (3, 3)

    Returns
    -------
    (float, float, float)
    """
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace >= m[0, 0] and trace >= m[1, 1] and trace >= m[2, 2]:
        w, x, y, z = 1.0 + trace, m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]
    elif m[0, 0] >= m[1, 1] and m[0, 0] >= m[2, 2]:
        w, x, y, z = m[2, 1] - m[1, 2], 1.0 + m[0, 0] - m[1, 1] - m[2, 2], m[1, 0] + m[0, 1], m[2, 0] + m[0, 2]
    elif m[1, 1] >= m[2, 2]:
        w, x, y, z = m[0, 2] - m[2, 0], m[1, 0] + m[0, 1], 1.0 + m[1, 1] - m[0, 0] - m[2, 2], m[2, 1] + m[1, 2]
    else:
        w, x, y, z = m[1, 0] - m[0, 1], m[2, 0] + m[0, 2], m[2, 1] + m[1, 2], 1.0 + m[2, 2] - m[0, 0] - m[1, 1]
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    s = math.sqrt(x * x + y * y + z * z)
    factor = 2.0 / w if s < 1e-8 else 2.0 * math.atan2(s, w) / s
    return factor * x, factor * y, factor * z
