"""The peer benchmark (bench/bench_vs_pyelastica.py) in its --fast mode: the table and PyElastica's convergence.

Skipped when PyElastica (the ``[peer]`` extra) is not installed. The run's reference goes to a temporary cache
folder, so the test computes it (a 32- and a 16-element mesh over t in [0, 5], a few seconds each).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("elastica", reason="PyElastica (the [peer] extra) is not installed")

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "bench" / "bench_vs_pyelastica.py"


@pytest.fixture(scope="module")
def fast_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("peer")
    out = folder / "result.json"
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get(
        "PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, str(SCRIPT), "--fast", "--repeat", "1", "--cache-dir",
                           str(folder / "cache"), "--json", str(out)], cwd=folder, env=env, capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout, json.loads(out.read_text()), folder


def test_table_has_every_run(fast_run):
    stdout, result, _ = fast_run
    assert "| code | model | wall (warm) | error |" in stdout
    rows = [line for line in stdout.splitlines() if line.startswith("| exu_floatbeam") or
            line.startswith("| PyElastica")]
    n_pyelastica = 2 * len(result["settings"]["rod_elements"])          # two laws, every resolution
    assert len(result["pyelastica"]) == n_pyelastica
    assert len(result["package"]) == len(result["settings"]["package_runs"])
    assert len(rows) == n_pyelastica + len(result["package"])
    for run in result["package"] + result["pyelastica"]:
        assert run["wall"] > 0.0
        assert 0.0 < run["error"] < 0.1          # every run tracks the reference (the start offset is 0.02)
    assert "Speed at equal accuracy" in stdout and "Pareto fronts" in stdout
    assert [row["error"] for row in result["levels"]] == sorted((row["error"] for row in result["levels"]),
                                                                reverse=True)


def test_pyelastica_error_falls_with_resolution(fast_run):
    _, result, _ = fast_run
    for law in ("stock", "simo_reissner"):
        runs = sorted((r for r in result["pyelastica"] if r["details"]["law"] == law),
                      key=lambda r: r["details"]["n_elements"])
        errors = [r["error"] for r in runs]
        assert len(errors) >= 3
        # 8 -> 16 elements: both laws lose most of their discretization error (2.9e-3 -> 1e-3 measured)
        assert errors[1] < 0.6 * errors[0], (law, errors)
        assert errors[-1] < errors[0], (law, errors)
    simo = sorted((r for r in result["pyelastica"] if r["details"]["law"] == "simo_reissner"),
                  key=lambda r: r["details"]["n_elements"])
    # the Simo-Reissner law converges to the reference (the beam it models), past 16 elements too
    assert simo[2]["error"] < 0.5 * simo[1]["error"], [r["error"] for r in simo]


def test_reference_is_cached_outside_the_working_folder(fast_run):
    _, result, folder = fast_run
    cached = list((folder / "cache").glob("reference_*.npz"))
    assert len(cached) == 2                      # the reference mesh and the coarser check mesh
    assert sorted(p.name for p in folder.iterdir()) == ["cache", "result.json"]
    assert result["reference"]["check_distance"] < 1e-3


def _bench_module():
    import importlib.util
    spec = importlib.util.spec_from_file_location("bench_vs_pyelastica", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module          # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def _loads(bench, rod_type, positions, directors, omega):
    """Internal forces, torques and angular accelerations of one rod type in the given (planar) state."""
    import elastica
    import numpy as np

    class Simulator(elastica.BaseSystemCollection):
        pass

    sim = Simulator()
    if rod_type is not elastica.CosseratRod:
        sim.enable_block_supports(*bench.rod_classes())
    n = directors.shape[2]
    rod = rod_type.straight_rod(n, np.zeros(3), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 1.0,
                                **bench.rod_section(bench.fb.paper_beam()))
    sim.append(rod)
    sim.finalize()
    block = next(iter(sim.final_systems()))
    rod.position_collection[:], rod.director_collection[:], rod.omega_collection[:] = positions, directors, omega
    block.compute_internal_forces_and_torques(0.0)
    rod.external_torques[0] = 0.3
    block.update_accelerations(0.0, 1e-3)
    return rod.internal_forces.copy(), rod.internal_torques.copy(), rod.alpha_collection.copy()


def _planar_state(chord_stretch, n=12, seed=3):
    """A bent, sheared planar state with every element stretched by ``chord_stretch``."""
    import numpy as np
    rng = np.random.default_rng(seed)
    chord_angle = np.cumsum(rng.normal(0.0, 0.2, n))
    section_angle = chord_angle + rng.normal(0.0, 0.05, n)
    x = np.zeros((3, n + 1))
    x[:2, 1:] = np.cumsum(chord_stretch / n * np.array([np.cos(chord_angle), np.sin(chord_angle)]), axis=1)
    q = np.zeros((3, 3, n))
    for k, a in enumerate(section_angle):
        d3 = np.array([np.cos(a), np.sin(a), 0.0])
        q[0, :, k], q[1, :, k], q[2, :, k] = (0.0, 0.0, 1.0), np.cross(d3, (0.0, 0.0, 1.0)), d3
    omega = np.zeros((3, n))
    omega[0] = rng.normal(0.0, 1.0, n)
    return x, q, omega


def test_simo_reissner_law_is_the_stock_rod_at_unit_stretch():
    import elastica
    import numpy as np
    bench = _bench_module()
    sr_rod, _ = bench.rod_classes()
    state = _planar_state(1.0)     # e = 1 on every element (bending and shear only): the two laws coincide
    for stock, simo in zip(_loads(bench, elastica.CosseratRod, *state), _loads(bench, sr_rod, *state)):
        assert np.allclose(simo, stock, rtol=1e-9, atol=1e-9 * np.abs(stock).max())
    stretched = _planar_state(1.03)    # 3 % axial strain (the transient's): the stock rod divides by e, e^3
    stock, simo = _loads(bench, elastica.CosseratRod, *stretched), _loads(bench, sr_rod, *stretched)
    ratio = np.abs(simo[0]).max() / np.abs(stock[0]).max()
    assert 1.02 < ratio < 1.04          # internal forces: the stock rod's are smaller by the stretch
