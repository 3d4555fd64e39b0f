"""The TOML spec of ``exu-floatbeam sweep SPEC.toml``: base scenario, points, metrics, output, figures.

::

    base = "paper"                     # or a JSON file of Scenario.to_dict(), relative to this file
    out = "gains.csv"                  # the CSV export, relative to this file (the runs go into gains.runs/)
    engine = "galerkin"                # optional
    metrics = ["peak_error_before", "peak_error_after"]   # optional (default: every named metric)
    workers = 2                        # optional, local pool

    [overrides]                        # optional: changes of the base scenario, dotted keys
    t_end = 100.0

    [grid]                             # exactly one of [grid], [latin_hypercube], [sobol], [halton], [[points]]
    "gains.position_gain" = {begin = 0.5, end = 4.0, count = 8}    # (begin, end, count)
    "gains.velocity_gain" = [1.0, 3.0, 9.0]                         # explicit values

    [engine_options]                   # optional: settings of the engine (GalerkinOptions / ExudynOptions)
    max_evaluations_per_interval = 200000

    [[heatmap]]                        # optional figures written after the sweep (PNG)
    x = "gains.position_gain"
    y = "gains.velocity_gain"
    value = "peak_error_after_e2"
    file = "gains.png"

A sample instead of the grid (``[sobol]`` and ``[halton]`` take the same keys)::

    [latin_hypercube]
    n = 50
    seed = 1
    [latin_hypercube.ranges]
    "gains.position_gain" = [0.5, 4.0]
    "gains.velocity_gain" = [0.5, 8.0, "log"]

Dotted keys may be quoted (``"gains.shape_gain" = ...``) or written as TOML's
nested keys (``gains.shape_gain = ...``); both mean the same field. Everything,
including the engine options, the metric names and the columns of the figures,
is checked when the spec is read, before the first run.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .metrics import DEFAULT, resolve_metrics
from .points import apply_point, check_point_keys, grid, normalize_points
from .sampling import SAMPLERS

POINT_KINDS = ("grid", *SAMPLERS, "points")
TOP_KEYS = ("base", "out", "engine", "metrics", "workers", "overrides", *POINT_KINDS, "engine_options", "heatmap",
            "scatter")
RANGE_KEYS = {"begin", "end", "count"}
FIGURE_KEYS = {"heatmap": {"x", "y", "value", "file", "where", "log", "reduce"},
               "scatter": {"x", "y", "value", "file", "where", "log", "xlog", "ylog"}}


@dataclass(frozen=True)
class Spec:
    """A parsed sweep spec.

    Attributes
    ----------
    path : Path
        The spec file.
    base : Scenario
        The base scenario with the overrides applied.
    points : list of dict
    metrics : tuple of str
    out : Path
    engine : str
    engine_options : dict
    workers : int or None
    figures : tuple of dict
        ``{"kind": "heatmap" | "scatter", "file": Path, ...plot arguments}``.
    """

    path: Path
    base: Any
    points: list
    metrics: tuple
    out: Path
    engine: str
    engine_options: dict
    workers: int | None
    figures: tuple


def load_spec(path, overrides: Mapping[str, Any] | None = None) -> Spec:
    """Read and check a sweep spec.

    Parameters
    ----------
    path : str or Path
        The TOML file; relative paths inside it are relative to its folder.
    overrides : mapping, optional
        ``{dotted key: value}`` changes of the base scenario applied after the spec's ``[overrides]`` (the
        CLI's ``--set``).

    Returns
    -------
    Spec
    """
    from .api import check_engine_options

    path = Path(path)
    data = _read_toml(path)
    folder = path.resolve().parent
    if "out" not in data:
        raise ParameterError("a spec needs out = \"FILE.csv\", the CSV export of the runs")
    engine = data.get("engine", "galerkin")
    options = data.get("engine_options", {})
    if not isinstance(options, dict):
        raise ParameterError(f"engine_options must be a table, got {options!r}")
    check_engine_options(engine, options)
    points = _points(data)
    metrics = _metric_names(data)
    figures = _figures(data, folder)
    _check_figure_columns(figures, points, metrics)
    return Spec(path=path, base=_base(data, folder, overrides or {}), points=points, metrics=metrics,
                out=_path(folder, "out", data["out"]), engine=engine, engine_options=options,
                workers=_workers(data), figures=figures)


def toml_module():
    """``tomllib`` (Python 3.11+), else ``tomli``.

    Returns
    -------
    module
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        from ._errors import require
        tomllib = require("tomli", "reading a sweep spec on Python 3.10", "pip install tomli")
    return tomllib


