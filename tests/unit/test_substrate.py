"""Unit tests of exu_floatbeam.substrate: curves, tangent angle, closest point."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exu_floatbeam.errors import CurveError
from exu_floatbeam.substrate import (
    CircularArc,
    Curve,
    CurvePoint,
    PaperPath,
    ScalarOps,
    SplineCurve,
    StraightLine,
    curve_from_dict,
)


def _spiral_points(n=40, turns=2.0):
    phi = np.linspace(0.0, turns * 2.0 * np.pi, n)
    radius = 0.5 + 0.25 * phi
    return np.column_stack([radius * np.cos(phi), radius * np.sin(phi)])


# non-degenerate values: no axis-aligned line, arcs not starting at angle 0
CURVES = {
    "paper": PaperPath(),
    "line": StraightLine((1.0, -2.0), (4.0, 2.0)),
    "arc_ccw": CircularArc((0.5, -1.0), 2.0, 0.3, 4.0),
    "circle_cw": CircularArc((0.5, -1.0), 1.5, 2.0, -2.0 * np.pi),
    "spiral": SplineCurve(_spiral_points()),
    "curl": SplineCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [3.0, 2.0], [2.0, 4.0], [0.0, 3.0]]),
}
SEARCH = settings(max_examples=40, derandomize=True, deadline=None,
                  suppress_health_check=[HealthCheck.too_slow])


# ---------------------------------------------------------------------------
# closest point: property-based against brute force
# ---------------------------------------------------------------------------
def _box(curve):
    """Bounding box of the curve on its domain, enlarged by half its length."""
    core = curve.position(np.linspace(curve.s_start, curve.s_end, 2001))
    margin = 0.5 * np.max(np.abs(np.diff(core, axis=0)).sum(axis=1).sum())
    return core.min(axis=0) - margin, core.max(axis=0) + margin


def _brute_force(curve, points, n_samples=300_001):
    """Minimum distance over dense samples of the extended curve, and its sampling error.

    The extension beyond each end is long enough that every point of `_box` has
    its foot on a ray within the sampled part (the foot is never farther along
    the ray than the box diagonal).
    """
    lo, hi = _box(curve)
    end_speed = np.linalg.norm(curve.derivative([curve.s_start, curve.s_end]), axis=1)
    extension = 1.1 * np.linalg.norm(hi - lo) / end_speed.min()
    s = np.linspace(curve.s_start - extension, curve.s_end + extension, n_samples)
    samples = curve.position(s)
    chord = np.max(np.linalg.norm(np.diff(samples, axis=0), axis=1))
    distance = np.min(np.linalg.norm(points[:, None, :] - samples[None, :, :], axis=2), axis=1)
    return distance, 0.5 * chord


@st.composite
def _random_curve(draw):
    kind = draw(st.sampled_from(["fixed", "paper", "arc", "spline"]))
    if kind == "fixed":
        return CURVES[draw(st.sampled_from(sorted(CURVES)))]
    if kind == "paper":
        kink = draw(st.floats(1.0, 8.0))
        return PaperPath(s_end=kink + draw(st.floats(0.5, 8.0)), kink=kink,
                         coefficient=draw(st.floats(-0.5, 0.5)))
    if kind == "arc":
        sweep = draw(st.floats(0.1, 2.0 * np.pi)) * draw(st.sampled_from([-1.0, 1.0]))
        return CircularArc(center=(draw(st.floats(-3, 3)), draw(st.floats(-3, 3))),
                           radius=draw(st.floats(0.2, 5.0)),
                           start_angle=draw(st.floats(-4.0, 4.0)), sweep=sweep)
    steps = draw(st.lists(st.tuples(st.floats(0.5, 2.0), st.floats(-2.5, 2.5)),
                          min_size=1, max_size=6))
    points, heading = [np.zeros(2)], 0.0  # a random walk with bounded turns: no cusps
    for length, turn in steps:
        heading += turn
        points.append(points[-1] + length * np.array([np.cos(heading), np.sin(heading)]))
    return SplineCurve(np.array(points))


@st.composite
def _curve_and_points(draw):
    curve = draw(_random_curve())
    lo, hi = _box(curve)
    unit = st.floats(0.0, 1.0)
    fractions = np.array(draw(st.lists(st.tuples(unit, unit), min_size=1, max_size=8)))
    return curve, lo + fractions * (hi - lo)


@SEARCH
@given(_curve_and_points())
def test_closest_is_global_minimum(case):
    curve, points = case
    s_bar = curve.closest(points)
    assert s_bar.shape == (len(points),)
    found = np.linalg.norm(points - curve.position(s_bar), axis=1)
    brute, sampling_error = _brute_force(curve, points)
    # never worse than the best dense sample (up to round-off) ...
    np.testing.assert_array_less(found, brute + 1e-9)
    # ... and never better than the sampling allows
    np.testing.assert_array_less(brute - sampling_error - 1e-12, found)


@SEARCH
@given(_curve_and_points())
def test_closest_satisfies_first_order_condition(case):
    curve, points = case
    s_bar = curve.closest(points)
    residual = points - curve.position(s_bar)
    derivative = curve.derivative(s_bar)
    f = np.sum(residual * derivative, axis=1)
    scale = np.linalg.norm(derivative, axis=1) * np.maximum(1.0, np.linalg.norm(residual, axis=1))
    np.testing.assert_allclose(f / scale, 0.0, atol=1e-9)


def test_closest_shapes_and_scalar_input():
    curve = CURVES["paper"]
    assert isinstance(curve.closest([3.0, 9.0]), float)
    grid = np.stack(np.meshgrid(np.linspace(0, 15, 4), np.linspace(-1, 10, 3)), axis=-1)
    assert curve.closest(grid).shape == (3, 4)
    assert curve.closest(np.zeros((0, 2))).shape == (0,)


def test_closest_near_kink_matches_analytic_roots():
    curve = CURVES["paper"]
    x = np.array([10.0, 10.0 + 1e-9, 10.001, 12.5, 14.9])  # feet on the straight part
    for offset in (-0.3, -1e-6, 1e-6, 0.05):
        np.testing.assert_allclose(curve.closest(np.column_stack([x, np.full_like(x, offset)])),
                                   x, rtol=0, atol=1e-12)
    # feet on the arch: real roots u = s - 10 of 2 c^2 u^3 + (1 - 2 c p2) u + (10 - p1) = 0
    c = 0.1
    for p1, p2 in [(9.999, -0.3), (9.99, 1e-3), (9.5, 0.2), (8.0, -1.0), (3.0, 5.0)]:
        u = np.roots([2 * c**2, 0.0, 1.0 - 2 * c * p2, 10.0 - p1])
        u = u[(np.abs(u.imag) < 1e-12) & (u.real <= 0.0)].real
        best = u[np.argmin((10.0 + u - p1) ** 2 + (c * u**2 - p2) ** 2)]
        assert curve.closest([p1, p2]) == pytest.approx(10.0 + best, rel=0, abs=1e-12)


def test_closest_behind_start_follows_start_tangent():
    """The robot starts at eta(0) with its body along -tangent: feet on the start ray."""
    curve = CURVES["paper"]
    tangent = curve.tangent(0.0)
    body = curve.position(0.0) + np.linspace(-1.0, 0.0, 31)[:, None] * tangent
    expected = np.linspace(-1.0, 0.0, 31) / np.linalg.norm(curve.derivative(0.0))
    np.testing.assert_allclose(curve.closest(body), expected, rtol=0, atol=1e-12)


def test_closest_beyond_end_and_circle_center():
    curve = CURVES["paper"]
    np.testing.assert_allclose(curve.closest([[20.0, 0.4], [100.0, -3.0]]), [20.0, 100.0])
    arc = CURVES["arc_ccw"]  # from the centre every arc point is at the same distance
    s_bar = arc.closest([0.5, -1.0])
    assert np.linalg.norm(arc.position(s_bar) - [0.5, -1.0]) == pytest.approx(2.0, rel=1e-12)


# ---------------------------------------------------------------------------
# analytic checks
# ---------------------------------------------------------------------------
def test_paper_path_values():
    curve = CURVES["paper"]
    assert (curve.s_start, curve.s_end, curve.breakpoints) == (0.0, 15.0, (10.0,))
    np.testing.assert_allclose(curve.position([0.0, 5.0, 12.0]), [[0, 10], [5, 2.5], [12, 0]])
    assert curve.angle(0.0) == pytest.approx(math.atan(-2.0), rel=1e-14)
    s = np.linspace(0.0, 10.0, 101)
    np.testing.assert_allclose(curve.angle_rate(s), 0.2 / (1.0 + (0.2 * (s - 10.0)) ** 2),
                               rtol=1e-13)
    np.testing.assert_allclose(curve.angle(s), np.arctan(0.2 * (s - 10.0)), rtol=0, atol=1e-14)
    beyond = np.array([10.0 + 1e-9, 12.0, 15.0, 17.0])
    np.testing.assert_array_equal(curve.angle_rate(beyond), 0.0)
    speed = np.linalg.norm(curve.derivative(s), axis=1)
    np.testing.assert_allclose(curve.curvature(s), curve.angle_rate(s) / speed, rtol=1e-13)


@pytest.mark.parametrize("sweep, radius", [(4.0, 2.0), (-2.5, 0.7), (2 * np.pi, 1.5)])
def test_circular_arc_geometry(sweep, radius):
    arc = CircularArc((0.5, -1.0), radius, 0.3, sweep)
    s = np.linspace(0.0, arc.s_end, 57)
    np.testing.assert_allclose(arc.position(0.0), [0.5 + radius * np.cos(0.3),
                                                   -1.0 + radius * np.sin(0.3)])
    np.testing.assert_allclose(np.linalg.norm(arc.position(s) - [0.5, -1.0], axis=1), radius)
    np.testing.assert_allclose(np.linalg.norm(arc.derivative(s), axis=1), 1.0)  # arclength
    np.testing.assert_allclose(arc.curvature(s), np.sign(sweep) / radius, rtol=1e-13)
    assert arc.s_end == pytest.approx(radius * abs(sweep))


@pytest.mark.parametrize("name, total_turn", [("circle_cw", -2.0 * np.pi), ("spiral", None)])
def test_angle_is_continuous(name, total_turn):
    curve = CURVES[name]
    s = np.linspace(curve.s_start - 1.0, curve.s_end + 1.0, 20001)
    theta = curve.angle(s)
    assert np.max(np.abs(np.diff(theta))) < 0.05
    assert -np.pi < curve.angle(curve.s_start) <= np.pi
    if total_turn is not None:
        assert theta[-1] - theta[0] == pytest.approx(total_turn, rel=1e-12)
    else:  # the two-turn spiral turns by about 4 pi, monotonically (constant beyond the ends)
        inside = (s > curve.s_start) & (s < curve.s_end)
        assert np.all(np.diff(theta)[inside[1:]] > 0.0)
        assert 3.5 * np.pi < theta[-1] - theta[0] < 4.5 * np.pi
    # the rate is the derivative of the continuous angle
    inner = s[(s > curve.s_start + 1e-3) & (s < curve.s_end - 1e-3)][::97]
    h = 1e-5
    np.testing.assert_allclose((curve.angle(inner + h) - curve.angle(inner - h)) / (2 * h),
                               curve.angle_rate(inner), rtol=1e-5, atol=1e-7)


def test_angle_at_start_is_in_half_open_interval():
    # tangent (-1, -0): atan2 gives -pi; the convention (-pi, pi] asks for +pi
    assert StraightLine((0.0, 0.0), (-1.0, -0.0)).angle(0.0) == pytest.approx(np.pi)
    assert StraightLine((1.0, 1.0), (0.0, 1.0)).angle(0.5) == pytest.approx(np.pi)


@pytest.mark.parametrize("name", sorted(CURVES))
def test_derivatives_match_finite_differences(name):
    curve = CURVES[name]
    span = curve.s_end - curve.s_start
    s = curve.s_start + span * np.linspace(0.013, 0.987, 41)
    s = s[np.all(np.abs(s[:, None] - np.array(curve.breakpoints + (np.inf,))) > 1e-3, axis=1)]
    h = 1e-5 * span
    fd1 = (curve.position(s + h) - curve.position(s - h)) / (2 * h)
    fd2 = (curve.derivative(s + h) - curve.derivative(s - h)) / (2 * h)
    np.testing.assert_allclose(curve.derivative(s), fd1, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(curve.second_derivative(s), fd2, rtol=1e-5, atol=1e-6)
    point = curve.evaluate(s)
    np.testing.assert_array_equal(point.position, curve.position(s))
    np.testing.assert_allclose(np.linalg.norm(curve.tangent(s), axis=1), 1.0)


@pytest.mark.parametrize("name", sorted(CURVES))
def test_extension_is_straight(name):
    curve = CURVES[name]
    t = np.array([1e-9, 0.5, 3.0, 40.0])
    for end, sign in ((curve.s_start, -1.0), (curve.s_end, 1.0)):
        s = end + sign * t
        np.testing.assert_allclose(curve.position(s),
                                   curve.position(end) + sign * t[:, None] * curve.derivative(end),
                                   rtol=1e-13, atol=1e-12)
        np.testing.assert_array_equal(curve.derivative(s), np.tile(curve.derivative(end), (4, 1)))
        np.testing.assert_array_equal(curve.second_derivative(s), 0.0)
        np.testing.assert_array_equal(curve.angle_rate(s), 0.0)
        np.testing.assert_allclose(curve.angle(s), curve.angle(end), rtol=0, atol=1e-14)


def test_shapes_and_immutability():
    curve = CURVES["curl"]
    s = np.linspace(0.0, 1.0, 12).reshape(3, 4)
    assert curve.position(s).shape == (3, 4, 2)
    assert curve.position(0.5).shape == (2,)
    assert curve.angle(s).shape == (3, 4)
    assert np.ndim(curve.curvature(0.5)) == 0
    point = curve.evaluate(s)
    assert isinstance(point, CurvePoint) and point.second_derivative.shape == (3, 4, 2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        point.position = None
    with pytest.raises(dataclasses.FrozenInstanceError):
        CURVES["paper"].kink = 3.0
    assert isinstance(curve, Curve)


def test_spline_interpolates_and_two_points_are_a_line():
    points = _spiral_points()
    curve = CURVES["spiral"]
    chord = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    np.testing.assert_allclose(curve.position(chord), points, atol=1e-12)
    assert curve.s_end == pytest.approx(chord[-1])
    segment = SplineCurve([[1.0, 2.0], [4.0, 6.0]])
    s = np.linspace(0.0, 5.0, 11)
    np.testing.assert_allclose(segment.position(s), StraightLine((1, 2), (4, 6)).position(s),
                               atol=1e-13)
    np.testing.assert_allclose(segment.curvature(s), 0.0, atol=1e-13)


# ---------------------------------------------------------------------------
# errors
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("make, match", [
    (lambda: PaperPath(kink=0.0), "kink must satisfy 0 < kink < s_end"),
    (lambda: PaperPath(kink=15.0), "kink must satisfy"),
    (lambda: PaperPath(s_end=5.0), "kink must satisfy"),
    (lambda: PaperPath(s_end=float("nan")), "s_end must be finite"),
    (lambda: PaperPath(coefficient=float("inf")), "coefficient must be finite"),
    (lambda: PaperPath(coefficient="steep"), "coefficient must be a real number"),
    (lambda: StraightLine((1.0, 2.0), (1.0, 2.0)), "start and end must be distinct"),
    (lambda: StraightLine((1.0, 2.0, 3.0), (0.0, 0.0)), r"start must have shape \(2,\)"),
    (lambda: StraightLine((0.0, 0.0), (np.nan, 1.0)), "end must be finite"),
    (lambda: CircularArc((0.0, 0.0), 0.0, 0.0, 1.0), "radius must be > 0"),
    (lambda: CircularArc((0.0, 0.0), -2.0, 0.0, 1.0), "radius must be > 0, got -2.0"),
    (lambda: CircularArc((0.0, 0.0), np.inf, 0.0, 1.0), "radius must be finite"),
    (lambda: CircularArc((0.0, 0.0), 1.0, 0.0, 0.0), "sweep must be nonzero"),
    (lambda: CircularArc((0.0, 0.0), 1.0, 0.0, 6.3), r"\|sweep\| <= 2\*pi, got 6.3"),
    (lambda: CircularArc((0.0, "a"), 1.0, 0.0, 1.0), "center must be a length-2 real vector"),
    (lambda: SplineCurve([[0.0, 0.0]]), "at least two distinct points"),
    (lambda: SplineCurve([[1.0, 1.0]] * 3), "at least two distinct points"),
    (lambda: SplineCurve([[0, 0], [1, 1], [1, 1], [2, 0]]),
     "repeated consecutive.*row 1 and row 2"),
    (lambda: SplineCurve(np.zeros((4, 3))), r"points must have shape \(N, 2\)"),
    (lambda: SplineCurve([[0, 0], [np.nan, 1], [2, 0]]), "NaN or inf values \\(row 1\\)"),
])
def test_constructor_errors(make, match):
    with pytest.raises(CurveError, match=match):
        make()


@pytest.mark.parametrize("call, match", [
    (lambda c: c.closest([1.0, 2.0, 3.0]), r"points must have shape \(P, 2\)"),
    (lambda c: c.closest(np.ones((4, 3))), r"points must have shape \(P, 2\)"),
    (lambda c: c.closest([[1.0, np.nan]]), "points must be finite"),
    (lambda c: c.position([0.0, np.inf]), "s must be finite"),
    (lambda c: c.angle(np.nan), "s must be finite"),
])
def test_method_errors(call, match):
    with pytest.raises(CurveError, match=match):
        call(CURVES["paper"])


def test_curve_error_is_value_error():
    with pytest.raises(ValueError):
        CircularArc((0.0, 0.0), -1.0, 0.0, 1.0)


@pytest.mark.parametrize("content, match", [
    ("x,y\n0,0\n1,abc\n", "line 3 of .* is not numeric"),
    ("0,0\n1,2,3\n", "line 2 of .* has 3 columns, expected 2"),
    ("0\n1\n", "line 1 of .* has 1 columns"),
    ("x,y\n0,0\n1,nan\n2,1\n", "NaN or inf values \\(line 3\\)"),
    ("0,0\n1,inf\n", "NaN or inf values \\(line 2\\)"),
    ("x,y\n1,1\n", "at least two distinct points"),
    ("x,y\n2,2\n\n2,2\n", "at least two distinct points"),
    ("x,y\n0,0\n1,1\n1,1\n2,0\n", "repeated consecutive points \\(line 3 and line 4\\)"),
    ("x,y\n\n", "no data rows"),
    ("", "no data rows"),
])
def test_from_csv_errors(tmp_path, content, match):
    path = tmp_path / "curve.csv"
    path.write_text(content)
    with pytest.raises(CurveError, match=match):
        SplineCurve.from_csv(path)


def test_from_csv_unreadable(tmp_path):
    with pytest.raises(CurveError, match="cannot read curve file .*missing.csv"):
        SplineCurve.from_csv(tmp_path / "missing.csv")
    with pytest.raises(CurveError, match="cannot read curve file"):
        SplineCurve.from_csv(tmp_path)  # a directory
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81\x00")
    with pytest.raises(CurveError, match="cannot read curve file"):
        SplineCurve.from_csv(binary)


def test_from_csv_reads_header_and_skips_blank_lines(tmp_path):
    points = _spiral_points(12)
    path = tmp_path / "spiral.csv"
    rows = "\n\n".join(f"{x!r}, {y!r}" for x, y in points.tolist())
    path.write_text("x,y\n" + rows + "\n\n")
    assert SplineCurve.from_csv(path) == SplineCurve(points)
    headless = tmp_path / "headless.csv"
    headless.write_text("0,0\n1,1\n2,0\n")
    assert SplineCurve.from_csv(str(headless)).s_end == pytest.approx(2.0 * math.sqrt(2.0))


@pytest.mark.parametrize("d, match", [
    ({"radius": 1.0}, "'type' key"),
    ([("type", "PaperPath")], "must be a dict"),
    ({"type": "Ellipse"}, "unknown curve type 'Ellipse'"),
    ({"type": "CircularArc", "radius": 1.0}, "bad arguments for CircularArc"),
    ({"type": "PaperPath", "kink": 20.0}, "kink must satisfy"),
])
def test_curve_from_dict_errors(d, match):
    with pytest.raises(CurveError, match=match):
        curve_from_dict(d)


# ---------------------------------------------------------------------------
# serialization
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(CURVES))
def test_dict_round_trip(name):
    curve = CURVES[name]
    data = json.loads(json.dumps(curve.to_dict()))
    assert data["type"] == type(curve).__name__
    again = curve_from_dict(data)
    assert again == curve and type(again) is type(curve)
    s = np.linspace(curve.s_start - 1.0, curve.s_end + 1.0, 33)
    np.testing.assert_array_equal(again.position(s), curve.position(s))


class _NumpyOps:
    """The ``ops`` of Curve.frame_expressions in numpy (Exudyn passes its symbolic functions)."""
    min, max, atan, sin, cos = np.minimum, np.maximum, np.arctan, np.sin, np.cos
    where = staticmethod(np.where)


@pytest.mark.parametrize("curve", [
    PaperPath(),
    PaperPath(s_end=4.0, kink=1.5, coefficient=-0.7),
    StraightLine(start=(1.0, -2.0), end=(-3.0, 0.5)),
    CircularArc(center=(0.5, -1.0), radius=2.5, start_angle=2.8, sweep=4.0),
    CircularArc(center=(0.0, 0.0), radius=0.7, start_angle=-0.3, sweep=-5.5),
], ids=["paper", "paper-steep", "line", "arc-ccw", "arc-cw"])
def test_frame_expressions_equal_frame(curve):
    """The closed form (used symbolically by the Exudyn plug-in) equals frame() on and beyond the curve."""
    special = [curve.s_start, curve.s_end, *curve.breakpoints]
    s = np.concatenate([np.linspace(curve.s_start - 3.0, curve.s_end + 3.0, 401), special,
                        np.nextafter(special, np.inf), np.nextafter(special, -np.inf)])
    got = curve.frame_expressions(s, _NumpyOps)
    # the general (complex, table-unwrapped) evaluation is the independent reference
    want = (*curve.position(s).T, *curve.derivative(s).T, curve.angle(s), curve.angle_rate(s))
    for name, a, b in zip(("eta1", "eta2", "eta1'", "eta2'", "angle", "rate"), got, want):
        np.testing.assert_allclose(np.broadcast_to(a, s.shape), b, rtol=1e-12, atol=1e-12, err_msg=name)
    for sk in s[::37]:  # frame() takes the closed form with floats
        f = curve.frame(sk)
        scalar = curve.frame_expressions(float(sk), ScalarOps)
        assert (*f.position, *f.derivative, f.angle, f.angle_rate) == tuple(float(v) for v in scalar)
        np.testing.assert_allclose([*f.position, *f.derivative, f.angle, f.angle_rate],
                                   [*curve.position(sk), *curve.derivative(sk), curve.angle(sk),
                                    curve.angle_rate(sk)], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("curve, jump", [(PaperPath(), 10.0), (PaperPath(), 0.0),
                                         (CircularArc(center=(0.5, -1.0), radius=2.5, start_angle=2.8, sweep=4.0),
                                          10.0)], ids=["paper-kink", "paper-start", "arc-end"])
def test_frame_takes_the_rate_of_the_branch_side_and_every_value_of_s(curve, jump):
    """``branch`` picks the side of a curvature jump the rate is taken on; the other values are those of s."""
    s = jump if jump <= curve.s_end else curve.s_end
    left, right = curve.frame(float(np.nextafter(s, -np.inf))), curve.frame(float(np.nextafter(s, np.inf)))
    assert left.angle_rate != right.angle_rate                  # a jump of the rate there
    at = curve.frame(s)
    for branch, side in ((s - 1e-9, left), (s + 1e-9, right)):
        f = curve.frame(s, branch)
        assert f.angle_rate == pytest.approx(side.angle_rate, rel=1e-12, abs=1e-12)
        np.testing.assert_array_equal(np.r_[f.position, f.derivative, f.angle], np.r_[at.position, at.derivative,
                                                                                       at.angle])
    # a curve without a closed form takes the side of s itself
    general = SplineCurve(points=tuple(map(tuple, curve.position(np.linspace(curve.s_start, curve.s_end, 40)))))
    mid = 0.5 * general.s_end
    moved, own = general.frame(mid, mid + 1.0), general.frame(mid)
    assert (moved.angle, moved.angle_rate) == (own.angle, own.angle_rate)
    np.testing.assert_array_equal(moved.position, own.position)


def test_spline_has_no_closed_form(tmp_path):
    path = tmp_path / "pts.csv"
    path.write_text("x,y\n0,0\n1,0.5\n2,0.2\n3,1.0\n")
    assert SplineCurve.from_csv(path).frame_expressions(1.0, _NumpyOps) is None


@pytest.mark.parametrize("curve", [PaperPath(), PaperPath(s_end=3.0, kink=1.0, coefficient=-0.45),
                                   PaperPath(s_end=9.0, kink=6.0, coefficient=0.02)], ids=str)
def test_paper_path_closed_form_closest_equals_general_search(curve):
    """PaperPath's cubic-root closest point against the k-d tree + Newton search of every Curve."""
    rng = np.random.default_rng(5)
    lo, hi = _box(curve)
    points = np.concatenate([lo + rng.random((4000, 2)) * (hi - lo),
                             curve.position(rng.uniform(-2.0, curve.s_end + 2.0, 500))
                             + 1e-3 * rng.standard_normal((500, 2))])
    s_closed, foot = curve.project(points)
    s_general = Curve.closest(curve, points)
    d_closed = np.linalg.norm(points - foot, axis=1)
    d_general = np.linalg.norm(points - curve.position(s_general), axis=1)
    np.testing.assert_allclose(foot, curve.position(s_closed), atol=1e-13)
    np.testing.assert_array_less(d_closed, d_general + 1e-12)       # never farther than the general search
    unique = np.abs(d_closed - d_general) < 1e-12                     # where the minimizer is unique ...
    np.testing.assert_allclose(s_closed[unique], s_general[unique], atol=1e-8)   # ... both find it
    assert unique.mean() > 0.99
    assert curve.closest(points[0]).shape == () and curve.closest(points[:0]).shape == (0,)
    for got, want in zip(curve.project(points[0]), Curve.project(curve, points[0])):
        assert got.shape == want.shape


