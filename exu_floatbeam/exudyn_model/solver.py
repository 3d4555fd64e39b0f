"""Driving Exudyn's solvers for the floating beam: settings, integration, step budget.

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

import exudyn as exu
import numpy as np

from .._validate import choice, instance, integer, positive
from ..errors import FloatBeamError, ParameterError, SolverError
from .body import FloatBeamItems, check_mbs
from .held_loads import MAX_REPEATS
from .options import (
    ADAPTIVE_SOLVERS,
    DEFAULT_IMPLICIT_STEP,
    DEFAULT_TOLERANCE,
    FIXED_STEP_SOLVERS,
    IMPLICIT_SOLVERS,
    NEWTON_FLOOR,
    NEWTON_INCREMENT_TOLERANCE,
)
from .spatial_body import SpatialFloatBeamItems
from .symbolic_head import TargetPiece
from .user_functions import USER_FUNCTION_ERRORS, chain_post_newton, chain_post_step, chain_pre_step, recording_errors


def simulation_settings(end_time: float, *, tolerance: float = 1e-10, max_step: float = 0.05,
                        solver: str = "DOPRI5", held: bool = False):
    """Exudyn settings that write nothing to disk, for an explicit or the implicit solver.

    Parameters
    ----------
    end_time : float
    tolerance : float
        Absolute tolerance of the step-size control (DOPRI5, ODE23); the relative one is 0 (module docstring).
    max_step : float
        Largest step; for "RK67" and "GeneralizedAlpha" the (fixed) step.
    solver : {"DOPRI5", "ODE23", "RK67", "GeneralizedAlpha"}
        "GeneralizedAlpha": spectral radius 0.9, modified Newton until its increment of the coordinates is below
        1e-9 at the step 0.01, times ``(h / 0.01) ** 2`` at another (Exudyn's ``residualMode`` 1; Newton's error
        then 1/200-1/1000 of the step 0.01's; the residual reduced 1e-8-fold instead left up to 1/7 of it and took
        20-30 % more iterations), the step halved where
        Newton fails, down to a thousandth of it, and the discontinuous iteration the held loads' check uses.
    held : bool
        The loads are held (:mod:`~exu_floatbeam.exudyn_model.held_loads`): no Python load whose Jacobian Exudyn
        must differentiate (else the loads' Jacobian by numerical differentiation, positions and velocities).

    Returns
    -------
    exudyn.SimulationSettings
    """
    choice("solver", solver, ADAPTIVE_SOLVERS + FIXED_STEP_SOLVERS + IMPLICIT_SOLVERS)
    end_time, max_step = positive("end_time", end_time), positive("max_step", max_step)
    tolerance = positive("tolerance", tolerance) if solver in ADAPTIVE_SOLVERS else tolerance
    return _settings(end_time, tolerance, max_step, solver, bool(held))


def _settings(end_time: float, tolerance: float, max_step: float, solver: str, held: bool = False,
              newton: tuple[float, float] = (NEWTON_INCREMENT_TOLERANCE, NEWTON_INCREMENT_TOLERANCE)):
    """:func:`simulation_settings` of checked arguments."""
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = max_step
    ti = s.timeIntegration
    ti.verboseMode = 0
    ti.verboseModeFile = 0
    ti.endTime = end_time
    ti.numberOfSteps = max(1, int(np.ceil(end_time / max_step - 1e-9)))
    ti.solverType = getattr(exu.DynamicSolverType, solver)
    ti.automaticStepSize = solver in ADAPTIVE_SOLVERS
    if solver in ADAPTIVE_SOLVERS:
        ti.absoluteTolerance = tolerance
        ti.relativeTolerance = 0.0
        ti.minimumStepSize = 1e-12  # stiff variants (section feedback) need steps ~1e-4 and below
    if solver not in IMPLICIT_SOLVERS:  # the accelerations at a step's end are its next step's first stage anyway
        ti.explicit.computeEndOfStepAccelerations = False
    if solver in IMPLICIT_SOLVERS:
        ti.generalizedAlpha.spectralRadius = 0.9
        ti.adaptiveStep = True
        ti.minimumStepSize = 1e-3 * max_step
        ti.computeLoadsJacobian = 0 if held else 2     # Python loads that read the state: numerically
        ti.newton.residualMode = 1                      # converged by the increment of the coordinates
        ti.newton.relativeTolerance, ti.newton.absoluteTolerance = _newton_at_step(newton, max_step)
        ti.discontinuous.maxIterations = MAX_REPEATS + 1
        ti.discontinuous.iterationTolerance = 1.0
        ti.discontinuous.ignoreMaxIterations = True
    return s


def _newton_at_step(newton: tuple[float, float], step: float) -> tuple[float, ...]:
    """Newton's tolerances on the coordinates' increment (given for the step 0.01) at ``step``: scaled by
    ``(step / 0.01) ** 2``, which keeps the accelerations' error the same (an increment dq moves them by
    dq / (beta h^2)): at h = 1e-4 the unscaled 1e-9 left 1.5e-4 in the head, 1e-13 leaves 3e-8; not below
    ``NEWTON_FLOOR`` (round-off) unless given below it."""
    scale = (step / DEFAULT_IMPLICIT_STEP) ** 2
    return tuple(max(min(tolerance, NEWTON_FLOOR), tolerance * scale) for tolerance in newton)


class StepBudget:
    """A pre-step user function that stops a solver whose step size has collapsed; chains the one already set.

    It counts the steps of an output interval and raises a SolverError (which
    ends ``SolveSteps``) after ``budget`` steps, or at once when the step size
    reached the solver's minimum (Exudyn's explicit solvers would warn and go
    on, beyond their tolerance; the implicit one halves its step where Newton
    fails). Raising, not returning False: a solver stuck rejecting its step
    calls the pre-step function at every attempt but ignores a False.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    budget : int
        Steps allowed per output interval.
    solver : exudyn.MainSolverExplicit or exudyn.MainSolverImplicitSecondOrder
    method : str
        Its name, for messages.
    t_end : float
    post_newton : bool
        Count in the post-Newton user function instead (the held loads' one Python call per step: the
        count joins it instead of adding a pre-step call).
    post_step : bool
        Count in the post-step user function instead (joining a C++-side hold's refresh: one call per step). It
        sees accepted steps only; a solver rejecting step after step reaches its minimum step size, where it
        accepts them, and is stopped there.
    """

    def __init__(self, mbs, budget: int, solver, method: str, t_end: float, post_newton: bool = False,
                 post_step: bool = False):
        self.mbs, self.budget, self.solver, self.method, self.t_end = mbs, budget, solver, method, t_end
        self.steps, self.interval_end, self.message = 0, t_end, None
        self.step_size = None        # the last step not shortened to end an interval
        self.implicit = method in IMPLICIT_SOLVERS
        self.post_newton, self.post_step = post_newton, post_step and not post_newton
        if post_newton:
            self.previous = chain_post_newton(mbs, self._count_post_newton)
        elif self.post_step:
            self.previous = chain_post_step(mbs, self._count)
        else:
            self.previous = chain_pre_step(mbs, self._count)

    def _count_post_newton(self, mbs, t) -> list:
        self._count(mbs, t)
        return [0.0, -1.0]

    def begin_interval(self) -> None:
        """Before a ``SolveSteps`` call: what stays constant during it (read once, not at every step)."""
        it = self.solver.it
        self._it = it
        self._end = it.endTime
        self._min_step = it.minStepSize * (1 + 1e-9)
        self._adaptive = it.automaticStepSize or (self.implicit and it.adaptiveStep)

    def _count(self, mbs, t) -> bool:
        self.steps += 1
        it = self._it
        step = it.currentStepSize
        if t < self._end - 1e-12 * (1.0 + self._end):
            self.step_size = step
        if self.steps > self.budget:
            self.message = (f"Exudyn {self.method} took more than {self.budget} steps in the output interval ending "
                            f"at t = {self.interval_end:.6g} and was stopped at t = {it.currentTime:.6g} (of "
                            f"{self.t_end:.6g}): the step size collapsed to {step:.3g} (the motion is "
                            f"stiff for an explicit solver, or the tolerance too tight)")
            raise SolverError(self.message)
        # a step the solver shortened to end the interval is not a collapse: after ~10^4 fixed steps the times'
        # round-off leaves a last step of ~1e-10 (seen at t = 238 of the paper run at h = 0.01)
        step_end = t if self.post_newton or self.post_step else t + step
        ends_interval = step_end >= self._end - 1e-9 * (1.0 + abs(self._end))
        if self._adaptive and step <= self._min_step and it.currentStepIndex > 0 and not ends_interval:
            why = ("Newton did not converge at larger steps" if self.implicit else
                   "the motion is too stiff for an explicit solver at this tolerance")
            self.message = (f"Exudyn {self.method} reached its minimum step size {it.minStepSize:.3g} at t = "
                            f"{it.currentTime:.6g} (of {self.t_end:.6g}) and was stopped: {why}")
            raise SolverError(self.message)
        return True

    def remove(self) -> None:
        """Put back the pre-step (post-Newton) function that was set before."""
        if self.post_newton:
            previous = recording_errors(self.previous, "post-Newton") if callable(self.previous) else 0
            self.mbs.SetPostNewtonUserFunction(previous)
        elif self.post_step:
            previous = recording_errors(self.previous, "post-step") if callable(self.previous) else 0
            self.mbs.SetPostStepUserFunction(previous)
        else:
            previous = recording_errors(self.previous, "pre-step") if callable(self.previous) else 0
            self.mbs.SetPreStepUserFunction(previous)


def _stop_times(t_eval: np.ndarray, breakpoints) -> np.ndarray:
    """The output times with the breakpoints inside (0, t_end) added (where the integration is split)."""
    inside = [float(b) for b in breakpoints if t_eval[0] < b < t_eval[-1]]
    stops = np.union1d(t_eval[1:], inside)
    keep = np.concatenate([[True], np.diff(stops) > 1e-12 * (1.0 + stops[1:])])
    return stops[keep]


def integrate(mbs, items: FloatBeamItems, t_eval, *, tolerance: float = DEFAULT_TOLERANCE, max_step: float = 0.05,
              progress: Callable[[float], None] | None = None, solver: str = "DOPRI5",
              max_steps_per_interval: int = 20_000, breakpoints=(), implicit_step: float = DEFAULT_IMPLICIT_STEP,
              watch=()) -> np.ndarray:
    """Integrate an assembled ``mbs`` with an Exudyn solver and sample the body on ``t_eval``.

    Each output interval is integrated by ``SolveSteps`` calls that end at its
    end, and at the ``breakpoints`` inside it (where the loads are not smooth,
    e.g. the target passing a curvature jump of the substrate: the adaptive
    solver then does not step across them), so the samples sit exactly on ``t_eval``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        Assembled, at its initial state at ``t_eval[0] = 0``.
    items : FloatBeamItems or SpatialFloatBeamItems
    t_eval : array_like, shape (N,)
        Increasing output times starting at 0.
    tolerance : float
        Absolute tolerance of the explicit solvers' step-size control (:func:`simulation_settings`).
    max_step : float
        Largest step of the explicit solvers.
    progress : callable, optional
        ``progress(t)`` at every output time.
    solver : {"DOPRI5", "ODE23", "GeneralizedAlpha"}
        DOPRI5 (default) or Bogacki-Shampine ODE23: adaptive explicit; with the
        feedback their steps at loose tolerances are bounded by stability
        (DOPRI5's by the undamped elastic mode, its stability interval on the
        imaginary axis being short; ODE23's by the closed-loop pole near -56),
        where ODE23 takes about half the evaluations at a lower accuracy. "GeneralizedAlpha": implicit, second
        order, at the fixed ``implicit_step`` (for the stiff section head
        feedback, whose pole near -1e4 bounds explicit steps to ~3e-4).
    max_steps_per_interval : int
        Steps allowed per output interval; more, or a step at the solver's
        minimum step size, stop the run with a SolverError that names the time
        (:class:`StepBudget`).
    breakpoints : array_like
        Times inside (0, t_end) where a ``SolveSteps`` call ends.
    implicit_step : float
        The step of "GeneralizedAlpha".
    watch : iterable
        Objects with ``check(t)`` (e.g. a ``ShapeHold``), called after each interval; they raise on failure. Those
        that also have ``begin_interval(t_start, t_end)`` (e.g. a ``TargetPiece``) are told each ``SolveSteps``
        call's span before it (``PathFollowingItems.watchers`` lists what the path following needs).

    Returns
    -------
    ndarray, shape (N, 2 (3 + m)) or (N, 2 (6 + m))
        ``(zeta, zeta_dot)`` of the body at every output time (of a spatial body its coordinates ``(d, rotation
        vector, q)`` and velocities ``(v, omega, q_dot)``).

    Notes
    -----
    A body whose loads are held (``add_path_following(..., loads="held")``) needs ``solver="GeneralizedAlpha"``:
    the hold is refreshed in its post-Newton step.
    """
    check_mbs(mbs)
    instance("items", items, (FloatBeamItems, SpatialFloatBeamItems),
             "FloatBeamItems of add_float_beam or SpatialFloatBeamItems of add_spatial_float_beam")
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 2 or t_eval[0] != 0.0 or np.any(np.diff(t_eval) <= 0.0):
        raise ParameterError("t_eval must be an increasing 1-D array of at least two times starting at 0")
    method = choice("solver", solver, ADAPTIVE_SOLVERS + IMPLICIT_SOLVERS)
    budget = integer("max_steps_per_interval", max_steps_per_interval, 1)
    implicit = method in IMPLICIT_SOLVERS
    step = positive("implicit_step", implicit_step) if implicit else positive("max_step", max_step)
    tolerance = tolerance if implicit else positive("tolerance", tolerance)
    if items.forces.held is not None and not implicit:
        raise ParameterError(f"the body's loads are held (loads='held'): they need solver='GeneralizedAlpha', whose "
                             f"post-Newton step refreshes them, got solver={method!r}")
    return integrate_trusted(mbs, items, t_eval, tolerance, step, method, budget, progress=progress,
                             breakpoints=breakpoints, watch=watch, held=items.forces.held)


def integrate_trusted(mbs, items: FloatBeamItems, t_eval: np.ndarray, tolerance: float, step: float, method: str,
                      budget: int, *, progress: Callable[[float], None] | None = None, breakpoints=(),
                      watch=(), held=None, newton: tuple[float, float] | None = None) -> np.ndarray:
    """:func:`integrate` that trusts its arguments (the engine's own path, from a Scenario and its checked options).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    t_eval : ndarray, shape (N,)
    tolerance : float
    step : float
        ``max_step`` of the explicit solvers, ``implicit_step`` of the implicit one.
    method : str
        The solver.
    budget : int
        ``max_steps_per_interval``.
    progress, breakpoints, watch
        As for :func:`integrate`.
    held : HeldLoads, optional
        The body's held loads (the implicit solver): the hold of each interval's first step is set before it.
    newton : (float, float), optional
        The implicit solver's relative and absolute Newton tolerances on the increment of the coordinates at the
        step 0.01, scaled to ``step`` (:meth:`ExudynOptions.newton_tolerances`; default 1e-9, 1e-9).

    Returns
    -------
    ndarray, shape (N, 2 (3 + m))
        The solver stays in ``mbs.sys["dynamicSolver"]`` (its ``it`` counters), as ``SolveDynamic`` keeps it.
    """
    implicit = method in IMPLICIT_SOLVERS
    newton = (NEWTON_INCREMENT_TOLERANCE, NEWTON_INCREMENT_TOLERANCE) if newton is None else newton
    settings = _settings(float(t_eval[-1]), tolerance, step, method, held is not None, newton)
    states = np.empty((len(t_eval), 2 * items.body.n_coordinates))
    engine = exu.MainSolverImplicitSecondOrder() if implicit else exu.MainSolverExplicit()
    # the count joins the step's one Python call where there is one: the held loads' post-Newton function, or the
    # post-step refresh of a C++-side hold (watch; a TargetPiece only sets data before each call)
    guard = StepBudget(mbs, budget, engine, method, float(t_eval[-1]), post_newton=held is not None,
                       post_step=any(not isinstance(w, TargetPiece) for w in watch))
    mbs.sys["dynamicSolver"] = engine          # as SolveDynamic keeps it: its counters stay readable after the run
    outputs = {float(t): k for k, t in enumerate(t_eval)}
    try:
        engine.InitializeSolver(mbs, settings)
        states[0] = np.concatenate(items.coordinates(mbs))
        guard.steps = 0
        t_prev, starts = float(t_eval[0]), [w for w in watch if hasattr(w, "begin_interval")]
        for t_next in _stop_times(t_eval, breakpoints):
            t_next = float(t_next)
            if held is not None:
                held.start_interval(engine, step, t_next)
            for watcher in starts:
                watcher.begin_interval(t_prev, t_next)
            _solve_interval(mbs, engine, settings, guard, t_next)
            for watcher in watch:
                watcher.check(t_next)
            t_prev = t_next
            if t_next not in outputs:
                continue
            k, guard.steps = outputs[t_next], 0
            states[k] = np.concatenate(items.coordinates(mbs))
            if not np.all(np.isfinite(states[k])):
                raise SolverError(f"Exudyn {method}: the state became non-finite by t = {t_next:.6g} "
                                  f"(of {t_eval[-1]:.6g}); the motion diverged")
            if progress is not None:
                progress(t_next)
    finally:
        engine.FinalizeSolver(mbs, settings)
        guard.remove()
    return states


def _solve_interval(mbs, engine, settings, guard: StepBudget, t_next: float) -> None:
    """One ``SolveSteps`` call up to ``t_next``; every failure as a SolverError naming the time."""
    settings.timeIntegration.endTime = t_next
    engine.it.endTime = t_next  # the solver keeps its own copy from InitializeSolver
    guard.interval_end = max(guard.interval_end, t_next) if guard.steps else t_next
    if engine.it.automaticStepSize and guard.step_size is not None:
        engine.it.initialStepSize = guard.step_size     # go on at the last step size (Exudyn restarts at max_step)
    guard.begin_interval()
    USER_FUNCTION_ERRORS.clear()
    try:
        ok = engine.SolveSteps(mbs, settings)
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
                          f"{guard.t_end:.6g}): {engine.GetErrorString() or 'non-finite state or stopped'}")
