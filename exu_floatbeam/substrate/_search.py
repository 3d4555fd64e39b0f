"""The general closest-point search of the curves: a dense sample table, a k-d tree and clipped Newton steps."""
import dataclasses
import math

import numpy as np
from scipy.spatial import cKDTree

from ..errors import CurveError

_TWO_PI = 2.0 * math.pi
_MAX_TURN = 0.02         # rad, largest tangent turn between closest-point samples
_ARC_FRACTION = 2000     # at least this many samples along the arclength
_MAX_SAMPLES = 400_000
_NEWTON_ITERATIONS = 8


def _query_points(points):
    """Closest-point query points as a contiguous (P, 2) float array, and their leading shape."""
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise CurveError(f"points must be real numbers of shape (P, 2) or (2,), got {points!r}") from err
    if p.ndim == 0 or p.shape[-1] != 2:
        raise CurveError(f"points must have shape (P, 2) or (2,), got shape {p.shape}")
    if not np.isfinite(p).all():
        raise CurveError("points must be finite, got non-finite values")
    return np.ascontiguousarray(p.reshape(-1, 2)), p.shape[:-1]


@dataclasses.dataclass(frozen=True)
class _SampleTable:
    """Dense samples for `Curve.closest` and `Curve.angle`.

    Plane points are complex numbers x + iy: that halves the number of NumPy
    calls on the closest-point hot path. Per-sample arrays have shape (n,);
    ``end_*`` arrays have shape (2,) for (s_start, s_end).
    """

    s: np.ndarray            # increasing; includes the ends and the breakpoints
    s_prev: np.ndarray       # s[max(i - 1, 0)]
    s_next: np.ndarray       # s[min(i + 1, n - 1)]
    z: np.ndarray            # eta
    dz_conj: np.ndarray      # conj(eta')
    ddz_conj: np.ndarray     # conj(eta'')
    speed2: np.ndarray       # |eta'|^2
    theta: np.ndarray        # unwrapped tangent angle
    end_z: np.ndarray        # eta at the ends
    end_u: np.ndarray        # outward unit tangents of the extension rays
    end_s: np.ndarray        # s_start, s_end
    end_rate: np.ndarray     # ds per unit length along the rays: -1/|eta'|, +1/|eta'|
    tree: cKDTree            # over the sample positions
    step_tolerance: float    # Newton step accepted as converged
    max_chord: float         # largest distance between neighbouring samples


def build_table(curve) -> "_SampleTable":
    """Sample ``curve`` densely and build the k-d tree of its closest-point search (once, at construction).

    Coarse nodes (uniform, plus `_nodes`) are subdivided so that between
    samples the tangent turns by at most ``_MAX_TURN`` and the arclength
    is at most 1/``_ARC_FRACTION`` of the curve length.
    """
    s0, s1 = curve.s_start, curve.s_end
    nodes = np.unique(np.concatenate([np.linspace(s0, s1, 513), curve._nodes()]))
    nodes = nodes[(nodes >= s0) & (nodes <= s1)]
    probe = np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:])])
    _, dz, ddz = curve._eval(probe)
    speed = np.abs(dz)
    if not np.all(speed > 0.0):  # also catches NaN
        raise CurveError(f"the curve derivative vanishes at s={probe[np.argmin(speed)]:.6g}; "
                         "a regular parametrization (eta' != 0) is expected")
    rate = np.abs((dz.conj() * ddz).imag) / speed**2
    m = len(nodes)
    peak_rate = np.maximum.reduce([rate[:m - 1], rate[1:m], rate[m:]])
    arc = np.diff(nodes) * np.maximum.reduce([speed[:m - 1], speed[1:m], speed[m:]])
    n_sub = np.ceil(np.maximum(np.diff(nodes) * peak_rate / _MAX_TURN,
                               arc * _ARC_FRACTION / arc.sum()))
    n_sub = np.maximum(n_sub, 1)
    if n_sub.sum() > _MAX_SAMPLES:
        n_sub = np.maximum(np.floor(n_sub * _MAX_SAMPLES / n_sub.sum()), 1)
    s = np.concatenate([_subdivide(nodes, n_sub.astype(np.int64)), nodes[-1:]])
    z, dz, ddz = curve._eval(s)
    if not (np.isfinite(z).all() and np.isfinite(dz).all() and np.isfinite(ddz).all()):
        raise CurveError("the curve evaluates to non-finite values")
    theta = np.unwrap(np.angle(dz))
    if theta[0] <= -math.pi:
        theta = theta + _TWO_PI
    end_speed = np.abs(dz[[0, -1]])
    table = _SampleTable(
        s=s, s_prev=np.concatenate([s[:1], s[:-1]]), s_next=np.concatenate([s[1:], s[-1:]]),
        z=z, dz_conj=dz.conj(), ddz_conj=ddz.conj(), speed2=np.abs(dz) ** 2, theta=theta,
        end_z=z[[0, -1]], end_u=np.array([-dz[0], dz[-1]]) / end_speed, end_s=s[[0, -1]],
        end_rate=np.array([-1.0, 1.0]) / end_speed,
        tree=cKDTree(np.stack([z.real, z.imag], axis=1), leafsize=32, balanced_tree=False),
        step_tolerance=1e-9 * max(abs(s0), abs(s1), s1 - s0),
        max_chord=float(np.max(np.abs(np.diff(z)))))
    for value in vars(table).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return table