def _read_toml(path: Path) -> dict:
    tomllib = toml_module()
    try:
        data = tomllib.loads(path.read_text())
    except OSError as err:
        raise ParameterError(f"cannot read the spec {str(path)!r}: {err.strerror or err}") from err
    except tomllib.TOMLDecodeError as err:
        raise ParameterError(f"the spec {str(path)!r} is not valid TOML: {err}") from err
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise ParameterError(f"unknown spec keys {unknown}; expected some of {', '.join(TOP_KEYS)}")
    return data


def _flatten(table: dict, prefix: str = "", *, keep=lambda v: False) -> dict:
    """``{"gains": {"shape_gain": 1}}`` -> ``{"gains.shape_gain": 1}``; tables for which ``keep`` holds stay."""
    out = {}
    for k, v in table.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and not keep(v):
            out.update(_flatten(v, key + ".", keep=keep))
        else:
            out[key] = v
    return out


def _path(spec_dir: Path, name: str, value: Any) -> Path:
    if not isinstance(value, str) or not value:
        raise ParameterError(f"{name} must be a file path (a string), got {value!r}")
    p = Path(value).expanduser()
    return p if p.is_absolute() else spec_dir / p


def _metric_names(data: dict) -> tuple:
    metrics = data.get("metrics", list(DEFAULT))
    if isinstance(metrics, str):
        metrics = [metrics]
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise ParameterError(f"metrics must be a list of metric names, got {metrics!r}")
    resolve_metrics(metrics)          # unknown names raise here, naming the known ones
    return tuple(metrics)


def _workers(data: dict) -> int | None:
    workers = data.get("workers")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    return workers


def _base(data: dict, folder: Path, overrides: Mapping[str, Any]):
    """The spec's base scenario with its overrides, then ``overrides``."""
    from ..scenario import Scenario, paper_scenario

    base_name = data.get("base", "paper")
    if base_name == "paper":
        base_dict = paper_scenario().to_dict()
    else:
        base_file = _path(folder, "base", base_name)
        try:
            base_dict = json.loads(base_file.read_text())
        except (OSError, ValueError) as err:
            raise ParameterError(f"base must be 'paper' or a JSON file of Scenario.to_dict(), got {base_name!r} "
                                 f"({err})") from err
    table = data.get("overrides", {})
    if not isinstance(table, dict):
        raise ParameterError(f"overrides must be a table of dotted keys, got {table!r}")
    over = normalize_points([{**_flatten(table), **overrides}])[0]
    check_point_keys(base_dict, [over])
    try:
        return Scenario.from_dict(apply_point(base_dict, over))
    except (TypeError, ValueError) as err:
        raise ParameterError(f"the base scenario with the overrides is invalid: {err}") from err


def _points(data: dict) -> list:
    """The spec's points: from [grid], a sample table or [[points]] (exactly one)."""
    kinds = [k for k in POINT_KINDS if k in data]
    if len(kinds) != 1:
        raise ParameterError(f"a spec needs exactly one of {', '.join(f'[{k}]' for k in POINT_KINDS[:-1])} or "
                             f"[[points]], got {kinds or 'none'}")
    kind = kinds[0]
    if kind == "grid":
        return _grid(data["grid"])
    if kind == "points":
        return _listed(data["points"])
    return _sample(kind, data[kind])


