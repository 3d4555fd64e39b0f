"""Sweep points: grids, dotted overrides of a scenario dict, run ids (samples: :mod:`.sampling`).

A *point* is a dict of overrides ``{dotted key: value}``. A dotted key names a
field of ``Scenario.to_dict()``: a top-level field (``"speed"``), a field of a
nested dict (``"gains.shape_gain"``) or an entry of a list (``"initial_head_offset.1"``).
Keys are resolved against the base scenario's dict at run time, so the sweep
machinery knows no field name.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import ParameterError

ID_LENGTH = 16


def grid(**axes) -> list[dict]:
    """All combinations of the axis values (a full factorial design).

    Parameters
    ----------
    **axes : tuple or sequence
        One axis per dotted key (pass them as ``grid(**{"gains.shape_gain": ...})``). A *tuple*
        ``(begin, end, count)`` is Exudyn's ``ParameterVariation`` convention: ``count`` equally spaced values
        from ``begin`` to ``end`` inclusive (``count == 1`` gives ``begin``); they are ints when ``begin`` and
        ``end`` are ints and the spacing is a whole number. A *list* (or 1-D array) gives the values
        themselves, in that order (any JSON value, e.g. ``[[0.0, 0.0], [0.1, 0.0]]`` for a vector field).

    Returns
    -------
    list of dict
        ``prod(len(axis))`` points; the first axis varies slowest (``itertools.product`` order).
    """
    if not axes:
        raise ParameterError("grid needs at least one axis, got none")
    values = {key: axis_values(key, spec) for key, spec in axes.items()}
    return [dict(zip(values, combo)) for combo in itertools.product(*values.values())]


def axis_values(key: str, spec: Any) -> list:
    """The values of one grid axis (see :func:`grid`).

    Parameters
    ----------
    key : str
        The axis' dotted key (for error messages).
    spec : tuple (begin, end, count) or sequence of values

    Returns
    -------
    list
        The axis values as plain Python objects.
    """
    check_key(key)
    if isinstance(spec, tuple):
        return _spaced_axis(key, spec)
    if isinstance(spec, (str, bytes, Mapping)) or not isinstance(spec, (Sequence, np.ndarray)):
        raise ParameterError(f"grid axis {key!r} must be a (begin, end, count) tuple or a list of values, "
                             f"got {spec!r}")
    vals = [plain(v) for v in spec]
    if not vals:
        raise ParameterError(f"grid axis {key!r} has no values")
    return vals


def _spaced_axis(key: str, spec: tuple) -> list:
    """``count`` equally spaced values from ``begin`` to ``end``: ints when all of them are whole numbers."""
    if len(spec) != 3:
        raise ParameterError(f"grid axis {key!r} as a tuple must be (begin, end, count), got {spec!r}; "
                             f"give explicit values as a list")
    begin, end, count = spec
    _check_spacing(key, begin, end, count)
    if count == 1:
        return [plain(begin)]
    step = (end - begin) / (count - 1)
    if isinstance(begin, numbers.Integral) and isinstance(end, numbers.Integral) and float(step).is_integer():
        return [int(begin) + i * int(step) for i in range(int(count))]
    return [float(v) for v in np.linspace(float(begin), float(end), int(count))]


def _check_spacing(key: str, begin: Any, end: Any, count: Any) -> None:
    for name, v in (("begin", begin), ("end", end)):
        if not _is_real(v) or not math.isfinite(v):
            raise ParameterError(f"grid axis {key!r}: {name} must be a finite real number, got {v!r}")
    if isinstance(count, bool) or not isinstance(count, numbers.Integral) or count < 1:
        raise ParameterError(f"grid axis {key!r}: count must be an integer >= 1, got {count!r}")


def _is_real(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def check_key(key: Any) -> str:
    """``key`` if it is a non-empty dotted key (no empty parts), else raise ParameterError.

    Parameters
    ----------
    key : object

    Returns
    -------
    str
    """
    if not isinstance(key, str) or not key or any(part == "" for part in key.split(".")):
        raise ParameterError(f"a point key must be a dotted field name such as 'gains.shape_gain', got {key!r}")
    return key


def plain(value: Any) -> Any:
    """``value`` as plain JSON-able Python (numpy scalars and arrays, tuples -> float/int/list).

    Parameters
    ----------
    value : object

    Returns
    -------
    object
        None, bool, int, float, str, list or dict; anything else raises ParameterError.
    """
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ParameterError(f"point values must be numbers, strings, lists or dicts, got {value!r} "
                         f"({type(value).__name__})")


def normalize_points(points: Iterable[Mapping]) -> list[dict]:
    """Check a sequence of points and return them as plain dicts.

    Parameters
    ----------
    points : iterable of mapping
        ``{dotted key: value}`` per point.

    Returns
    -------
    list of dict
    """
    if isinstance(points, Mapping) or isinstance(points, (str, bytes)):
        raise ParameterError(f"points must be a list of dicts (e.g. from grid()), got {type(points).__name__}")
    try:
        items = list(points)
    except TypeError as err:
        raise ParameterError(f"points must be a list of dicts, got {points!r}") from err
    out = []
    for i, p in enumerate(items):
        if not isinstance(p, Mapping):
            raise ParameterError(f"points[{i}] must be a dict of overrides, got {p!r}")
        out.append({check_key(k): plain(v) for k, v in p.items()})
    return out


def _id_form(value: Any) -> Any:
    """The form hashed for a run id: every number as a float repr, so 5 and 5.0 name the same run."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            raise ParameterError(f"point values must be finite, got {value!r}")
        return repr(float(value))
    if isinstance(value, list):
        return [_id_form(v) for v in value]
    if isinstance(value, dict):
        return {k: _id_form(v) for k, v in value.items()}
    return value


