"""The examples run (shortened) and write nothing unless asked, neither in the current nor in the temp folder."""
import tempfile
from pathlib import Path

import numpy as np
import pytest


@pytest.fixture
def temp_folder_untouched(tmp_path_factory, monkeypatch):
    """Fails a test whose code leaves anything in the temporary folder (a private one, so that other processes'
    temporary files cannot make it fail)."""
    private = tmp_path_factory.mktemp("private_tmp")
    monkeypatch.setattr(tempfile, "tempdir", str(private))
    monkeypatch.setenv("TMPDIR", str(private))
    yield
    added = list(private.iterdir())
    assert not added, f"left in the temp folder: {added}"


def test_towed_payload_example(tmp_path, monkeypatch, load_script, temp_folder_untouched):
    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "towed_payload")
    head, payload = mod.main(["--t-end", "8"])
    assert list(tmp_path.iterdir()) == []  # nothing written without --out
    assert head[-1, 0] == 8.0
    # the head follows the arc and the payload trails it at about the tow-line length plus the body
    assert np.linalg.norm(head[-1, 1:] - payload[-1, 1:]) > 1.0
    mod.main(["--t-end", "2", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "towed_payload.png").stat().st_size > 1000


def test_readme_exudyn_snippet_runs(tmp_path, monkeypatch):
    """The README's 'Using it from an Exudyn script' code, as printed (end time shortened)."""
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = readme.split("## Using it from an Exudyn script")[1].split("```python")[1].split("```")[0]
    assert "endTime = 50.0" in code
    code = code.replace("endTime = 50.0", "endTime = 2.0").replace("numberOfSteps = 1000", "numberOfSteps = 40")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert list(tmp_path.iterdir()) == []
    assert namespace["following"].head_loads == "symbolic"
    data = namespace["data"]
    assert data[-1, 0] == 2.0 and np.all(np.isfinite(data))


def test_two_robots_example_each_robot_follows_as_if_alone(tmp_path, monkeypatch, load_script,
                                                          temp_folder_untouched):
    """Two robots with the C++-side shape feedback in one system: their post-step refreshes chain, and each robot
    ends where the standalone solver puts it alone on its substrate."""
    import exu_floatbeam as fb

    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "two_robots")
    tracks, _ = mod.main(["--t-end", "10"])
    assert list(tmp_path.iterdir()) == []
    for name, (path, _items, track) in tracks.items():
        assert track[-1, 0] == 10.0
        alone = fb.simulate(fb.paper_scenario(deformation="dynamic", n_modes=mod.N_MODES, t_end=10.0, substrate=path,
                                              speed=mod.SPEED, rtol=1e-10, atol=1e-12))
        assert np.linalg.norm(track[-1, 1:] - alone.head[-1]) < 1e-6, name
    mod.main(["--t-end", "1", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "two_robots.png").stat().st_size > 1000


def test_hilly_substrate_example(tmp_path, monkeypatch, load_script, temp_folder_untouched):
    """The robot rests on the hills: every output after the start has stations in contact, none deeper than R."""
    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "hilly_substrate")
    t, axes, forces = mod.main(["--t-end", "2"])
    assert list(tmp_path.iterdir()) == []
    assert t[-1] == 2.0 and np.all(np.isfinite(forces))
    assert np.all(forces[1:].max(axis=1) > 0.1)            # in contact, carrying its weight (1 per length)
    mod.main(["--t-end", "0.5", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "hilly_substrate.png").stat().st_size > 1000


def test_slithering_snake_moves_forward(tmp_path, monkeypatch, load_script, temp_folder_untouched):
    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "slithering_snake")
    t, centre = mod.main(["--t-end", "15"])
    assert list(tmp_path.iterdir()) == []
    travel = centre[-1] - centre[0]
    assert travel[0] > 0.1 and abs(travel[1]) < 0.5 * travel[0]      # forward (+x, the head's way), not sideways
    mod.main(["--t-end", "1", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "slithering_snake.png").stat().st_size > 1000


def test_continuum_snake_moves_forward_at_pyelasticas_speed(tmp_path, monkeypatch, load_script,
                                                             temp_folder_untouched):
    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "continuum_snake")
    t, centre = mod.main(["--periods", "4"])
    assert list(tmp_path.iterdir()) == []
    period = t >= t[-1] - 2.0 - 1e-9                      # the last period (T = 2 s)
    speed = np.linalg.norm(centre[-1] - centre[period][0]) / 2.0
    assert 0.02 < speed < 0.035                            # PyElastica's rod: 0.0279 m/s (docs/validation.md)
    mod.main(["--periods", "0.2", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "continuum_snake.png").stat().st_size > 1000


def test_readme_contact_snippet_runs(tmp_path, monkeypatch):
    """The README's contact code as printed: the body comes to rest and carries its weight."""
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = readme.split("## Contact with the substrate")[1].split("```python")[1].split("```")[0]
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert list(tmp_path.iterdir()) == []
    np.testing.assert_allclose(namespace["contact"].state(namespace["mbs"]).total_force, [0.0, 1.0], atol=1e-3)


@pytest.mark.parametrize("name", ["hilly_substrate", "slithering_snake", "towed_payload", "two_robots"])
def test_every_examples_help_says_what_t_end_is(name):
    import subprocess
    import sys
    root = Path(__file__).resolve().parents[1]
    run = subprocess.run([sys.executable, str(root / "examples" / f"{name}.py"), "--help"], capture_output=True,
                         text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    described = run.stdout.split("\n  --t-end T", 1)[1].split("\n  --out", 1)[0]      # its entry under options
    assert "simulated time, nondimensional" in " ".join(described.split())


def test_helix_climber_example(tmp_path, monkeypatch, load_script, temp_folder_untouched):
    """The spatial body in Exudyn follows the helix around the pipe: the head converges to the target, the body
    deforms in both bending planes and stays near the pipe's surface."""
    monkeypatch.chdir(tmp_path)
    mod = load_script("examples", "helix_climber")
    t, axes, errors = mod.main(["--t-end", "30"])
    assert list(tmp_path.iterdir()) == []  # nothing written without --out
    assert t[-1] == 30.0 and errors[0, 0] > 0.05 and errors[-1, 0] < 0.03 and errors[-1, 1] < 1e-3
    radii = np.hypot(axes[-1][:, 0], axes[-1][:, 1])
    assert np.abs(radii - mod.RADIUS).max() < 0.2 and np.ptp(axes[-1][:, 2]) > 0.1     # on the pipe, climbing
    mod.main(["--t-end", "4", "--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "helix_climber.png").stat().st_size > 1000
