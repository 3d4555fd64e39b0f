"""The outcome of a sweep: :class:`SweepResult`, its table, figures and the CSV and Parquet exports."""

from __future__ import annotations

import json
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._io import atomic_write_bytes
from ..errors import ParameterError
from ._errors import require
from .store import PLAN_FILE, read_plan, read_records, run_folder
from .table import TEXT_COLUMNS, column_array, columns_for, csv_bytes, encode, read_csv, record_row

REDUCERS = {"min": np.nanmin, "max": np.nanmax, "mean": np.nanmean, "median": np.nanmedian}


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The runs of a sweep as columns (one entry per run).

    Attributes
    ----------
    columns : tuple of str
        Column names in file order: ``run_id, status``, the point keys, the metric columns, then
        ``engine, base_hash, versions, host, finished, error``.
    data : dict of str to ndarray, each shape (n_runs,)
        Numeric columns as float (int for integer point values), others as object arrays.
    point_keys : tuple of str
        The swept dotted keys.
    metric_columns : tuple of str
    path : Path or None
        The CSV export (None for a sweep run without ``out``).
    meta : dict
        The sweep's plan without its points: base scenario dict, engine, engine options, base_hash, point keys,
        metric columns and metric names (empty for a CSV read without its run folder).
    """

    columns: tuple[str, ...]
    data: dict[str, np.ndarray]
    point_keys: tuple[str, ...]
    metric_columns: tuple[str, ...]
    path: Path | None = None
    meta: dict = field(default_factory=dict)

    @classmethod
    def from_rows(cls, columns: Sequence[str], rows: Sequence[Mapping[str, Any]], *, point_keys: Sequence[str],
                  metric_columns: Sequence[str], path=None, meta: Mapping | None = None) -> SweepResult:
        """Build from table rows (column -> value).

        Parameters
        ----------
        columns : sequence of str
            See :func:`columns_for`.
        rows : sequence of mapping
            One per run: numbers, strings or JSON values; None or NaN for a metric without a value.
        point_keys, metric_columns : sequence of str
        path : str or Path, optional
        meta : mapping, optional

        Returns
        -------
        SweepResult
        """
        metric = set(metric_columns)
        data = {c: column_array(c, [r.get(c) for r in rows], c in metric) for c in columns}
        return cls(columns=tuple(columns), data=data, point_keys=tuple(point_keys),
                   metric_columns=tuple(metric_columns), path=None if path is None else Path(path),
                   meta=dict(meta or {}))

    @classmethod
    def from_records(cls, records: Mapping[str, Mapping], plan: Mapping, *, path=None) -> SweepResult:
        """The runs of a sweep plan's points that have a record, in point order.

        Parameters
        ----------
        records : mapping of str to mapping
            Run records by run id (see :mod:`~exu_floatbeam.sweeps.store`).
        plan : mapping
            The sweep's plan: ``base``, ``points``, ``point_keys``, ``metric_columns``, ...
        path : str or Path, optional
            The CSV export.

        Returns
        -------
        SweepResult
        """
        from .points import run_id

        keys, metrics = plan["point_keys"], plan["metric_columns"]
        chosen = [records[rid] for rid in (run_id(p) for p in plan["points"]) if rid in records]
        rows = [record_row(r, plan["base"], keys, metrics) for r in chosen]
        meta = {k: v for k, v in plan.items() if k != "points"}
        return cls.from_rows(columns_for(keys, metrics), rows, point_keys=keys, metric_columns=metrics, path=path,
                             meta=meta)

    @classmethod
    def load(cls, path) -> SweepResult:
        """Read a sweep: from its run folder when there is one, else from the CSV export alone.

        Parameters
        ----------
        path : str or Path
            The ``out`` of :func:`~exu_floatbeam.sweeps.sweep` (``gains.csv``, whose runs are in
            ``gains.runs``), or a CSV export without its folder (then every column between ``status`` and
            ``engine`` counts as a metric column).

        Returns
        -------
        SweepResult
        """
        folder = run_folder(path)
        if (folder / PLAN_FILE).is_file():
            return cls.from_records(read_records(folder), read_plan(folder), path=path)
        header, rows = read_csv(path)
        middle = [c for c in header if c not in TEXT_COLUMNS]
        return cls.from_rows(header, rows, point_keys=(), metric_columns=middle, path=path)

    def __len__(self) -> int:
        return len(self.data["run_id"]) if "run_id" in self.data else 0

    def column(self, name: str) -> np.ndarray:
        """One column.

        Parameters
        ----------
        name : str

        Returns
        -------
        ndarray, shape (n_runs,)
        """
        if name not in self.data:
            raise ParameterError(f"no column {name!r}; columns: {', '.join(self.columns)}")
        return self.data[name]

    def counts(self) -> dict[str, int]:
        """Number of runs per status (``ok``, ``failed``, ``crashed``).

        Returns
        -------
        dict of str to int
        """
        status = self.column("status")
        return {s: int(np.sum(status == s)) for s in ("ok", "failed", "crashed")}

    @property
    def table(self):
        """The runs as a ``pandas.DataFrame`` if pandas is installed, else a numpy structured array.

        Returns
        -------
        pandas.DataFrame or ndarray, shape (n_runs,)
        """
        try:
            import pandas as pd
        except ImportError:
            return self.to_numpy()
        return pd.DataFrame({c: self.data[c] for c in self.columns})

    def to_numpy(self) -> np.ndarray:
        """The runs as a numpy structured array (field names = column names).

        Returns
        -------
        ndarray, shape (n_runs,)
        """
        dtype = [(c, self.data[c].dtype) for c in self.columns]
        out = np.empty(len(self), dtype=dtype)
        for c in self.columns:
            out[c] = self.data[c]
        return out

    def records(self) -> list[dict]:
        """The runs as one dict per run.

        Returns
        -------
        list of dict
        """
        return [{c: _item(self.data[c][i]) for c in self.columns} for i in range(len(self))]

    def select(self, where: Mapping[str, Any] | None = None, *, ok_only: bool = False) -> np.ndarray:
        """Mask of the runs whose columns equal the given values.

        Parameters
        ----------
        where : mapping, optional
            ``{column: value}``; floats compare with a relative tolerance of 1e-12.
        ok_only : bool
            Keep only runs with status ``ok``.

        Returns
        -------
        ndarray of bool, shape (n_runs,)
        """
        mask = np.ones(len(self), dtype=bool)
        for name, value in (where or {}).items():
            col = self.column(name)
            if col.dtype.kind in "fi" and isinstance(value, numbers.Real):
                mask &= np.isclose(col.astype(float), float(value), rtol=1e-12, atol=0.0)
            else:
                mask &= np.array([v == value for v in col], dtype=bool)
        if ok_only:
            mask &= self.column("status") == "ok"
        return mask

    def grid_values(self, x: str, y: str, value: str, *, where: Mapping[str, Any] | None = None,
                    reduce: str | None = None) -> tuple[list, list, np.ndarray]:
        """The value on the (x, y) grid of the selected runs.

        Parameters
        ----------
        x, y : str
            Columns of the two grid axes.
        value : str
            A metric column.
        where : mapping, optional
            See :meth:`select`.
        reduce : {"min", "max", "mean", "median"}, optional
            How to combine runs that share an (x, y) cell (when other keys vary); required then.

        Returns
        -------
        xs : list, shape (n_x,)
            Sorted distinct x values.
        ys : list, shape (n_y,)
        values : ndarray, shape (n_y, n_x)
            NaN where no run (or only failed runs) fell.
        """
        if reduce is not None and reduce not in REDUCERS:
            raise ParameterError(f"reduce must be one of {', '.join(REDUCERS)} or None, got {reduce!r}")
        mask = self.select(where)
        cells = _cells(self.column(x)[mask], self.column(y)[mask], self.column(value)[mask].astype(float))
        shared = [cell for cell, vals in cells.items() if len(vals) > 1]
        if shared and reduce is None:
            raise self._shared_cell_error(x, y, shared[0], len(cells[shared[0]]), mask)
        return _grid(cells, REDUCERS[reduce or "mean"])

    def _shared_cell_error(self, x: str, y: str, cell: tuple, count: int, mask: np.ndarray) -> ParameterError:
        others = [k for k in self.point_keys if k not in (x, y) and len(set(self.column(k)[mask].tolist())) > 1]
        return ParameterError(f"{count} runs share the cell {x} = {cell[0]!r}, {y} = {cell[1]!r} (other swept keys "
                              f"vary: {', '.join(others) or 'none'}); pass where={{...}} to fix them or "
                              f"reduce='min'|'max'|'mean'|'median'")

    def heatmap(self, x: str, y: str, value: str, *, where: Mapping[str, Any] | None = None,
                reduce: str | None = None, log: bool | str = "auto", ax=None, cmap: str = "viridis",
                annotate: bool | None = None, title: str | None = None):
        """A heat map of ``value`` over the grid of ``x`` and ``y`` (failed runs grey).

        Parameters
        ----------
        x, y : str
            Point keys (or any columns) that form the grid.
        value : str
            The metric column that colours the cells.
        where : mapping, optional
            Fix other swept keys, e.g. ``{"speed": 0.03}`` (see :meth:`select`).
        reduce : {"min", "max", "mean", "median"}, optional
            Combine runs that share a cell (see :meth:`grid_values`).
        log : bool or "auto"
            Log colour scale; "auto" when the values are positive and span a decade or more.
        ax : matplotlib Axes, optional
            Draw into it; default a new ``matplotlib.figure.Figure``.
        cmap : str
        annotate : bool, optional
            Print the values in the cells (default for grids up to 12 x 12).
        title : str, optional
            Default: the engine and the number of runs.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import heatmap

        xs, ys, values = self.grid_values(x, y, value, where=where, reduce=reduce)
        return heatmap(xs, ys, values, x_label=x, y_label=y, value_label=value, log=log, ax=ax, cmap=cmap,
                       annotate=annotate, title=self._title() if title is None else title)

    def scatter(self, x: str, y: str, value: str | None = None, *, where: Mapping[str, Any] | None = None,
                log: bool | str = "auto", xlog: bool = False, ylog: bool = False, ax=None, cmap: str = "viridis",
                title: str | None = None):
        """A scatter plot of the runs at (x, y), coloured by ``value`` (for samples that are not a grid).

        Parameters
        ----------
        x, y : str
            Numeric columns.
        value : str, optional
            The metric column that colours the points; None: plain points.
        where : mapping, optional
            See :meth:`select`.
        log : bool or "auto"
            Log colour scale.
        xlog, ylog : bool
            Log axes.
        ax : matplotlib Axes, optional
        cmap : str
        title : str, optional

        Returns
        -------
        matplotlib.figure.Figure
        """
        from .plotting import scatter

        mask = self.select(where)
        for name in (x, y):
            if self.column(name).dtype.kind not in "fi":
                raise ParameterError(f"scatter needs numeric columns, {name!r} holds {self.column(name)[:3]!r}")
        values = None if value is None else self.column(value)[mask].astype(float)
        return scatter(self.column(x)[mask], self.column(y)[mask], values, x_label=x, y_label=y,
                       value_label=value or "", log=log, xlog=xlog, ylog=ylog, ax=ax, cmap=cmap,
                       title=self._title() if title is None else title)

    def _title(self) -> str:
        c = self.counts()
        engine = self.meta.get("engine", "")
        bad = ", ".join(f"{v} {k}" for k, v in c.items() if k != "ok" and v)
        return f"{engine} engine, {len(self)} runs" + (f" ({bad})" if bad else "")

    def to_csv(self, path) -> Path:
        """Write the table as a CSV file (atomically): a header line, then one line per run.

        Numbers are written with ``repr`` (they read back bit for bit), a metric without a value as an empty
        cell, lists as JSON in a quoted cell, line breaks of error texts as `` | ``.

        Parameters
        ----------
        path : str or Path
            Must end in ``.csv``.

        Returns
        -------
        Path
        """
        path = Path(path)
        if path.suffix.lower() != ".csv":
            raise ParameterError(f"path must end in .csv, got {str(path)!r}")
        cells = ([encode(_item(self.data[c][i])) for c in self.columns] for i in range(len(self)))
        return atomic_write_bytes(path, csv_bytes(self.columns, cells))

    def to_parquet(self, path) -> Path:
        """Write the table as a Parquet file (atomically). Needs pyarrow.

        Text columns and point values that are not all numbers (lists, strings) are written as strings
        (lists and dicts as their JSON text).

        Parameters
        ----------
        path : str or Path
            Must end in ``.parquet``.

        Returns
        -------
        Path
        """
        path = Path(path)
        if path.suffix != ".parquet":
            raise ParameterError(f"path must end in .parquet, got {str(path)!r}")
        pa = require("pyarrow", "SweepResult.to_parquet", "pip install pyarrow")
        parquet = require("pyarrow.parquet", "SweepResult.to_parquet", "pip install pyarrow")
        table = pa.table({c: _arrow_values(self.data[c]) for c in self.columns})
        sink = pa.BufferOutputStream()
        parquet.write_table(table, sink)
        return atomic_write_bytes(path, sink.getvalue().to_pybytes())


