"""``sweep()``: run a scenario over many points on any executor, one CSV row per finished run."""

from __future__ import annotations

import json
import os
import pickle
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .._validate import integer
from ..errors import ParameterError
from .metrics import DEFAULT, resolve_metrics
from .points import check_point_keys, normalize_points, plain, run_id
from .result import SweepResult
from .runner import ExecutorRunner, LocalPool, Outcome, Progress, check_executor, default_workers
from .store import STATUSES, ResultFile, columns_for, encode, fingerprint, point_cells, read_file

PROGRESS_MODES = ("auto", "tqdm", "line", "off")


class _MemoryStore:
    """Rows kept in memory (``out=None``): no file, no resume."""

    def __init__(self, columns):
        self.columns, self.rows, self.path = tuple(columns), [], None

    def done_ids(self, statuses=STATUSES):
        """None: nothing is kept between calls.

        Parameters
        ----------
        statuses : tuple of str
            The statuses that count as done.

        Returns
        -------
        set
        """
        return set()

    def append(self, row):
        """Keep ``row``.

        Parameters
        ----------
        row : dict
            Column name -> value.
        """
        self.rows.append({c: encode(row.get(c)) for c in self.columns})

    def close(self):
        pass


def _base_dict(base: Any) -> dict:
    import exu_floatbeam as fb

    if isinstance(base, fb.Scenario):
        return base.to_dict()
    if isinstance(base, Mapping):
        try:
            return fb.Scenario.from_dict(plain(base)).to_dict()
        except (TypeError, ValueError) as err:
            raise ParameterError(f"base must be a Scenario or a Scenario.to_dict() dict; the dict given does not "
                                 f"build one: {err}") from err
    raise ParameterError(f"base must be a Scenario (e.g. paper_scenario()) or its to_dict(), got "
                         f"{type(base).__name__}")


def sweep(base, points: Iterable[Mapping], metrics=DEFAULT, *, out=None, executor=None,
          workers: int | None = None, engine: str = "galerkin", engine_options: Mapping | None = None,
          resume: bool = True, retry_failed: bool = False, progress: bool | str = True,
          max_pending: int | None = None, start_method: str | None = None) -> SweepResult:
    """Simulate ``base`` changed by each point, recording the metrics of every run as one row of ``out``.

    Rows are appended (and fsynced) as runs finish, so an interrupted or crashed
    sweep keeps every finished run; calling ``sweep`` again with the same
    arguments reruns only what is missing. A run that raises is a ``failed`` row
    with the error text; a worker that dies on a point is a ``crashed`` row
    (with the default local pool, always isolated to that point).

    Parameters
    ----------
    base : Scenario or dict
        The scenario every point changes (or its ``to_dict()``).
    points : iterable of dict
        ``{dotted key: value}`` overrides per run, e.g. from :func:`grid` or :func:`latin_hypercube`; keys
        resolve against ``base.to_dict()`` (``"speed"``, ``"gains.shape_gain"``, ``"initial_head_offset.1"``).
        Equal points are refused (they would have the same run id).
    metrics : str, callable, Metric, or a sequence or dict of them
        What to record per run: named metrics (``"peak_error_before"``, ``"peak_error_after"``,
        ``"late_position_error"``, ``"shape_gap"``, ``"run_time"``; all of them by default) or functions
        ``f(solution) -> float`` defined at module level (they are sent to the workers).
    out : str or Path, optional
        The CSV result file (its folder is created; a ``<out>.json`` sidecar records the base scenario).
        None keeps the rows in memory only (no resume).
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
        Engine settings passed to ``simulate`` (``engine="exudyn"`` only), part of the base fingerprint.
    resume : bool
        Continue an existing ``out`` (refused if it was written for another base scenario, engine, engine
        options or other columns); False refuses an ``out`` that already holds runs.
    retry_failed : bool
        Also rerun points whose last row is ``failed`` or ``crashed`` (the new row supersedes the old one).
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
        The rows of ``points`` (this call's and earlier ones found in ``out``), in point order.

    Raises
    ------
    ParameterError
        For bad arguments (naming the argument, the value and what was expected).
    SweepFileError
        When ``out`` belongs to another sweep, or another sweep is writing it.
    KeyboardInterrupt
        On Ctrl-C: the workers are stopped and ``out`` holds every run finished so far.
    """
    options, progress = _check_settings(engine, engine_options, executor, workers, max_pending, progress,
                                        start_method)
    plan = _make_plan(_base_dict(base), points, resolve_metrics(metrics), engine, options)
    if out is not None:
        if not isinstance(out, (str, os.PathLike)):
            raise ParameterError(f"out must be a file path or None, got {out!r}")
        store = ResultFile(Path(out), plan.columns, plan.meta, resume=resume)
    else:
        store = _MemoryStore(plan.columns)
    try:
        done = store.done_ids(("ok",) if retry_failed else STATUSES)
        todo = [i for i, rid in enumerate(plan.ids) if rid not in done]
        progress_bar = Progress(len(todo), len(plan.ids) - len(todo), mode=progress)
        if todo:
            runner = (LocalPool(min(workers or default_workers(), len(todo)), start_method) if executor is None
                      else ExecutorRunner(executor, max_pending))
            _run(plan, todo, runner, store, progress_bar)
        else:
            progress_bar.close()
    finally:
        store.close()
    header, rows = (read_file(out) if out is not None else (plan.columns, store.rows))
    return SweepResult.from_rows(header, rows, point_keys=plan.point_keys, metric_columns=plan.metric_columns,
                                 path=out, meta=plan.meta, order=plan.ids)


