"""The command line's animation, its honest progress, and what a failed or interrupted run leaves behind."""
import io

import pytest
from PIL import Image

from exu_floatbeam import SolverError, cli


@pytest.fixture
def short_paper(monkeypatch):
    from exu_floatbeam import scenario as scenario_module
    real = scenario_module.paper_scenario
    monkeypatch.setattr(scenario_module, "paper_scenario", lambda **kw: real(**{"t_end": 20.0, **kw}))


def test_paper_animate_writes_a_playable_gif_beside_the_outputs(tmp_path, capsys, monkeypatch, short_paper):
    from exu_floatbeam import plotting_animation
    real = plotting_animation.animate
    monkeypatch.setattr(plotting_animation, "animate", lambda sol, path, **kw: real(sol, path, frames=5, dpi=40))
    movie = tmp_path / "movies" / "run.gif"
    assert cli.main(["paper", "--animate", str(movie), "--out", str(tmp_path / "out")]) == 0
    assert f"wrote {movie}" in capsys.readouterr().out
    with Image.open(movie) as gif:
        assert gif.format == "GIF" and gif.n_frames == 5
        gif.seek(4)                                   # the last frame decodes
    assert (tmp_path / "out" / "fig1_tracking_errors.png").exists()


def test_an_animation_it_cannot_write_is_refused_before_the_run(tmp_path, capsys):
    assert cli.main(["paper", "--animate", str(tmp_path / "run.avi"), "--out", str(tmp_path / "out")]) == 2
    assert "the animation file must end in .gif or .mp4" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()            # refused before anything was made


def test_an_empty_out_is_refused(capsys):
    with pytest.raises(SystemExit) as stop:
        cli.main(["paper", "--out", ""])
    assert stop.value.code == 2
    assert "argument --out: must name a folder, got an empty string" in capsys.readouterr().err


@pytest.mark.parametrize("failure, code", [(KeyboardInterrupt, 130), (SolverError("stopped"), 2)])
def test_a_failed_or_interrupted_run_leaves_no_empty_folder_it_made(tmp_path, monkeypatch, short_paper, failure,
                                                                   code):
    from exu_floatbeam import paper as paper_module

    def failing(*args, **kwargs):
        raise failure
    monkeypatch.setattr(paper_module, "simulate", failing)
    kept = tmp_path / "kept"
    kept.mkdir()
    assert cli.main(["paper", "--out", str(tmp_path / "new" / "deeper")]) == code
    assert not (tmp_path / "new").exists()
    assert cli.main(["paper", "--out", str(kept)]) == code
    assert kept.is_dir()                               # a folder that was there stays


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_progress_counts_from_the_first_step_so_a_compile_does_not_burst_lines(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(cli.time, "perf_counter", clock)
    stream = io.StringIO()
    progress = cli.ProgressPrinter(500.0, delay=2.0, stream=stream)
    clock.now = 60.0                                   # the first output step came after compiling the kernels
    for t in range(1, 501):
        progress(float(t))
        clock.now += 1e-4                              # then the integration takes 0.05 s in all
    assert stream.getvalue() == ""                     # no ten lines at once at the end


def test_progress_lines_come_as_a_slow_run_goes_with_the_time_left(monkeypatch):
    clock = Clock()
    monkeypatch.setattr(cli.time, "perf_counter", clock)
    stream = io.StringIO()
    progress = cli.ProgressPrinter(100.0, delay=2.0, stream=stream)
    seen = []
    for t in range(0, 101):
        clock.now = 0.1 * t                            # 10 s for the run
        progress(float(t))
        seen.append(stream.getvalue().count("\n"))
    lines = stream.getvalue().splitlines()
    assert len(lines) == 9                             # 20 % (2 s) onward, one per tenth
    assert seen[20] == 1 and seen[50] == 4 and seen[100] == 9     # printed as the run goes
    assert lines[0].startswith("  t =    20.00 / 100 ( 20 %),    2.0 s, about 8 s left")
    assert lines[-1].endswith("about 0 s left")
