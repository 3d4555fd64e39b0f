"""Space-filling samples of parameter ranges: Latin hypercube, Sobol and Halton points from ``scipy.stats.qmc``.

Each function takes the number of points, a seed and one range per dotted key,
``(low, high)`` (uniform) or ``(low, high, "log")`` (uniform in ``log(value)``,
for gains that span decades), and returns a list of points for
:func:`~exu_floatbeam.sweeps.sweep`. The seed is required: a resumed sweep must
get the same points again, and an unseeded sample would be another point set.

- :func:`latin_hypercube`: each range cut into ``n`` strata with one point in each
  (``qmc.LatinHypercube``); another ``n`` gives other points.
- :func:`sobol`: a scrambled Sobol sequence (``qmc.Sobol``), balanced when ``n``
  is a power of two; the first ``n`` points of a longer sequence with the same
  seed are the ``n`` points, so a sweep can be extended by doubling ``n``.
- :func:`halton`: a scrambled Halton sequence (``qmc.Halton``), any ``n``,
  extendable in the same way.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from .points import check_key

SCALES = ("linear", "log")


@dataclass(frozen=True)
class Range:
    """One sampled range: ``low <= value <= high``, uniform in the value or in its logarithm.

    Attributes
    ----------
    key : str
        The dotted key.
    low, high : float
        Bounds, ``low < high`` (``0 < low`` for ``scale="log"``).
    scale : {"linear", "log"}
    """

    key: str
    low: float
    high: float
    scale: str

    def values(self, u: np.ndarray) -> np.ndarray:
        """The values at the unit coordinates ``u``.

        Parameters
        ----------
        u : ndarray, shape (n,)
            Coordinates in [0, 1).

        Returns
        -------
        ndarray, shape (n,)
            In [low, high] (clipped against the round-off of ``exp(log(...))``).
        """
        if self.scale == "log":
            lo, hi = math.log(self.low), math.log(self.high)
            return np.clip(np.exp(lo + u * (hi - lo)), self.low, self.high)
        return np.clip(self.low + u * (self.high - self.low), self.low, self.high)


def _real(key: str, name: str, value: Any) -> float:
    if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
        raise ParameterError(f"range {key!r}: {name} must be a finite real number, got {value!r}")
    return float(value)


def parse_range(key: str, spec: Any) -> Range:
    """A checked :class:`Range` from ``(low, high)`` or ``(low, high, "log")``.

    Parameters
    ----------
    key : str
        The dotted key (named in the errors).
    spec : tuple or list

    Returns
    -------
    Range
    """
    check_key(key)
    if not isinstance(spec, (tuple, list)) or len(spec) not in (2, 3):
        raise ParameterError(f"range {key!r} must be (low, high) or (low, high, 'log'), got {spec!r}")
    low, high = _real(key, "low", spec[0]), _real(key, "high", spec[1])
    scale = spec[2] if len(spec) == 3 else "linear"
    if not low < high:
        raise ParameterError(f"range {key!r}: low must be < high, got ({spec[0]!r}, {spec[1]!r})")
    if scale not in SCALES:
        raise ParameterError(f"range {key!r}: the scale must be 'linear' or 'log', got {scale!r}")
    if scale == "log" and not low > 0:
        raise ParameterError(f"range {key!r}: a 'log' range needs low > 0, got {spec[0]!r}")
    return Range(key, low, high, scale)


def _check_count_and_seed(method: str, n: Any, seed: Any, ranges: dict) -> None:
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ParameterError(f"{method}: n must be an integer >= 1, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ParameterError(f"{method}: seed must be an integer >= 0 (the same seed gives the same points), "
                             f"got {seed!r}")
    if not ranges:
        raise ParameterError(f"{method} needs at least one range, e.g. {method}(16, 1, **{{'speed': (0.02, 0.04)}})"
                             f", got none")


def _engine(cls, d: int, seed: int):
    """A scipy.stats.qmc engine of dimension ``d`` seeded by ``seed`` (``rng=`` from scipy 1.15, else ``seed=``)."""
    try:
        return cls(d, rng=np.random.default_rng(seed))
    except TypeError:  # pragma: no cover - scipy < 1.15
        return cls(d, seed=np.random.default_rng(seed))


def _points(unit: np.ndarray, ranges: list[Range]) -> list[dict]:
    columns = [r.values(unit[:, j]) for j, r in enumerate(ranges)]
    return [{r.key: float(col[i]) for r, col in zip(ranges, columns)} for i in range(unit.shape[0])]


def latin_hypercube(n: int, seed: int, **ranges) -> list[dict]:
    """A Latin hypercube sample: ``n`` points, each range cut into ``n`` strata, one point per stratum.

    Parameters
    ----------
    n : int
        Number of points (>= 1).
    seed : int
        Seed (>= 0) of ``scipy.stats.qmc.LatinHypercube``; the same seed and ``n`` give the same points.
    **ranges : tuple
        One range per dotted key (pass them as ``latin_hypercube(n, seed, **{"gains.shape_gain": ...})``):
        ``(low, high)`` samples uniformly, ``(low, high, "log")`` uniformly in ``log(value)`` (``0 < low``).

    Returns
    -------
    list of dict
        ``n`` points with float values, ``low <= value <= high``.
    """
    from scipy.stats import qmc

    _check_count_and_seed("latin_hypercube", n, seed, ranges)
    checked = [parse_range(key, spec) for key, spec in ranges.items()]
    return _points(_engine(qmc.LatinHypercube, len(checked), int(seed)).random(int(n)), checked)


def sobol(n: int, seed: int, **ranges) -> list[dict]:
    """A scrambled Sobol sample: the first ``n`` points of a low-discrepancy sequence (``scipy.stats.qmc.Sobol``).

    Its balance properties need ``n`` to be a power of two; another ``n`` works but warns. With the same seed,
    ``sobol(2 * n, ...)`` begins with the points of ``sobol(n, ...)``: a sweep grows by doubling ``n`` and
    reuses the runs it has.

    Parameters
    ----------
    n : int
        Number of points (>= 1; a power of two for a balanced sample).
    seed : int
        Seed (>= 0) of the scrambling.
    **ranges : tuple
        As for :func:`latin_hypercube`.

    Returns
    -------
    list of dict
        ``n`` points with float values, ``low <= value <= high``.

    Warns
    -----
    UserWarning
        When ``n`` is not a power of two (naming the powers of two next to it).
    """
    from scipy.stats import qmc

    _check_count_and_seed("sobol", n, seed, ranges)
    checked = [parse_range(key, spec) for key, spec in ranges.items()]
    n = int(n)
    m = math.ceil(math.log2(n))
    if n != 2 ** m:
        warnings.warn(f"sobol: n = {n} is not a power of two, so the sample loses the balance of Sobol points; "
                      f"take n = {2 ** (m - 1)} or {2 ** m}", UserWarning, stacklevel=2)
    unit = _engine(qmc.Sobol, len(checked), int(seed)).random_base2(m)[:n]
    return _points(unit, checked)


def halton(n: int, seed: int, **ranges) -> list[dict]:
    """A scrambled Halton sample: the first ``n`` points of a low-discrepancy sequence (``scipy.stats.qmc.Halton``).

    Any ``n``; with the same seed, a longer sample begins with the points of a shorter one.

    Parameters
    ----------
    n : int
        Number of points (>= 1).
    seed : int
        Seed (>= 0) of the scrambling.
    **ranges : tuple
        As for :func:`latin_hypercube`.

    Returns
    -------
    list of dict
        ``n`` points with float values, ``low <= value <= high``.
    """
    from scipy.stats import qmc

    _check_count_and_seed("halton", n, seed, ranges)
    checked = [parse_range(key, spec) for key, spec in ranges.items()]
    return _points(_engine(qmc.Halton, len(checked), int(seed)).random(int(n)), checked)


SAMPLERS = {"latin_hypercube": latin_hypercube, "sobol": sobol, "halton": halton}
