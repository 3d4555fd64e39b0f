"""The result file of a sweep: an append-only CSV, one line per finished run, with resume and repair.

Layout: a header line, then one row per run in the order the runs finished. The
columns are ``run_id, status``, the point keys (the values each run used; the
base value where a point does not override the key), the metric columns, then
``engine, base_hash, versions, host, finished, error``. Every row is one
physical line (line breaks in error texts are replaced), written with a single
``write`` and followed by ``fsync``, so a killed sweep leaves at most an
incomplete last line, which the next open removes.

Beside it, ``<out>.json`` (written atomically) records the base scenario, the
engine and its options; ``base_hash`` in every row is their fingerprint, and a
resume against another base or engine is refused. If a run id occurs more than
once (a retried failure), the last row wins.
"""

from __future__ import annotations

import csv
import errno
import hashlib
import io
import json
import os
import tempfile
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ._errors import SweepFileError
from .points import leaf_keys, resolve

FORMAT = "exu_floatbeam.sweep"
FORMAT_VERSION = 1
HEAD = ("run_id", "status")
TAIL = ("engine", "base_hash", "versions", "host", "finished", "error")
STATUSES = ("ok", "failed", "crashed")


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


def columns_for(point_keys: Sequence[str], metric_columns: Sequence[str]) -> tuple[str, ...]:
    """The CSV columns of a sweep.

    Parameters
    ----------
    point_keys : sequence of str
    metric_columns : sequence of str

    Returns
    -------
    tuple of str
    """
    cols = (*HEAD, *point_keys, *metric_columns, *TAIL)
    dup = sorted({c for c in cols if cols.count(c) > 1})
    if dup:
        raise ParameterError(f"the columns {dup} occur twice (a point key named like a metric or a fixed column "
                             f"{HEAD + TAIL})")
    return cols


def encode(value: Any) -> str:
    """A cell's text: numbers as ``repr`` (exact round trip), strings on one line, lists/dicts as JSON.

    Parameters
    ----------
    value : object

    Returns
    -------
    str
        ``""`` for None.
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return " | ".join(value.replace("\r\n", "\n").replace("\r", "\n").split("\n"))
    return json.dumps(value, separators=(",", ":"))


def decode(text: str) -> Any:
    """Inverse of :func:`encode` for point values.

    Parameters
    ----------
    text : str

    Returns
    -------
    object
        None for ``""``; bool, int, float, list or dict where the text reads as one; else the text.
    """
    if text == "":
        return None
    if text in ("true", "false", "null") or text[0] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def point_cells(base: dict, point: Mapping, keys: Iterable[str]) -> dict[str, Any]:
    """The point-key columns of a row: the point's value, else the base scenario's.

    Parameters
    ----------
    base : dict
    point : mapping
    keys : iterable of str

    Returns
    -------
    dict
    """
    return {k: point[k] if k in point else resolve(base, k) for k in keys}


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (a reader sees the old file or the whole new one).

    Parameters
    ----------
    path : str or Path
    data : bytes

    Returns
    -------
    Path
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def sidecar_path(path) -> Path:
    """The sidecar ``<out>.json`` beside the CSV.

    Parameters
    ----------
    path : str or Path
        The CSV.

    Returns
    -------
    Path
    """
    path = Path(path)
    return path.with_name(path.name + ".json")


def _split_lines(data: bytes) -> list[tuple[int, list[str]]]:
    """(line number, cells) of the complete lines of ``data`` (an incomplete last line is left out)."""
    end = data.rfind(b"\n") + 1
    text = data[:end].decode("utf-8", errors="replace")
    return [(number, next(csv.reader([line]), [])) for number, line in enumerate(text.split("\n")[:-1], start=1)]


def read_file(path) -> tuple[tuple[str, ...], list[dict[str, str]]]:
    """Header and rows of a result file, without changing it.

    An incomplete last line is ignored; a line with the wrong number of cells is
    skipped with a warning.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    header : tuple of str
    rows : list of dict of str to str
        In file order (duplicates of a run id included).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise SweepFileError(f"cannot read the sweep file {str(path)!r}: {err}") from err
    return _parse(data, path)


def _parse(data: bytes, path) -> tuple[tuple[str, ...], list[dict[str, str]]]:
    lines = _split_lines(data)
    if not lines:
        return (), []
    header = tuple(lines[0][1])
    if not header or header[:2] != HEAD:
        raise SweepFileError(f"{str(path)!r} is not a sweep result file (its first line is {lines[0][1]!r}, "
                             f"expected columns starting with {list(HEAD)})")
    rows = []
    for number, cells in lines[1:]:
        if len(cells) != len(header):
            warnings.warn(f"{path}: line {number} has {len(cells)} cells, expected {len(header)}; skipped "
                          f"(its run is rerun on resume)", stacklevel=3)
            continue
        rows.append(dict(zip(header, cells)))
    return header, rows


