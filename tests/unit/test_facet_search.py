"""The compiled facet search (:func:`~exu_floatbeam.kernels.substrate_contact.nearest_facet`) against the full
search of the reference (the first facet of smallest midpoint distance), on facets of curves that come back near
themselves, with any guess, and on ties."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from exu_floatbeam import CircularArc, PaperPath  # noqa: E402
from exu_floatbeam.kernels.substrate_contact import midpoint_spacing, nearest_facet  # noqa: E402
from exu_floatbeam.model.loads.facets import Facets  # noqa: E402


def _full_search(vertices, point):
    mid = 0.5 * (vertices[:-1] + vertices[1:]) - point
    return int(np.argmin(mid[:, 0] * mid[:, 0] + mid[:, 1] * mid[:, 1]))


def _spiral(turns=3.0, count=900):
    """A polyline of unequal facets winding around the origin: far facets of the index lie near in space."""
    phi = np.linspace(0.0, 2.0 * np.pi * turns, count + 1)
    r = 0.2 + 0.05 * phi
    return np.column_stack([r * np.cos(phi), r * np.sin(phi)])


CASES = {
    "paper path": Facets.from_curve(PaperPath(), 0.05).vertices,
    "almost closed arc": Facets.from_curve(CircularArc(center=(0.0, 0.0), radius=1.0, start_angle=0.0,
                                                       sweep=1.9 * np.pi), 0.03).vertices,
    "spiral": _spiral(),
}


@pytest.mark.parametrize("name", list(CASES))
def test_the_search_finds_the_full_searchs_facet_from_any_guess(name):
    vertices = np.ascontiguousarray(CASES[name])
    spacing = midpoint_spacing(vertices)
    rng = np.random.default_rng(5)
    low, high = vertices.min(axis=0) - 1.0, vertices.max(axis=0) + 1.0
    near = vertices[rng.integers(0, len(vertices), 300)] + 0.05 * rng.standard_normal((300, 2))
    points = np.vstack([rng.uniform(low, high, (300, 2)), near, vertices[:-1]])
    n_facets = len(vertices) - 1
    for point in points:
        expected = _full_search(vertices, point)
        for guess in (-1, 0, n_facets - 1, int(rng.integers(0, n_facets)), expected):
            assert nearest_facet(vertices, point[0], point[1], guess, spacing) == expected, (point, guess)


def test_of_two_equally_near_midpoints_the_search_takes_the_first():
    """A polyline mirrored about x = 0: a point on the axis is exactly as far from mirrored midpoints."""
    x = np.arange(-20, 21) / 8.0                       # binary fractions: the mirror images are exact
    vertices = np.column_stack([x, 0.25 * x ** 2])
    spacing = midpoint_spacing(vertices)
    for y in (-1.0, 0.0625, 0.5, 2.0):
        expected = _full_search(vertices, np.array([0.0, y]))
        mid = 0.5 * (vertices[:-1] + vertices[1:])
        d2 = np.sum((mid - [0.0, y]) ** 2, axis=1)
        assert np.count_nonzero(d2 == d2.min()) == 2          # the tie the case is for
        for guess in (-1, 0, 39, 20, 19):
            assert nearest_facet(vertices, 0.0, y, guess, spacing) == expected


def test_the_spacing_bounds_the_distance_of_neighbouring_midpoints():
    vertices = _spiral()
    mid = 0.5 * (vertices[:-1] + vertices[1:])
    steps = np.linalg.norm(np.diff(mid, axis=0), axis=1)
    spacing = midpoint_spacing(vertices)
    assert steps.max() <= spacing <= np.linalg.norm(np.diff(vertices, axis=0), axis=1).max() * (1.0 + 1e-8)
