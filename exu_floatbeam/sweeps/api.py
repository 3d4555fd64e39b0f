"""``sweep()``: run a scenario over many points on any executor, one record per finished run."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import pickle
import time
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Any

from .._validate import integer
from ..errors import ParameterError
from .metrics import DEFAULT, Metric, resolve_metrics
from .points import check_point_keys, normalize_points, plain, run_id
from .result import SweepResult
from .runner import ExecutorRunner, LocalPool, Outcome, Progress, check_executor, default_workers
from .store import STATUSES, MemoryStore, RunStore, check_out, make_record
from .table import columns_for

PROGRESS_MODES = ("auto", "tqdm", "line", "off")
EXPORT_INTERVAL = 5.0    # seconds between two rebuilds of the CSV export while a sweep runs
START_METHODS = ("fork", "spawn", "forkserver")


def sweep(base, points: Iterable[Mapping], metrics=DEFAULT, *, out=None, executor=None,
          workers: int | None = None, engine: str = "galerkin", engine_options: Mapping | None = None,
          resume: bool = True, retry_failed: bool = False, progress: bool | str = True,
          max_pending: int | None = None, start_method: str | None = None) -> SweepResult:
    """Simulate ``base`` changed by each point, recording the metrics of every finished run.

    Each finished run is one small JSON record, written atomically into the run folder beside ``out``
    (``gains.csv`` -> ``gains.runs/``), so an interrupted or crashed sweep keeps every finished run and
    calling ``sweep`` again with the same arguments runs only what is missing. ``out`` itself (and
    ``gains.parquet`` when pyarrow is installed) is an export of the records, rebuilt while the
    sweep runs and when it ends. A run that raises is a ``failed`` record with the error text; a worker that
    dies on a point is a ``crashed`` one (with the default local pool, always isolated to that point).

    Parameters
    ----------
    base : Scenario, SpatialScenario or dict
        The scenario every point changes (or its ``to_dict()``).
    points : iterable of dict
        ``{dotted key: value}`` overrides per run, e.g. from :func:`grid`, :func:`latin_hypercube`,
        :func:`sobol` or :func:`halton`; keys resolve against ``base.to_dict()`` (``"speed"``,
        ``"gains.shape_gain"``, ``"initial_head_offset.1"``). Equal points are refused (they would have the same
        run id).
    metrics : str, callable, Metric, or a sequence or dict of them
        What to record per run: named metrics (``"peak_error_before"``, ``"peak_error_after"``,
        ``"late_position_error"``, ``"shape_gap"``, ``"run_time"``; all of them by default) or functions
        ``f(solution) -> float`` defined at module level (they are sent to the workers).
    out : str or Path, optional
        The CSV export (a path ending in ``.csv``; its folder is created). None keeps the records in memory
        only (no files, no resume).
    executor : concurrent.futures.Executor, optional
        Where the runs go, e.g. ``dask.distributed.Client(...).get_executor()`` or
        ``mpi4py.futures.MPIPoolExecutor()``; it is not shut down. None: a local pool of ``workers``
        processes owned by this call.
    workers : int, optional
        Processes of the local pool (default: the CPUs available, at most the number of runs).
        Only without ``executor``.
    engine : {"galerkin", "exudyn"}
        The engine of :func:`exu_floatbeam.simulate`.
    engine_options : dict, optional
        Settings of the engine passed to ``simulate`` (for "galerkin" the fields of ``GalerkinOptions``, for
        "exudyn" those of ``ExudynOptions``), checked before the first run; part of the base fingerprint.
    resume : bool
        Continue the runs recorded beside ``out`` (refused if they were made for another base scenario,
        engine, engine options, point keys, metrics or point set); False refuses an ``out`` that holds runs.
    retry_failed : bool
        Also rerun points whose record is ``failed`` or ``crashed`` (the new record replaces the old one).
    progress : bool or {"auto", "tqdm", "line", "off"}
        Progress on stderr; True is "auto": a tqdm bar in a terminal if tqdm is installed, else a line
        every 10 s with the time left.
    max_pending : int, optional
        With ``executor``: at most this many runs submitted at once (default: all).
    start_method : {"fork", "spawn", "forkserver"}, optional
        Start method of the local pool's processes (default: the platform's).

    Returns
    -------
    SweepResult
        The runs of ``points`` (this call's and earlier ones recorded beside ``out``), in point order.

    Raises
    ------
    ParameterError
        For bad arguments (naming the argument, the value and what was expected), before anything runs.
    SweepFileError
        When the run folder belongs to another sweep, or another sweep is writing into it.
    OutputError
        When the folder of ``out`` cannot be created or written.
    KeyboardInterrupt
        On Ctrl-C: the workers are stopped, every finished run is kept and the exports are rebuilt.
    """
    options = check_engine_options(engine, engine_options)
    progress = _check_running(executor, workers, max_pending, progress, start_method)
    plan = make_plan(_base_dict(base), points, resolve_metrics(metrics), engine, options)
    store = MemoryStore(plan.stored()) if out is None else RunStore(check_out(out), plan.stored(), resume=resume)
    try:
        done = store.done_ids(("ok",) if retry_failed else STATUSES)
        todo = [i for i, rid in enumerate(plan.ids) if rid not in done]
        _run_todo(plan, todo, store, executor=executor, workers=workers, max_pending=max_pending,
                  start_method=start_method, progress=progress)
    finally:
        store.close()
    return SweepResult.from_records(store.records, store.plan, path=store.out)


def _run_todo(plan: Plan, todo: list[int], store, *, executor, workers, max_pending, start_method, progress) -> None:
    """Run the points ``todo`` on the local pool or ``executor``, then rebuild the exports (also when stopped)."""
    finished = False
    try:
        bar = Progress(len(todo), len(plan.ids) - len(todo), mode=progress)
        if todo:
            runner = (LocalPool(min(workers or default_workers(), len(todo)), start_method) if executor is None
                      else ExecutorRunner(executor, max_pending))
            _run(plan, todo, runner, store, bar)
        bar.close()
        finished = True
    finally:
        _close(store, finished)


def _close(store, finished: bool) -> None:
    """Rebuild the exports; after an error or Ctrl-C, a failed export only warns."""
    if finished:
        write_exports(store)
        return
    try:
        write_exports(store)
    except Exception as err:  # do not hide the error that stopped the sweep
        warnings.warn(f"could not rebuild the sweep's exports ({err}); the run records are kept", stacklevel=3)


def write_exports(store, *, parquet: bool = True) -> list:
    """Rebuild the exports of a store from its records: the CSV, and the Parquet file if pyarrow is installed.

    Parameters
    ----------
    store : RunStore or MemoryStore
        A MemoryStore has no exports.
    parquet : bool
        Also the Parquet file (``out`` with the suffix ``.parquet``).

    Returns
    -------
    list of Path
        The files written.
    """
    if store.out is None:
        return []
    result = SweepResult.from_records(store.records, store.plan, path=store.out)
    written = [result.to_csv(store.out)]
    if parquet and importlib.util.find_spec("pyarrow") is not None:
        written.append(result.to_parquet(store.out.with_suffix(".parquet")))
    return written


def _base_dict(base: Any) -> dict:
    from ..scenario import Scenario
    from ..spatial_scenario import SpatialScenario, scenario_from_dict

    if isinstance(base, (Scenario, SpatialScenario)):
        return base.to_dict()
    if isinstance(base, Mapping):
        try:
            return scenario_from_dict(plain(base)).to_dict()
        except (TypeError, ValueError) as err:
            raise ParameterError(f"base must be a Scenario or a Scenario.to_dict() dict; the dict given does not "
                                 f"build one: {err}") from err
    raise ParameterError(f"base must be a Scenario (e.g. paper_scenario()), a SpatialScenario or its to_dict(), got "
                         f"{type(base).__name__}")


def check_engine_options(engine: Any, engine_options: Any) -> dict:
    """The engine options as a plain dict, after building the engine's options object from them once.

    Parameters
    ----------
    engine : str
        One of ``exu_floatbeam.ENGINES``.
    engine_options : mapping or None
        Field names of the engine's options (``GalerkinOptions`` or ``ExudynOptions``) to values.

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        For an unknown engine, an option the engine does not have (naming the allowed ones) or a bad value.
    """
    from ..simulation import ENGINES
    from ..simulation import engine_options as build_options

    if engine not in ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    if engine_options is None:
        return {}
    if not isinstance(engine_options, Mapping) or not all(isinstance(k, str) for k in engine_options):
        raise ParameterError(f"engine_options must be a dict of option names to values, got {engine_options!r}")
    options = plain(engine_options)
    build_options(engine, options)      # unknown names and bad values raise here, before any run
    return options


def _check_running(executor, workers, max_pending, progress, start_method) -> str:
    """Check where and how the runs go; return the progress mode."""
    check_executor(executor)
    if executor is not None and workers is not None:
        raise ParameterError(f"workers applies to the local pool only; with an executor, size the executor "
                             f"instead (got workers={workers!r})")
    if workers is not None:
        integer("workers", workers, 1)
    if max_pending is not None:
        integer("max_pending", max_pending, 1)
    if start_method is not None and start_method not in START_METHODS:
        raise ParameterError(f"start_method must be 'fork', 'spawn', 'forkserver' or None, got {start_method!r}")
    return _progress_mode(progress)


def _progress_mode(progress) -> str:
    mode = {True: "auto", False: "off"}[progress] if isinstance(progress, bool) else progress
    if mode not in PROGRESS_MODES:
        raise ParameterError(f"progress must be True, False or one of {', '.join(PROGRESS_MODES)}, got {progress!r}")
    if mode == "tqdm" and importlib.util.find_spec("tqdm") is None:
        raise ParameterError("progress='tqdm' needs tqdm: pip install tqdm (or exu_floatbeam[progress])")
    return mode


@dataclass(frozen=True)
class Plan:
    """What every run of one sweep shares, and how a point becomes a task and an outcome a record.

    Attributes
    ----------
    points : list of dict
        The checked points.
    ids : list of str
        Their run ids.
    base : dict
        ``Scenario.to_dict()`` of the base scenario.
    base_json : str
        ``base`` as the JSON text sent to the workers.
    engine : str
    options : dict
        Engine options.
    metrics : tuple of Metric
    point_keys : list of str
        Every key a point sets, in order of appearance.
    metric_columns : list of str
    base_hash : str
        :func:`~exu_floatbeam.sweeps.store.fingerprint` of base, engine and options.
    """

    points: list
    ids: list
    base: dict
    base_json: str
    engine: str
    options: dict
    metrics: tuple
    point_keys: list
    metric_columns: list
    base_hash: str

    def stored(self) -> dict:
        """The plan as the run folder keeps it (``sweep.json``).

        Returns
        -------
        dict
        """
        return {"base": self.base, "engine": self.engine, "engine_options": self.options,
                "base_hash": self.base_hash, "point_keys": self.point_keys, "metric_columns": self.metric_columns,
                "metrics": [m.name for m in self.metrics], "points": self.points}

    def task(self, i: int) -> dict:
        """The task of point ``i`` for :func:`~exu_floatbeam.sweeps.runner.run_point` (under 2 KB).

        Parameters
        ----------
        i : int
            Index of the point.

        Returns
        -------
        dict
        """
        return {"base": self.base_json, "point": self.points[i], "engine": self.engine, "options": self.options,
                "metrics": self.metrics}

    def record(self, outcome: Outcome) -> dict:
        """The record of a finished or crashed point.

        Parameters
        ----------
        outcome : Outcome

        Returns
        -------
        dict
        """
        res = outcome.result if outcome.kind == "result" else {"status": "crashed", "error": outcome.error}
        status = res.get("status", "crashed")
        return make_record(self.ids[outcome.key], status, self.points[outcome.key],
                           metrics=res["metrics"] if status == "ok" else {}, error=res.get("error", ""),
                           engine=self.engine, base_hash=self.base_hash, versions=res.get("versions", ""),
                           host=res.get("host", ""), finished=datetime.now(timezone.utc).isoformat(timespec="seconds"))


def make_plan(base: dict, points, metrics: tuple[Metric, ...], engine: str, options: dict) -> Plan:
    """The checked points, their run ids and the columns of a sweep.

    Parameters
    ----------
    base : dict
        ``Scenario.to_dict()``.
    points : iterable of mapping
    metrics : tuple of Metric
    engine : str
    options : dict
        Checked engine options.

    Returns
    -------
    Plan
    """
    pts = normalize_points(points)
    if not pts:
        raise ParameterError("points must hold at least one point, got none")
    check_point_keys(base, pts)
    ids = [run_id(p) for p in pts]
    first: dict[str, int] = {}
    for i, rid in enumerate(ids):
        if rid in first:
            raise ParameterError(f"points[{first[rid]}] and points[{i}] are the same point {pts[i]!r}")
        first[rid] = i
    _check_picklable(metrics)
    point_keys = list(dict.fromkeys(k for p in pts for k in p))
    metric_columns = [c for m in metrics for c in m.columns]
    columns_for(point_keys, metric_columns)       # refuses a point key named like a column
    return Plan(points=pts, ids=ids, base=base, base_json=json.dumps(base, sort_keys=True, separators=(",", ":")),
                engine=engine, options=options, metrics=tuple(metrics), point_keys=point_keys,
                metric_columns=metric_columns, base_hash=fingerprint(base, engine, options))


def fingerprint(base: dict, engine: str, engine_options: Mapping) -> str:
    """Hash of the base scenario dict, the engine and its options (16 hexadecimal digits).

    Parameters
    ----------
    base : dict
        ``Scenario.to_dict()``.
    engine : str
    engine_options : mapping

    Returns
    -------
    str
    """
    text = json.dumps({"base": base, "engine": engine, "engine_options": dict(engine_options)},
                      sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_picklable(metrics: tuple[Metric, ...]) -> None:
    for m in metrics:
        try:
            pickle.dumps(m)
        except Exception as err:
            raise ParameterError(f"metric {m.name!r} cannot be sent to worker processes ({err}); define its "
                                 f"function at module level (not a lambda or a nested function)") from err


def _run(plan: Plan, todo: list[int], runner, store, progress: Progress) -> None:
    """Run the points ``todo`` on ``runner`` and add their records to ``store`` as they finish."""
    for i in todo:
        runner.submit(i, plan.task(i))
    finished = False
    exported = time.monotonic()
    try:
        while runner.pending():
            for outcome in runner.wait(0.5):
                if outcome.kind == "lost":      # cancelled or interrupted: no record, rerun on resume
                    continue
                record = plan.record(outcome)
                store.add(record)
                progress.update(record["status"])
            if time.monotonic() - exported >= EXPORT_INTERVAL:
                write_exports(store, parquet=False)
                exported = time.monotonic()
        finished = True
    finally:
        runner.close(abort=not finished)
        if not finished:
            where = f" in {store.folder}" if store.folder is not None else ""
            progress.close(f"sweep stopped: {progress.done} of {len(todo)} runs finished and kept{where}; "
                           f"run the same sweep again to resume")
