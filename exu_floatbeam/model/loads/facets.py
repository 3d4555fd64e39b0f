"""The substrate as facets: a polyline with its vertices on the curve (what Exudyn's triangles are).

A facet of length ds on a part of radius rho lies at most its sagitta
ds^2 / (8 rho) from the curve (inside a convex part); its projection has the
contract of the exact curve's (:func:`exact_projection`): signed distances to
the closest point and unit normals from it toward the point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from ..._validate import instance, positive
from ...errors import ParameterError
from ...substrate import Curve

DEFAULT_SAGITTA = 1e-5        # automatic facet length: the largest sagitta on the substrate
MAX_FACETS = 20_000


@dataclass(frozen=True, eq=False)
class Facets:
    """A polyline with its vertices on a curve: the substrate as the Exudyn engine's triangles see it.

    Attributes
    ----------
    vertices : ndarray, shape (K + 1, 2)
        Global points eta(s_k), equally spaced in arclength, covering the curve and ``extension``
        beyond each end (on the end tangents).
    segment_length : float
        The spacing (arclength), ds.
    sagitta : float
        ds^2 / (8 rho_min): the largest distance between a facet and the curve.
    """

    vertices: np.ndarray
    segment_length: float
    sagitta: float

    @classmethod
    def from_curve(cls, curve: Curve, segment_length: float | None = None, *, extension: float = 2.0) -> Facets:
        """Facets of ``curve`` (its extensions by ``extension`` in length included).

        Parameters
        ----------
        curve : Curve
        segment_length : float, optional
            Facet length; default the length of sagitta ``DEFAULT_SAGITTA`` on the most curved part.
        extension : float
            Length covered beyond each end, along the end tangents.

        Returns
        -------
        Facets
        """
        instance("substrate", curve, Curve, "substrate Curve")
        s_fine = np.linspace(curve.s_start, curve.s_end, 20_001)
        points = curve.position(s_fine)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
        length = float(arc[-1])
        kappa = float(np.max(np.abs(curve.curvature(s_fine))))
        if segment_length is None:
            segment_length = math.sqrt(8.0 * DEFAULT_SAGITTA / kappa) if kappa > 0.0 else 1.0
            segment_length = min(segment_length, max(length, 1e-3))
        ds = positive("segment_length", segment_length)
        if ds > length:
            raise ParameterError(f"segment_length must be <= the substrate's length {length:.6g}, got {ds!r}")
        total = length + 2.0 * extension
        count = int(math.ceil(total / ds))
        if count > MAX_FACETS:
            raise ParameterError(f"segment_length={ds!r} makes {count} facets of a substrate of length {total:.4g} "
                                 f"(extensions included), more than {MAX_FACETS}; raise it")
        along = -extension + total * np.arange(count + 1) / count
        inner = (along >= 0.0) & (along <= length)
        s = np.empty(count + 1)
        s[inner] = np.interp(along[inner], arc, s_fine)
        speed = np.linalg.norm(curve.derivative(np.array([curve.s_start, curve.s_end])), axis=1)
        s[along < 0.0] = curve.s_start + along[along < 0.0] / speed[0]
        s[along > length] = curve.s_end + (along[along > length] - length) / speed[1]
        return cls(vertices=curve.position(s), segment_length=total / count,
                   sagitta=(total / count) ** 2 * kappa / 8.0)

    def project(self, points: np.ndarray, side_sign: float):
        """Closest points on the polyline, signed distances and outward unit normals.

        Parameters
        ----------
        points : ndarray, shape (N, 2)
        side_sign : float
            +1 for the left side, -1 for the right one.

        Returns
        -------
        distance : ndarray, shape (N,)
            Distance to the closest point, negative where the point is behind that facet.
        normal : ndarray, shape (N, 2)
            From the closest point toward the point (the facet's side normal where they coincide).
        """
        a, b = self.vertices[:-1], self.vertices[1:]
        edge = b - a
        length2 = np.sum(edge * edge, axis=1)
        rel = points[:, None, :] - a[None, :, :]
        t = np.clip(np.sum(rel * edge[None], axis=2) / length2, 0.0, 1.0)
        diff = rel - t[:, :, None] * edge[None]
        dist2 = np.sum(diff * diff, axis=2)
        k = np.argmin(dist2, axis=1)
        rows = np.arange(len(points))
        d = diff[rows, k]
        dist = np.sqrt(dist2[rows, k])
        side = side_sign * np.column_stack([-edge[k, 1], edge[k, 0]]) / np.sqrt(length2[k])[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            normal = np.where(dist[:, None] > 0.0, d / dist[:, None], side)
        sign = np.where(np.sum(d * side, axis=1) > 0.0, 1.0, -1.0)
        return sign * dist, normal


def exact_projection(curve: Curve, points: np.ndarray, side_sign: float):
    """The exact curve's signed distances and side normals (the contract of :meth:`Facets.project`).

    Parameters
    ----------
    curve : Curve
    points : ndarray, shape (N, 2)
    side_sign : float
        +1 for the left side, -1 for the right one.

    Returns
    -------
    distance, normal : ndarray, shapes (N,), (N, 2)
    """
    _, foot, derivative = curve.project_derivative(points)
    tangent = derivative / np.linalg.norm(derivative, axis=1)[:, None]
    side = side_sign * np.column_stack([-tangent[:, 1], tangent[:, 0]])
    signed = np.sum((points - foot) * side, axis=1)
    return signed, side


def facet_contacts(facets: Facets, points: np.ndarray, side_sign: float, radius: float):
    """The contacts of spheres (radius R) on ``points`` with the facets, by GeneralContact's rules.

    Exudyn 1.13.6 (``GeneralContact``, sphere-triangle) takes every facet whose foot of the
    perpendicular lies inside it, within R and on its side, as a full contact; a facet whose closest
    point is one of its end vertices counts half (the vertex is shared by two facets), unless a facet
    adjacent to that vertex is a full contact (the vertex lies in its plane). So a sphere over a convex
    corner gets one contact through the vertex, and a sphere in the wedge above a concave corner (the
    feet on both facets inside them) two.

    Parameters
    ----------
    facets : Facets
    points : ndarray, shape (N, 2)
    side_sign : float
        +1 for the left side, -1 for the right one.
    radius : float
        R.

    Returns
    -------
    station : ndarray of int, shape (M,)
        The point of each contact.
    distance : ndarray, shape (M,)
        Distance of the point to the contact's closest point (< R).
    normal : ndarray, shape (M, 2)
        Unit vector from the closest point to the point.
    factor : ndarray, shape (M,)
        1 (inside a facet) or 0.5 (at a vertex).
    """
    a, b = facets.vertices[:-1], facets.vertices[1:]
    n_facets = len(a)
    reach = int(math.ceil(radius / facets.segment_length)) + 2   # the nearest midpoint's facet +- R
    _, nearest = _nearest(facets, points)
    width = min(2 * reach + 1, n_facets)
    first = np.clip(nearest - reach, 0, n_facets - width)
    window = first[:, None] + np.arange(width)[None, :]                 # (N, W): consecutive facets
    a_w, b_w = a[window], b[window]
    edge = b_w - a_w
    length2 = np.sum(edge * edge, axis=2)
    rel = points[:, None, :] - a_w
    t_raw = np.sum(rel * edge, axis=2) / length2
    t = np.clip(t_raw, 0.0, 1.0)
    diff = rel - t[:, :, None] * edge
    dist = np.sqrt(np.sum(diff * diff, axis=2))
    side = side_sign * np.stack([-edge[:, :, 1], edge[:, :, 0]], axis=2) / np.sqrt(length2)[:, :, None]
    near = (dist < radius) & (np.sum(diff * side, axis=2) > 0.0)
    inside = near & (t_raw > 0.0) & (t_raw < 1.0)
    # a facet ending at a vertex is excluded when the neighbour sharing that vertex is a full contact
    inside_before = np.zeros_like(inside)
    inside_before[:, 1:] = inside[:, :-1]
    inside_after = np.zeros_like(inside)
    inside_after[:, :-1] = inside[:, 1:]
    vertex = near & ~inside & ~((t_raw <= 0.0) & inside_before) & ~((t_raw >= 1.0) & inside_after)
    keep = inside | vertex
    rows, cols = np.nonzero(keep)
    d = dist[rows, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        normal = np.where(d[:, None] > 0.0, diff[rows, cols] / d[:, None], side[rows, cols])
    return rows, d, normal, np.where(inside[rows, cols], 1.0, 0.5)


def _nearest(facets: Facets, points: np.ndarray):
    """Distance to and index of the facet whose midpoint is nearest to every point (k-d tree, built once)."""
    tree = facets.__dict__.get("_tree")
    if tree is None:
        tree = cKDTree(0.5 * (facets.vertices[:-1] + facets.vertices[1:]))
        facets.__dict__["_tree"] = tree
    return tree.query(points)
