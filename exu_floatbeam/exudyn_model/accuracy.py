"""The implicit solver's accuracy: fixed steps, Richardson extrapolation, the step halved until the estimate meets
the accuracy asked (:func:`richardson`).

Generalized-alpha is second order: at steps ``h`` and ``h / 2`` on the same output grid the finer run's error is
about ``|y_{h/2} - y_h| / 3`` (the estimate), and ``y_{h/2} + (y_{h/2} - y_h) / 3`` cancels the ``h^2`` term (the
result). The estimate is trusted where the runs are in the method's asymptotic range, seen from the ratio of two
successive differences (about 4); a first pair without a ratio must beat the accuracy by :data:`SAFETY`. The
steps divide the output step, so the outputs lie on every run's step grid.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

START_STEP = 0.02            # the first (coarsest) step of an error-controlled run
MAX_HALVINGS = 5             # down to START_STEP / 32
SAFETY = 4.0                 # a pair without a ratio check must meet accuracy / SAFETY
ASYMPTOTIC = (2.5, 6.5)      # successive differences falling by this factor: second order seen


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
        The estimated error of the finest run's coordinates (largest over the outputs; the extrapolated result's
        is smaller where the runs are asymptotic).
    ratio : float or None
        The last ratio of successive differences (about 4 in the asymptotic range; None with one pair).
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


def richardson(run: Callable[[float], np.ndarray], accuracy: float, output_step: float, *,
               start_step: float = START_STEP, max_halvings: int = MAX_HALVINGS,
               clock: Callable[[], float] | None = None) -> Extrapolation:
    """Runs at halving steps until the Richardson estimate meets ``accuracy`` (module docstring).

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
    clock : callable, optional
        ``time.perf_counter`` or the like, for :attr:`Extrapolation.walls`.

    Returns
    -------
    Extrapolation
    """
    def timed(step):
        start = clock() if clock else 0.0
        states = run(step)
        walls.append((clock() - start) if clock else float("nan"))
        return states

    walls: list = []
    step = fitted_step(start_step, output_step)
    steps = [step]
    coarse = timed(step)
    difference, ratio = None, None
    for _ in range(max_halvings):
        step *= 0.5
        steps.append(step)
        fine = timed(step)
        n = fine.shape[1] // 2                          # the coordinates (the rates follow)
        previous, difference = difference, float(np.abs(fine[:, :n] - coarse[:, :n]).max())
        ratio = previous / difference if previous is not None and difference > 0.0 else None
        estimate = difference / 3.0
        asymptotic = ratio is not None and ASYMPTOTIC[0] <= ratio <= ASYMPTOTIC[1]
        if estimate <= accuracy and (asymptotic or estimate <= accuracy / SAFETY):
            break
        coarse_last, coarse = coarse, fine
    else:
        coarse = coarse_last
        warnings.warn(f"the implicit solver's estimated error {estimate:.2g} at the step {step:.3g} is above the "
                      f"accuracy asked, {accuracy:.2g}, after {max_halvings} halvings of the step (the runs "
                      f"{'are' if ratio is not None and ASYMPTOTIC[0] <= ratio <= ASYMPTOTIC[1] else 'are not'} "
                      f"in the method's asymptotic range); the solution's info reports the estimate", stacklevel=3)
    states = fine + (fine - coarse) / 3.0
    return Extrapolation(states=states, steps=steps, estimate=estimate, ratio=ratio, accuracy=accuracy, walls=walls)