def _check_settings(engine, engine_options, executor, workers, max_pending, progress, start_method):
    """The checked engine options and progress mode of :func:`sweep` (the other settings raise if wrong)."""
    import exu_floatbeam as fb

    if engine not in fb.ENGINES:
        raise ParameterError(f"engine must be one of {', '.join(map(repr, fb.ENGINES))}, got {engine!r}")
    if engine_options is None:
        options: dict = {}
    elif isinstance(engine_options, Mapping) and all(isinstance(k, str) for k in engine_options):
        options = plain(engine_options)
    else:
        raise ParameterError(f"engine_options must be a dict of option names to values, got {engine_options!r}")
    check_executor(executor)
    if executor is not None and workers is not None:
        raise ParameterError(f"workers applies to the local pool only; with an executor, size the executor "
                             f"instead (got workers={workers!r})")
    if workers is not None:
        integer("workers", workers, 1)
    if max_pending is not None:
        integer("max_pending", max_pending, 1)
    progress = {True: "auto", False: "off"}.get(progress, progress) if isinstance(progress, bool) else progress
    if progress not in PROGRESS_MODES:
        raise ParameterError(f"progress must be True, False or one of {', '.join(PROGRESS_MODES)}, got {progress!r}")
    if start_method is not None and start_method not in ("fork", "spawn", "forkserver"):
        raise ParameterError(f"start_method must be 'fork', 'spawn', 'forkserver' or None, got {start_method!r}")
    return options, progress


def _make_plan(base_dict: dict, points, metric_objs, engine: str, options: dict) -> _Plan:
    """The checked points, their run ids, the columns and the file metadata of a sweep."""
    pts = normalize_points(points)
    if not pts:
        raise ParameterError("points must hold at least one point, got none")
    check_point_keys(base_dict, pts)
    ids = [run_id(p) for p in pts]
    first: dict[str, int] = {}
    for i, rid in enumerate(ids):
        if rid in first:
            raise ParameterError(f"points[{first[rid]}] and points[{i}] are the same point {pts[i]!r}")
        first[rid] = i
    for m in metric_objs:
        try:
            pickle.dumps(m)
        except Exception as err:
            raise ParameterError(f"metric {m.name!r} cannot be sent to worker processes ({err}); define its "
                                 f"function at module level (not a lambda or a nested function)") from err
    point_keys = list(dict.fromkeys(k for p in pts for k in p))
    base_hash = fingerprint(base_dict, engine, options)
    return _Plan(points=pts, ids=ids, base=base_dict, engine=engine, options=options, metrics=tuple(metric_objs),
                 point_keys=point_keys, base_hash=base_hash)


@dataclass(frozen=True)
class _Plan:
    """What every run of one sweep shares, and how a point becomes a task and an outcome a row."""

    points: list
    ids: list
    base: dict
    engine: str
    options: dict
    metrics: tuple
    point_keys: list
    base_hash: str
    base_json: str = field(init=False)
    metric_columns: list = field(init=False)
    columns: list = field(init=False)
    meta: dict = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "base_json", json.dumps(self.base, sort_keys=True, separators=(",", ":")))
        metric_columns = [c for m in self.metrics for c in m.columns]
        object.__setattr__(self, "metric_columns", metric_columns)
        object.__setattr__(self, "columns", columns_for(self.point_keys, metric_columns))
        object.__setattr__(self, "meta", {"base": self.base, "engine": self.engine, "engine_options": self.options,
                                          "base_hash": self.base_hash, "point_keys": self.point_keys,
                                          "metric_columns": metric_columns,
                                          "metrics": [m.name for m in self.metrics]})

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

    def row(self, outcome: Outcome) -> dict:
        """The CSV row of a finished or crashed point.

        Parameters
        ----------
        outcome : Outcome

        Returns
        -------
        dict
        """
        i, res = outcome.key, outcome.result or {}
        status = res.get("status", "crashed") if outcome.kind == "result" else "crashed"
        row = {"run_id": self.ids[i], "status": status, **point_cells(self.base, self.points[i], self.point_keys),
               "engine": self.engine, "base_hash": self.base_hash, "versions": res.get("versions", ""),
               "host": res.get("host", ""), "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"),
               "error": res.get("error", "") if outcome.kind == "result" else outcome.error}
        if status == "ok":
            row.update(res["metrics"])
        return row


def _run(plan: _Plan, todo: list[int], runner, store, progress: Progress) -> None:
    """Run the points ``todo`` on ``runner`` and append their rows to ``store`` as they finish."""
    for i in todo:
        runner.submit(i, plan.task(i))
    finished = False
    try:
        while runner.pending():
            for outcome in runner.wait(0.5):
                if outcome.kind == "lost":      # cancelled or interrupted: no row, rerun on resume
                    continue
                row = plan.row(outcome)
                store.append(row)
                progress.update(row["status"])
        finished = True
    finally:
        runner.close(abort=not finished)
        if finished:
            progress.close()
        else:
            where = f" in {store.path}" if store.path is not None else ""
            progress.close(f"sweep stopped: {progress.done} of {len(todo)} runs finished and kept{where}; "
                           f"run the same sweep again to resume")
