"""The implicit solver's accuracy: fixed steps, Richardson extrapolation, the step halved until a verified estimate
meets the accuracy asked (:func:`richardson`).

Generalized-alpha is second order and its error expands in even powers of the step (measured: the extrapolated
runs below converge at fourth order). Runs at ``h, h/2, h/4, ...`` on the same output grid give

* the extrapolations ``R_k = y_k + (y_k - y_{k-1}) / 3``, which cancel the ``h^2`` term;
* the estimate of ``R_k``'s error ``|R_k - R_{k-1}| / 15`` where two successive differences of the ``R`` fall by
  the fourth-order factor (:data:`QUARTIC`, about 16), else ``|R_k - R_{k-1}|`` (they fall at least by half);
  with one pair only the finer run's own estimate ``|y_1 - y_0| / 3`` (the extrapolation is better still); where
  the last difference fell by more than the fourth-order factor's upper bound, the one before it (the differences
  are not asymptotic: an impact, whose error depends on where the touch falls in each run's step grid, made two
  extrapolations agree by chance -- a body dropped onto the path, contact on: 4.4e-7 apart, both 3e-6 off).

The first accepted ``R_k`` is the result (the n = 1 section/nodal run from the large start, t in [0, 100]: the
extrapolations' errors 6.2e-5, 3.9e-6, 2.5e-7, 1.7e-8 at h = 0.01 ... 0.00125, the estimates 3.9e-6, 2.4e-7,
1.6e-8). The steps divide the output step, so the outputs lie on every run's step grid.

Where the loads have kinks (the plane friction's sliding velocity through zero) the order falls to 1.3-1.7 and the
extrapolation gains little: the n = 1 section/nodal run with plane friction from the large start, t in [0, 2],
rtol 1e-10 (accuracy 1e-6) has the estimates 2.2e-6 at h = 3e-4 (six halvings) and 7.8e-7 at 1.5e-4 (seven:
met), the standalone engine then 3.2e-7 away; hence :data:`MAX_HALVINGS` 7, which costs nothing where the
accuracy is met earlier.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

START_STEP = 0.02            # the first (coarsest) step of an error-controlled run
MAX_HALVINGS = 7             # down to START_STEP / 128 (the plane friction's kinks: order ~1.5, met at /128)
QUARTIC = (8.0, 32.0)        # successive differences of the extrapolations falling by this factor: fourth order seen


def fitted_step(step: float, output_step: float) -> float:
    """The largest step at most ``step`` that divides ``output_step``.

    Parameters
    ----------
    step, output_step : float

    Returns
    -------
    float
    """
    return output_step / math.ceil(output_step / step - 1e-9)


@dataclass
class Extrapolation:
    """What :func:`richardson` delivered.

    Attributes
    ----------
    states : ndarray, shape (N, 2 n)
        The extrapolated ``(zeta, zeta_dot)`` at the output times.
    steps : list of float
        The steps run, coarsest first.
    estimate : float
        The estimated error of the result's coordinates (largest over the outputs, nondimensional).
    ratio : float or None
        The last ratio of successive differences of the extrapolations (about 16 in the asymptotic range; None
        with fewer than three runs).
    accuracy : float
        What was asked.
    walls : list of float
        Seconds of each run.
    """

    states: np.ndarray
    steps: list
    estimate: float
    ratio: float | None
    accuracy: float
    walls: list = field(default_factory=list)

    @property
    def met(self) -> bool:
        """True when the estimate meets the accuracy asked."""
        return self.estimate <= self.accuracy

    def details(self) -> dict:
        """The ``RunInfo.details`` entries of the extrapolation.

        Returns
        -------
        dict
        """
        return {"implicit_step": self.steps[-1], "richardson_steps": list(self.steps[-2:]),
                "implicit_runs": list(self.steps), "accuracy_requested": self.accuracy,
                "accuracy_estimate": self.estimate, "accuracy_met": self.met, "convergence_ratio": self.ratio}


def _largest(a: np.ndarray, b: np.ndarray) -> float:
    n = a.shape[1] // 2                         # the coordinates (the rates follow)
    return float(np.abs(a[:, :n] - b[:, :n]).max())


def richardson(run: Callable[[float], np.ndarray], accuracy: float, output_step: float, *,
               start_step: float = START_STEP, max_halvings: int = MAX_HALVINGS,
               clock: Callable[[], float] | None = None) -> Extrapolation:
    """Runs at halving steps until the estimate of the extrapolated result meets ``accuracy`` (module docstring).

    Parameters
    ----------
    run : callable
        ``run(step) -> states``, shape (N, 2 n): one fixed-step run, ``(zeta, zeta_dot)`` at the outputs (the
        estimate measures zeta).
    accuracy : float
        The largest error asked of the coordinates (nondimensional).
    output_step : float
        The steps divide it.
    start_step : float
    max_halvings : int
        At least 1.
    clock : callable, optional
        ``time.perf_counter`` or the like, for :attr:`Extrapolation.walls`.

    Returns
    -------
    Extrapolation
    """
    walls: list = []

    def _timed(step):
        start = clock() if clock else 0.0
        states = run(step)
        walls.append((clock() - start) if clock else float("nan"))
        return states

    step = fitted_step(start_step, output_step)
    steps, runs, extrapolated, differences = [step], [_timed(step)], [], []
    ratio = None
    for _ in range(max(1, max_halvings)):
        step *= 0.5
        steps.append(step)
        runs.append(_timed(step))
        coarse, fine = runs[-2], runs[-1]
        extrapolated.append(fine + (fine - coarse) / 3.0)
        if len(extrapolated) == 1:
            estimate = _largest(fine, coarse) / 3.0                 # of the finer run; the extrapolation is better
        else:
            differences.append(_largest(extrapolated[-1], extrapolated[-2]))
            ratio = differences[-2] / differences[-1] if len(differences) > 1 and differences[-1] > 0.0 else None
            quartic = ratio is not None and QUARTIC[0] <= ratio <= QUARTIC[1]
            if ratio is not None and ratio > QUARTIC[1]:    # fell too fast to be asymptotic: trust one level less
                estimate = differences[-2]
            else:
                estimate = min(differences[-1] / (15.0 if quartic else 1.0), _largest(fine, coarse) / 3.0)
        if estimate <= accuracy:
            break
    else:
        warnings.warn(f"the implicit solver's estimated error {estimate:.2g} at the step {step:.3g} is above the "
                      f"accuracy asked, {accuracy:.2g}, after {max(1, max_halvings)} halvings of the step; the "
                      f"solution's info reports the estimate", stacklevel=3)
    return Extrapolation(states=extrapolated[-1], steps=steps, estimate=estimate, ratio=ratio, accuracy=accuracy,
                         walls=walls)
