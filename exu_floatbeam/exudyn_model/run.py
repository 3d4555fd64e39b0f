"""A Scenario in Exudyn: :func:`build_system` and :func:`simulate` (``engine="exudyn"``).

The engine never imports the standalone solver: the output grid and the
target timing come from the Scenario, the body and the feedback from the
model layer, the result assembly from :meth:`Solution.from_coordinates`.
With the implicit solver the loads are held (:mod:`~exu_floatbeam.exudyn_model.held_loads`) and the step follows
the accuracy asked (:mod:`~exu_floatbeam.exudyn_model.accuracy`, :class:`ExudynOptions`).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import exudyn as exu
import numpy as np

from .._validate import instance
from ..discretization import build_body, contact_step_hint, feedback_loads, load_outputs, scenario_loads
from ..errors import ParameterError, SolverError
from ..results import RunInfo, Solution, package_versions
from ..scenario import Scenario
from .accuracy import fitted_step, richardson
from .body import FloatBeamItems, add_body_trusted
from .environment import add_load_trusted
from .feedback import PathFollowingItems, add_feedback_trusted, add_held_feedback
from .held_loads import HeldLoads, held_loads_of
from .options import DEFAULT_IMPLICIT_STEP, IMPLICIT_SOLVERS, ExudynOptions
from .solver import integrate_trusted
from .supported import check_scenario


@dataclass(frozen=True, eq=False)
class ExudynSystem:
    """The Exudyn system of one scenario (:func:`build_system`); keep it alive while ``mbs`` is used.

    Attributes
    ----------
    container : exudyn.SystemContainer
    mbs : exudyn.MainSystem
        Assembled.
    items : FloatBeamItems
    following : PathFollowingItems or None
        None when built with ``path_following=False``.
    scenario : Scenario
    options : ExudynOptions
    loads : tuple
        What :func:`~exu_floatbeam.exudyn_model.add_body_load` returned for each of the scenario's loads
        (gravity, contact, plane friction, modal damping).
    method : str
        The solver the system is built for.
    held : HeldLoads or None
        The held loads (``loads="held"``, the implicit solver's default).
    """

    container: object
    mbs: object
    items: FloatBeamItems
    following: PathFollowingItems | None
    scenario: Scenario
    options: ExudynOptions
    loads: tuple = ()
    method: str = "DOPRI5"
    held: HeldLoads | None = None

    def load_outputs(self, zeta, zeta_dot) -> dict:
        """The loads' outputs (contact forces on the facets Exudyn sees, friction) at output states.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)

        Returns
        -------
        dict of str to ndarray
        """
        reporters = [getattr(item, "law", None) or getattr(item, "load", None) for item in self.loads]
        return load_outputs([r for r in reporters if r is not None], zeta, zeta_dot)


def _solver_facts(scenario: Scenario) -> dict:
    """What of ``scenario`` chooses the Exudyn solver besides its head feedback (ExudynOptions.solver_for)."""
    return dict(contact=scenario.contact is not None, mean_axis=scenario.orientation_target.name == "mean_axis")


def build_system(scenario: Scenario, options: ExudynOptions | None = None, *, path_following: bool = True,
                 **kwargs) -> ExudynSystem:
    """The floating beam of ``scenario`` with its path following in a new, assembled Exudyn system.

    Parameters
    ----------
    scenario : Scenario
        ``deformation="dynamic"`` (the FFRF object carries the modal inertia).
    options : ExudynOptions, optional
    path_following : bool
        False: the body alone, at the scenario's start (e.g. to measure what the feedback costs).
    **kwargs
        Fields of :class:`ExudynOptions` (instead of ``options``).

    Returns
    -------
    ExudynSystem
    """
    instance("scenario", scenario, Scenario)
    options = _options(options, kwargs)
    check_scenario(scenario)
    method = options.solver_for(scenario.head_feedback, **_solver_facts(scenario))
    mode = options.loads_for(method)
    body = build_body(scenario)
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    head, angle = scenario.initial_placement()
    q0 = np.zeros(body.n_elastic)
    items = add_body_trusted(mbs, body, scenario.elastic.bind(body), head, angle, scenario.initial_velocity, 0.0, q0,
                             q0, None)
    held = held_loads_of(mbs, items, options.check_tolerance) if mode == "held" else None
    following = None
    if path_following and scenario.path_following:
        feedback = feedback_loads(scenario, body)
        if held is not None:
            following = add_held_feedback(mbs, items, feedback, options.check_tolerance)
        else:
            closest, how = ("stage", "python") if mode == "per_iteration" else (options.closest_points,
                                                                                 options.head_loads)
            following = add_feedback_trusted(mbs, items, feedback, closest, how, options.hold_tolerance)
    contact = options.contact_for(mode)
    added = tuple(add_load_trusted(mbs, items, load, contact) for load in scenario_loads(scenario, body))
    if held is not None and held.per_iteration:
        warnings.warn(f"Exudyn engine: {', '.join(held.per_iteration)} stay Python at every Newton iteration (no "
                      f"compiled Jacobian to hold them with); the package's own loads are held", stacklevel=3)
    mbs.Assemble()
    return ExudynSystem(container=container, mbs=mbs, items=items, following=following, scenario=scenario,
                        options=options, loads=added, method=method, held=held)


def _options(options: ExudynOptions | None, kwargs: dict) -> ExudynOptions:
    if options is not None and kwargs:
        raise ParameterError(f"give options= or keyword settings, not both (got {', '.join(sorted(kwargs))})")
    if options is not None:
        return instance("options", options, ExudynOptions)
    fields = set(ExudynOptions.__dataclass_fields__)
    unknown = sorted(set(kwargs) - fields)
    if unknown:
        raise ParameterError(f"engine 'exudyn' has no option {', '.join(unknown)}; expected some of "
                             f"{', '.join(sorted(fields))}")
    return ExudynOptions(**kwargs)


@dataclass
class _Run:
    system: ExudynSystem
    states: np.ndarray
    wall: float


def _run_once(scenario: Scenario, options: ExudynOptions, step: float, progress, newton=None) -> _Run:
    """Build the scenario's system and integrate it once (``step``: the explicit solvers' largest, the implicit
    solver's fixed step; ``newton``: its Newton tolerances)."""
    system = build_system(scenario, options)
    following, method = system.following, system.method
    watch = following.watchers if following is not None else ()
    tolerance = 0.0 if method in IMPLICIT_SOLVERS else options.explicit_tolerance(scenario)
    start = time.perf_counter()
    try:
        states = integrate_trusted(system.mbs, system.items, scenario.output_times(), tolerance, step, method,
                                   options.max_steps_per_interval, progress=progress,
                                   breakpoints=scenario.breakpoint_times(), watch=watch,
                                   held=system.held, newton=newton)
    except SolverError as err:
        hint = contact_step_hint(scenario)
        if not hint:
            raise
        raise SolverError(f"{err}{hint}") from err
    return _Run(system=system, states=states, wall=time.perf_counter() - start)


def _newton_counts(system: ExudynSystem) -> dict:
    it = system.mbs.sys["dynamicSolver"].it
    return {"newton_iterations": int(it.newtonStepsCount), "newton_jacobians": int(it.newtonJacobiCount)}


def simulate(scenario: Scenario, *, progress: Callable[[float], None] | None = None,
             options: ExudynOptions | None = None, **kwargs) -> Solution:
    """Run ``scenario`` with Exudyn (``engine="exudyn"`` of :func:`exu_floatbeam.simulate`).

    Each output interval is integrated up to its end (and split at the times the
    target passes a curvature jump, ``Scenario.breakpoint_times``), so the
    outputs sit exactly on the scenario's time grid. The solver: adaptive
    explicit DOPRI5, or the implicit generalized-alpha for a stiff head
    feedback (``ExudynOptions.solver="auto"``), with the loads held and the step chosen by the accuracy asked
    (:class:`ExudynOptions`): the run's ``info.details`` reports the steps, the estimated error and the hold.

    Parameters
    ----------
    scenario : Scenario
        ``deformation="dynamic"``.
    progress : callable, optional
        Called as ``progress(t)`` at every output time (of every run, when the step is halved).
    options : ExudynOptions, optional
    **kwargs
        Fields of :class:`ExudynOptions` (``tolerance``, ``max_step``, ``closest_points``, ``head_loads``,
        ``solver``, ``loads``, ``implicit_step``, ``accuracy``, ``hold_tolerance``, ``check_tolerance``,
        ``max_steps_per_interval``) instead of ``options``.

    Returns
    -------
    Solution
    """
    instance("scenario", scenario, Scenario)
    opts = _options(options, kwargs)
    method = opts.solver_for(scenario.head_feedback, **_solver_facts(scenario))
    t_eval = scenario.output_times()
    details: dict = {}
    if method not in IMPLICIT_SOLVERS:
        last = _run_once(scenario, opts, opts.max_step, progress)
        states, wall = last.states, last.wall
        details["max_step"] = opts.max_step
    else:
        accuracy = opts.implicit_accuracy(scenario)
        newton = opts.newton_tolerances(accuracy)
        output_step = float(t_eval[1] - t_eval[0])
        runs: list = []

        def _run(step):
            runs.append(_run_once(scenario, opts, step, progress, newton))
            return runs[-1].states

        if accuracy is None:
            step = opts.implicit_step or fitted_step(DEFAULT_IMPLICIT_STEP, output_step)
            states = _run(step)
            details.update(implicit_step=step, accuracy_estimate=None)
        else:
            extrapolation = richardson(_run, accuracy, output_step)
            states = extrapolation.states
            details.update(extrapolation.details())
        last, wall = runs[-1], sum(r.wall for r in runs)
        details.update(newton_tolerances=list(newton), **_newton_counts(last.system))
    return _solution(scenario, last.system, method, states, wall, details)


def _solution(scenario: Scenario, system: ExudynSystem, method: str, states: np.ndarray, wall: float,
              details: dict) -> Solution:
    following, opts = system.following, system.options
    details.update(loads="held" if system.held is not None else opts.loads_for(method),
                   head_loads=following.head_loads if following else None,
                   closest_points=following.closest_points if following else None)
    hold = following.hold if following is not None else None
    if hold is not None:
        details.update(hold_tolerance=opts.hold_tolerance, hold_refreshes=hold.refreshes,
                       hold_max_error=hold.max_error)
    if system.held is not None:
        details.update(system.held.details())
    implicit = method in IMPLICIT_SOLVERS
    info = RunInfo(engine="exudyn", deformation=scenario.deformation.name, method=method, rtol=0.0,
                   atol=0.0 if implicit else opts.explicit_tolerance(scenario), wall_time=wall,
                   versions=package_versions(), details=details)
    nc = system.items.body.n_coordinates
    zeta, zeta_dot = states[:, :nc], states[:, nc:]
    return Solution.from_coordinates(scenario, scenario.output_times(), zeta, zeta_dot, info,
                                     outputs=system.load_outputs(zeta, zeta_dot))