def _grid(table: Any) -> list:
    if not isinstance(table, dict):
        raise ParameterError(f"grid must be a table of axes, got {table!r}")
    axes = _flatten(table, keep=lambda v: set(v) <= RANGE_KEYS)
    return grid(**{key: _axis(key, value) for key, value in axes.items()})


def _axis(key: str, value: Any):
    if isinstance(value, dict):
        if set(value) != RANGE_KEYS:
            raise ParameterError(f"grid axis {key!r} as a table must have exactly begin, end and count, got "
                                 f"{sorted(value)}")
        return (value["begin"], value["end"], value["count"])
    return value


def _sample(kind: str, table: Any) -> list:
    if not isinstance(table, dict) or set(table) != {"n", "seed", "ranges"}:
        raise ParameterError(f"{kind} must have n, seed and a ranges table, got {table!r}")
    if not isinstance(table["ranges"], dict):
        raise ParameterError(f"{kind}.ranges must be a table, got {table['ranges']!r}")
    ranges = {k: tuple(v) if isinstance(v, list) else v for k, v in _flatten(table["ranges"]).items()}
    return SAMPLERS[kind](table["n"], table["seed"], **ranges)


def _listed(entries: Any) -> list:
    if not isinstance(entries, list):
        raise ParameterError(f"points must be an array of tables ([[points]]), got {entries!r}")
    return [_flatten(p) if isinstance(p, dict) else p for p in entries]


def _figures(data: dict, folder: Path) -> tuple:
    """The spec's [[heatmap]] and [[scatter]] entries, checked."""
    figures = []
    for kind in FIGURE_KEYS:
        entries = data.get(kind, [])
        if not isinstance(entries, list):
            raise ParameterError(f"{kind} must be an array of tables ([[{kind}]]), got {entries!r}")
        figures += [_figure(kind, i, entry, folder) for i, entry in enumerate(entries)]
    return tuple(figures)


def _figure(kind: str, i: int, entry: Any, folder: Path) -> dict:
    allowed = FIGURE_KEYS[kind]
    needed = {"x", "y", "file"} | ({"value"} if kind == "heatmap" else set())
    if not isinstance(entry, dict):
        raise ParameterError(f"{kind}[{i}] must be a table ([[{kind}]]), got {entry!r}")
    missing, unknown = sorted(needed - set(entry)), sorted(set(entry) - allowed)
    if missing or unknown:
        raise ParameterError(f"{kind}[{i}] " + (f"needs {', '.join(missing)}" if missing else
                                                f"has the unknown keys {unknown}")
                             + f" (it needs {', '.join(sorted(needed))} and may have "
                             f"{', '.join(sorted(allowed - needed))})")
    fig = dict(entry, kind=kind, file=_path(folder, f"{kind}[{i}].file", entry["file"]))
    if "where" in fig:
        if not isinstance(fig["where"], dict):
            raise ParameterError(f"{kind}[{i}].where must be a table of column = value, got {fig['where']!r}")
        fig["where"] = _flatten(fig["where"])
    return fig


def _check_figure_columns(figures: tuple, points: list, metrics: tuple) -> None:
    """Every column a figure names must be a point key or a metric column of this sweep."""
    keys = list(dict.fromkeys(k for p in normalize_points(points) for k in p))
    columns = [c for m in resolve_metrics(list(metrics)) for c in m.columns]
    for fig in figures:
        where = f"{fig['kind']} of {fig['file'].name}"
        for role in ("x", "y"):
            _known(where, role, fig[role], keys + columns)
        if fig.get("value") is not None:
            _known(where, "value", fig["value"], columns)
        for key in fig.get("where", {}):
            _known(where, "where", key, keys + columns)


def _known(where: str, role: str, name: Any, allowed: list) -> None:
    if name not in allowed:
        raise ParameterError(f"{where}: {role} = {name!r} is not a column of this sweep; expected one of "
                             f"{', '.join(allowed)}")
