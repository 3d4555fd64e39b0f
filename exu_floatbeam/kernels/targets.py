"""Compiled (numba) orientation targets: the commanded pose the head PD (10a), (10b) tracks.

The same mathematics as :mod:`exu_floatbeam.model.target` (the tested reference), allocation-free, one time at a
time:

* the paper's :class:`~exu_floatbeam.model.target.HeadTangent` (:data:`HEAD_TANGENT`): the target point and the
  substrate's tangent angle there (:func:`~exu_floatbeam.kernels.curves.frame`);
* :class:`~exu_floatbeam.model.target.MeanAxis` (:data:`MEAN_AXIS`): the pose of the weighted least-squares chord
  of the arc of length 1 behind the target, with its rates and accelerations. The arc length is the reference's
  own table (:class:`~exu_floatbeam.model.target.ArcLength`: its nodes and cumulative lengths are packed, see
  :func:`arc_length` and :func:`arc_parameter`), so both paths pair the stations with the same substrate points.

:func:`commanded_pose` returns ``(x, y, vx, vy, angle, rate, ax, ay, alpha)`` (accelerations zero for the
head tangent, which provides none); :func:`rigid_feedforward` the acceleration feedforward of
:meth:`~exu_floatbeam.model.loads.feedback.FeedbackLoads.feedforward`. For the Exudyn engine's held loads the mean
axis also comes as one flat array (:func:`pack_mean_axis`), evaluated with its feedforward by
:func:`mean_axis_target`.
"""

import math

import numpy as np
from numba import njit

from .curves import frame, second_derivative

HEAD_TANGENT, MEAN_AXIS = 0, 1     # orientation-target kinds

FAST = {"reassoc", "contract", "nsz", "arcp"}
INLINE = dict(cache=True, error_model="numpy", inline="always", fastmath=FAST)
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)     # the reference's rule (model/target.py)


@njit(**INLINE)
def _speed(kind, p, s):
    _, _, dx, dy, _, _ = frame(kind, p, s)
    return math.hypot(dx, dy)


@njit(**INLINE)
def _piece(kind, p, lo, hi):
    """The arc length from ``lo`` to ``hi`` by the 8-point Gauss-Legendre rule."""
    half, mid, acc = 0.5 * (hi - lo), 0.5 * (hi + lo), 0.0
    for g in range(_GAUSS_X.shape[0]):
        acc += _GAUSS_W[g] * _speed(kind, p, mid + half * _GAUSS_X[g])
    return half * acc


@njit(**INLINE)
def arc_length(kind, p, nodes, cumulative, start_speed, end_speed, s):
    """Arc length from the curve's start to ``s`` (:meth:`~exu_floatbeam.model.target.ArcLength.length`).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    nodes, cumulative : ndarray, shape (K,)
        The reference's table.
    start_speed, end_speed : float
        ``|eta'|`` at the ends (the extensions are straight).
    s : float

    Returns
    -------
    float
    """
    a, b = nodes[0], nodes[-1]
    if s < a:
        return (s - a) * start_speed
    if s > b:
        return cumulative[-1] + (s - b) * end_speed
    i = min(max(np.searchsorted(nodes, s, side="right") - 1, 0), nodes.shape[0] - 2)
    return cumulative[i] + _piece(kind, p, nodes[i], s)


@njit(**INLINE)
def arc_parameter(kind, p, nodes, cumulative, start_speed, end_speed, length):
    """The parameter at a given arc length (:meth:`~exu_floatbeam.model.target.ArcLength.parameter`).

    Parameters
    ----------
    kind : int
    p : ndarray, shape (8,)
    nodes, cumulative : ndarray, shape (K,)
    start_speed, end_speed : float
    length : float

    Returns
    -------
    float
    """
    a, b = nodes[0], nodes[-1]
    if length < 0.0:
        s = a + length / start_speed
    elif length > cumulative[-1]:
        s = b + (length - cumulative[-1]) / end_speed
    else:
        s = np.interp(length, cumulative, nodes)
    for _ in range(2):          # Newton, as the reference
        s = s - (arc_length(kind, p, nodes, cumulative, start_speed, end_speed, s) - length) / _speed(kind, p, s)
    return s


