"""The one real-number check behind ``parameters.check_finite`` and the curves' argument checks."""

import math
from typing import Any


def finite_float(name: str, value: Any, error: type[Exception]) -> float:
    """``value`` as a finite float, or raise ``error`` naming ``name`` and the value (bools and strings refused)."""
    if isinstance(value, (bool, str, bytes)):
        raise error(f"{name} must be a real number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as err:
        raise error(f"{name} must be a real number, got {value!r}") from err
    if not math.isfinite(x):
        raise error(f"{name} must be finite, got {value!r}")
    return x
