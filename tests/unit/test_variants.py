"""Variants as objects, checked once where they enter; the old spellings keep working with a warning."""
import dataclasses
import warnings

import pytest

import exu_floatbeam as fb
from exu_floatbeam.errors import FloatBeamDeprecationWarning
from exu_floatbeam.model.deformation import Deformation, Dynamic, QuasiStatic
from exu_floatbeam.model.head import FrameHead, HeadFeedback, SectionHead
from exu_floatbeam.model.shape import ModalShape, NodalShape, ShapeFeedback


def test_names_become_objects_once_and_still_compare_as_names():
    sc = fb.Scenario(deformation="dynamic", head_feedback="section", shape_feedback="nodal")
    assert isinstance(sc.deformation, Dynamic) and isinstance(sc.head_feedback, SectionHead)
    assert isinstance(sc.shape_feedback, NodalShape)
    assert sc.head_feedback == "section" and sc.head_feedback != "frame" and str(sc.shape_feedback) == "nodal"
    assert sc == fb.Scenario(deformation=Dynamic(), head_feedback=SectionHead(), shape_feedback=NodalShape())
    assert hash(sc) == hash(fb.Scenario(deformation="dynamic", head_feedback="section", shape_feedback="nodal"))
    assert sc.to_dict()["head_feedback"] == "section"
    assert fb.Scenario.from_dict(sc.to_dict()) == sc


def test_each_family_lists_its_names_and_refuses_others():
    assert Deformation.names() == ("quasi_static", "dynamic")
    assert HeadFeedback.names() == ("frame", "section") and ShapeFeedback.names() == ("modal", "nodal")
    assert HeadFeedback.resolve("x", FrameHead()) == FrameHead() and ShapeFeedback.resolve("x", "modal") == ModalShape()
    with pytest.raises(fb.ParameterError, match="x must be one of 'frame', 'section' or a HeadFeedback, got 'tail'"):
        HeadFeedback.resolve("x", "tail")
    with pytest.raises(TypeError, match="x must be one of 'modal', 'nodal' or a ShapeFeedback, got int 3"):
        ShapeFeedback.resolve("x", 3)
    assert not QuasiStatic().inertia and Dynamic().inertia and SectionHead.stiff and not FrameHead.stiff


def test_unsupported_combinations_are_refused_where_they_enter():
    with pytest.raises(fb.ParameterError, match="quasi_static.*head_feedback='section'.*shape_feedback='nodal'"):
        fb.Scenario(head_feedback="section", shape_feedback="nodal")


def test_wrong_types_are_type_errors_and_wrong_values_value_errors():
    for kwargs in (dict(n_modes=1.5), dict(speed="fast"), dict(beam="steel"), dict(gap="up")):
        with pytest.raises(fb.ParameterTypeError) as info:
            fb.Scenario(**kwargs)
        assert isinstance(info.value, TypeError) and isinstance(info.value, fb.ParameterError)
    for kwargs in (dict(n_modes=0), dict(speed=-1.0), dict(n_modes=1000)):
        with pytest.raises(fb.ParameterError) as info:
            fb.Scenario(**kwargs)
        assert isinstance(info.value, ValueError) and not isinstance(info.value, TypeError)


def test_old_names_work_and_name_their_replacement():
    with pytest.warns(FloatBeamDeprecationWarning, match=r"Scenario\(n=...\) is deprecated; use n_modes="):
        sc = fb.Scenario(n=2, deformation="dynamic")
    assert sc.n_modes == 2
    with pytest.warns(FloatBeamDeprecationWarning, match=r"paper_scenario\(mode=...\) is deprecated; use deformation="):
        assert fb.paper_scenario(mode="dynamic").deformation == "dynamic"
    with pytest.warns(FloatBeamDeprecationWarning, match=r"Scenario.n is deprecated; use Scenario.n_modes"):
        assert sc.n == 2
    with pytest.warns(FloatBeamDeprecationWarning, match=r"Scenario.mode is deprecated"):
        assert sc.mode == "dynamic"
    with pytest.warns(FloatBeamDeprecationWarning):
        assert dataclasses.replace(sc, n=3).n_modes == 3 and sc.replace(n=4).n_modes == 4
    with pytest.raises(fb.ParameterTypeError, match="got both n= and its replacement n_modes="):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fb.Scenario(n=2, n_modes=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # files of the old format load silently
        assert fb.Scenario.from_dict({"n": 2, "mode": "dynamic"}) == fb.Scenario(n_modes=2, deformation="dynamic")


def test_physics_arguments_are_keyword_only_with_a_deprecation_for_positions():
    with pytest.warns(FloatBeamDeprecationWarning, match=r"positional arguments to ControlGains are deprecated; "
                                                         r"pass them by name \(position_gain=, velocity_gain="):
        gains = fb.ControlGains(1.0, 2.0, 3.0, 4.0, 5.0)
    assert gains == fb.ControlGains(position_gain=1.0, velocity_gain=2.0, angle_gain=3.0, angular_velocity_gain=4.0,
                                    shape_gain=5.0)
    with pytest.warns(FloatBeamDeprecationWarning, match="positional arguments to BeamParameters"):
        beam = fb.BeamParameters(1.0, 3.12, 1.0, area=1.0, second_moment=1e-3)
    assert (beam.length, beam.youngs_modulus, beam.shear_modulus) == (1.0, 3.12, 1.0)
    with pytest.raises(fb.ParameterTypeError, match="ControlGains takes at most 5 arguments"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fb.ControlGains(1, 2, 3, 4, 5, 6)


def test_moved_modules_forward_with_a_warning():
    with pytest.warns(FloatBeamDeprecationWarning, match="exu_floatbeam.body.make_body is deprecated; use "
                                                         "exu_floatbeam.model.body.make_body"):
        from exu_floatbeam.body import make_body
    with pytest.warns(FloatBeamDeprecationWarning, match="use exu_floatbeam.model.shape.FrozenModalFeedback"):
        from exu_floatbeam.loads import FrozenModalFeedback  # noqa: F401
    assert make_body(fb.paper_beam(), 1).n_coordinates == 6


def test_the_solutions_info_is_typed_and_the_old_keys_still_read():
    sol = fb.simulate(fb.paper_scenario(t_end=1.0))
    # integrator="auto": the compiled Radau loop (BDF on the numpy backend)
    assert (sol.info.engine, sol.info.deformation, sol.info.method) == ("galerkin", "quasi_static", "Radau")
    assert sol.info.details["backend"] == "compiled"
    assert fb.simulate(fb.paper_scenario(t_end=1.0), backend="numpy").info.method == "BDF"
    assert sol.info.rtol == 1e-8 and sol.info.wall_time > 0.0 and "numpy" in sol.info.versions
    with pytest.warns(FloatBeamDeprecationWarning, match=r"Solution.info\['n_rhs'\] is deprecated .*details"):
        assert sol.info["n_rhs"] == sol.info.details["n_rhs"] > 0


def test_tolerances_an_integrator_cannot_deliver_are_refused():
    with pytest.raises(fb.ParameterError, match=r"rtol must be >= 2.22e-14 \(100 machine epsilons"):
        fb.paper_scenario(rtol=1e-20)
    with pytest.raises(fb.ParameterError, match="max_step must be finite and > 0, got 0"):
        fb.simulate(fb.paper_scenario(deformation="dynamic", t_end=1.0), "exudyn", max_step=0)
