"""The store of a sweep: one atomically written JSON record per finished run, in a run folder beside the output.

For ``out="results/gains.csv"``::

    results/gains.runs/sweep.json       the plan: base scenario, engine and options, point keys, metrics, points
    results/gains.runs/<run_id>.json    one record per finished run (ok, failed or crashed)
    results/gains.runs/.lock            locked while a sweep writes into the folder
    results/gains.csv                   export: one row per run, in point order, rebuilt from the records
    results/gains.parquet               the same table, when pyarrow is installed

Every file is written with :func:`exu_floatbeam._io.atomic_write_bytes` (the records
durably, with fsync), so a killed sweep leaves each record complete or absent:
resuming is listing the records, and there is nothing to repair. A record is
replaced only when its failed run is retried. The exports are rebuilt from the
records (:func:`exu_floatbeam.sweeps.api.write_exports`) while the sweep runs, at
most every few seconds, and when it ends or stops.
"""

from __future__ import annotations

import errno
import json
import math
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .._io import atomic_write_bytes, check_output_folder
from ..errors import ParameterError
from ._errors import SweepFileError
from .points import leaf_keys, resolve, run_id

PLAN_FORMAT = "exu_floatbeam.sweep"
RECORD_FORMAT = "exu_floatbeam.sweep.run"
FORMAT_VERSION = 2
PLAN_FILE = "sweep.json"
LOCK_FILE = ".lock"
RUN_FOLDER_SUFFIX = ".runs"
STATUSES = ("ok", "failed", "crashed")


def run_folder(out) -> Path:
    """The run folder of the output ``out``: ``gains.csv`` -> ``gains.runs``.

    Parameters
    ----------
    out : str or Path
        The CSV export.

    Returns
    -------
    Path
    """
    return Path(out).with_suffix(RUN_FOLDER_SUFFIX)


def check_out(out) -> Path:
    """``out`` as a Path if it names a ``.csv`` file in a folder that is (or can be made) writable.

    Parameters
    ----------
    out : str or os.PathLike

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        For a value that is not a ``.csv`` file path, or an existing folder.
    OutputError
        When its folder cannot be created or written (naming it and why).
    """
    if not isinstance(out, (str, os.PathLike)) or not str(out):
        raise ParameterError(f"out must be a file path or None, got {out!r}")
    path = Path(out)
    if path.suffix.lower() != ".csv":
        raise ParameterError(f"out must name the CSV export (a path ending in .csv; the runs go into the folder "
                             f"beside it with the suffix .runs), got {str(out)!r}")
    if path.is_dir():
        raise ParameterError(f"out must be a file path, got the folder {str(path)!r}")
    check_output_folder(path.parent)
    return path


def jsonable(value: Any) -> Any:
    """``value`` with non-finite floats as None, so that a record is standard JSON.

    Parameters
    ----------
    value : object
        Plain JSON data (numbers, strings, lists, dicts).

    Returns
    -------
    object
    """
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [jsonable(v) for v in value]
    return value


def _dump(data: dict) -> bytes:
    return (json.dumps(jsonable(data), indent=1, allow_nan=False) + "\n").encode()


def _read_json(path: Path, what: str) -> dict:
    try:
        data = json.loads(path.read_bytes())
    except (OSError, ValueError) as err:
        raise SweepFileError(f"cannot read the {what} {str(path)!r} ({err}); delete it to run that part again, or "
                             f"use another out file") from err
    if not isinstance(data, dict):
        raise SweepFileError(f"the {what} {str(path)!r} is not a JSON object; use another out file")
    return data


def read_plan(folder) -> dict:
    """The plan (``sweep.json``) of a run folder.

    Parameters
    ----------
    folder : str or Path

    Returns
    -------
    dict
    """
    plan = _read_json(Path(folder) / PLAN_FILE, "sweep plan")
    if plan.get("format") != PLAN_FORMAT or plan.get("format_version") != FORMAT_VERSION:
        raise SweepFileError(f"{str(folder)!r} holds no sweep of this version (format {plan.get('format')!r} "
                             f"version {plan.get('format_version')!r}, expected {PLAN_FORMAT!r} version "
                             f"{FORMAT_VERSION}); use another out file")
    return plan