def _cells(x: np.ndarray, y: np.ndarray, values: np.ndarray) -> dict[tuple[Any, Any], list[float]]:
    """The values of the runs by their (x, y) cell."""
    cells: dict[tuple[Any, Any], list[float]] = {}
    for a, b, v in zip(x.tolist(), y.tolist(), values.tolist()):
        cells.setdefault((a, b), []).append(v)
    return cells


def _grid(cells: dict[tuple[Any, Any], list[float]], reducer) -> tuple[list, list, np.ndarray]:
    """Sorted x and y values and the matrix of ``reducer`` over each cell's finite values (NaN if none)."""
    xs, ys = sorted({a for a, _ in cells}, key=_sort_key), sorted({b for _, b in cells}, key=_sort_key)
    ix, iy = {v: i for i, v in enumerate(xs)}, {v: i for i, v in enumerate(ys)}
    out = np.full((len(ys), len(xs)), np.nan)
    for (a, b), vals in cells.items():
        finite = [v for v in vals if math.isfinite(v)]
        out[iy[b], ix[a]] = reducer(finite) if finite else math.nan
    return xs, ys, out


def _arrow_values(column: np.ndarray):
    """A column as pyarrow takes it: numbers as they are, objects as strings (JSON text unless a string)."""
    if column.dtype != object:
        return column
    return [v if isinstance(v, str) else json.dumps(v) for v in column]


def _item(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def _sort_key(v: Any):
    return (0, float(v), "") if isinstance(v, numbers.Real) and not isinstance(v, bool) else (1, 0.0, str(v))
