"""Variants as objects, checked once where they enter; the spellings removed in 0.3.0 are refused."""
import importlib
import warnings

import pytest

import exu_floatbeam as fb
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


def test_the_removed_spellings_are_refused():
    # 0.3.0 removed the compatibility layer (CHANGELOG.md): old names are errors, not warnings
    with pytest.raises(fb.ParameterError, match=r"unknown Scenario fields \['n'\]"):
        fb.Scenario.from_dict({"n_modes": 2, "n": 2})
    with pytest.raises(TypeError, match="unexpected keyword argument 'n'"):
        fb.Scenario(n=2)
    with pytest.raises(fb.ParameterError, match="paper_scenario got unknown fields \\['mode'\\]"):
        fb.paper_scenario(mode="dynamic")
    with pytest.raises(TypeError, match="positional"):
        fb.ControlGains(1.0, 2.0, 3.0, 4.0, 5.0)
    with pytest.raises(TypeError, match="positional"):
        fb.BeamParameters(1.0, 3.12, 1.0, area=1.0, second_moment=1e-3)
    assert not hasattr(fb.paper_scenario(), "n") and not hasattr(fb.paper_scenario(), "mode")
    for module in ("body", "fe", "modes", "control", "loads", "_moved", "_compat"):
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(f"exu_floatbeam.{module}")
    for module, name in (("scenario", "MODES"), ("parameters", "Scenario"), ("parameters", "check_finite")):
        assert not hasattr(importlib.import_module(f"exu_floatbeam.{module}"), name)


def test_files_of_the_old_format_still_load():
    # Scenario files written before n and mode were renamed (the regression references are such files)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert fb.Scenario.from_dict({"n": 2, "mode": "dynamic"}) == fb.Scenario(n_modes=2, deformation="dynamic")


def test_the_solutions_info_is_typed():
    sol = fb.simulate(fb.paper_scenario(t_end=1.0))
    # integrator="auto": the compiled Radau loop (BDF on the numpy backend)
    assert (sol.info.engine, sol.info.deformation, sol.info.method) == ("galerkin", "quasi_static", "Radau")
    assert sol.info.details["backend"] == "compiled"
    assert fb.simulate(fb.paper_scenario(t_end=1.0), backend="numpy").info.method == "BDF"
    # the quasi-static run's default tolerances (galerkin/tolerances.py), recorded as the ones that ran
    assert (sol.info.rtol, sol.info.atol, sol.info.details["tolerances"]) == (1e-8, 1e-10, "default")
    assert sol.info.wall_time > 0.0 and "numpy" in sol.info.versions
    assert sol.info.details["n_rhs"] > 0
    with pytest.raises(TypeError, match="not subscriptable"):
        sol.info["n_rhs"]


def test_tolerances_an_integrator_cannot_deliver_are_refused():
    with pytest.raises(fb.ParameterError, match=r"rtol must be >= 2.22e-14 \(100 machine epsilons"):
        fb.paper_scenario(rtol=1e-20)
    with pytest.raises(fb.ParameterError, match="max_step must be finite and > 0, got 0"):
        fb.simulate(fb.paper_scenario(deformation="dynamic", t_end=1.0), "exudyn", max_step=0)


def test_a_scenario_names_its_choices_for_the_engines_declarations():
    paper = fb.paper_scenario().variant_choices()
    assert paper == {"deformation": "quasi_static", "head_feedback": "frame", "shape_feedback": "modal",
                     "basis": "free_free", "elastic": "linear", "orientation_target": "head_tangent",
                     "curvature_feedforward": "off", "spring_reaction": "off", "gravity": "off", "contact": "off",
                     "plane_friction": "off", "modal_damping": "off", "muscle_torques": "off",
                     "rotation_damping": "off", "path_following": "on", "head_ramp": "off"}
    conforming = fb.conforming_scenario(deformation="dynamic", gravity=0.5).variant_choices()
    assert (conforming["basis"], conforming["orientation_target"], conforming["gravity"]) == \
        ("curvature", "mean_axis", "on")
    assert conforming["curvature_feedforward"] == conforming["spring_reaction"] == "on"
    assert fb.paper_scenario(head_ramp=0.5).variant_choices()["head_ramp"] == "on"
