"""The band-limited start ``Scenario(head_ramp=T)``: the head loads (10a), (10b) ramped in smoothly over T."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.discretization import discrete_model
from exu_floatbeam.model.control import head_ramp


def test_the_ramp_rises_smoothly_from_zero_to_one():
    duration = 0.8
    t = np.linspace(-0.1, 1.2, 1301)
    r = np.array([head_ramp(ti, duration) for ti in t])
    assert r[t <= 0.0].max() == 0.0 and np.all(r[t >= duration] == 1.0)
    assert np.all(np.diff(r) >= 0.0)
    assert head_ramp(0.5 * duration, duration) == pytest.approx(0.5)
    h = 1e-4          # first and second derivatives vanish at both ends (C2: no step in the load or its rate)
    for end in (0.0, duration):
        slope = (head_ramp(end + h, duration) - head_ramp(end - h, duration)) / (2 * h)
        curve = (head_ramp(end + h, duration) - 2 * head_ramp(end, duration) + head_ramp(end - h, duration)) / h**2
        assert abs(slope) < 1e-6 and abs(curve) < 1e-2
    assert head_ramp(0.0, 0.0) == 1.0 and head_ramp(-1.0, 0.0) == 1.0     # 0: off, the paper's step


def test_the_head_loads_are_scaled_by_the_ramp_and_nothing_else():
    plain = fb.paper_scenario(deformation="dynamic", t_end=2.0, initial_head_offset=(0.0, 0.2))
    ramped = plain.replace(head_ramp=1.0)
    a, b = discrete_model(plain), discrete_model(ramped)
    zeta = np.concatenate([[0.1, 0.2, 0.05], 1e-3 * np.arange(1, a.body.n_elastic + 1)])
    zeta_dot = 0.01 * np.ones_like(zeta)
    for t in (0.0, 0.3, 0.7, 1.5):
        fa, ta = a.feedback.head_force_torque(t, zeta, zeta_dot)
        fb_, tb = b.feedback.head_force_torque(t, zeta, zeta_dot)
        np.testing.assert_allclose(fb_, head_ramp(t, 1.0) * fa, rtol=1e-14, atol=0)
        assert tb == pytest.approx(head_ramp(t, 1.0) * ta, rel=1e-14, abs=0)
        np.testing.assert_allclose(b.feedback.shape_loads(zeta), a.feedback.shape_loads(zeta), rtol=1e-14, atol=1e-300)


def test_a_negative_ramp_is_refused_by_name():
    with pytest.raises(fb.ParameterError, match="head_ramp must be finite and >= 0, got -1"):
        fb.paper_scenario(head_ramp=-1.0)


def test_the_ramp_round_trips_and_is_absent_from_the_dict_when_off():
    assert "head_ramp" not in fb.paper_scenario().to_dict()
    sc = fb.paper_scenario(head_ramp=0.5)
    assert fb.Scenario.from_dict(sc.to_dict()).head_ramp == 0.5