def read_records(folder) -> dict[str, dict]:
    """The run records of a run folder, by run id.

    Parameters
    ----------
    folder : str or Path

    Returns
    -------
    dict of str to dict
    """
    records = {}
    for path in sorted(Path(folder).glob("*.json")):
        if path.name == PLAN_FILE:
            continue
        record = _read_json(path, "run record")
        if record.get("format") != RECORD_FORMAT or record.get("run_id") != path.stem:
            raise SweepFileError(f"{str(path)!r} is not the record of run {path.stem!r}; delete it to rerun that "
                                 f"point, or use another out file")
        records[path.stem] = record
    return records


class RunStore:
    """The run folder of one sweep, locked while open: the records found on resume, and new ones as runs finish.

    Parameters
    ----------
    out : Path
        The CSV export (checked by :func:`check_out`); the run folder is :func:`run_folder` of it.
    plan : dict
        The plan of this sweep (``base``, ``engine``, ``engine_options``, ``base_hash``, ``point_keys``,
        ``metric_columns``, ``metrics``, ``points``).
    resume : bool
        Continue a folder that holds runs of the same plan (True) or refuse one that holds runs (False).
    """

    def __init__(self, out: Path, plan: dict, *, resume: bool):
        self.out, self.folder, self.plan = Path(out), run_folder(out), dict(plan)
        self._check_folder()
        self.folder.mkdir(exist_ok=True)
        self._lock_fd: int | None = _lock(self.folder / LOCK_FILE)
        try:
            self.records = self._open(resume)
        except BaseException:
            self.close()
            raise

    def _check_folder(self) -> None:
        if self.folder.exists() and not self.folder.is_dir():
            raise SweepFileError(f"the run folder {str(self.folder)!r} of out {str(self.out)!r} is a file; move it "
                                 f"or choose another out file")
        if self.folder.is_dir() and not (self.folder / PLAN_FILE).exists():
            foreign = [p.name for p in self.folder.iterdir() if p.name != LOCK_FILE and not _is_temporary(p)]
            if foreign:
                raise SweepFileError(f"{str(self.folder)!r} is not a sweep's run folder (it holds {foreign[:3]} and "
                                     f"no {PLAN_FILE}); choose another out file")

    def _open(self, resume: bool) -> dict[str, dict]:
        for tmp in filter(_is_temporary, self.folder.iterdir()):  # left by a write that was killed midway
            tmp.unlink(missing_ok=True)
        records = read_records(self.folder)
        if records:
            _check_plan(read_plan(self.folder), self.plan, self.folder, len(records))
            if not resume:
                raise SweepFileError(f"out {str(self.out)!r} already holds {len(records)} runs (in "
                                     f"{str(self.folder)!r}); pass resume=True (--resume) to continue that sweep, "
                                     f"or choose another out file")
        atomic_write_bytes(self.folder / PLAN_FILE, _dump({"format": PLAN_FORMAT, "format_version": FORMAT_VERSION,
                                                            **self.plan}), durable=True)
        return records

    def add(self, record: dict) -> None:
        """Write one run's record (atomically and durably).

        Parameters
        ----------
        record : dict
            From :func:`make_record`.
        """
        if self._lock_fd is None:
            raise SweepFileError(f"the run folder {str(self.folder)!r} is closed")
        atomic_write_bytes(self.folder / f"{record['run_id']}.json", _dump(record), durable=True)
        self.records[record["run_id"]] = record

    def done_ids(self, statuses: Iterable[str] = STATUSES) -> set[str]:
        """Run ids whose record has one of ``statuses``.

        Parameters
        ----------
        statuses : iterable of str

        Returns
        -------
        set of str
        """
        wanted = set(statuses)
        return {rid for rid, record in self.records.items() if record["status"] in wanted}

    def close(self) -> None:
        """Release the lock (idempotent)."""
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None


class MemoryStore:
    """Records kept in memory (``out=None``): no files, no resume.

    Parameters
    ----------
    plan : dict
        As for :class:`RunStore`.
    """

    def __init__(self, plan: dict):
        self.plan, self.records, self.out, self.folder = dict(plan), {}, None, None

    def add(self, record: dict) -> None:
        """Keep one run's record.

        Parameters
        ----------
        record : dict
        """
        self.records[record["run_id"]] = record

    def done_ids(self, statuses: Iterable[str] = STATUSES) -> set[str]:
        """None: nothing is kept between calls.

        Parameters
        ----------
        statuses : iterable of str

        Returns
        -------
        set
        """
        return set()

    def close(self) -> None:
        """Nothing to release."""


