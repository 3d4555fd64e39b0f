"""The table of a sweep: its columns, a run record as a row, and the CSV form of rows (cells, files).

Columns: ``run_id, status``, the point keys (each run's value, the base
scenario's where its point does not set the key), the metric columns, then the
provenance ``engine, base_hash, versions, host, finished, error``. In a CSV,
numbers are written with ``repr`` (they read back bit for bit), a metric without
a value is an empty cell, lists are JSON in a quoted cell and line breaks of
error texts become `` | ``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ._errors import SweepFileError
from .points import resolve

HEAD = ("run_id", "status")
TAIL = ("engine", "base_hash", "versions", "host", "finished", "error")
TEXT_COLUMNS = frozenset(HEAD + TAIL)


def columns_for(point_keys: Sequence[str], metric_columns: Sequence[str]) -> tuple[str, ...]:
    """The columns of a sweep's table: ``run_id, status``, the point keys, the metric columns, the provenance.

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


def record_row(record: Mapping, base: dict, point_keys: Sequence[str], metric_columns: Sequence[str]) -> dict:
    """One run's record as a table row (column -> value; NaN for a metric without a value).

    Parameters
    ----------
    record : mapping
        From :func:`~exu_floatbeam.sweeps.store.make_record`.
    base : dict
        The base scenario's dict (the value of a point key that the point does not set).
    point_keys, metric_columns : sequence of str

    Returns
    -------
    dict
    """
    metrics = record.get("metrics") or {}
    values = {c: math.nan if metrics.get(c) is None else float(metrics[c]) for c in metric_columns}
    return {"run_id": record["run_id"], "status": record["status"], **point_cells(base, record["point"], point_keys),
            **values, **{c: record.get(c, "") for c in TAIL}}


def encode(value: Any) -> str:
    """A CSV cell: numbers as ``repr`` (exact round trip), NaN and None empty, strings on one line, lists as JSON.

    Parameters
    ----------
    value : object

    Returns
    -------
    str
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return " | ".join(value.replace("\r\n", "\n").replace("\r", "\n").split("\n"))
    return json.dumps(value, separators=(",", ":"))


def decode(text: str) -> Any:
    """Inverse of :func:`encode`.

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
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def column_array(name: str, values: Sequence, metric: bool) -> np.ndarray:
    """One column as an array: text as objects, metrics as floats (NaN for None), point values typed.

    Parameters
    ----------
    name : str
    values : sequence, shape (n_runs,)
    metric : bool
        Whether ``name`` is a metric column.

    Returns
    -------
    ndarray, shape (n_runs,)
        int64 when every point value is an integer, float when every one is a real number, else object.
    """
    if name in TEXT_COLUMNS:
        return np.array([str(v) for v in values], dtype=object)
    if metric:
        return np.array([math.nan if v is None else float(v) for v in values], dtype=float)
    kinds = {_number_kind(v) for v in values}
    if kinds == {"int"}:
        return np.array(values, dtype=np.int64)
    if kinds and "other" not in kinds:
        return np.array(values, dtype=float)
    out = np.empty(len(values), dtype=object)
    out[:] = list(values)
    return out


def _number_kind(v: Any) -> str:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return "other"
    return "int" if isinstance(v, numbers.Integral) else "float"


def point_cells(base: dict, point: Mapping, keys: Iterable[str]) -> dict[str, Any]:
    """The point-key columns of a run: the point's value, else the base scenario's.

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


def csv_bytes(columns: Sequence[str], rows: Iterable[Sequence[str]]) -> bytes:
    """A CSV file of encoded cells: the header line, then one line per row.

    Parameters
    ----------
    columns : sequence of str
    rows : iterable of sequence of str
        Cells from :func:`encode`.

    Returns
    -------
    bytes
        UTF-8.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows(rows)
    return buf.getvalue().encode()


def read_csv(path) -> tuple[tuple[str, ...], list[dict[str, Any]]]:
    """Header and rows (cells decoded) of a CSV export.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    header : tuple of str
    rows : list of dict
    """
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise SweepFileError(f"cannot read the sweep file {str(path)!r}: {err.strerror or err}") from err
    reader = csv.reader(io.StringIO(text))
    header = tuple(next(reader, ()))
    if header[:2] != HEAD:
        raise SweepFileError(f"{str(path)!r} is not a sweep's CSV export (its first line is {list(header)!r}, "
                             f"expected columns starting with {list(HEAD)})")
    rows = [{c: cell if c in TEXT_COLUMNS else decode(cell) for c, cell in zip(header, cells)}
            for cells in reader if len(cells) == len(header)]
    return header, rows