@njit(**INLINE)
def _mean_axis(kind, p, s, speed, stations, weights, nodes, cumulative, start_speed, end_speed):
    """The chord pose at ``s`` (:meth:`~exu_floatbeam.model.target.MeanAxisTarget.pose`)."""
    _, _, hdx, hdy, angle_ref, _ = frame(kind, p, s)
    hddx, hddy = second_derivative(kind, p, s)
    head_speed = math.hypot(hdx, hdy)
    arc_rate = speed * head_speed
    arc_accel = speed * speed * (hdx * hddx + hdy * hddy) / head_speed
    head_length = arc_length(kind, p, nodes, cumulative, start_speed, end_speed, s)
    # sums over the stations: l_i P_i and l_i (X_i - 1/2) P_i, with their rates and accelerations
    m0 = m1 = md0 = md1 = mdd0 = mdd1 = 0.0
    v0 = v1 = vd0 = vd1 = vdd0 = vdd1 = lever_sum = 0.0
    for i in range(stations.shape[0]):
        si = arc_parameter(kind, p, nodes, cumulative, start_speed, end_speed, head_length - (1.0 - stations[i]))
        x, y, dx, dy, _, _ = frame(kind, p, si)
        ddx, ddy = second_derivative(kind, p, si)
        sp = math.hypot(dx, dy)
        tx, ty = dx / sp, dy / sp
        kappa = (dx * ddy - dy * ddx) / (sp * sp * sp)
        normal_accel = arc_rate * arc_rate * kappa
        pdx, pdy = arc_rate * tx, arc_rate * ty
        pddx, pddy = arc_accel * tx - normal_accel * ty, arc_accel * ty + normal_accel * tx
        li, lever = weights[i], weights[i] * (stations[i] - 0.5)
        m0 += li * x
        m1 += li * y
        md0 += li * pdx
        md1 += li * pdy
        mdd0 += li * pddx
        mdd1 += li * pddy
        v0 += lever * x
        v1 += lever * y
        vd0 += lever * pdx
        vd1 += lever * pdy
        vdd0 += lever * pddx
        vdd1 += lever * pddy
        lever_sum += lever
    v0, v1 = v0 - lever_sum * m0, v1 - lever_sum * m1           # sum l_i (X_i - 1/2) (P_i - Pbar)
    vd0, vd1 = vd0 - lever_sum * md0, vd1 - lever_sum * md1
    vdd0, vdd1 = vdd0 - lever_sum * mdd0, vdd1 - lever_sum * mdd1
    norm2 = v0 * v0 + v1 * v1
    norm = math.sqrt(norm2)
    e10, e11 = v0 / norm, v1 / norm
    cross_dot = v0 * vd1 - v1 * vd0
    rate = cross_dot / norm2
    alpha = (v0 * vdd1 - v1 * vdd0) / norm2 - 2.0 * (v0 * vd0 + v1 * vd1) * cross_dot / (norm2 * norm2)
    angle = math.atan2(e11, e10)
    angle += 2.0 * math.pi * round((angle_ref - angle) / (2.0 * math.pi))   # the nearest branch
    return (m0 + 0.5 * e10, m1 + 0.5 * e11, md0 - 0.5 * rate * e11, md1 + 0.5 * rate * e10, angle, rate,
            mdd0 + 0.5 * (-alpha * e11 - rate * rate * e10), mdd1 + 0.5 * (alpha * e10 - rate * rate * e11), alpha)


@njit(**INLINE)
def commanded_pose(target, kind, p, t, speed, stations, weights, nodes, cumulative, arc_ends):
    """The pose the head tracks at ``t``: ``(x, y, vx, vy, angle, rate, ax, ay, alpha)``.

    Parameters
    ----------
    target : int
        :data:`HEAD_TANGENT` or :data:`MEAN_AXIS`.
    kind : int
        The curve's kind.
    p : ndarray, shape (8,)
    t, speed : float
    stations, weights : ndarray, shape (N,)
        The body's stations and weights (the mean-axis pairing).
    nodes, cumulative : ndarray, shape (K,)
        The arc-length table (placeholders for the head tangent).
    arc_ends : ndarray, shape (2,)
        ``|eta'|`` at the start and the end.

    Returns
    -------
    tuple of float
        Position, velocity (global), angle, angular velocity, and the accelerations (zero for the head tangent).
    """
    s = speed * t
    if target == MEAN_AXIS:
        return _mean_axis(kind, p, s, speed, stations, weights, nodes, cumulative, arc_ends[0], arc_ends[1])
    x, y, dx, dy, angle, rate = frame(kind, p, s)
    return x, y, speed * dx, speed * dy, angle, speed * rate, 0.0, 0.0, 0.0


@njit(**INLINE)
def rigid_feedforward(gain, mass, inertia0, first_moment, angle, rate, ax, ay, alpha):
    """``k (M_rr(theta*, 0) (d*_ddot, theta*_ddot) - Q_v,r(theta*, 0, theta*_dot))``: force (global) and torque.

    Parameters
    ----------
    gain : float
        The target's ``acceleration_feedforward`` k.
    mass, inertia0 : float
    first_moment : ndarray, shape (2,)
        I1 of the undeformed body.
    angle, rate : float
        theta* and its rate.
    ax, ay, alpha : float
        The commanded accelerations.

    Returns
    -------
    tuple of float
        ``(F1, F2, tau)``.
    """
    cos, sin = math.cos(angle), math.sin(angle)
    cx, cy = cos * first_moment[0] - sin * first_moment[1], sin * first_moment[0] + cos * first_moment[1]
    jx, jy, w2 = -cy, cx, rate * rate
    return (gain * (mass * ax + jx * alpha - w2 * cx), gain * (mass * ay + jy * alpha - w2 * cy),
            gain * (jx * ax + jy * ay + inertia0 * alpha))


