"""Every argument check of the package, in one place.

Each helper returns the value converted to its canonical type or raises a
:class:`~exu_floatbeam.errors.ParameterError` (a ``ValueError``) for a wrong
value and a :class:`~exu_floatbeam.errors.ParameterTypeError` (also a
``TypeError``) for a wrong type, with a message that names the argument, what
was received and what was expected. ``error`` lets the curves raise their own
:class:`~exu_floatbeam.errors.CurveError`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .errors import ParameterError, ParameterTypeError

# What one run may ask of memory: arrays beyond this many float64 values are refused with a clear error.
MAX_ARRAY_VALUES = 200_000_000


def _type_error(error: type[Exception]) -> type[Exception]:
    return ParameterTypeError if error is ParameterError else error


def finite_float(name: str, value: Any, error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float, or raise ``error`` naming ``name`` and the value (bools and strings refused)."""
    if isinstance(value, (bool, str, bytes)) or value is None:
        raise _type_error(error)(f"{name} must be a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as err:
        raise _type_error(error)(f"{name} must be a real number, got {value!r}") from err
    if not math.isfinite(x):
        raise error(f"{name} must be finite, got {value!r}")
    return x


def positive(name: str, value: Any, error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float > 0."""
    x = _real_or_nan(name, value, error)
    if not x > 0.0:
        raise error(f"{name} must be finite and > 0, got {value!r}")
    return x


def nonnegative(name: str, value: Any, error: type[Exception] = ParameterError) -> float:
    """``value`` as a finite float >= 0."""
    x = _real_or_nan(name, value, error)
    if not x >= 0.0:
        raise error(f"{name} must be finite and >= 0, got {value!r}")
    return x


def _real_or_nan(name: str, value: Any, error: type[Exception]) -> float:
    """A real number as float (NaN for inf/NaN, so that the caller's range message applies)."""
    if isinstance(value, (bool, str, bytes)) or value is None:
        raise _type_error(error)(f"{name} must be a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as err:
        raise _type_error(error)(f"{name} must be a real number, got {value!r}") from err
    return x if math.isfinite(x) else math.nan


def integer(name: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (bools and floats refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterTypeError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise ParameterError(f"{name} must be >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ParameterError(f"{name} must be <= {maximum}, got {value!r}")
    return int(value)


def choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """``value`` if it is one of the strings ``choices``."""
    if not isinstance(value, str):
        raise ParameterTypeError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    if value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def vector2(name: str, value: Any) -> tuple[float, float]:
    """``value`` as a tuple of two finite floats."""
    if isinstance(value, (str, bytes)) or value is None:
        raise ParameterTypeError(f"{name} must be a pair of real numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterTypeError(f"{name} must be a pair of real numbers, got {value!r}") from err
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be a pair of finite real numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]))


def instance(name: str, value: Any, cls: type | tuple[type, ...], expected: str | None = None) -> Any:
    """``value`` if it is an instance of ``cls``, else a ParameterTypeError naming the type received."""
    if not isinstance(value, cls):
        what = expected or (cls.__name__ if isinstance(cls, type) else " or ".join(c.__name__ for c in cls))
        article = "an" if what[:1].lower() in "aeiou" else "a"
        raise ParameterTypeError(f"{name} must be {article} {what}, got {type(value).__name__}")
    return value


def real_vector(name: str, value: Any, size: int) -> np.ndarray:
    """``value`` as a float array of shape ``(size,)`` with finite entries."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterTypeError(f"{name} must be {size} real numbers, got {value!r}") from err
    if arr.shape != (size,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be {size} finite values, got shape {arr.shape}")
    return arr


def array_budget(name: str, n_values: float, what: str) -> None:
    """Refuse an allocation of ``n_values`` float64 values beyond :data:`MAX_ARRAY_VALUES` (1.6 GB)."""
    if n_values > MAX_ARRAY_VALUES:
        raise ParameterError(f"{name} asks for {what}: {n_values:.3g} values ({8 * n_values / 2**30:.1f} GiB), more "
                             f"than the {MAX_ARRAY_VALUES:.0e} values one run may hold; reduce {name}")


def named_arrays(name: str, value: Any, n_rows: int) -> dict:
    """``value`` as a dict of str names to float arrays of leading dimension ``n_rows``."""
    if not isinstance(value, dict):
        raise ParameterTypeError(f"{name} must be a dict of named arrays, got {type(value).__name__}")
    checked = {}
    for key, item in value.items():
        if not isinstance(key, str) or not key:
            raise ParameterTypeError(f"{name} must have non-empty str names, got {key!r}")
        try:
            arr = np.asarray(item, dtype=float)
        except (TypeError, ValueError) as err:
            raise ParameterTypeError(f"{name}[{key!r}] must be a real array, got {type(item).__name__}") from err
        if arr.ndim < 1 or arr.shape[0] != n_rows:
            raise ParameterError(f"{name}[{key!r}] must have shape ({n_rows}, ...) (one row per output time), "
                                 f"got {arr.shape}")
        checked[key] = arr
    return checked


def known_fields(cls, data, what: str) -> dict:
    """``data`` if it is a dict whose keys are fields of the dataclass ``cls``, else a ParameterError.

    Parameters
    ----------
    cls : type
        A dataclass.
    data : dict
    what : str
        Its name, for the message.

    Returns
    -------
    dict
    """
    if not isinstance(data, dict):
        raise ParameterTypeError(f"{what} data must be a dict, got {type(data).__name__}")
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = set(data) - known
    if unknown:
        raise ParameterError(f"unknown {what} fields {sorted(unknown)}; expected a subset of {sorted(known)}")
    return data


class FieldsDict:
    """``to_dict`` / ``from_dict`` of a flat dataclass of numbers (a mixin)."""

    def to_dict(self) -> dict:
        """JSON-serializable dict of the fields; inverse :meth:`from_dict`.

        Returns
        -------
        dict
        """
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict):
        """Inverse of :meth:`to_dict`; unknown keys are a ParameterError.

        Parameters
        ----------
        data : dict

        Returns
        -------
        an instance of the class
        """
        return cls(**known_fields(cls, data, cls.__name__))
