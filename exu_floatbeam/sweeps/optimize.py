"""``optimize()``: CMA-ES (the ``cma`` package) over scenario parameters, each generation one sweep.

Every generation of the evolution strategy is a batch of runs on the sweep runner (:func:`~.api.sweep`: the
local pool, dask or MPI through any ``concurrent.futures.Executor``), and with ``out`` every evaluation is a run
record in the sweep's run folder. The strategy draws its points from numpy's random generator seeded by
``seed``, and is told recorded objective values exactly (JSON keeps a float's repr), so a restarted optimisation
asks for the same points again: those already recorded are replayed from their records instead of run, and the
optimisation continues where it stopped.

The strategy works on the unit box: a parameter with bounds (low, high) is ``low + u (high - low)`` with
``u`` in [0, 1] (cma's ``BoundTransform`` keeps every point inside), so ``sigma0`` is a fraction of each range.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write_text
from .._validate import finite_float, instance, integer
from ..errors import ParameterError
from ._errors import OptimizationError, require
from .api import _base_dict
from .metrics import Metric
from .points import check_key, resolve, run_id
from .store import PLAN_FILE, check_out, read_plan, read_records, run_folder

OBJECTIVE = "objective"
EXTRA = "pip install exu_floatbeam[optimize] (or pip install cma)"
RESERVED_OPTIONS = ("bounds", "seed", "popsize", "maxfevals", "maxiter", "verbose", "verb_disp", "verb_log")


@dataclass(frozen=True)
class OptimizationResult:
    """What :func:`optimize` found, and every evaluation it made (or replayed).

    Attributes
    ----------
    best : dict
        ``{dotted key: value}`` of the best evaluated point.
    best_value : float
        Its objective value.
    points : list of dict
        Every evaluated point, in the order they were asked for.
    values : ndarray, shape (n_evaluations,)
        Their objective values (``failed_value`` for a failed run).
    generations : list of dict
        Per generation: ``generation``, ``evaluations`` (so far), ``best_value`` (of that generation),
        ``mean_value``, ``sigma`` (the step size, a fraction of the ranges), ``replayed`` (points read from
        records), ``wall_s``.
    stop : dict
        Why the strategy stopped (cma's termination criteria and their values).
    replayed : int
        Evaluations read from the run records of an earlier call instead of run.
    wall_s : float
        Wall time of the call [s].
    path : Path or None
        The CSV export of the evaluations (``out``), None without ``out``.
    """

    best: dict
    best_value: float
    points: list
    values: np.ndarray
    generations: list
    stop: dict
    replayed: int
    wall_s: float
    path: Path | None = field(default=None)

    @property
    def evaluations(self) -> int:
        """Number of objective evaluations (run or replayed).

        Returns
        -------
        int
        """
        return len(self.points)


def _check_parameters(base: dict, parameters: Any) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The keys and the lower and upper bounds of ``parameters`` (each key a real number of ``base``)."""
    if not isinstance(parameters, Mapping) or not parameters:
        raise ParameterError(f"parameters must be a non-empty dict {{dotted key: (low, high)}}, got {parameters!r}")
    keys, low, high = [], [], []
    for key, bounds in parameters.items():
        check_key(key)
        value = resolve(base, key)       # unknown keys raise, naming every valid one
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"parameters[{key!r}]: the base scenario's value there is {value!r}, not a number "
                                 f"(name a numeric field, e.g. an entry 'muscle_torques.coefficients.0')")
        if not isinstance(bounds, (tuple, list)) or len(bounds) != 2:
            raise ParameterError(f"parameters[{key!r}] must be the bounds (low, high), got {bounds!r}")
        lo = finite_float(f"parameters[{key!r}] low", bounds[0])
        hi = finite_float(f"parameters[{key!r}] high", bounds[1])
        if not lo < hi:
            raise ParameterError(f"parameters[{key!r}] must have low < high, got ({lo!r}, {hi!r})")
        keys.append(key)
        low.append(lo)
        high.append(hi)
    return keys, np.array(low), np.array(high)


