"""Post-processing on solutions with known answers: peaks, shape adaptation against a circle, agreement."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement, peak_errors, shape_adaptation

R = 4.0
ARC = fb.CircularArc((0.0, 0.0), R, np.pi / 2 + 0.5, -2.0)      # clockwise, over the top at s = 2


def _solution(zeta, t, scenario=None):
    sc = scenario or fb.Scenario(substrate=ARC, deformation="dynamic", n_modes=2, t_end=float(t[-1]),
                                 output_step=float(t[1] - t[0]), speed=0.1)
    info = fb.RunInfo(engine="test")
    return fb.Solution.from_coordinates(sc, t, zeta, np.zeros_like(zeta), info)


def test_shape_adaptation_of_a_straight_body_tangent_to_a_circle():
    t = np.array([0.0, 1.0])
    zeta = np.zeros((2, 9))
    zeta[:, :2] = (0.0, R)          # the head on top of the circle, the body along -e1 on the tangent
    zeta[:, 2] = -0.0
    shape = shape_adaptation(_solution(zeta, t), 0.5, n_points=401)
    x = np.linspace(0.0, 1.0, 401)
    sagitta = np.sqrt(R ** 2 + (1.0 - x) ** 2) - R   # distance of the tangent point X1 to the circle
    assert shape.rms_gap_undeformed == pytest.approx(np.sqrt(np.mean(sagitta ** 2)), rel=1e-10)
    assert shape.rms_gap_deformed == pytest.approx(shape.rms_gap_undeformed, rel=1e-12)
    assert shape.axis_curvature == 0.0
    assert shape.substrate_curvature == pytest.approx(-1.0 / R, rel=1e-12)   # clockwise
    np.testing.assert_allclose(shape.gap_undeformed, -sagitta * R / np.sqrt(R ** 2 + (1 - x) ** 2), atol=1e-12)


def test_a_bent_body_has_the_curvature_of_its_modes():
    t = np.array([0.0, 1.0])
    zeta = np.zeros((2, 9))
    zeta[:, 1] = 5.0
    zeta[:, 5] = 1e-3                   # the first w-amplitude
    sol = _solution(zeta, t)
    x = np.linspace(0.0, 1.0, 201)
    w2 = sol.body.basis.w(x, 2)[:, 0] * 1e-3
    dw = sol.body.basis.w(x, 1)[:, 0] * 1e-3
    assert shape_adaptation(sol, 0.0).axis_curvature == pytest.approx(np.mean(w2 / (1 + dw ** 2) ** 1.5), rel=1e-9)


def test_peak_errors_split_at_the_given_time():
    t = np.linspace(0.0, 10.0, 11)
    sc = fb.paper_scenario(t_end=10.0, output_step=1.0)
    sol = fb.simulate(sc)
    peaks = peak_errors(sol, t_split=6.0, t_settle=3.0)
    e = np.abs(sol.tracking_error)
    np.testing.assert_array_equal(peaks.before, e[t < 6.0].max(axis=0))
    np.testing.assert_array_equal(peaks.after, e[t >= 6.0].max(axis=0))
    np.testing.assert_array_equal(peaks.before_settled, e[(t >= 3.0) & (t < 6.0)].max(axis=0))
    with pytest.raises(fb.ParameterError, match=r"t_split must lie in \(0.0, 10.0\], got 11"):
        peak_errors(sol, 11.0)


def test_agreement_measures_the_differences():
    t = np.linspace(0.0, 2.0, 5)
    rng = np.random.default_rng(3)
    zeta = np.column_stack([rng.normal(size=(5, 3)), 1e-3 * rng.normal(size=(5, 6))])
    a = _solution(zeta, t)
    shifted = zeta.copy()
    shifted[:, 0] += 3e-7
    shifted[:, 2] += 2e-7
    shifted[:, 4] += 1e-9
    b = _solution(shifted, t)
    agree = agreement(a, b)
    assert agree.head == pytest.approx(3e-7) and agree.theta == pytest.approx(2e-7)
    assert agree.modal_absolute == pytest.approx(1e-9)
    assert agree.modal == pytest.approx(1e-9 / np.abs(zeta[:, 4]).max())
    assert agree.within() and not agree.within(head=1e-7)
    assert agreement(a, a).head == agreement(a, a).modal == 0.0
    with pytest.raises(fb.ParameterError, match="same output times"):
        agreement(a, _solution(zeta, t + 0.5))
