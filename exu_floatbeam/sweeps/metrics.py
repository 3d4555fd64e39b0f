"""What a sweep records per run: named metrics and user functions of a :class:`~exu_floatbeam.Solution`.

A metric is a callable ``metric(solution) -> float`` (one column, named after the
metric) or a :class:`Metric` whose function returns a dict with the declared
columns. The columns must be known before the first run: they are the table's columns.

Named metrics (strings accepted by :func:`~exu_floatbeam.sweeps.sweep`):

``peak_error_before``, ``peak_error_after``
    ``max |e_i|`` (``analysis.peak_errors``) of the tracking errors along e1, e2 and of the
    angle before and after the first change of curvature of the substrate (the
    paper's s = 10); columns ``<name>_e1``, ``<name>_e2``, ``<name>_angle``. A run
    that ends before the change has NaN after it; one on a substrate without a
    breakpoint counts wholly as "before".
``late_position_error``
    ``max |(e1, e2)|`` over the last tenth of the run: the error left after transients.
``shape_gap``
    RMS distance of the deformed axis to the substrate at the end time
    (``analysis.shape_adaptation``); column ``shape_gap`` and ``shape_gap_rigid``
    (the undeformed axis, for comparison).
``run_time``
    Seconds spent in ``simulate`` (column ``run_time_s``; machine-dependent, so
    left out when comparing result files).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .. import Solution

RUN_TIME = "run_time"


@dataclass(frozen=True)
class Metric:
    """A named metric with its columns.

    Parameters
    ----------
    name : str
        The metric's name (and its column when it has one).
    function : callable
        ``function(solution) -> float`` for a single column, or ``-> dict`` with exactly ``columns``.
        Must be picklable (defined at module level) to run in worker processes.
    columns : tuple of str, optional
        The CSV columns it fills; default ``(name,)``.
    """

    name: str
    function: Callable[[Solution], Any]
    columns: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"a metric name must be an identifier-like string, got {self.name!r}")
        if not callable(self.function):
            raise ParameterError(f"metric {self.name!r}: function must be callable, got {self.function!r}")
        cols = tuple(self.columns) or (self.name,)
        for c in cols:
            if not isinstance(c, str) or not c.isidentifier():
                raise ParameterError(f"metric {self.name!r}: columns must be identifier-like strings, got {c!r}")
        object.__setattr__(self, "columns", cols)

    def evaluate(self, solution) -> dict[str, float]:
        """Column values of this metric for one solution.

        Parameters
        ----------
        solution : Solution

        Returns
        -------
        dict of str to float
            One finite or NaN float per column.
        """
        value = self.function(solution)
        if isinstance(value, Mapping):
            if set(value) != set(self.columns):
                raise ParameterError(f"metric {self.name!r} returned the keys {sorted(value)}, expected "
                                     f"{sorted(self.columns)}")
            return {c: _real(self.name, c, value[c]) for c in self.columns}
        if len(self.columns) != 1:
            raise ParameterError(f"metric {self.name!r} declares columns {list(self.columns)} but returned a "
                                 f"single value {value!r}; return a dict")
        return {self.columns[0]: _real(self.name, self.columns[0], value)}


def _real(name: str, column: str, value: Any) -> float:
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"metric {name!r} returned {value!r} for column {column!r}, expected a real number")
    return float(value)


def _change_of_curvature_time(solution) -> float | None:
    """First output time at which the target passes a substrate breakpoint, or None."""
    s, t = np.asarray(solution.s), np.asarray(solution.t)
    inside = [b for b in solution.scenario.substrate.breakpoints if s[0] < b <= s[-1]]
    return float(np.interp(min(inside), s, t)) if inside else None


def _peaks(solution) -> tuple[np.ndarray, np.ndarray]:
    from .. import analysis

    t_change = _change_of_curvature_time(solution)
    err = np.abs(np.asarray(solution.tracking_error))
    if t_change is None:
        return err.max(axis=0), np.full(3, np.nan)
    peaks = analysis.peak_errors(solution, t_change)
    return np.asarray(peaks.before), np.asarray(peaks.after)


@dataclass(frozen=True)
class PeakError:
    """Peak ``|e1|, |e2|, |angle|`` before (``side="before"``) or after the change of curvature."""

    side: str = "before"

    def __call__(self, solution) -> dict[str, float]:
        """The three peaks of one run.

        Parameters
        ----------
        solution : Solution

        Returns
        -------
        dict of str to float
            ``peak_error_<side>_e1``, ``_e2``, ``_angle``; NaN after the change if the run ends before it.
        """
        before, after = _peaks(solution)
        values = before if self.side == "before" else after
        return {f"peak_error_{self.side}_{c}": float(v) for c, v in zip(("e1", "e2", "angle"), values)}


@dataclass(frozen=True)
class LatePositionError:
    """``max |(e1, e2)|`` over the last ``fraction`` of the run's time span."""

    fraction: float = 0.1

    def __call__(self, solution) -> float:
        """The late position error of one run.

        Parameters
        ----------
        solution : Solution

        Returns
        -------
        float
        """
        t = np.asarray(solution.t)
        late = t >= t[-1] - self.fraction * (t[-1] - t[0])
        e = np.asarray(solution.tracking_error)[late]
        return float(np.hypot(e[:, 0], e[:, 1]).max())