def _start(base: dict, keys: list[str], low: np.ndarray, high: np.ndarray, x0: Any) -> np.ndarray:
    """The start point in the unit box: ``x0``'s values, or the base scenario's."""
    if x0 is not None and not isinstance(x0, Mapping):
        raise ParameterError(f"x0 must be a dict {{dotted key: value}} or None (the base scenario's values), got "
                             f"{x0!r}")
    x0 = dict(x0 or {})
    unknown = sorted(set(x0) - set(keys))
    if unknown:
        raise ParameterError(f"x0 sets {unknown}, which are not among the parameters {keys}")
    start = []
    for key, lo, hi in zip(keys, low, high, strict=True):
        value = finite_float(f"x0[{key!r}]", x0[key]) if key in x0 else float(resolve(base, key))
        if not lo <= value <= hi:
            where = f"x0[{key!r}]" if key in x0 else f"the base scenario's {key!r}"
            raise ParameterError(f"{where} = {value!r} lies outside the bounds ({lo!r}, {hi!r}); pass x0 or widen "
                                 f"the bounds")
        start.append((value - lo) / (hi - lo))
    return np.array(start)


def _check_settings(objective, sigma0, max_evaluations, max_generations, popsize, seed, failed_value, cma_options,
                    resume, progress) -> dict:
    """Check the strategy's settings; return cma's options."""
    if not callable(objective):
        raise ParameterError(f"objective must be a callable objective(solution) -> float defined at module level, "
                             f"got {objective!r}")
    sigma0 = finite_float("sigma0", sigma0)
    if not 0.0 < sigma0 <= 1.0:
        raise ParameterError(f"sigma0 must lie in (0, 1] (a fraction of each parameter's range), got {sigma0!r}")
    options: dict[str, Any] = {"bounds": [0.0, 1.0], "seed": integer("seed", seed, 1), "verbose": -9,
                               "verb_log": 0, "verb_disp": 0,
                               "maxfevals": integer("max_evaluations", max_evaluations, 1)}
    if max_generations is not None:
        options["maxiter"] = integer("max_generations", max_generations, 1)
    if popsize is not None:
        options["popsize"] = integer("popsize", popsize, 2)
    if failed_value is not None:
        finite_float("failed_value", failed_value)
    for name, flag in (("resume", resume), ("progress", progress)):
        instance(name, flag, bool, "bool (True or False)")
    if cma_options is not None:
        if not isinstance(cma_options, Mapping):
            raise ParameterError(f"cma_options must be a dict of cma options, got {cma_options!r}")
        taken = sorted(set(cma_options) & set(RESERVED_OPTIONS))
        if taken:
            raise ParameterError(f"cma_options must not set {taken}: optimize sets them from its own arguments")
        options.update(cma_options)
    return options


