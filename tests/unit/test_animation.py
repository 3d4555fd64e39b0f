"""The animation of a run: a playable GIF of the body moving on its substrate, with a progress bar."""
import io

import numpy as np
import pytest
from PIL import Image, ImageChops

import exu_floatbeam as fb
from exu_floatbeam import OutputError, ParameterError
from exu_floatbeam.plotting_animation import ProgressBar, body_outline


@pytest.fixture(scope="module")
def run():
    return fb.simulate(fb.paper_scenario(t_end=60.0, initial_head_offset=(0.0, 0.05)))


def test_the_gif_plays_its_frames_and_the_body_moves_in_them(run, tmp_path, capsys):
    path = run.animate(tmp_path / "run.gif", frames=6, fps=10.0, dpi=50)
    assert path == tmp_path / "run.gif" and not list(tmp_path.glob(".run.*"))   # no temporary file left
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.n_frames == 6 and gif.size == (360, 225)
        frames = []
        for k in range(gif.n_frames):           # every frame decodes: the file plays to its end
            gif.seek(k)
            frames.append(gif.convert("RGB"))
        assert gif.info["duration"] == pytest.approx(100, abs=10)       # 10 frames per second
    assert all(ImageChops.difference(a, b).getbbox() is not None for a, b in zip(frames, frames[1:]))
    err = capsys.readouterr().err
    assert "animation run.gif [" in err and "6/6" in err                 # the progress bar reached its end


def test_the_outline_is_the_surface_at_the_half_thickness_around_the_deformed_axis(run):
    zeta = run.state_at(60.0)
    outline = body_outline(run.body, zeta)
    n = len(run.body.stations)
    assert outline.shape == (2 * n + 1, 2)
    np.testing.assert_allclose(outline[0], outline[-1])                  # closed
    axis = run.body.axis_points(zeta)
    half = np.sqrt(3.0 * run.scenario.beam.alpha2)                       # a rectangle's half-thickness
    np.testing.assert_allclose(np.linalg.norm(outline[:n] - axis, axis=1), half, rtol=1e-2)
    np.testing.assert_allclose(0.5 * (outline[:n] + outline[n:2 * n][::-1]), axis, atol=1e-12)


@pytest.mark.parametrize("name, match", [
    ("run.avi", "must end in .gif or .mp4"),
    ("run.mp4", "needs ffmpeg on the PATH"),
])
def test_formats_it_cannot_write_are_refused_before_drawing(run, tmp_path, monkeypatch, name, match):
    import shutil
    monkeypatch.setattr(shutil, "which", lambda _: None)                 # a machine without ffmpeg
    with pytest.raises(ParameterError, match=match):
        run.animate(tmp_path / name, frames=3)


def test_a_missing_folder_is_an_output_error(run, tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        run.animate(tmp_path / "missing" / "run.gif", frames=3, progress=False)


def test_the_progress_bar_prints_a_line_per_tenth_when_not_on_a_terminal():
    stream = io.StringIO()
    bar = ProgressBar(50, "frames", stream=stream)
    for i in range(50):
        bar(i + 1, 50)
    lines = stream.getvalue().splitlines()
    assert len(lines) == 10 and lines[-1].startswith("  frames [" + "#" * 30 + "] 50/50")