@pytest.mark.parametrize("name", sorted(CURVES) + ["paper_steep"])
def test_project_derivative_is_project_with_the_derivative_there(name):
    """One call for closest point, foot and eta'(s_bar): the closed form of PaperPath and the general one."""
    curve = CURVES.get(name, PaperPath(s_end=3.0, kink=1.0, coefficient=-0.45))
    rng = np.random.default_rng(11)
    lo, hi = _box(curve)
    points = lo + rng.random((300, 2)) * (hi - lo)           # ends, extensions and the kink region included
    s_bar, foot, derivative = curve.project_derivative(points)
    s_want, foot_want = curve.project(points)
    assert s_bar.shape == (300,) and foot.shape == derivative.shape == (300, 2)
    np.testing.assert_array_equal(s_bar, s_want)
    np.testing.assert_allclose(foot, foot_want, rtol=0.0, atol=1e-13)
    np.testing.assert_allclose(derivative, curve.derivative(s_bar), rtol=0.0, atol=1e-13)
    s_general, foot_general, derivative_general = Curve.project_derivative(curve, points[:3])
    np.testing.assert_allclose(derivative_general, curve.derivative(s_general), rtol=0.0, atol=1e-13)


def test_from_csv_takes_a_header_only_when_no_field_is_numeric(tmp_path):
    typo = tmp_path / "typo.csv"
    typo.write_text("0,O\n1,1\n2,0\n")                  # a letter O for a zero: not a header
    with pytest.raises(CurveError, match=r"line 1 of .* is not numeric: '0,O'"):
        SplineCurve.from_csv(typo)
    spaced = tmp_path / "spaced.txt"
    spaced.write_text("# x y\nx; y\n0 0\n1\t1\n2;0\n")    # comment, header, three separators
    assert SplineCurve.from_csv(spaced).points == ((0.0, 0.0), (1.0, 1.0), (2.0, 0.0))
    forced = tmp_path / "forced.csv"
    forced.write_text("10,20\n0,0\n1,1\n2,0\n")
    assert SplineCurve.from_csv(forced, header=True).points[0] == (0.0, 0.0)
    with pytest.raises(CurveError, match="line 1 of .* is not numeric: 'x,y'"):
        spaced_header = tmp_path / "h.csv"
        spaced_header.write_text("x,y\n0,0\n1,1\n")
        SplineCurve.from_csv(spaced_header, header=False)


def test_non_numeric_queries_are_curve_errors():
    with pytest.raises(CurveError, match="points must be real numbers of shape"):
        CURVES["paper"].closest("abc")
    with pytest.raises(CurveError, match="s must be real numbers, got 'x'"):
        CURVES["paper"].position("x")