def optimize(base, parameters: Mapping, objective: Callable, *, x0: Mapping | None = None, sigma0: float = 0.25,
             max_evaluations: int = 200, max_generations: int | None = None, popsize: int | None = None,
             seed: int = 1, out=None, executor=None, workers: int | None = None, engine: str = "galerkin",
             engine_options: Mapping | None = None, resume: bool = True, failed_value: float | None = None,
             cma_options: Mapping | None = None, progress: bool = False) -> OptimizationResult:
    """Minimise ``objective(simulate(base changed by x))`` over the parameters x by CMA-ES (module docstring).

    Parameters
    ----------
    base : Scenario or dict
        The scenario every evaluation changes (or its ``to_dict()``).
    parameters : dict
        ``{dotted key: (low, high)}``: the numeric fields varied and their bounds (keys as for :func:`sweep`,
        e.g. ``"muscle_torques.coefficients.0"``), in the units of the scenario.
    objective : callable
        ``objective(solution) -> float``, to be minimised; defined at module level (it is sent to the workers).
    x0 : dict, optional
        Start values of some parameters (default: the base scenario's values, which must lie in the bounds).
    sigma0 : float
        Initial step size as a fraction of each range, in (0, 1].
    max_evaluations : int
        At most this many evaluations (checked after each generation: the last one may pass it by up to a generation).
    max_generations : int, optional
        At most this many generations.
    popsize : int, optional
        Points per generation (cma's default ``4 + 3 ln(n)`` for n parameters).
    seed : int
        Seed (>= 1) of the strategy's random numbers; the same seed asks for the same points (resume).
    out : str or Path, optional
        The CSV export of the evaluations (their records in the run folder beside it, see :func:`sweep`), and
        ``<stem>.optimize.json`` with the generations and the best point. None: nothing on disk, no resume. One
        ``out`` holds the evaluations of one objective (the run folder checks the base scenario, the engine and
        the parameter keys, not the objective's code).
    executor : concurrent.futures.Executor, optional
        Where the runs go (dask's ``Client.get_executor()``, ``mpi4py.futures.MPIPoolExecutor()``); None: a local
        pool of ``workers`` processes per generation.
    workers : int, optional
        Processes of the local pool (default: the CPUs available).
    engine : {"galerkin", "exudyn"}
    engine_options : dict, optional
        As for :func:`sweep`.
    resume : bool
        Replay the evaluations recorded beside ``out`` (they must be of the same base, engine and objective);
        False refuses an ``out`` that holds runs.
    failed_value : float, optional
        The value told to the strategy for a run that fails (or an objective that is NaN); None raises
        :class:`OptimizationError` instead.
    cma_options : dict, optional
        Further options of ``cma.CMAEvolutionStrategy`` (e.g. ``{"tolfun": 1e-6}``), except those set from the
        arguments above.
    progress : bool
        One line per generation on stderr.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    ParameterError
        For bad arguments (naming the argument, the value and what was expected), before anything runs.
    MissingDependencyError
        When cma is not installed.
    OptimizationError
        When a run fails and ``failed_value`` is None.
    """
    started = time.perf_counter()
    base = _base_dict(base)
    keys, low, high = _check_parameters(base, parameters)
    options = _check_settings(objective, sigma0, max_evaluations, max_generations, popsize, seed, failed_value,
                              cma_options, resume, progress)
    start = _start(base, keys, low, high, x0)
    if out is not None:
        out = check_out(out)
    cma = require("cma", "exu_floatbeam.optimize", EXTRA)
    strategy = cma.CMAEvolutionStrategy(start.tolist(), float(sigma0), options)
    batch = _Batches(base, keys, low, high, objective, failed_value, out, resume,
                     dict(executor=executor, workers=workers, engine=engine, engine_options=engine_options))
    generations = []
    while not strategy.stop():
        t0 = time.perf_counter()
        unit = strategy.ask()
        values, replayed = batch.evaluate(unit)
        strategy.tell(unit, values)
        generations.append({"generation": len(generations) + 1, "evaluations": len(batch.points),
                            "best_value": min(values), "mean_value": float(np.mean(values)),
                            "sigma": float(strategy.sigma), "replayed": replayed,
                            "wall_s": time.perf_counter() - t0})
        if progress:
            g = generations[-1]
            print(f"optimize: generation {g['generation']}: {g['evaluations']} evaluations, best "
                  f"{g['best_value']:.6g} (overall {min(batch.values):.6g}), sigma {g['sigma']:.3g}"
                  + (f", {replayed} replayed" if replayed else ""), file=sys.stderr, flush=True)
    best = int(np.argmin(batch.values))
    result = OptimizationResult(best=batch.points[best], best_value=batch.values[best], points=batch.points,
                                values=np.array(batch.values), generations=generations,
                                stop={k: _plain(v) for k, v in strategy.stop().items()}, replayed=batch.replayed,
                                wall_s=time.perf_counter() - started, path=out)
    if out is not None:
        _write_summary(out, keys, low, high, result)
    return result


