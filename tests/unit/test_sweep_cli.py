"""`exu-floatbeam sweep SPEC.toml`: the spec format, outputs, checks before the first run, exit codes."""
import json

import pytest

import exu_floatbeam as fb
from exu_floatbeam import ParameterError, cli
from exu_floatbeam.sweeps.spec import load_spec

SPEC = """
base = "paper"
out = "out/gains.csv"
metrics = ["peak_error_before", "late_position_error"]
workers = 2
[overrides]
t_end = 20.0
[grid]
gains.position_gain = {begin = 1.0, end = 3.0, count = 2}
"gains.velocity_gain" = [2.0, 4.0]
[[heatmap]]
x = "gains.position_gain"
y = "gains.velocity_gain"
value = "peak_error_before_e1"
file = "out/gains.png"
"""


def write(tmp_path, text, name="spec.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_sweep_command_writes_the_table_and_the_heat_map(tmp_path, capsys):
    spec = write(tmp_path, SPEC)
    assert cli.main(["sweep", str(spec)]) == 0
    out = capsys.readouterr().out
    assert "4 runs in" in out and "(4 ok, 0 failed, 0 crashed)" in out and "gains.png" in out
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["gains.csv", "gains.parquet", "gains.png",
                                                                     "gains.runs"]
    result = fb.SweepResult.load(tmp_path / "out" / "gains.csv")
    assert result.point_keys == ("gains.position_gain", "gains.velocity_gain") and len(result) == 4
    assert json.loads((tmp_path / "out" / "gains.runs" / "sweep.json").read_text())["base"]["t_end"] == 20.0
    # without --resume a result folder with runs is refused; with it nothing is rerun
    assert cli.main(["sweep", str(spec)]) == 2
    assert "already holds 4 runs (in" in capsys.readouterr().err
    assert cli.main(["sweep", str(spec), "--resume"]) == 0


def test_set_changes_the_base_after_the_overrides(tmp_path, capsys):
    spec = write(tmp_path, SPEC.replace("[[heatmap]]", "[[nothing]]").split("[[nothing]]")[0])
    assert cli.main(["sweep", str(spec), "--set", "t_end=5", "--set", "gains.shape_gain=12.5"]) == 0
    base = json.loads((tmp_path / "out" / "gains.runs" / "sweep.json").read_text())["base"]
    assert base["t_end"] == 5 and base["gains"]["shape_gain"] == 12.5
    capsys.readouterr()
    assert cli.main(["sweep", str(spec), "--set", "t_ende=5"]) == 2
    assert "unknown point key 't_ende'" in capsys.readouterr().err
    for bad in ("t_end", "t_end=five"):
        with pytest.raises(SystemExit) as exc:
            cli.main(["sweep", str(spec), "--set", bad])
        assert exc.value.code == 2
    assert "--set needs KEY=VALUE (e.g. t_end=20), got 't_end'" in capsys.readouterr().err


FAILING = """
out = "f.csv"
metrics = ["late_position_error"]
[overrides]
t_end = 5.0
[[points]]
t_end = -1.0
[[points]]
t_end = -2.0
"""


def test_exit_code_1_when_every_run_failed_and_3_when_some_did(tmp_path, capsys):
    assert cli.main(["sweep", str(write(tmp_path, FAILING))]) == 1
    captured = capsys.readouterr()
    assert "(0 ok, 2 failed, 0 crashed)" in captured.out
    assert "every run failed or crashed" in captured.err and "1 x ParameterError: t_end must be" in captured.err
    some = FAILING.replace('out = "f.csv"', 'out = "g.csv"') + "[[points]]\nt_end = 2.0\n"
    assert cli.main(["sweep", str(write(tmp_path, some, "some.toml"))]) == 3
    captured = capsys.readouterr()
    assert "(1 ok, 2 failed, 0 crashed)" in captured.out and "2 of 3 runs failed or crashed" in captured.err


def test_spec_forms_latin_hypercube_points_and_a_json_base(tmp_path):
    (tmp_path / "base.json").write_text(json.dumps(fb.paper_scenario(t_end=30.0).to_dict()))
    lhs = write(tmp_path, 'base = "base.json"\nout = "a.csv"\n[latin_hypercube]\nn = 5\nseed = 2\n'
                          '[latin_hypercube.ranges]\n"gains.shape_gain" = [1.0, 100.0, "log"]\n')
    spec = load_spec(lhs)
    assert spec.base.t_end == 30.0 and len(spec.points) == 5 and spec.out == tmp_path / "a.csv"
    assert spec.points == fb.latin_hypercube(5, 2, **{"gains.shape_gain": (1.0, 100.0, "log")})
    listed = write(tmp_path, 'out = "/tmp/x.csv"\n[[points]]\nspeed = 0.02\n[[points]]\ngains.shape_gain = 3.0\n')
    assert load_spec(listed).points == [{"speed": 0.02}, {"gains.shape_gain": 3.0}]
    for kind in ("sobol", "halton"):
        text = f'out = "a.csv"\n[{kind}]\nn = 4\nseed = 2\n[{kind}.ranges]\n"gains.shape_gain" = [1.0, 100.0, "log"]\n'
        sampler = getattr(fb, kind)
        assert load_spec(write(tmp_path, text)).points == sampler(4, 2, **{"gains.shape_gain": (1.0, 100.0, "log")})


@pytest.mark.parametrize("text, match", [
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n[[points]]\nspeed = 0.03\n', "exactly one of"),
    ('out = "a.csv"\n', "exactly one of"),
    ('[grid]\nspeed = [0.02]\n', 'needs out = "FILE.csv"'),
    ('out = "a.csv"\nsped = 1\n[grid]\nspeed = [0.02]\n', r"unknown spec keys \['sped'\]"),
    ('out = "a.csv"\n[grid]\nspeed = {begin = 0.01, end = 0.02}\n', "begin, end and count"),
    ('out = "a.csv"\n[overrides]\nt_end = -1.0\n[grid]\nspeed = [0.02]\n', "t_end must be finite and > 0"),
    ('out = "a.csv"\n[overrides]\nt_ende = 1.0\n[grid]\nspeed = [0.02]\n', "unknown point key 't_ende'"),
    ('out = "a.csv"\nbase = "nothing.json"\n[grid]\nspeed = [0.02]\n', "base must be 'paper' or a JSON file"),
    ('out = "a.csv"\nworkers = 0\n[grid]\nspeed = [0.02]\n', "workers must be an integer >= 1, got 0"),
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n[[heatmap]]\nx = "speed"\ny = "speed"\nfile = "a.png"\n',
     "heatmap.0. needs value"),
    ('out = "a.csv\n', "not valid TOML"),
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n[engine_options]\ntolerance = 1e-8\n',
     "engine 'galerkin' has no option tolerance; expected some of backend, max_evaluations_per_interval"),
    ('out = "a.csv"\nengine = "exudyn"\n[grid]\nspeed = [0.02]\n[engine_options]\ntolerances = 1e-8\n',
     "engine 'exudyn' has no option tolerances; expected some of"),
    ('out = "a.csv"\nengine = "ansys"\n[grid]\nspeed = [0.02]\n', "engine must be one of 'galerkin', 'exudyn'"),
    ('out = "a.csv"\nmetrics = ["peak"]\n[grid]\nspeed = [0.02]\n', "unknown metric 'peak'; named metrics"),
    ('out = "a.csv"\nmetrics = ["late_position_error"]\n[grid]\nspeed = [0.02]\n[[heatmap]]\nx = "speed"\n'
     'y = "sped"\nvalue = "late_position_error"\nfile = "a.png"\n',
     "heatmap of a.png: y = 'sped' is not a column of this sweep; expected one of speed, late_position_error"),
    ('out = "a.csv"\nmetrics = ["late_position_error"]\n[grid]\nspeed = [0.02]\n[[heatmap]]\nx = "speed"\n'
     'y = "speed"\nvalue = "peak_error_after_e2"\nfile = "a.png"\n',
     "heatmap of a.png: value = 'peak_error_after_e2' is not a column of this sweep; expected one of "
     "late_position_error"),
    ('out = "a.csv"\nmetrics = ["late_position_error"]\n[grid]\nspeed = [0.02]\n[[scatter]]\nx = "speed"\n'
     'y = "speed"\nfile = "a.png"\nwhere = {gap = 1}\n', "scatter of a.png: where = 'gap' is not a column"),
    ('out = "a.csv"\n[sobol]\nn = 4\n[sobol.ranges]\nspeed = [0.01, 0.02]\n', "sobol must have n, seed"),
])
def test_bad_specs_raise_parameter_errors(tmp_path, text, match):
    with pytest.raises(ParameterError, match=match):
        load_spec(write(tmp_path, text))


@pytest.mark.parametrize("text, argv, match", [
    ('out = "a.csv"\n[grid]\nsped = [0.02]\n', [], "unknown point key 'sped'"),
    ('out = "a.csv"\nmetrics = ["nope"]\n[grid]\nspeed = [0.02]\n', [], "unknown metric 'nope'"),
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n[engine_options]\ntolerance = 1e-8\n', ["--executor", "dask"],
     "engine 'galerkin' has no option tolerance"),
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n', ["--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs"),
])
def test_bad_input_is_one_line_on_stderr_and_exit_code_2(tmp_path, capsys, text, argv, match):
    assert cli.main(["sweep", str(write(tmp_path, text)), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("exu-floatbeam: error: ") and err.count("\n") == 1
    assert match in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["spec.toml"]       # refused before anything ran
    assert cli.main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read the spec" in capsys.readouterr().err


def test_bad_arguments_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep", "spec.toml", "--executor", "slurm"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep", "spec.toml", "--workers", "0"])
    assert exc.value.code == 2 and "--workers must be an integer >= 1, got '0'" in capsys.readouterr().err
