"""fb.optimize: CMA-ES over scenario parameters on the sweep runner (converges, resumes by replay, clear errors)."""

from __future__ import annotations

import json
import sys
from dataclasses import replace

import numpy as np
import pytest

import exu_floatbeam as fb
from exu_floatbeam.errors import ParameterError
from exu_floatbeam.sweeps import MissingDependencyError, OptimizationError, run_folder

pytest.importorskip("cma")

OPTIMUM = {"gains.position_gain": 2.7, "gains.velocity_gain": 1.3}
BOUNDS = {"gains.position_gain": (0.5, 5.0), "gains.velocity_gain": (0.2, 4.0)}


def quadratic(solution) -> float:
    """A bowl in the run's gains with its minimum 0.25 at OPTIMUM (the run must have finished: its last time)."""
    assert solution.t[-1] > 0.99 * solution.scenario.t_end
    gains = solution.scenario.gains
    return (0.25 + (gains.position_gain - 2.7) ** 2 + 3.0 * (gains.velocity_gain - 1.3) ** 2
            + 0.5 * (gains.position_gain - 2.7) * (gains.velocity_gain - 1.3))


def fails_above_four(solution) -> float:
    """The quadratic, but a run with position gain above 4 raises."""
    if solution.scenario.gains.position_gain > 4.0:
        raise RuntimeError("position gain above 4")
    return quadratic(solution)


@pytest.fixture(scope="module")
def base():
    """A 1-time-unit paper run (a few ms per run once compiled)."""
    scenario = replace(fb.paper_scenario(), t_end=1.0, output_step=0.5)
    fb.simulate(scenario)        # compile before the pools fork
    return scenario


def test_converges_to_the_optimum_of_a_quadratic(base):
    result = fb.optimize(base, BOUNDS, quadratic, sigma0=0.3, max_evaluations=400, seed=3, workers=1,
                         cma_options={"tolfun": 1e-10, "tolx": 1e-6})
    assert result.best["gains.position_gain"] == pytest.approx(2.7, abs=2e-3)
    assert result.best["gains.velocity_gain"] == pytest.approx(1.3, abs=2e-3)
    assert result.best_value == pytest.approx(0.25, abs=1e-5)
    assert result.evaluations == len(result.values) <= 400 + 6
    assert min(result.values) == result.best_value
    assert all(BOUNDS[k][0] <= p[k] <= BOUNDS[k][1] for p in result.points for k in BOUNDS)
    assert result.generations[-1]["evaluations"] == result.evaluations
    assert result.replayed == 0


def test_a_restarted_optimisation_replays_its_records(base, tmp_path):
    out = tmp_path / "opt.csv"
    first = fb.optimize(base, BOUNDS, quadratic, max_generations=3, popsize=4, seed=5, out=out, workers=1)
    assert len(list(run_folder(out).glob("*.json"))) == first.evaluations + 1     # the records and the plan
    summary = json.loads(out.with_suffix(".optimize.json").read_text())
    assert summary["evaluations"] == first.evaluations == 12

    old = {p.name: p.stat().st_mtime_ns for p in run_folder(out).glob("*.json") if p.name != "sweep.json"}
    longer = fb.optimize(base, BOUNDS, quadratic, max_generations=5, popsize=4, seed=5, out=out, workers=1)
    assert longer.replayed == 12
    assert longer.points[:12] == first.points
    np.testing.assert_allclose(longer.values[:12], first.values, rtol=1e-12)
    now = {p.name: p.stat().st_mtime_ns for p in run_folder(out).glob("*.json") if p.name != "sweep.json"}
    assert {name: now[name] for name in old} == old        # the recorded runs were read, not run again
    assert len(now) == 20
    assert longer.evaluations == 20
    assert len(fb.SweepResult.load(out).data["run_id"]) == 20


def test_a_failed_run_raises_or_takes_the_penalty(base):
    start = {"gains.position_gain": 4.5}
    with pytest.raises(OptimizationError, match="position gain above 4.*failed_value"):
        fb.optimize(base, BOUNDS, fails_above_four, x0=start, max_generations=2, workers=1)
    result = fb.optimize(base, BOUNDS, fails_above_four, x0=start, failed_value=100.0, max_evaluations=120,
                         workers=1)
    assert 100.0 in result.values
    assert result.best["gains.position_gain"] == pytest.approx(2.7, abs=0.05)


@pytest.mark.parametrize("kwargs, message", [
    ({"parameters": {"gains.no_such_gain": (0.0, 1.0)}}, "unknown point key 'gains.no_such_gain'"),
    ({"parameters": {"integrator": (0.0, 1.0)}}, "not a number"),
    ({"parameters": {"gains.position_gain": (2.0, 1.0)}}, "low < high"),
    ({"parameters": {"gains.position_gain": (0.0,)}}, r"bounds \(low, high\)"),
    ({"parameters": {}}, "non-empty dict"),
    ({"parameters": {"gains.position_gain": (5.0, 6.0)}}, "outside the bounds"),
    ({"objective": 3.0}, "objective must be a callable"),
    ({"sigma0": 2.0}, "sigma0 must lie in"),
    ({"seed": 0}, "seed"),
    ({"x0": {"speed": 1.0}}, "not among the parameters"),
    ({"cma_options": {"bounds": [0, 2]}}, "must not set"),
    ({"progress": "yes"}, "progress"),
    ({"objective": lambda solution: 1.0}, "cannot be sent to worker processes"),
])
def test_bad_inputs_raise_clear_errors(base, kwargs, message):
    arguments = {"parameters": BOUNDS, "objective": quadratic, **kwargs}
    with pytest.raises(ParameterError, match=message):
        fb.optimize(base, arguments.pop("parameters"), arguments.pop("objective"), max_evaluations=4, workers=1,
                    **arguments)


def test_without_cma_the_error_names_the_extra(base, monkeypatch):
    monkeypatch.setitem(sys.modules, "cma", None)          # import cma raises ImportError
    with pytest.raises(MissingDependencyError, match=r"pip install exu_floatbeam\[optimize\]"):
        fb.optimize(base, BOUNDS, quadratic, max_evaluations=4, workers=1)


def test_an_executor_evaluates_the_same_generations_as_the_local_pool(base):
    import concurrent.futures as cf
    import multiprocessing as mp

    local = fb.optimize(base, BOUNDS, quadratic, max_generations=2, popsize=4, seed=7, workers=2)
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("fork")) as executor:
        remote = fb.optimize(base, BOUNDS, quadratic, max_generations=2, popsize=4, seed=7, executor=executor)
    assert remote.points == local.points            # the same seed asks for the same points
    np.testing.assert_allclose(remote.values, local.values, rtol=1e-9)
    with cf.ThreadPoolExecutor(1) as threads, pytest.raises(ParameterError, match="applies to the local pool only"):
        fb.optimize(base, BOUNDS, quadratic, max_generations=1, executor=threads, workers=2)
