"""Space curves: positions, the orientation target (parallel transport, twist), closest points, files."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from exu_floatbeam.errors import CurveError
from exu_floatbeam.model.rotations import vee
from exu_floatbeam.substrate import PaperPath, StraightLine
from exu_floatbeam.substrate.space_curves import (
    CylinderCurve,
    EmbeddedPlanarCurve,
    Helix,
    SpaceLine,
    SpaceSpline,
    space_curve_from_dict,
)

POINTS = np.array([[0, 0, 0], [1, 0.5, 0.2], [2, 0, 0.8], [3, -0.4, 1.0], [4, 0, 1.5]], float)
CURVES = {
    "line": SpaceLine(start=(0, 0, 0), end=(1, 2, 3), twist_rate=0.5),
    "helix": Helix(radius=1.0, pitch=0.8, turns=2.0),
    "left helix, twisted": Helix(radius=1.5, pitch=-2.0, turns=1.5, left_handed=True, twist_rate=0.3,
                                 normal=(0.0, 0.0, 1.0)),
    "spline": SpaceSpline(points=POINTS, twist_rate=0.2),
    "planar": EmbeddedPlanarCurve(curve=PaperPath()),
    "cylinder": CylinderCurve(radius=1.0, chart=StraightLine(start=(0, 0), end=(6, 2))),
    "cylinder, transported": CylinderCurve(radius=1.0, chart=StraightLine(start=(0, 0), end=(6, 2)),
                                           surface_frame=False, twist_rate=0.1),
}


@pytest.mark.parametrize("name", CURVES)
def test_the_frame_is_a_rotation_on_the_tangent_and_its_rate_is_its_derivative(name):
    c = CURVES[name]
    s = np.linspace(c.s_start - 0.5, c.s_end + 0.5, 41)
    r = c.rotation(s)
    assert np.allclose(np.einsum("kji,kjl->kil", r, r), np.eye(3), atol=1e-14)
    assert np.allclose(np.linalg.det(r), 1.0)
    assert np.allclose(r[..., 0], c.tangent(s), atol=1e-14)
    h = 1e-6
    inside = (s > c.s_start + 1e-3) & (s < c.s_end - 1e-3)
    derivative = (c.rotation(s + h) - c.rotation(s - h)) / (2 * h)
    rate = vee(np.einsum("kij,klj->kil", derivative, r))
    assert np.allclose(rate[inside], c.angular_rate(s)[inside], atol=1e-8)
    outside = (s < c.s_start) | (s > c.s_end)
    assert np.allclose(c.angular_rate(s)[outside], 0.0) and np.allclose(r[s < c.s_start], c.rotation(c.s_start))


def test_the_transported_frame_turns_about_the_tangent_only_by_the_twist():
    for name in ("helix", "spline", "line", "left helix, twisted", "cylinder, transported"):
        c = CURVES[name]
        s = np.linspace(c.s_start + 0.01, c.s_end - 0.01, 23)
        speed = np.linalg.norm(c.derivative(s), axis=1)
        about_tangent = np.sum(c.angular_rate(s) * c.tangent(s), axis=1) / speed
        assert np.allclose(about_tangent, c.twist_rate, atol=1e-12), name


def test_the_helix_frame_in_closed_form_equals_the_transport_on_the_sample_table():
    """The closed form (principal normal turned by alpha0 + (twist - torsion) s) against the double-reflection
    transport that a spline through the same helix points gets on its table: two independent constructions."""
    helix = Helix(radius=1.2, pitch=1.5, turns=1.0, twist_rate=0.0)
    s = np.linspace(0.0, helix.s_end, 4001)
    spline = SpaceSpline(points=helix.position(s), normal=tuple(helix.rotation(0.0)[:, 1]))
    for fraction in (0.25, 0.5, 0.75):
        a = helix.rotation(fraction * helix.s_end)
        b = spline.rotation(spline.closest(helix.position(fraction * helix.s_end)))
        assert np.abs(a - b).max() < 2e-6        # the spline through 4001 points is a helix to ~1e-7
    assert helix.torsion == pytest.approx((1.5 / (2 * np.pi)) / (1.2 ** 2 + (1.5 / (2 * np.pi)) ** 2))
    frenet = Helix(radius=1.2, pitch=1.5, turns=1.0, twist_rate=helix.torsion)
    s = np.linspace(0, frenet.s_end, 9)
    inward = -np.column_stack([np.cos(s / frenet._length), np.sin(s / frenet._length), 0 * s])
    assert np.allclose(frenet.rotation(s)[..., 1], inward, atol=1e-14)     # D2 on the principal normal


@pytest.mark.parametrize("name", CURVES)
def test_closest_points_are_global_minimizers(name):
    c = CURVES[name]
    rng = np.random.default_rng(11)
    points = c.position(rng.uniform(c.s_start - 0.3, c.s_end + 0.3, 60)) + 0.15 * rng.normal(size=(60, 3))
    s_bar, feet = c.project(points)
    dense = c.position(np.linspace(c.s_start - 2.0, c.s_end + 2.0, 400_001))
    brute, _ = cKDTree(dense).query(points)
    distance = np.linalg.norm(feet - points, axis=1)
    assert np.all(distance <= brute + 1e-12)
    assert np.allclose(feet, c.position(s_bar), atol=1e-12)


@pytest.mark.parametrize("name", CURVES)
def test_curves_round_trip_through_their_dict(name):
    c = CURVES[name]
    again = space_curve_from_dict(c.to_dict())
    s = np.linspace(c.s_start, c.s_end, 9)
    assert type(again) is type(c) and np.allclose(again.rotation(s), c.rotation(s))
    assert np.allclose(again.position(s), c.position(s))


def test_the_planar_embedding_is_the_planar_curve():
    planar = PaperPath()
    c = CURVES["planar"]
    s = np.linspace(-1, 16, 50)
    assert np.allclose(c.position(s)[:, :2], planar.position(s)) and np.allclose(c.position(s)[:, 2], 0.0)
    angle = planar.angle(s)
    assert np.allclose(c.rotation(s)[:, :2, 0], np.column_stack([np.cos(angle), np.sin(angle)]))
    assert np.allclose(c.rotation(s)[:, 2], [0, 0, 1])
    assert np.allclose(c.angular_rate(s)[:, 2], planar.angle_rate(s)) and c.breakpoints == (10.0,)


def test_spline_from_csv(tmp_path):
    path = tmp_path / "path.csv"
    path.write_text("x,y,z\n" + "\n".join(",".join(map(str, p)) for p in POINTS) + "\n")
    c = SpaceSpline.from_csv(path, twist_rate=0.2)
    assert np.allclose(c.position(0.0), POINTS[0]) and np.allclose(c.position(c.s_end), POINTS[-1])
    path.write_text("0 0 0\n1 2\n")
    with pytest.raises(CurveError, match="line 2 .* 2 columns, expected 3"):
        SpaceSpline.from_csv(path)


def test_bad_curves_are_refused():
    with pytest.raises(CurveError, match="start and end must differ"):
        SpaceLine(start=(1, 1, 1), end=(1, 1, 1))
    with pytest.raises(CurveError, match="normal must not be parallel"):
        SpaceLine(start=(0, 0, 0), end=(1, 0, 0), normal=(2, 0, 0))
    with pytest.raises(CurveError, match="radius and turns"):
        Helix(radius=-1.0)
    with pytest.raises(CurveError, match="repeated consecutive points"):
        SpaceSpline(points=[[0, 0, 0], [0, 0, 0], [1, 1, 1]])
    with pytest.raises(CurveError, match="surface_frame=True sets"):
        CylinderCurve(radius=1.0, chart=StraightLine(start=(0, 0), end=(1, 1)), twist_rate=0.2)
    with pytest.raises(CurveError, match="unknown space curve type"):
        space_curve_from_dict({"type": "Spiral"})
