"""The command line: outputs, progress, bad input and atomic failure."""
import io

import pytest

from exu_floatbeam import SolverError, cli


def test_paper_command_writes_outputs(tmp_path, capsys, monkeypatch):
    from exu_floatbeam import scenario as scenario_module
    real = scenario_module.paper_scenario
    monkeypatch.setattr(scenario_module, "paper_scenario", lambda **kw: real(t_end=30.0, **kw))
    assert cli.main(["paper", "--out", str(tmp_path / "out")]) == 0
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["fig1_tracking_errors.png", "fig2_snapshots.png", "solution.npz", "summary.json"]
    out = capsys.readouterr().out
    assert "peak |tracking error|" in out and "shape adaptation at t = 30" in out


def test_paper_command_with_the_conforming_controller(tmp_path, capsys, monkeypatch):
    from exu_floatbeam import scenario as scenario_module
    real = scenario_module.paper_scenario
    monkeypatch.setattr(scenario_module, "paper_scenario", lambda **kw: real(**{"t_end": 30.0, **kw}))
    assert cli.main(["paper", "--controller", "conforming", "--out", str(tmp_path / "out")]) == 0
    paper = ["fig1_tracking_errors.png", "fig2_snapshots.png", "solution.npz", "summary.json"]
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(paper + ["conforming",
                                                                                  "fig3_conforming.png"])
    assert sorted(p.name for p in (tmp_path / "out" / "conforming").iterdir()) == paper
    import json
    summary = json.loads((tmp_path / "out" / "conforming" / "summary.json").read_text())
    assert summary["controller"]["orientation_target"] == {"name": "mean_axis", "acceleration_feedforward": 1.0}
    assert summary["n_modes"] == 2
    assert summary["conformity"]["rms_gap"] < 1e-4 < json.loads(
        (tmp_path / "out" / "summary.json").read_text())["conformity"]["rms_gap"]
    out = capsys.readouterr().out
    assert out.count("conformity at t = 30: normal gap to the substrate RMS") == 2


def test_failed_run_leaves_no_files(tmp_path, monkeypatch, capsys):
    from exu_floatbeam import paper as paper_module

    def failing(*args, **kwargs):
        raise SolverError("DOP853 failed at t = 12.5 (of 500): step size too small")

    monkeypatch.setattr(paper_module, "simulate", failing)
    out = tmp_path / "out"
    assert cli.main(["paper", "--out", str(out)]) == 2
    assert not out.exists() or not any(out.iterdir())
    assert "t = 12.5" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [["paper", "--n", "0"], ["paper", "--mode", "static"], ["nothing"]])
def test_bad_arguments(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert "error" in capsys.readouterr().err


def test_progress_printer_is_quiet_for_short_runs():
    stream = io.StringIO()
    p = cli.ProgressPrinter(100.0, delay=1e9, stream=stream)
    for t in range(101):
        p(float(t))
    assert stream.getvalue() == ""
    loud = cli.ProgressPrinter(100.0, delay=0.0, stream=stream)
    for t in range(101):
        loud(float(t))
    assert stream.getvalue().count("\n") == 10


def test_engine_both_cross_checks_the_same_model(tmp_path, monkeypatch, capsys):
    """--engine both: both engines at tight tolerances (Exudyn's following the scenario's, its C++-side shape feedback
    held to 1e-9); a cross-check outside its bounds exits 1."""
    from exu_floatbeam import paper as paper_module
    from exu_floatbeam import scenario as scenario_module

    real_scenario, real_simulate, calls = scenario_module.paper_scenario, paper_module.simulate, []
    monkeypatch.setattr(scenario_module, "paper_scenario", lambda **kw: real_scenario(t_end=3.0, **kw))

    def recording(scenario, engine, **kwargs):
        solution = real_simulate(scenario, engine, **kwargs)
        calls.append((engine, scenario.rtol, solution.info.details.get("closest_points")))
        return solution

    monkeypatch.setattr(paper_module, "simulate", recording)
    assert cli.main(["paper", "--mode", "dynamic", "--engine", "both", "--out", str(tmp_path / "out")]) == 0
    assert calls == [("galerkin", 1e-10, None), ("exudyn", 1e-10, "hold")]
    written = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"crosscheck.png", "crosscheck.json", "solution_exudyn.npz"} <= written
    captured = capsys.readouterr()
    assert "cross-check galerkin vs exudyn: max |d head|" in captured.out
    assert "(bounds 1e-6, 1e-6, 1e-5: within)" in captured.out and "run times: galerkin" in captured.out
    assert "each run costs more than at its engine's defaults" in captured.err
    monkeypatch.setattr(paper_module, "CROSS_CHECK_BOUNDS", dict(head=1e-16, theta=1e-16, modal=1e-16))
    assert cli.main(["paper", "--mode", "dynamic", "--engine", "both", "--out", str(tmp_path / "again")]) == 1
    captured = capsys.readouterr()
    assert "NOT within" in captured.out and "the cross-check is NOT within its bounds" in captured.err


def test_a_failed_cross_check_with_the_implicit_engine_says_why(monkeypatch):
    """The implicit engine meets an absolute accuracy (Richardson's); the cross-check's modal bound is relative to
    each coordinate's peak: a failed check names the accuracy, its estimate and the absolute modal difference."""
    import exu_floatbeam as fb
    from exu_floatbeam import paper as paper_module

    monkeypatch.setattr(paper_module, "CROSS_CHECK_BOUNDS", dict(head=1e-16, theta=1e-16, modal=1e-16))
    frame = fb.paper_scenario(deformation="dynamic", t_end=0.5, rtol=1e-10, atol=1e-12)      # DOPRI5: no why
    text = paper_module.cross_check_text(fb.simulate(frame), fb.simulate(frame, "exudyn"))
    assert "NOT within" in text and "why" not in text
    sc = frame.replace(head_feedback="section")
    standalone, exudyn = fb.simulate(sc), fb.simulate(sc, "exudyn")
    assert exudyn.info.details["accuracy_requested"] == pytest.approx(1e-6)
    text = paper_module.cross_check_text(standalone, exudyn)
    assert "NOT within" in text and "why: the exudyn run is generalized-alpha extrapolated to the absolute " \
                                    "accuracy 1e-06 of the coordinates (its estimate" in text
    assert "largest absolute modal difference is" in text


def test_simulate_engine_options():
    import exu_floatbeam as fb

    sc = fb.paper_scenario(deformation="dynamic", t_end=0.5)
    assert fb.simulate(sc, "exudyn", closest_points="stage", solver="ODE23").info.method == "ODE23"
    with pytest.raises(fb.ParameterError, match="engine 'galerkin' has no option tolerance; expected some of"):
        fb.simulate(sc, "galerkin", tolerance=1e-9)
    with pytest.raises(fb.ParameterError, match="engine 'exudyn' has no option rtol; expected some of"):
        fb.simulate(sc, "exudyn", rtol=1e-9)
