"""The TOML spec of ``exu-floatbeam sweep SPEC.toml``: base scenario, points, metrics, output, figures.

::

    base = "paper"                     # or a JSON file of Scenario.to_dict(), relative to this file
    out = "gains.csv"                  # the result file, relative to this file
    engine = "galerkin"                # optional
    metrics = ["peak_error_before", "peak_error_after"]   # optional (default: every named metric)
    workers = 2                        # optional, local pool

    [overrides]                        # optional: changes of the base scenario, dotted keys
    t_end = 100.0

    [grid]                             # exactly one of [grid], [latin_hypercube], [[points]]
    "gains.position_gain" = {begin = 0.5, end = 4.0, count = 8}    # (begin, end, count)
    "gains.velocity_gain" = [1.0, 3.0, 9.0]                         # explicit values

    [engine_options]                   # optional, engine="exudyn" only
    tolerance = 1e-8

    [[heatmap]]                        # optional figures written after the sweep (PNG)
    x = "gains.position_gain"
    y = "gains.velocity_gain"
    value = "peak_error_after_e2"
    file = "gains.png"

A Latin hypercube instead of the grid::

    [latin_hypercube]
    n = 50
    seed = 1
    [latin_hypercube.ranges]
    "gains.position_gain" = [0.5, 4.0]
    "gains.velocity_gain" = [0.5, 8.0, "log"]

Dotted keys may be quoted (``"gains.shape_gain" = ...``) or written as TOML's
nested keys (``gains.shape_gain = ...``); both mean the same field.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .metrics import DEFAULT
from .points import grid, latin_hypercube

TOP_KEYS = ("base", "out", "engine", "metrics", "workers", "overrides", "grid", "latin_hypercube", "points",
            "engine_options", "heatmap", "scatter")
RANGE_KEYS = {"begin", "end", "count"}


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


def _axis(key: str, value: Any):
    if isinstance(value, dict):
        if set(value) != RANGE_KEYS:
            raise ParameterError(f"grid axis {key!r} as a table must have exactly begin, end and count, got "
                                 f"{sorted(value)}")
        return (value["begin"], value["end"], value["count"])
    return value


def _path(spec_dir: Path, name: str, value: Any) -> Path:
    if not isinstance(value, str) or not value:
        raise ParameterError(f"{name} must be a file path (a string), got {value!r}")
    p = Path(value).expanduser()
    return p if p.is_absolute() else spec_dir / p


def load_spec(path) -> Spec:
    """Read and check a sweep spec.

    Parameters
    ----------
    path : str or Path
        The TOML file; relative paths inside it are relative to its folder.

    Returns
    -------
    Spec
    """
    path = Path(path)
    data = _read_toml(path)
    folder = path.resolve().parent
    metrics = data.get("metrics", list(DEFAULT))
    if isinstance(metrics, str):
        metrics = [metrics]
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise ParameterError(f"metrics must be a list of metric names, got {metrics!r}")
    if "out" not in data:
        raise ParameterError("a spec needs out = \"FILE.csv\", the result file")
    options = data.get("engine_options", {})
    if not isinstance(options, dict):
        raise ParameterError(f"engine_options must be a table, got {options!r}")
    workers = data.get("workers")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    return Spec(path=path, base=_base(data, folder), points=_points(data), metrics=tuple(metrics),
                out=_path(folder, "out", data["out"]), engine=data.get("engine", "galerkin"), engine_options=options,
                workers=workers, figures=_figures(data, folder))


def _read_toml(path: Path) -> dict:
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        from ._errors import require
        tomllib = require("tomli", "reading a sweep spec on Python 3.10", "pip install tomli")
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


def _base(data: dict, folder: Path):
    """The spec's base scenario with its overrides."""
    import exu_floatbeam as fb

    from .points import apply_point, check_point_keys, normalize_points

    base_name = data.get("base", "paper")
    if base_name == "paper":
        base_dict = fb.paper_scenario().to_dict()
    else:
        base_file = _path(folder, "base", base_name)
        try:
            base_dict = json.loads(base_file.read_text())
        except (OSError, ValueError) as err:
            raise ParameterError(f"base must be 'paper' or a JSON file of Scenario.to_dict(), got {base_name!r} "
                                 f"({err})") from err
    overrides = data.get("overrides", {})
    if not isinstance(overrides, dict):
        raise ParameterError(f"overrides must be a table of dotted keys, got {overrides!r}")
    over = normalize_points([_flatten(overrides)])[0]
    check_point_keys(base_dict, [over])
    try:
        return fb.Scenario.from_dict(apply_point(base_dict, over))
    except (TypeError, ValueError) as err:
        raise ParameterError(f"the base scenario with the overrides is invalid: {err}") from err


def _points(data: dict) -> list:
    """The spec's points: from [grid], [latin_hypercube] or [[points]] (exactly one)."""
    kinds = [k for k in ("grid", "latin_hypercube", "points") if k in data]
    if len(kinds) != 1:
        raise ParameterError(f"a spec needs exactly one of [grid], [latin_hypercube] or [[points]], got "
                             f"{kinds or 'none'}")
    kind = kinds[0]
    if kind == "grid":
        if not isinstance(data["grid"], dict):
            raise ParameterError(f"grid must be a table of axes, got {data['grid']!r}")
        axes = _flatten(data["grid"], keep=lambda v: set(v) <= RANGE_KEYS)
        return grid(**{k: _axis(k, v) for k, v in axes.items()})
    if kind == "latin_hypercube":
        lhs = data["latin_hypercube"]
        if not isinstance(lhs, dict) or set(lhs) != {"n", "seed", "ranges"}:
            raise ParameterError(f"latin_hypercube must have n, seed and a ranges table, got {lhs!r}")
        if not isinstance(lhs["ranges"], dict):
            raise ParameterError(f"latin_hypercube.ranges must be a table, got {lhs['ranges']!r}")
        ranges = {k: tuple(v) if isinstance(v, list) else v for k, v in _flatten(lhs["ranges"]).items()}
        return latin_hypercube(lhs["n"], lhs["seed"], **ranges)
    if not isinstance(data["points"], list):
        raise ParameterError(f"points must be an array of tables ([[points]]), got {data['points']!r}")
    return [_flatten(p) if isinstance(p, dict) else p for p in data["points"]]


def _figures(data: dict, folder: Path) -> tuple:
    """The spec's [[heatmap]] and [[scatter]] entries, checked."""
    figures = []
    for kind_name in ("heatmap", "scatter"):
        entries = data.get(kind_name, [])
        if not isinstance(entries, list):
            raise ParameterError(f"{kind_name} must be an array of tables ([[{kind_name}]]), got {entries!r}")
        for i, entry in enumerate(entries):
            allowed = {"x", "y", "value", "file", "where", "log"} | ({"reduce"} if kind_name == "heatmap" else
                                                                     {"xlog", "ylog"})
            if not isinstance(entry, dict) or not {"x", "y", "file"} <= set(entry) or set(entry) - allowed:
                raise ParameterError(f"{kind_name}[{i}] needs x, y, file (and value) and may have "
                                     f"{sorted(allowed - {'x', 'y', 'file', 'value'})}, got {entry!r}")
            if kind_name == "heatmap" and "value" not in entry:
                raise ParameterError(f"heatmap[{i}] needs value = a metric column")
            fig = dict(entry, kind=kind_name, file=_path(folder, f"{kind_name}[{i}].file", entry["file"]))
            if "where" in fig:
                fig["where"] = _flatten(fig["where"])
            figures.append(fig)
    return tuple(figures)