def make_record(run: str, status: str, point: Mapping, *, metrics: Mapping[str, float], error: str, engine: str,
                base_hash: str, versions: str, host: str, finished: str) -> dict:
    """One run's record.

    Parameters
    ----------
    run : str
        Its run id.
    status : {"ok", "failed", "crashed"}
    point : mapping
        The point's overrides.
    metrics : mapping of str to float
        Metric columns (empty unless ``ok``).
    error : str
        ``Type: message`` of a failed run, how a crashed one died; "" if ok.
    engine, base_hash, versions, host, finished : str
        Provenance: engine, fingerprint of base and engine options, package versions and host of the worker,
        UTC time stamp.

    Returns
    -------
    dict
    """
    return {"format": RECORD_FORMAT, "format_version": FORMAT_VERSION, "run_id": run, "status": status,
            "point": dict(point), "metrics": dict(metrics), "error": error, "engine": engine, "base_hash": base_hash,
            "versions": versions, "host": host, "finished": finished}


def _is_temporary(path: Path) -> bool:
    return path.name.startswith(".") and path.name.endswith(".tmp")


def _lock(path: Path) -> int:
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        return fd
    try:
        fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as err:
        if err.errno in (errno.EACCES, errno.EAGAIN):
            os.close(fd)
            raise SweepFileError(f"another sweep is writing into {str(path.parent)!r}; wait for it or use another "
                                 f"out file") from err
        warnings.warn(f"cannot lock the run folder {str(path.parent)!r} ({err}); do not run two sweeps into it at "
                      f"once", stacklevel=4)
    return fd


def _check_plan(old: dict, new: dict, folder: Path, n_records: int) -> None:
    """Raise SweepFileError unless the runs recorded under ``old`` belong to the sweep ``new``."""
    where = f"{str(folder)!r} holds {n_records} runs"
    if old.get("engine") != new["engine"]:
        raise SweepFileError(f"{where} of engine {old.get('engine')!r}; this sweep uses engine {new['engine']!r}; "
                             f"use another out file")
    if old.get("base_hash") != new["base_hash"]:
        raise SweepFileError(f"{where} of another base scenario or other engine options (base_hash "
                             f"{old.get('base_hash')} vs {new['base_hash']}{_differences(old, new)}); use another "
                             f"out file")
    for name, what in (("point_keys", "point keys"), ("metric_columns", "metric columns")):
        if list(old.get(name, [])) != list(new[name]):
            raise SweepFileError(f"{where} with other columns: its {what} are {old.get(name)}, this sweep's "
                                 f"{new[name]} (other point keys or metrics); use another out file")
    dropped = _dropped_points(old.get("points", []), new["points"])
    if dropped:
        raise SweepFileError(f"{where} of another point set: {len(dropped)} of its {len(old.get('points', []))} "
                             f"points are not points of this sweep (e.g. {dropped[0]}); pass the same points (or "
                             f"more: a longer Sobol or Halton sample of the same seed extends it), or use another "
                             f"out file")


def _dropped_points(old_points: Sequence[Mapping], new_points: Sequence[Mapping]) -> list:
    new_ids = {run_id(p) for p in new_points}
    return [p for p in old_points if run_id(p) not in new_ids]


def _differences(old: dict, new: dict) -> str:
    if old.get("engine_options") != new.get("engine_options"):
        return f"; engine options {old.get('engine_options')} vs {new.get('engine_options')}"
    a, b = old.get("base", {}), new.get("base", {})
    diff = [f"{key} {_get(a, key)!r} -> {_get(b, key)!r}" for key in sorted(set(leaf_keys(a)) | set(leaf_keys(b)))
            if _get(a, key) != _get(b, key) and not isinstance(_get(a, key), (dict, list))
            and not isinstance(_get(b, key), (dict, list))]
    return "; differing fields: " + ", ".join(diff[:8]) if diff else ""


def _get(data, key):
    try:
        return resolve(data, key)
    except ParameterError:
        return None