@dataclass(frozen=True)
class ShapeGap:
    """RMS gap of the deformed and of the undeformed axis to the substrate at ``t`` (None: the end time)."""

    t: float | None = None

    def __call__(self, solution) -> dict[str, float]:
        """The two RMS gaps of one run.

        Parameters
        ----------
        solution : Solution or SpatialSolution

        Returns
        -------
        dict of str to float
            ``shape_gap`` (deformed axis) and ``shape_gap_rigid`` (undeformed).
        """
        from .. import analysis

        t = float(solution.t[-1]) if self.t is None else min(self.t, float(solution.t[-1]))
        spatial = hasattr(solution, "rotation_error")            # a SpatialSolution measures its own gaps
        shape = solution.shape_adaptation(t) if spatial else analysis.shape_adaptation(solution, t)
        return {"shape_gap": float(shape.rms_gap_deformed), "shape_gap_rigid": float(shape.rms_gap_undeformed)}


def _not_called(solution):  # run_time is measured around simulate, not computed from the solution
    raise AssertionError("run_time is filled in by the runner")


NAMED = {
    "peak_error_before": Metric("peak_error_before", PeakError("before"),
                                ("peak_error_before_e1", "peak_error_before_e2", "peak_error_before_angle")),
    "peak_error_after": Metric("peak_error_after", PeakError("after"),
                               ("peak_error_after_e1", "peak_error_after_e2", "peak_error_after_angle")),
    "late_position_error": Metric("late_position_error", LatePositionError()),
    "shape_gap": Metric("shape_gap", ShapeGap(), ("shape_gap", "shape_gap_rigid")),
    RUN_TIME: Metric(RUN_TIME, _not_called, ("run_time_s",)),
}

DEFAULT = ("peak_error_before", "peak_error_after", "late_position_error", "shape_gap", "run_time")


def resolve_metrics(metrics: Any) -> tuple[Metric, ...]:
    """Metrics given as names, callables, :class:`Metric` objects or ``{column: callable}`` as Metric objects.

    Parameters
    ----------
    metrics : str, callable, Metric, sequence of those, or dict of str to callable

    Returns
    -------
    tuple of Metric
        With distinct columns.
    """
    out = tuple(_as_metric(m) for m in _items(metrics))
    if not out:
        raise ParameterError("metrics must name at least one metric, got none")
    columns = [c for m in out for c in m.columns]
    dup = sorted({c for c in columns if columns.count(c) > 1})
    if dup:
        raise ParameterError(f"metrics give the columns {dup} more than once")
    return out


def _items(metrics: Any) -> list:
    """The entries of ``metrics``: a dict's items as Metric objects, a single metric as a list of one."""
    if isinstance(metrics, Mapping):
        return [Metric(name, fn) for name, fn in metrics.items()]
    if isinstance(metrics, (str, Metric)) or callable(metrics):
        return [metrics]
    try:
        return list(metrics)
    except TypeError as err:
        raise ParameterError(f"metrics must be names, callables or a dict of them, got {metrics!r}") from err


def _as_metric(m: Any) -> Metric:
    if isinstance(m, Metric):
        return m
    if isinstance(m, str):
        if m not in NAMED:
            raise ParameterError(f"unknown metric {m!r}; named metrics: {', '.join(NAMED)}")
        return NAMED[m]
    if not callable(m):
        raise ParameterError(f"a metric must be a name, a callable or a Metric, got {m!r}")
    name = getattr(m, "__name__", None)
    if not isinstance(name, str) or not name.isidentifier() or name == "<lambda>":
        raise ParameterError(f"metric {m!r} has no usable name; wrap it as Metric('name', function) or pass a "
                             f"dict {{'name': function}}")
    return Metric(name, m)


def evaluate(metrics: Sequence[Metric], solution, run_time: float) -> dict[str, float]:
    """All metric columns for one run.

    Parameters
    ----------
    metrics : sequence of Metric
    solution : Solution
    run_time : float
        Seconds spent in ``simulate`` (for the ``run_time`` metric).

    Returns
    -------
    dict of str to float
    """
    values = {}
    for m in metrics:
        if m.function is _not_called:
            values["run_time_s"] = float(run_time)
        else:
            values.update(m.evaluate(solution))
    return values

