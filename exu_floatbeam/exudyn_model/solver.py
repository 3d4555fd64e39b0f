"""Driving Exudyn's explicit solvers for the floating beam: settings, integration, step budget.

Exudyn 1.13.6's adaptive explicit solvers scale each coordinate's error by
``atol + rtol * max(y_new, y_old)`` with the *signed* values
(``CSolverExplicit.cpp``), which vanishes where a coordinate passes
``-atol / rtol``: with equal tolerances the step size collapses where a
coordinate or velocity passes -1.0. :func:`simulation_settings` therefore sets
the tolerance as an absolute one only (``relativeTolerance = 0``), which has no
such point; the nondimensional coordinates are O(1) to O(10).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import exudyn as exu
import numpy as np

from .._validate import choice, instance, integer, positive
from ..errors import FloatBeamError, ParameterError, SolverError
from .body import USER_FUNCTION_ERRORS, FloatBeamItems, check_mbs, recording_errors

ADAPTIVE_SOLVERS = ("DOPRI5", "ODE23")
FIXED_STEP_SOLVERS = ("RK67",)


def simulation_settings(end_time: float, *, tolerance: float = 1e-10, max_step: float = 0.05,
                        solver: str = "DOPRI5"):
    """Exudyn settings that write nothing to disk; an adaptive (DOPRI5, ODE23) or fixed-step (RK67) explicit solver.

    Parameters
    ----------
    end_time : float
    tolerance : float
        Absolute tolerance of the step-size control (DOPRI5, ODE23); the relative one is 0 (module docstring).
    max_step : float
        Largest step; for "RK67" the fixed step.
    solver : {"DOPRI5", "ODE23", "RK67"}

    Returns
    -------
    exudyn.SimulationSettings
    """
    choice("solver", solver, ADAPTIVE_SOLVERS + FIXED_STEP_SOLVERS)
    end_time, max_step = positive("end_time", end_time), positive("max_step", max_step)
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = max_step
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.verboseModeFile = 0
    s.timeIntegration.endTime = end_time
    s.timeIntegration.numberOfSteps = max(1, int(np.ceil(end_time / max_step - 1e-9)))
    s.timeIntegration.solverType = getattr(exu.DynamicSolverType, solver)
    s.timeIntegration.automaticStepSize = solver in ADAPTIVE_SOLVERS
    if solver in ADAPTIVE_SOLVERS:
        s.timeIntegration.absoluteTolerance = positive("tolerance", tolerance)
        s.timeIntegration.relativeTolerance = 0.0
        s.timeIntegration.minimumStepSize = 1e-12  # stiff variants (section feedback) need steps ~1e-4 and below
    return s


@dataclass(frozen=True)
class ExudynOptions:
    """Settings of the Exudyn engine beyond the scenario (``simulate(..., engine="exudyn", **options)``).

    Parameters
    ----------
    tolerance : float or None
        Absolute tolerance of the solver's step-size control (default the scenario's ``rtol``).
    max_step : float
        Largest step.
    closest_points : {"auto", "stage", "step"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following` (the same default).
    head_loads : {"auto", "python", "symbolic"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following`.
    solver : {"DOPRI5", "ODE23"}
        See :func:`integrate`.
    max_steps_per_interval : int
        See :func:`integrate`.
    """

    tolerance: float | None = None
    max_step: float = 0.05
    closest_points: str = "auto"
    head_loads: str = "auto"
    solver: str = "DOPRI5"
    max_steps_per_interval: int = 20_000

    def __post_init__(self):
        from .loads import CLOSEST_POINTS, HEAD_LOADS
        if self.tolerance is not None:
            object.__setattr__(self, "tolerance", positive("tolerance", self.tolerance))
        object.__setattr__(self, "max_step", positive("max_step", self.max_step))
        choice("closest_points", self.closest_points, CLOSEST_POINTS)
        choice("head_loads", self.head_loads, HEAD_LOADS)
        choice("solver", self.solver, ADAPTIVE_SOLVERS)
        integer("max_steps_per_interval", self.max_steps_per_interval, 1)


def chain_pre_step(mbs, first: Callable) -> Callable | None:
    """Set a pre-step user function that runs ``first(mbs, t)`` and then the one set before (if ``first`` goes on).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    first : callable
        ``first(mbs, t) -> bool``; False stops the solver.

    Returns
    -------
    callable or None
        The previous function (None when there was none).
    """
    previous = mbs.GetPreStepUserFunction(asDict=True)  # 0 when none is set
    previous = previous.get("function") if isinstance(previous, dict) else None

    def _pre_step(mbs_, t):
        if not first(mbs_, t):
            return False
        return previous(mbs_, t) if callable(previous) else True

    mbs.SetPreStepUserFunction(recording_errors(_pre_step))
    return previous


class StepBudget:
    """A pre-step user function that stops a solver whose step size has collapsed; chains the one already set.

    It counts the steps of an output interval and raises a SolverError (which
    ends ``SolveSteps``) after ``budget`` steps, or at once when the step size
    reached the solver's minimum (Exudyn would warn and go on, beyond its
    tolerance). Raising, not returning False: a solver stuck rejecting its step
    calls the pre-step function at every attempt but ignores a False.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    budget : int
        Steps allowed per output interval.
    solver : exudyn.MainSolverExplicit
    method : str
        Its name, for messages.
    t_end : float
    """

    def __init__(self, mbs, budget: int, solver, method: str, t_end: float):
        self.mbs, self.budget, self.solver, self.method, self.t_end = mbs, budget, solver, method, t_end
        self.steps, self.interval_end, self.message = 0, t_end, None
        self.previous = chain_pre_step(mbs, self._count)

    def _count(self, mbs, t) -> bool:
        self.steps += 1
        it = self.solver.it
        if self.steps > self.budget:
            self.message = (f"Exudyn {self.method} took more than {self.budget} steps in the output interval ending "
                            f"at t = {self.interval_end:.6g} and was stopped at t = {it.currentTime:.6g} (of "
                            f"{self.t_end:.6g}): the step size collapsed to {it.currentStepSize:.3g} (the motion is "
                            f"stiff for an explicit solver, or the tolerance too tight)")
            raise SolverError(self.message)
        if it.automaticStepSize and it.currentStepIndex > 0 and it.currentStepSize <= it.minStepSize * (1 + 1e-9):
            self.message = (f"Exudyn {self.method} reached its minimum step size {it.minStepSize:.3g} at t = "
                            f"{it.currentTime:.6g} (of {self.t_end:.6g}) and was stopped: the motion is too stiff "
                            f"for an explicit solver at this tolerance")
            raise SolverError(self.message)
        return True

    def remove(self) -> None:
        """Put back the pre-step function that was set before."""
        self.mbs.SetPreStepUserFunction(self.previous if callable(self.previous) else 0)


def integrate(mbs, items: FloatBeamItems, t_eval, *, tolerance: float = 1e-10, max_step: float = 0.05,
              progress: Callable[[float], None] | None = None, solver: str = "DOPRI5",
              max_steps_per_interval: int = 20_000) -> np.ndarray:
    """Integrate an assembled ``mbs`` with an adaptive explicit Exudyn solver and sample the body on ``t_eval``.

    Each output interval is integrated by one ``MainSolverExplicit.SolveSteps``
    call (adaptive steps inside), so the samples sit exactly on ``t_eval``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        Assembled, at its initial state at ``t_eval[0] = 0``.
    items : FloatBeamItems
    t_eval : array_like, shape (N,)
        Increasing output times starting at 0.
    tolerance : float
        Absolute tolerance of the step-size control (:func:`simulation_settings`).
    max_step : float
        Largest step.
    progress : callable, optional
        ``progress(t)`` at every output time.
    solver : {"DOPRI5", "ODE23"}
        DOPRI5 (default) or Bogacki-Shampine ODE23. With the feedback, steps
        at loose tolerances are bounded by stability (the closed-loop pole near
        -56), where ODE23 takes about half the evaluations; its accuracy is
        lower, by how much depends on the run (``bench/bench_exudyn.py``).
    max_steps_per_interval : int
        Steps allowed per output interval; more, or a step at the solver's
        minimum step size, stop the run with a SolverError that names the time
        (:class:`StepBudget`).

    Returns
    -------
    ndarray, shape (N, 2 (3 + m))
        ``(zeta, zeta_dot)`` of the body at every output time.
    """
    check_mbs(mbs)
    instance("items", items, FloatBeamItems, "FloatBeamItems of add_float_beam")
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 2 or t_eval[0] != 0.0 or np.any(np.diff(t_eval) <= 0.0):
        raise ParameterError("t_eval must be an increasing 1-D array of at least two times starting at 0")
    method = choice("solver", solver, ADAPTIVE_SOLVERS)
    budget = integer("max_steps_per_interval", max_steps_per_interval, 1)
    settings = simulation_settings(float(t_eval[-1]), tolerance=tolerance, max_step=max_step, solver=method)
    states = np.empty((len(t_eval), 2 * items.body.n_coordinates))
    explicit = exu.MainSolverExplicit()
    guard = StepBudget(mbs, budget, explicit, method, float(t_eval[-1]))
    try:
        explicit.InitializeSolver(mbs, settings)
        states[0] = np.concatenate(items.coordinates(mbs))
        for k, t_next in enumerate(t_eval[1:], start=1):
            _solve_interval(mbs, explicit, settings, guard, float(t_next))
            states[k] = np.concatenate(items.coordinates(mbs))
            if not np.all(np.isfinite(states[k])):
                raise SolverError(f"Exudyn {method}: the state became non-finite by t = {t_next:.6g} "
                                  f"(of {t_eval[-1]:.6g}); the motion diverged")
            if progress is not None:
                progress(float(t_next))
    finally:
        explicit.FinalizeSolver(mbs, settings)
        guard.remove()
    return states


def _solve_interval(mbs, explicit, settings, guard: StepBudget, t_next: float) -> None:
    """One ``SolveSteps`` call up to ``t_next``; every failure as a SolverError naming the time."""
    settings.timeIntegration.endTime = t_next
    explicit.it.endTime = t_next  # the explicit solver keeps its own copy from InitializeSolver
    guard.steps, guard.interval_end = 0, t_next
    USER_FUNCTION_ERRORS.clear()
    try:
        ok = explicit.SolveSteps(mbs, settings)
    except KeyboardInterrupt:
        raise
    except (RuntimeError, ValueError, FloatBeamError) as err:
        if guard.message is not None:    # raised by the step budget inside the solver
            raise SolverError(guard.message) from err
        cause = USER_FUNCTION_ERRORS[0] if USER_FUNCTION_ERRORS else None
        if isinstance(cause, KeyboardInterrupt) or "KeyboardInterrupt" in str(err):
            raise KeyboardInterrupt from err
        if isinstance(cause, SolverError):
            raise cause from err
        what = f"{type(cause).__name__}: {cause}" if cause is not None else str(err)
        raise SolverError(f"Exudyn {guard.method} failed at t = {mbs.systemData.GetTime():.6g} "
                          f"(of {guard.t_end:.6g}) in a user function: {what}") from (cause or err)
    if not ok or mbs.systemData.GetTime() < t_next - 1e-9 * (1 + t_next):
        raise SolverError(f"Exudyn {guard.method} failed at t = {mbs.systemData.GetTime():.6g} (of "
                          f"{guard.t_end:.6g}): {explicit.GetErrorString() or 'non-finite state or stopped'}")