class ResultFile:
    """An open result file: existing rows on resume, appends with fsync, an exclusive lock while open.

    Parameters
    ----------
    path : str or Path
        The CSV file; its folder is created if missing.
    columns : sequence of str
        The columns this sweep writes (see :func:`columns_for`).
    meta : dict
        The sidecar content (``base``, ``engine``, ``engine_options``, ``base_hash``, ...).
    resume : bool
        Continue an existing file (True) or refuse one that already holds rows (False).
    """

    def __init__(self, path, columns: Sequence[str], meta: dict, *, resume: bool):
        self.path = Path(path)
        self.meta = dict(meta)
        self.fd: int | None = None
        self.repaired = 0
        if self.path.exists() and self.path.is_dir():
            raise ParameterError(f"out must be a file path, got the folder {str(self.path)!r}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o666)
        try:
            self._lock(fd)
            data = _read_all(fd)
            complete = data.rfind(b"\n") + 1
            if data and not complete and not _line(columns).startswith(data):
                raise SweepFileError(f"{str(self.path)!r} is not a sweep result file (it starts with "
                                     f"{data[:40]!r}); choose another out file")
            header, rows = _parse(data[:complete], self.path)    # refuses a file that is not a sweep's
            if rows and not resume:
                raise SweepFileError(f"out {str(self.path)!r} already holds {len(rows)} runs; pass resume=True "
                                     f"(--resume) to continue that sweep, or choose another file")
            if header:
                if set(header) != set(columns):
                    missing, extra = sorted(set(columns) - set(header)), sorted(set(header) - set(columns))
                    raise SweepFileError(
                        f"out {str(self.path)!r} has other columns than this sweep writes (this sweep adds "
                        f"{missing or 'none'}, the file has {extra or 'none'} in addition): other point keys or "
                        f"metrics; use another out file")
                self.columns = header
            self._check_base(rows)
            if complete < len(data):
                os.ftruncate(fd, complete)     # the incomplete last line of a killed sweep
                self.repaired = len(data) - complete
                warnings.warn(f"{self.path}: removed an incomplete last line ({self.repaired} bytes) left by an "
                              f"interrupted sweep; its run is rerun", stacklevel=3)
            if not header:
                self.columns = tuple(columns)
                _write_all(fd, _line(self.columns))
                os.fsync(fd)
                _fsync_dir(self.path.parent)
            self.rows = rows
            self.fd = fd
        except BaseException:
            os.close(fd)
            raise
        self._write_sidecar()

    @staticmethod
    def _lock(fd: int) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            return
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno in (errno.EACCES, errno.EAGAIN):
                raise SweepFileError("another sweep is writing to this out file; wait for it or use another "
                                     "file") from err
            warnings.warn(f"cannot lock the sweep file ({err}); do not run two sweeps into it at once",
                          stacklevel=3)

    def _check_base(self, rows: list[dict[str, str]]) -> None:
        want_hash, want_engine = self.meta["base_hash"], self.meta["engine"]
        for row in rows:
            if row["engine"] != want_engine:
                raise SweepFileError(f"out {str(self.path)!r} holds runs of engine {row['engine']!r}; this sweep "
                                     f"uses engine {want_engine!r}; use another out file")
            if row["base_hash"] != want_hash:
                raise SweepFileError(f"out {str(self.path)!r} holds runs of another base scenario or other engine "
                                     f"options (base_hash {row['base_hash']} vs {want_hash}{self._differences()}); "
                                     f"use another out file")

    def _differences(self) -> str:
        try:
            old = json.loads(sidecar_path(self.path).read_text())
        except (OSError, ValueError):
            return ""
        if old.get("engine_options") != self.meta.get("engine_options"):
            return f"; engine options {old.get('engine_options')} vs {self.meta.get('engine_options')}"
        a, b = old.get("base", {}), self.meta.get("base", {})
        diff = []
        for key in sorted(set(leaf_keys(a)) | set(leaf_keys(b))):
            va, vb = _get(a, key), _get(b, key)
            if va != vb and not isinstance(va, (dict, list)) and not isinstance(vb, (dict, list)):
                diff.append(f"{key} {va!r} -> {vb!r}")
        return "; differing fields: " + ", ".join(diff[:8]) if diff else ""

    def _write_sidecar(self) -> None:
        path = sidecar_path(self.path)
        if self.rows and path.exists():
            return
        data = {"format": FORMAT, "format_version": FORMAT_VERSION, "columns": list(self.columns), **self.meta}
        atomic_write_bytes(path, (json.dumps(data, indent=1) + "\n").encode())

    def done_ids(self, statuses: Iterable[str] = STATUSES) -> set[str]:
        """Run ids whose last row has one of ``statuses``.

        Parameters
        ----------
        statuses : iterable of str

        Returns
        -------
        set of str
        """
        last = {row["run_id"]: row["status"] for row in self.rows}
        wanted = set(statuses)
        return {rid for rid, status in last.items() if status in wanted}

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one row and fsync it.

        Parameters
        ----------
        row : mapping
            Cell values by column; missing columns are left empty.
        """
        if self.fd is None:
            raise SweepFileError(f"{str(self.path)!r} is closed")
        unknown = set(row) - set(self.columns)
        if unknown:
            raise ParameterError(f"row has columns {sorted(unknown)} that {str(self.path)!r} does not have")
        _write_all(self.fd, _line([encode(row.get(c)) for c in self.columns]))
        os.fsync(self.fd)

    def close(self) -> None:
        """Release the lock and close the file (idempotent)."""
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> ResultFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _get(data, key):
    try:
        return resolve(data, key)
    except ParameterError:
        return None


def _line(cells: Sequence[str]) -> bytes:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(cells)
    return buf.getvalue().encode()


def _read_all(fd: int) -> bytes:
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while True:
        chunk = os.read(fd, 1 << 20)
        if not chunk:
            return b"".join(chunks)
        chunks.append(chunk)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _fsync_dir(folder: Path) -> None:
    try:
        dfd = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(dfd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(dfd)
