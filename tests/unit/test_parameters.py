"""Parameters, gains and scenarios: physical scaling, validation, round trips."""
import math

import pytest

from exu_floatbeam import BeamParameters, ControlGains, ParameterError, Scenario, paper_beam, paper_scenario
from exu_floatbeam.substrate import StraightLine


def test_physical_beam_scales():
    # steel-like strip 0.5 m long, 10 x 50 mm section
    b, h = 0.05, 0.01
    beam = BeamParameters(length=0.5, youngs_modulus=2.1e11, poisson_ratio=0.3, shear_correction=5 / 6,
                          density=7850.0, area=b * h, second_moment=b * h ** 3 / 12)
    g = 2.1e11 / 2.6
    assert beam.shear_modulus == pytest.approx(g)
    assert beam.alpha1 == pytest.approx(2.1e11 / (5 / 6 * g))
    assert beam.alpha2 == pytest.approx(h ** 2 / 12 / 0.5 ** 2)
    assert beam.time_scale == pytest.approx(0.5 * math.sqrt(7850.0 / (5 / 6 * g)))
    assert beam.force_scale == pytest.approx(5 / 6 * b * h * g)
    assert beam.slenderness == pytest.approx(0.5 / math.sqrt(h ** 2 / 12))


def test_paper_beam_is_e10():
    beam = paper_beam()
    assert beam.alpha1 == pytest.approx(3.12)
    assert beam.alpha2 == pytest.approx(1 / 1200)
    # the same numbers from nu = 0.3, k = 5/6 and a rectangle with l/h = 10
    phys = BeamParameters(length=1.0, youngs_modulus=1.0, poisson_ratio=0.3, shear_correction=5 / 6,
                          area=0.1, second_moment=0.1 ** 3 / 12)
    assert phys.alpha1 == pytest.approx(3.12)
    assert phys.alpha2 == pytest.approx(1 / 1200)


@pytest.mark.parametrize("kwargs, match", [
    (dict(length=-1.0), "length must be finite and > 0, got -1.0"),
    (dict(youngs_modulus=float("nan")), "youngs_modulus must be finite and > 0, got nan"),
    (dict(density=0.0), "density must be finite and > 0, got 0.0"),
    (dict(area=float("inf")), "area must be finite and > 0, got inf"),
    (dict(poisson_ratio=0.7), r"poisson_ratio must lie in \(-1, 0.5\), got 0.7"),
    (dict(poisson_ratio=None, shear_modulus=None), "give shear_modulus or poisson_ratio"),
    (dict(shear_modulus=5.0), "contradicts poisson_ratio"),
])
def test_bad_beam_parameters(kwargs, match):
    args = dict(length=1.0, youngs_modulus=2.6, poisson_ratio=0.3, density=1.0, area=1.0, second_moment=1.0)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        BeamParameters(**args)


def test_bad_nondimensional_and_gains():
    with pytest.raises(ParameterError, match="alpha2 must be finite and > 0, got -1"):
        BeamParameters.nondimensional(alpha1=3.0, alpha2=-1)
    with pytest.raises(ParameterError, match="shape_gain must be finite and >= 0, got -2"):
        ControlGains(shape_gain=-2)


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_modes=0), "n_modes must be >= 1, got 0"),
    (dict(speed=0.0), "speed must be finite and > 0, got 0.0"),
    (dict(speed=-0.03), "speed must be finite and > 0, got -0.03"),
    (dict(t_end=-5.0), "t_end must be finite and > 0, got -5.0"),
    (dict(deformation="static"), "deformation must be one of 'quasi_static', 'dynamic' or a Deformation, got 'static'"),
    (dict(integrator="Euler"), "integrator must be one of"),
    (dict(head_feedback="tail"), "head_feedback must be one of 'frame', 'section' or a HeadFeedback, got 'tail'"),
    (dict(shape_feedback="x"), "shape_feedback must be one of 'modal', 'nodal' or a ShapeFeedback, got 'x'"),
    (dict(initial_head_offset=(0.1,)), "initial_head_offset must be a pair of finite real numbers"),
    (dict(output_step=600.0), "output_step must be <= t_end"),
    (dict(substrate="line"), "substrate must be a substrate Curve, got str"),
    (dict(nonsense=1), "unknown fields"),
])
def test_bad_scenarios(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        paper_scenario(**kwargs)


def test_paper_scenario_defaults_are_the_papers():
    sc = paper_scenario()
    assert (sc.n_modes, sc.deformation, sc.speed, sc.t_end) == (1, "quasi_static", 0.03, 500.0)
    assert (sc.head_feedback, sc.shape_feedback, sc.basis, sc.elastic) == ("frame", "modal", "free_free", "linear")
    g = sc.gains
    assert (g.position_gain, g.velocity_gain, g.angle_gain, g.angular_velocity_gain, g.shape_gain) == (2, 3, 3, 4, 10)
    assert sc.gap == (0.0, 0.0)
    assert sc.substrate.s_end == 15.0 and sc.substrate.breakpoints == (10.0,)


def test_scenario_round_trip():
    sc = paper_scenario(n_modes=3, deformation="dynamic", substrate=StraightLine((0, 0), (3, 4)), gap=(0.0, 0.01),
                        gains=ControlGains(shape_gain=4.0), initial_head_offset=(0.1, -0.2))
    back = Scenario.from_dict(sc.to_dict())
    assert back.to_dict() == sc.to_dict()
    assert back.replace(n_modes=2).n_modes == 2
    assert back == sc
