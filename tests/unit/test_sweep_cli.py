"""`exu-floatbeam sweep SPEC.toml`: the spec format, outputs, one-line errors with exit code 2."""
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
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["gains.csv", "gains.csv.json", "gains.png"]
    result = fb.SweepResult.load(tmp_path / "out" / "gains.csv")
    assert result.point_keys == ("gains.position_gain", "gains.velocity_gain") and len(result) == 4
    assert json.loads((tmp_path / "out" / "gains.csv.json").read_text())["base"]["t_end"] == 20.0
    # without --resume an existing result file is refused; with it nothing is rerun
    assert cli.main(["sweep", str(spec)]) == 2
    assert "already holds 4 runs; pass resume=True (--resume)" in capsys.readouterr().err
    assert cli.main(["sweep", str(spec), "--resume"]) == 0


def test_spec_forms_latin_hypercube_points_and_a_json_base(tmp_path):
    (tmp_path / "base.json").write_text(json.dumps(fb.paper_scenario(t_end=30.0).to_dict()))
    lhs = write(tmp_path, 'base = "base.json"\nout = "a.csv"\n[latin_hypercube]\nn = 5\nseed = 2\n'
                          '[latin_hypercube.ranges]\n"gains.shape_gain" = [1.0, 100.0, "log"]\n')
    spec = load_spec(lhs)
    assert spec.base.t_end == 30.0 and len(spec.points) == 5 and spec.out == tmp_path / "a.csv"
    assert spec.points == fb.latin_hypercube(5, 2, **{"gains.shape_gain": (1.0, 100.0, "log")})
    listed = write(tmp_path, 'out = "/tmp/x.csv"\n[[points]]\nspeed = 0.02\n[[points]]\ngains.shape_gain = 3.0\n')
    assert load_spec(listed).points == [{"speed": 0.02}, {"gains.shape_gain": 3.0}]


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
])
def test_bad_specs_raise_parameter_errors(tmp_path, text, match):
    with pytest.raises(ParameterError, match=match):
        load_spec(write(tmp_path, text))


@pytest.mark.parametrize("text, argv, match", [
    ('out = "a.csv"\n[grid]\nsped = [0.02]\n', [], "unknown point key 'sped'"),
    ('out = "a.csv"\nmetrics = ["nope"]\n[grid]\nspeed = [0.02]\n', [], "unknown metric 'nope'"),
    ('out = "a.csv"\n[grid]\nspeed = [0.02]\n', ["--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs"),
])
def test_bad_input_is_one_line_on_stderr_and_exit_code_2(tmp_path, capsys, text, argv, match):
    assert cli.main(["sweep", str(write(tmp_path, text)), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("exu-floatbeam: error: ") and err.count("\n") == 1
    assert match in err
    assert cli.main(["sweep", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read the spec" in capsys.readouterr().err


def test_bad_arguments_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep", "spec.toml", "--executor", "slurm"])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        cli.main(["sweep", "spec.toml", "--workers", "0"])
    assert exc.value.code == 2 and "--workers must be an integer >= 1, got '0'" in capsys.readouterr().err