class _Batches:
    """The evaluations of one optimisation: each generation one :func:`sweep` of every point asked so far."""

    def __init__(self, base, keys, low, high, objective, failed_value, out, resume, running):
        self.base, self.keys, self.low, self.high = base, keys, low, high
        self.metric = Metric(OBJECTIVE, objective)
        self.failed_value, self.out, self.resume, self.running = failed_value, out, resume, running
        self.points: list[dict] = []
        self.values: list[float] = []
        self.known: dict[str, float] = {}       # run id -> value, this call's evaluations
        folder = None if out is None else run_folder(out)
        earlier = resume and folder is not None and (folder / PLAN_FILE).is_file()
        self.recorded = set(read_records(folder)) if earlier else set()
        self.planned = list(read_plan(folder)["points"]) if earlier else []    # the folder's plan only grows
        self.replayed = 0

    def point(self, u) -> dict:
        """The scenario overrides of a point ``u`` of the unit box.

        Parameters
        ----------
        u : array_like, shape (d,)
            The point, clipped to [0, 1].

        Returns
        -------
        dict
        """
        x = self.low + np.clip(np.asarray(u, dtype=float), 0.0, 1.0) * (self.high - self.low)
        return {k: float(v) for k, v in zip(self.keys, x, strict=True)}

    def evaluate(self, unit) -> tuple[list[float], int]:
        """The objective values of the points ``unit`` (unit box), and how many were read from records.

        Parameters
        ----------
        unit : sequence of array_like, shape (d,)
            The points.

        Returns
        -------
        (list of float, int)
        """
        from .api import sweep

        points = [self.point(u) for u in unit]
        ids = [run_id(p) for p in points]
        new = list({rid: p for rid, p in zip(ids, points, strict=True) if rid not in self.known}.items())
        if new:
            # with a run folder: every point so far, so that the folder's plan grows (earlier runs are replayed)
            asked = [p for _, p in new] if self.out is None else self._all_points(new)
            result = sweep(self.base, asked, self.metric, out=self.out,
                           resume=self.resume or bool(self.known), progress=False, **self.running)
            rows = {rid: i for i, rid in enumerate(result.data["run_id"])}
            for rid, p in new:
                self.known[rid] = self._value(result, rows[rid], p)
        replayed = sum(rid in self.recorded for rid, _ in new)
        self.replayed += replayed
        values = [self.known[rid] for rid in ids]
        self.points += points
        self.values += values
        return values, replayed

    def _all_points(self, new: list) -> list[dict]:
        seen = {run_id(p): p for p in self.planned + self.points}
        seen.update(dict(new))
        return list(seen.values())

    def _value(self, result, row: int, point: dict) -> float:
        status, value = result.data["status"][row], float(result.data[OBJECTIVE][row])
        if status == "ok" and math.isfinite(value):
            return value
        if self.failed_value is not None:
            return float(self.failed_value)
        why = result.data["error"][row] if status != "ok" else "the objective returned NaN"
        where = f" (its record is in {self.out.with_suffix('.runs')})" if self.out is not None else ""
        raise OptimizationError(f"the run of the point {point} {status if status != 'ok' else 'gave no value'}: "
                                f"{why}{where}; pass failed_value= to go on with a penalty, or narrow the bounds")


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _write_summary(out: Path, keys, low, high, result: OptimizationResult) -> str:
    summary = {"parameters": {k: [float(lo), float(hi)] for k, lo, hi in zip(keys, low, high, strict=True)},
               "best": result.best, "best_value": result.best_value, "evaluations": result.evaluations,
               "replayed": result.replayed, "wall_s": result.wall_s, "stop": result.stop,
               "generations": result.generations}
    return atomic_write_text(os.fspath(out.with_suffix(".optimize.json")), json.dumps(summary, indent=1))