# The mean-axis target as one flat array (target_model): a header of scalars, the curve's parameters, then the
# stations, their weights and the arc-length table. Its first entry says whose target it is: TARGET_COMPILED (this
# array's) or TARGET_OTHER (the paper's, or one the caller fills).
TARGET_OTHER, TARGET_COMPILED = 0.0, 1.0
TARGET_KIND = 0           # where the array says which it is
_T_CURVE, _T_SPEED, _T_GAIN, _T_MASS, _T_INERTIA, _T_MOMENT, _T_ENDS, _T_SIZES, _T_PARAMETERS = (
    1, 2, 3, 4, 5, 6, 8, 10, 12)
_T_ARRAYS = _T_PARAMETERS + 8


def pack_mean_axis(curve_kind: int, curve: np.ndarray, speed: float, gain: float, mass: float, inertia0: float,
                   first_moment: np.ndarray, stations: np.ndarray, weights: np.ndarray, nodes: np.ndarray,
                   cumulative: np.ndarray, arc_ends: np.ndarray) -> np.ndarray:
    """The mean-axis target as one flat array (what :func:`mean_axis_target` and the held loads'
    :func:`~exu_floatbeam.kernels.hold_step.fill_target` take).

    Parameters
    ----------
    curve_kind : int
        The :class:`~exu_floatbeam.kernels.curves.CurveSpec` kind (a closed-form curve).
    curve : ndarray, shape (8,)
        Its parameters.
    speed : float
        The target's speed along the curve (nondimensional).
    gain : float
        The acceleration feedforward's gain ``k`` (0: off).
    mass, inertia0 : float
        The undeformed body's mass and polar moment about the frame origin (nondimensional).
    first_moment : ndarray, shape (2,)
        Its first moment I1.
    stations, weights : ndarray, shape (N,)
        The body's stations and weights (the chord's pairing).
    nodes, cumulative : ndarray, shape (K,)
        The reference's arc-length table (:class:`~exu_floatbeam.model.target.ArcLength`).
    arc_ends : ndarray, shape (2,)
        ``|eta'|`` at the curve's start and end.

    Returns
    -------
    ndarray, float64
    """
    header = np.zeros(_T_PARAMETERS)
    header[TARGET_KIND], header[_T_CURVE], header[_T_SPEED], header[_T_GAIN] = TARGET_COMPILED, curve_kind, speed, gain
    header[_T_MASS], header[_T_INERTIA] = mass, inertia0
    header[_T_MOMENT:_T_MOMENT + 2], header[_T_ENDS:_T_ENDS + 2] = first_moment, arc_ends
    header[_T_SIZES], header[_T_SIZES + 1] = len(stations), len(nodes)
    parts = [header, curve, stations, weights, nodes, cumulative]
    return np.ascontiguousarray(np.concatenate([np.asarray(a, dtype=float).ravel() for a in parts]))


def no_target() -> np.ndarray:
    """The flat array of a target that is not :func:`pack_mean_axis`'s (the paper's, or the caller's).

    Returns
    -------
    ndarray, shape (20,)
        Zeros: the header and curve part of :func:`pack_mean_axis`'s, no stations.
    """
    out = np.zeros(_T_ARRAYS)
    out[TARGET_KIND] = TARGET_OTHER
    return out


@njit(cache=True, error_model="numpy")
def mean_axis_target(t, target_model, target):
    """The mean-axis commanded pose at ``t`` and its acceleration feedforward into ``target`` (as the held loads'
    :func:`~exu_floatbeam.kernels.linearized_loads.held_loads` reads it: position, velocity, angle, rate,
    feedforward force (global) and torque).

    Parameters
    ----------
    t : float
    target_model : ndarray
        :func:`pack_mean_axis`'s array.
    target : ndarray, shape (9,)
        Written in place.
    """
    g = target_model
    n, k = int(g[_T_SIZES] + 0.5), int(g[_T_SIZES + 1] + 0.5)
    curve = g[_T_PARAMETERS:_T_ARRAYS]
    stations, weights = g[_T_ARRAYS:_T_ARRAYS + n], g[_T_ARRAYS + n:_T_ARRAYS + 2 * n]
    nodes, cumulative = g[_T_ARRAYS + 2 * n:_T_ARRAYS + 2 * n + k], g[_T_ARRAYS + 2 * n + k:_T_ARRAYS + 2 * n + 2 * k]
    x, y, vx, vy, angle, rate, ax, ay, alpha = commanded_pose(MEAN_AXIS, int(g[_T_CURVE] + 0.5), curve, t,
                                                              g[_T_SPEED], stations, weights, nodes, cumulative,
                                                              g[_T_ENDS:_T_ENDS + 2])
    target[0], target[1], target[2], target[3], target[4], target[5] = x, y, vx, vy, angle, rate
    gain = g[_T_GAIN]
    if gain > 0.0:
        target[6], target[7], target[8] = rigid_feedforward(gain, g[_T_MASS], g[_T_INERTIA],
                                                            g[_T_MOMENT:_T_MOMENT + 2], angle, rate, ax, ay, alpha)
    else:
        target[6] = target[7] = target[8] = 0.0
