"""The conforming controller (issue 15) in both engines: the same numbers to the cross-check bounds (head and angle
1e-6, modal 1e-5 of each coordinate's peak) on short runs, and clear errors where the Exudyn side has no form."""
import numpy as np
import pytest

import exu_floatbeam as fb

TIGHT = dict(rtol=1e-11, atol=1e-12)
PER_STAGE = dict(solver="DOPRI5", tolerance=1e-11)     # the loads per stage (the implicit default holds them)
CONFORMING = dict(orientation_target="mean_axis", curvature_feedforward=1.0, spring_reaction=True,
                  basis="curvature")


def test_best_combination_agrees():
    sc = fb.paper_scenario(deformation="dynamic", n_modes=2, t_end=3.0, initial_head_offset=(0.0, 0.2),
                           initial_angle_offset=0.3, **CONFORMING, **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", **PER_STAGE)
    assert b.info.details["closest_points"] == "stage" and b.info.details["head_loads"] == "python"
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    assert np.abs(a.modal).max() > 1e-4


def test_acceleration_feedforward_agrees():
    """The feedforward goes through the same head-load objects in Exudyn (Python head loads)."""
    sc = fb.conforming_scenario(deformation="dynamic", t_end=3.0, speed=0.3, initial_head_offset=(0.0, 0.05),
                                **TIGHT)
    assert sc.orientation_target.acceleration_feedforward == 1.0
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", **PER_STAGE)
    assert b.info.details["head_loads"] == "python"
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree
    plain = fb.simulate(sc.replace(orientation_target="mean_axis"))
    assert np.abs(plain.head - a.head).max() > 1e-6            # the feedforward changes the run


def test_mean_axis_on_a_spline_agrees():
    curve = fb.SplineCurve([(0.0, 0.0), (1.5, 0.4), (3.0, 0.2), (4.5, 0.9), (6.0, 0.5)])
    sc = fb.paper_scenario(substrate=curve, deformation="dynamic", n_modes=1, t_end=2.0, speed=0.3,
                           orientation_target="mean_axis", spring_reaction=True, **TIGHT)
    a = fb.simulate(sc)
    b = fb.simulate(sc, "exudyn", **PER_STAGE)
    agree = fb.agreement(a, b)
    assert agree.within(head=1e-6, theta=1e-6, modal=1e-5), agree


@pytest.mark.parametrize("options, match", [
    (dict(closest_points="hold"), "closest_points='hold' has no form of curvature_feedforward"),
    (dict(closest_points="step"), "closest_points='step' has no form of curvature_feedforward"),
    (dict(head_loads="symbolic"), "head_loads='symbolic' needs orientation_target='head_tangent'"),
])
def test_exudyn_refuses_what_it_has_no_form_of(options, match):
    sc = fb.paper_scenario(deformation="dynamic", t_end=1.0, **CONFORMING)
    with pytest.raises(fb.ParameterError, match=match):
        fb.simulate(sc, "exudyn", solver="DOPRI5", **options)
