"""A Scenario in Exudyn: :func:`build_system` and :func:`simulate` (``engine="exudyn"``).

The engine never imports the standalone solver: the output grid and the
target timing come from the Scenario, the body and the feedback from the
model layer, the result assembly from :meth:`Solution.from_coordinates`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import exudyn as exu
import numpy as np

from .._validate import instance
from ..discretization import build_body, contact_step_hint, feedback_loads, load_outputs, scenario_loads
from ..errors import ParameterError, SolverError
from ..results import RunInfo, Solution, package_versions
from ..scenario import Scenario
from .body import FloatBeamItems, add_body_trusted
from .environment import add_load_trusted
from .feedback import PathFollowingItems, add_feedback_trusted
from .options import IMPLICIT_SOLVERS, ExudynOptions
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
    """

    container: object
    mbs: object
    items: FloatBeamItems
    following: PathFollowingItems | None
    scenario: Scenario
    options: ExudynOptions
    loads: tuple = ()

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
    body = build_body(scenario)
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    head, angle = scenario.initial_placement()
    q0 = np.zeros(body.n_elastic)
    items = add_body_trusted(mbs, body, scenario.elastic.bind(body), head, angle, scenario.initial_velocity, 0.0, q0,
                             q0, None)
    following = None
    if path_following and scenario.path_following:
        following = add_feedback_trusted(mbs, items, feedback_loads(scenario, body), options.closest_points,
                                         options.head_loads, options.hold_tolerance)
    added = tuple(add_load_trusted(mbs, items, load) for load in scenario_loads(scenario, body))
    mbs.Assemble()
    return ExudynSystem(container=container, mbs=mbs, items=items, following=following, scenario=scenario,
                        options=options, loads=added)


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


def simulate(scenario: Scenario, *, progress: Callable[[float], None] | None = None,
             options: ExudynOptions | None = None, **kwargs) -> Solution:
    """Run ``scenario`` with Exudyn (``engine="exudyn"`` of :func:`exu_floatbeam.simulate`).

    Each output interval is integrated up to its end (and split at the times the
    target passes a curvature jump, ``Scenario.breakpoint_times``), so the
    outputs sit exactly on the scenario's time grid. The solver: adaptive
    explicit DOPRI5, or the implicit generalized-alpha for a stiff head
    feedback (``ExudynOptions.solver="auto"``).

    Parameters
    ----------
    scenario : Scenario
        ``deformation="dynamic"``.
    progress : callable, optional
        Called as ``progress(t)`` at every output time.
    options : ExudynOptions, optional
    **kwargs
        Fields of :class:`ExudynOptions` (``tolerance``, ``max_step``, ``closest_points``, ``head_loads``,
        ``solver``, ``implicit_step``, ``hold_tolerance``, ``max_steps_per_interval``) instead of ``options``.

    Returns
    -------
    Solution
    """
    system = build_system(scenario, options, **kwargs)
    opts, following = system.options, system.following
    method = opts.solver_for(scenario.head_feedback)
    t_eval = scenario.output_times()
    hold = following.hold if following is not None else None
    start = time.perf_counter()
    try:
        step = opts.implicit_step if method in IMPLICIT_SOLVERS else opts.max_step
        states = integrate_trusted(system.mbs, system.items, t_eval, opts.tolerance, step, method,
                                   opts.max_steps_per_interval, progress=progress,
                                   breakpoints=scenario.breakpoint_times(), watch=() if hold is None else (hold,))
    except SolverError as err:
        hint = contact_step_hint(scenario)
        if not hint:
            raise
        raise SolverError(f"{err}{hint}") from err
    wall = time.perf_counter() - start
    nc = system.items.body.n_coordinates
    details = {"max_step": opts.max_step, "head_loads": following.head_loads if following else None,
               "closest_points": following.closest_points if following else None}
    if method in IMPLICIT_SOLVERS:
        details["implicit_step"] = opts.implicit_step
    if hold is not None:
        details.update(hold_tolerance=opts.hold_tolerance, hold_refreshes=hold.refreshes,
                       hold_max_error=hold.max_error)
    info = RunInfo(engine="exudyn", deformation=scenario.deformation.name, method=method, rtol=0.0,
                   atol=0.0 if method in IMPLICIT_SOLVERS else opts.tolerance, wall_time=wall,
                   versions=package_versions(), details=details)
    zeta, zeta_dot = states[:, :nc], states[:, nc:]
    return Solution.from_coordinates(scenario, t_eval, zeta, zeta_dot, info,
                                     outputs=system.load_outputs(zeta, zeta_dot))
