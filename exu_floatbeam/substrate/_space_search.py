"""The general closest-point search of the space curves: a dense sample table, a k-d tree and clipped Newton steps.

The three-dimensional twin of :mod:`._search`: the nearest dense sample ``s_k`` (k-d tree) and the sign of
``f(s) = (eta(s) - p) . eta'(s)`` there select the sample interval holding the local minimizer; Newton on
``f``, clipped to that interval, refines it; the rays that continue the curve beyond its ends are projected in
closed form and the nearest candidate wins. The table also holds what the frames need: the unit tangents, the
rotation-minimizing normals (double reflection, Wang et al. 2008) and the arclength at the samples.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial import cKDTree

from ..errors import CurveError

_MAX_TURN = 0.01         # rad, largest tangent turn between samples
_ARC_FRACTION = 2000     # at least this many samples along the arclength
_MAX_SAMPLES = 400_000
_NEWTON_ITERATIONS = 8


def query_points(points) -> tuple[np.ndarray, tuple]:
    """Closest-point query points as a contiguous (P, 3) float array, and their leading shape.

    Parameters
    ----------
    points : array_like, shape (P, 3) or (3,)

    Returns
    -------
    points : ndarray, shape (P, 3)
    shape : tuple
    """
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"points must be real numbers of shape (P, 3) or (3,), got {points!r}") from err
    if p.ndim == 0 or p.shape[-1] != 3:
        raise CurveError(f"points must have shape (P, 3) or (3,), got shape {p.shape}")
    if not np.isfinite(p).all():
        raise CurveError("points must be finite, got non-finite values")
    return np.ascontiguousarray(p.reshape(-1, 3)), p.shape[:-1]


@dataclasses.dataclass(frozen=True)
class SpaceTable:
    """Dense samples of a space curve (arrays of shape (n,) or (n, 3); ``end_*`` of the two ends)."""

    s: np.ndarray            # increasing; includes the ends and the nodes
    s_prev: np.ndarray
    s_next: np.ndarray
    position: np.ndarray     # eta
    derivative: np.ndarray   # eta'
    second: np.ndarray       # eta''
    tangent: np.ndarray      # eta' / |eta'|
    normal: np.ndarray       # rotation-minimizing normal (no twist)
    arclength: np.ndarray    # from s_start
    end_position: np.ndarray
    end_direction: np.ndarray   # outward unit tangents of the extension rays, (2, 3)
    end_s: np.ndarray
    end_rate: np.ndarray        # ds per unit length along the rays: -1/|eta'|, +1/|eta'|
    tree: cKDTree
    step_tolerance: float


def _double_reflection(normal, t0, t1, x0, x1):
    """Transport ``normal`` from the tangent ``t0`` at ``x0`` to ``t1`` at ``x1`` (rows of arrays, (n, 3))."""
    v1 = x1 - x0
    c1 = np.sum(v1 * v1, axis=-1, keepdims=True)
    c1 = np.where(c1 > 0.0, c1, 1.0)
    r_left = normal - (2.0 / c1) * np.sum(v1 * normal, axis=-1, keepdims=True) * v1
    t_left = t0 - (2.0 / c1) * np.sum(v1 * t0, axis=-1, keepdims=True) * v1
    v2 = t1 - t_left
    c2 = np.sum(v2 * v2, axis=-1, keepdims=True)
    safe = np.where(c2 > 0.0, c2, 1.0)
    out = r_left - np.where(c2 > 0.0, 2.0 / safe, 0.0) * np.sum(v2 * r_left, axis=-1, keepdims=True) * v2
    out -= np.sum(out * t1, axis=-1, keepdims=True) * t1          # round-off back onto the normal plane
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def transport(normal, t0, t1, x0, x1) -> np.ndarray:
    """The rotation-minimizing transport of unit normals from one curve point to another (double reflection).

    Parameters
    ----------
    normal, t0, t1, x0, x1 : ndarray, shape (n, 3)
        Unit normals at ``x0`` (orthogonal to the unit tangents ``t0``) and the tangents ``t1`` at ``x1``.

    Returns
    -------
    ndarray, shape (n, 3)
        Unit normals at ``x1``, orthogonal to ``t1``.
    """
    return _double_reflection(normal, t0, t1, x0, x1)


def build_table(curve, initial_normal: np.ndarray) -> SpaceTable:
    """Sample ``curve`` densely: closest-point table, tangents, transported normals and arclength.

    Parameters
    ----------
    curve : SpaceCurve
    initial_normal : ndarray, shape (3,), or None
        Unit normal at ``s_start``, orthogonal to the tangent there, transported along the samples; None: no
        normals (a curve whose frame is in closed form).

    Returns
    -------
    SpaceTable
    """
    s0, s1 = curve.s_start, curve.s_end
    nodes = np.unique(np.concatenate([np.linspace(s0, s1, 513), curve._nodes()]))
    nodes = nodes[(nodes >= s0) & (nodes <= s1)]
    probe = np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:])])
    _, d1, d2 = curve._eval(probe)
    speed = np.linalg.norm(d1, axis=1)
    if not np.all(speed > 0.0):
        raise CurveError(f"the curve derivative vanishes at s={probe[np.argmin(speed)]:.6g}; a regular "
                         f"parametrization (eta' != 0) is expected")
    rate = np.linalg.norm(np.cross(d1, d2), axis=1) / speed ** 2          # tangent turn per unit s
    m = len(nodes)
    peak_rate = np.maximum.reduce([rate[:m - 1], rate[1:m], rate[m:]])
    arc = np.diff(nodes) * np.maximum.reduce([speed[:m - 1], speed[1:m], speed[m:]])
    n_sub = np.maximum(np.ceil(np.maximum(np.diff(nodes) * peak_rate / _MAX_TURN, arc * _ARC_FRACTION / arc.sum())),
                       1)
    if n_sub.sum() > _MAX_SAMPLES:
        n_sub = np.maximum(np.floor(n_sub * _MAX_SAMPLES / n_sub.sum()), 1)
    s = np.concatenate([np.linspace(a, b, int(k), endpoint=False) for a, b, k in zip(nodes[:-1], nodes[1:], n_sub)]
                       + [nodes[-1:]])
    x, d1, d2 = curve._eval(s)
    if not (np.isfinite(x).all() and np.isfinite(d1).all() and np.isfinite(d2).all()):
        raise CurveError("the curve evaluates to non-finite values")
    speed = np.linalg.norm(d1, axis=1)
    tangent = d1 / speed[:, None]
    normal = np.zeros_like(tangent)
    normal[0] = 0.0 if initial_normal is None else initial_normal
    for k in range(1, len(s) if initial_normal is not None else 0):      # each step transports the last normal
        normal[k] = _double_reflection(normal[k - 1:k], tangent[k - 1:k], tangent[k:k + 1], x[k - 1:k], x[k:k + 1])[0]
    arclength = np.concatenate([[0.0], np.cumsum(_segment_lengths(curve, s))])
    end_speed = speed[[0, -1]]
    table = SpaceTable(
        s=s, s_prev=np.concatenate([s[:1], s[:-1]]), s_next=np.concatenate([s[1:], s[-1:]]), position=x,
        derivative=d1, second=d2, tangent=tangent, normal=normal, arclength=arclength,
        end_position=x[[0, -1]], end_direction=np.array([-tangent[0], tangent[-1]]), end_s=s[[0, -1]],
        end_rate=np.array([-1.0, 1.0]) / end_speed,
        tree=cKDTree(x, leafsize=32, balanced_tree=False),
        step_tolerance=1e-10 * max(abs(s0), abs(s1), s1 - s0))
    for value in vars(table).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return table


def _segment_lengths(curve, s: np.ndarray) -> np.ndarray:
    """Arclength of each sample interval by 8-point Gauss-Legendre."""
    nodes, weights = np.polynomial.legendre.leggauss(8)
    a, b = s[:-1], s[1:]
    half = 0.5 * (b - a)
    points = (0.5 * (a + b))[:, None] + half[:, None] * nodes[None, :]
    _, d1, _ = curve._eval(points.ravel())
    speed = np.linalg.norm(d1, axis=1).reshape(points.shape)
    return half * (speed @ weights)


def closest_on_table(curve, points) -> np.ndarray:
    """Global closest-point parameters of ``points`` on the extended curve (module docstring).

    Parameters
    ----------
    curve : SpaceCurve
    points : array_like, shape (P, 3) or (3,)

    Returns
    -------
    ndarray, shape (P,) or float
    """
    p, shape = query_points(points)
    if p.size == 0:
        return np.empty(shape)
    t = curve._table
    d_near, k = t.tree.query(p)
    k = np.minimum(k, len(t.s) - 1)
    s_k = t.s[k]
    with np.errstate(divide="ignore", invalid="ignore"):
        r = t.position[k] - p
        f = np.sum(r * t.derivative[k], axis=1)
        right = f < 0.0
        lo = np.where(right, s_k, t.s_prev[k])
        hi = np.where(right, t.s_next[k], s_k)
        s = s_k - f / (np.sum(t.derivative[k] ** 2, axis=1) + np.sum(r * t.second[k], axis=1))
        s = np.fmin(np.fmax(s, lo), hi)
        for _ in range(_NEWTON_ITERATIONS):
            x, d1, d2 = curve._eval(s)
            r = x - p
            f = np.sum(r * d1, axis=1)
            fp = np.sum(d1 * d1, axis=1) + np.sum(r * d2, axis=1)
            s_new = np.fmin(np.fmax(s - f / fp, lo), hi)
            converged = np.abs(s_new - s).max() <= t.step_tolerance
            s = s_new
            if converged:
                break
        r = curve._eval(s)[0] - p
    distance = np.linalg.norm(r, axis=1)
    use_sample = d_near < distance
    if use_sample.any():
        s = np.where(use_sample, s_k, s)
        distance = np.fmin(distance, d_near)
    rel = p[:, None, :] - t.end_position[None, :, :]                      # (P, 2, 3)
    tau = np.fmax(np.sum(rel * t.end_direction[None], axis=2), 0.0)        # (P, 2)
    if tau.any():
        ray_distance = np.linalg.norm(rel - tau[:, :, None] * t.end_direction[None], axis=2)
        rows, end = np.arange(len(p)), ray_distance.argmin(axis=1)
        use_ray = ray_distance[rows, end] < distance
        s = np.where(use_ray, (t.end_s + tau * t.end_rate)[rows, end], s)
    return s.reshape(shape)[()]


def twist_rotation(normal: np.ndarray, tangent: np.ndarray, angle) -> np.ndarray:
    """Normals turned by ``angle`` about their tangents: ``cos a n + sin a (t x n)``.

    Parameters
    ----------
    normal, tangent : ndarray, shape (n, 3)
    angle : ndarray, shape (n,)

    Returns
    -------
    ndarray, shape (n, 3)
    """
    angle = np.asarray(angle, dtype=float)[:, None]
    return np.cos(angle) * normal + np.sin(angle) * np.cross(tangent, normal)