def _subdivide(nodes, counts):
    """``counts[i]`` equal steps from ``nodes[i]`` toward ``nodes[i + 1]`` (end excluded), all intervals at once:
    the values of ``np.linspace(nodes[i], nodes[i + 1], counts[i], endpoint=False)``, concatenated."""
    interval = np.repeat(np.arange(len(counts)), counts)
    j = np.arange(interval.size) - np.repeat(np.cumsum(counts) - counts, counts)
    step = (nodes[1:] - nodes[:-1]) / counts
    return j * step[interval] + nodes[:-1][interval]


def closest_on_table(curve, points):
    """The general closest-point search of :meth:`Curve.closest` on the curve's sample table."""
    p, shape = _query_points(points)
    if p.size == 0:
        return np.empty(shape)
    q = p.view(np.complex128)[:, 0]
    t = curve._table
    d_near, k = t.tree.query(p)
    k = np.minimum(k, len(t.s) - 1)  # the tree reports len(s) when a distance overflows (absurdly far points)
    s_k = t.s[k]
    with np.errstate(divide="ignore", invalid="ignore"):
        # f(s_k) < 0: |eta - p| decreases at s_k, the minimizer is right of s_k.
        # The first Newton step uses the tabulated eta, eta', eta'' at s_k.
        r = t.z[k] - q
        f = (r * t.dz_conj[k]).real
        right = f < 0.0
        lo = np.where(right, s_k, t.s_prev[k])
        hi = np.where(right, t.s_next[k], s_k)
        s = s_k - f / (t.speed2[k] + (r * t.ddz_conj[k]).real)
        s = np.fmin(np.fmax(s, lo), hi)  # fmax/fmin also replace NaN
        for _ in range(_NEWTON_ITERATIONS):
            z, dz, ddz = curve._eval(s)
            r = z - q
            dz_conj = dz.conj()
            f = (r * dz_conj).real
            fp = (dz * dz_conj).real + (r * ddz.conj()).real
            s_new = np.fmin(np.fmax(s - f / fp, lo), hi)
            converged = np.abs(s_new - s).max() <= t.step_tolerance
            s = s_new
            if converged:
                break
        else:  # not converged (pathological): measure the distance at the final s
            r = curve._eval(s)[0] - q
    # once converged, |r| at the last evaluated s differs from the distance at
    # the returned s only by O(step^2), far below round-off
    distance = np.abs(r)
    use_sample = d_near < distance  # only where the refinement failed
    if use_sample.any():
        s = np.where(use_sample, s_k, s)
        distance = np.fmin(distance, d_near)
    # extension rays; tau: distance of the foot beyond the end along the ray.
    # With tau = 0 the foot is an end sample, never nearer than s_k.
    rel = q[:, None] - t.end_z  # (P, 2)
    tau = np.fmax((rel * t.end_u.conj()).real, 0.0)
    if tau.any():
        ray_distance = np.abs(rel - tau * t.end_u)
        rows, end = np.arange(len(q)), ray_distance.argmin(axis=1)
        use_ray = ray_distance[rows, end] < distance
        s = np.where(use_ray, (t.end_s + tau * t.end_rate)[rows, end], s)
    return s.reshape(shape)[()]
