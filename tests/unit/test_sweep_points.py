"""Sweep points: grid construction, dotted overrides, run ids (samples: test_sweep_sampling.py)."""
import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam import ParameterError
from exu_floatbeam.sweeps.points import apply_point, check_point_keys, leaf_keys, resolve, run_id


def test_grid_follows_parameter_variation_axes_and_product_order():
    pts = fb.grid(**{"gains.shape_gain": (5.0, 15.0, 3), "speed": [0.02, 0.03]})
    assert pts == [{"gains.shape_gain": g, "speed": s} for g in (5.0, 10.0, 15.0) for s in (0.02, 0.03)]
    assert fb.grid(n=(1, 4, 4)) == [{"n": 1}, {"n": 2}, {"n": 3}, {"n": 4}]          # ints stay ints
    assert all(isinstance(p["n"], int) for p in fb.grid(n=(2, 8, 4)))
    assert fb.grid(x=(0, 1, 3)) == [{"x": 0.0}, {"x": 0.5}, {"x": 1.0}]            # non-integral step: floats
    assert fb.grid(speed=(0.03, 0.05, 1)) == [{"speed": 0.03}]
    assert fb.grid(initial_head_offset=[[0.0, 0.0], (0.1, -0.02)]) == [
        {"initial_head_offset": [0.0, 0.0]}, {"initial_head_offset": [0.1, -0.02]}]
    values = fb.grid(speed=np.array([0.01, 0.02]))
    assert values == [{"speed": 0.01}, {"speed": 0.02}] and type(values[0]["speed"]) is float


@pytest.mark.parametrize("axes, match", [
    ({}, "at least one axis"),
    ({"speed": (0.01, 0.02)}, r"'speed' as a tuple must be \(begin, end, count\)"),
    ({"speed": (0.01, 0.02, 0)}, "count must be an integer >= 1, got 0"),
    ({"speed": (0.01, 0.02, 2.5)}, "count must be an integer >= 1, got 2.5"),
    ({"speed": ("a", 0.02, 2)}, "begin must be a finite real number, got 'a'"),
    ({"speed": (0.01, float("inf"), 2)}, "end must be a finite real number"),
    ({"speed": "0.02"}, "must be a .* tuple or a list of values, got '0.02'"),
    ({"speed": []}, "'speed' has no values"),
    ({"gains..shape_gain": [1.0]}, "dotted field name"),
])
def test_grid_rejects_bad_axes(axes, match):
    with pytest.raises(ParameterError, match=match):
        fb.grid(**axes)


def test_dotted_overrides_reach_nested_fields_and_list_entries():
    base = fb.paper_scenario(t_end=20.0).to_dict()
    point = {"gains.shape_gain": 12.5, "initial_head_offset.1": -0.04, "speed": 0.021}
    data = apply_point(base, point)
    sc = fb.Scenario.from_dict(data)
    assert sc.gains.shape_gain == 12.5 and sc.initial_head_offset == (0.0, -0.04) and sc.speed == 0.021
    assert base["gains"]["shape_gain"] == 10.0 and base["initial_head_offset"] == [0.0, 0.0]   # not changed
    assert resolve(base, "gains.position_gain") == 2.0 and resolve(base, "initial_head_offset.0") == 0.0
    assert {"speed", "gains", "gains.shape_gain", "initial_head_offset.1", "substrate.kink"} <= set(leaf_keys(base))
    # a whole vector first, then one entry of it
    assert fb.Scenario.from_dict(apply_point(base, {"gap": [0.1, 0.2], "gap.1": 0.3})).gap == (0.1, 0.3)


@pytest.mark.parametrize("key, bad", [("gains.shape_gian", "gains.shape_gian"), ("sped", "sped"),
                                      ("initial_head_offset.2", "initial_head_offset.2"),
                                      ("speed.x", "speed.x")])
def test_unknown_keys_are_named_with_the_valid_ones(key, bad):
    base = fb.paper_scenario().to_dict()
    with pytest.raises(ParameterError, match=f"unknown point key '{bad}'.*valid keys: .*gains.shape_gain"):
        check_point_keys(base, [{key: 1.0}])


def test_run_id_depends_on_the_values_only():
    a = run_id({"gains.shape_gain": 5, "speed": 0.02})
    assert a == run_id({"speed": 0.02, "gains.shape_gain": 5.0})       # key order and int/float spelling
    assert a != run_id({"gains.shape_gain": 5.0, "speed": 0.021})
    assert a != run_id({"gains.position_gain": 5.0, "speed": 0.02})
    assert len(a) == 16 and int(a, 16) >= 0
    with pytest.raises(ParameterError, match="finite"):
        run_id({"speed": float("nan")})


def test_a_key_reaches_an_entry_of_a_tuple_field():
    """Scenario.to_dict() keeps some vectors as tuples (the muscle couples' coefficients): keys index them too."""
    muscle = fb.MuscleTorques(coefficients=(1e-4, 2e-4, 3e-4, 4e-4), period=10.0)
    base = fb.Scenario(deformation="dynamic", path_following=False, muscle_torques=muscle).to_dict()
    assert isinstance(base["muscle_torques"]["coefficients"], tuple)
    assert resolve(base, "muscle_torques.coefficients.2") == 3e-4
    assert "muscle_torques.coefficients.3" in leaf_keys(base)
    changed = apply_point(base, {"muscle_torques.coefficients.1": 5e-4})
    assert fb.Scenario.from_dict(changed).muscle_torques.coefficients == (1e-4, 5e-4, 3e-4, 4e-4)
    with pytest.raises(ParameterError, match="unknown point key 'muscle_torques.coefficients.4'"):
        resolve(base, "muscle_torques.coefficients.4")