def run_id(point: Mapping) -> str:
    """The run id of a point: a hash of its keys and values (the same point always gets the same id).

    Parameters
    ----------
    point : mapping
        ``{dotted key: value}``.

    Returns
    -------
    str
        16 hexadecimal digits.
    """
    text = json.dumps(_id_form(dict(point)), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:ID_LENGTH]


def leaf_keys(data: Any, prefix: str = "") -> list[str]:
    """Every dotted key that resolves in ``data`` (dict keys, list indices and their nested entries).

    Parameters
    ----------
    data : dict
        E.g. ``Scenario.to_dict()``.
    prefix : str
        Prepended to every key (the recursion's path so far).

    Returns
    -------
    list of str
    """
    keys = []
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, (list, tuple)) else ()
    for k, v in items:
        key = f"{prefix}{k}"
        keys.append(key)
        keys.extend(leaf_keys(v, key + "."))
    return keys


def _lookup(data: dict, key: str, *, what: str = "point key"):
    """(container, last part) of ``key`` in ``data``, or raise ParameterError naming the valid keys."""
    parts = key.split(".")
    node = data
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        if isinstance(node, dict):
            found = part in node
            index = part
        elif isinstance(node, (list, tuple)):      # to_dict() keeps some vectors as tuples
            found = part.isdigit() and int(part) < len(node)
            index = int(part) if found else part
        else:
            found = False
            index = part
        if not found:
            valid = leaf_keys(data)
            raise ParameterError(f"unknown {what} {key!r}: {'.'.join(parts[:depth + 1])!r} is not a field of the "
                                 f"base scenario; valid keys: {', '.join(valid)}")
        if last:
            return node, index
        node = node[index]
    raise AssertionError("unreachable")


def check_point_keys(base: dict, points: Sequence[Mapping]) -> None:
    """Raise ParameterError for the first point key that does not resolve in ``base``.

    Parameters
    ----------
    base : dict
        ``Scenario.to_dict()`` of the base scenario.
    points : sequence of mapping
    """
    seen = set()
    for p in points:
        for key in p:
            if key not in seen:
                _lookup(base, key)
                seen.add(key)


def resolve(base: dict, key: str) -> Any:
    """The value of dotted ``key`` in ``base``.

    Parameters
    ----------
    base : dict
        A nested dict such as ``Scenario.to_dict()``.
    key : str
        E.g. ``"gains.shape_gain"`` or ``"initial_head_offset.1"``.

    Returns
    -------
    object
    """
    node, index = _lookup(base, check_key(key))
    return node[index]


def apply_point(base: dict, point: Mapping) -> dict:
    """A copy of ``base`` with the point's overrides applied (``base`` is not changed).

    Parameters
    ----------
    base : dict
        ``Scenario.to_dict()``.
    point : mapping
        ``{dotted key: value}``; keys are applied in order, so ``"gap"`` then ``"gap.1"`` works.

    Returns
    -------
    dict
    """
    data = json.loads(json.dumps(base))    # a deep copy of plain JSON data
    for key, value in point.items():
        node, index = _lookup(data, check_key(key))
        node[index] = plain(value)
    return data
