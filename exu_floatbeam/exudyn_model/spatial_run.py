"""A SpatialScenario in Exudyn: :func:`build_spatial_system` and :func:`simulate_spatial` (``engine="exudyn"``).

The body of :mod:`~exu_floatbeam.exudyn_model.spatial_body` with the feedback of
:mod:`~exu_floatbeam.exudyn_model.spatial_feedback`, integrated on the scenario's output times by the planar
engine's driver (:func:`~exu_floatbeam.exudyn_model.solver.integrate_trusted`: one ``SolveSteps`` per output
interval, the step budget, the errors). Solver "auto": DOPRI5 for the frame head, generalized-alpha for the
stiff section head (as in the planar engine). The options that choose how the planar feedback is held on the
C++ side (``closest_points``, ``head_loads``, ``hold_tolerance``) have no spatial form and must stay at their
defaults.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass

import exudyn as exu
import numpy as np

from .._validate import instance
from ..errors import ParameterError
from ..model.rotations import rotation_vector_to_quaternion
from ..model.spatial_elastic import bind_spatial_elastic
from ..results import RunInfo, package_versions
from ..spatial_discretization import build_spatial_body, spatial_feedback_loads
from ..spatial_results import SpatialSolution
from ..spatial_scenario import SpatialScenario
from ..variant_choices import OFF_ON
from .accuracy import fitted_step
from .options import DEFAULT_IMPLICIT_STEP, IMPLICIT_SOLVERS, ExudynOptions
from .solver import integrate_trusted
from .spatial_body import SpatialFloatBeamItems, add_spatial_body_trusted
from .spatial_feedback import SpatialPathFollowingItems, add_spatial_feedback_trusted

SPATIAL_SUPPORTED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": ("dynamic",),
    "head_feedback": ("frame", "section"),
    "shape_feedback": ("modal", "nodal"),
    "basis": ("free_free", "curvature", "attachment", "krylov"),
    "elastic": ("linear", "exact_strain"),
    "path_following": OFF_ON,
}
"""The choices of each SpatialScenario field the Exudyn engine builds."""

_PLANAR_ONLY = ("closest_points", "head_loads", "hold_tolerance")


@dataclass(frozen=True, eq=False)
class SpatialExudynSystem:
    """The Exudyn system of one spatial scenario (:func:`build_spatial_system`); keep it alive while mbs is used.

    Attributes
    ----------
    container : exudyn.SystemContainer
    mbs : exudyn.MainSystem
        Assembled.
    items : SpatialFloatBeamItems
    following : SpatialPathFollowingItems or None
    scenario : SpatialScenario
    options : ExudynOptions
    """

    container: object
    mbs: object
    items: SpatialFloatBeamItems
    following: SpatialPathFollowingItems | None
    scenario: SpatialScenario
    options: ExudynOptions


def _check(scenario: SpatialScenario, options: ExudynOptions) -> None:
    for name, choice in scenario.variant_choices().items():
        if choice not in SPATIAL_SUPPORTED_VARIANTS[name]:
            raise ParameterError(f"engine 'exudyn' builds the spatial {name} in {SPATIAL_SUPPORTED_VARIANTS[name]}, "
                                 f"got {choice!r}")
    defaults = ExudynOptions()
    changed = [n for n in _PLANAR_ONLY if getattr(options, n) != getattr(defaults, n)]
    if changed:
        raise ParameterError(f"the Exudyn options {', '.join(changed)} choose how the planar feedback is held in "
                             f"C++; the spatial feedback has no such forms: leave them at their defaults")


def build_spatial_system(scenario: SpatialScenario, options: ExudynOptions | None = None) -> SpatialExudynSystem:
    """The spatial floating beam of ``scenario`` with its feedback in a new, assembled Exudyn system.

    Parameters
    ----------
    scenario : SpatialScenario
    options : ExudynOptions, optional

    Returns
    -------
    SpatialExudynSystem
    """
    instance("scenario", scenario, SpatialScenario)
    options = ExudynOptions() if options is None else instance("options", options, ExudynOptions)
    _check(scenario, options)
    body = build_spatial_body(scenario)
    container = exu.SystemContainer()
    mbs = container.AddSystem()
    head, rotation = scenario.initial_placement()
    zeros = np.zeros(body.n_elastic)
    items = add_spatial_body_trusted(mbs, body, bind_spatial_elastic(scenario.elastic, body), head, rotation,
                                     np.array(scenario.initial_velocity), np.zeros(3), zeros, zeros)
    following = None
    if scenario.path_following:
        following = add_spatial_feedback_trusted(items, spatial_feedback_loads(scenario, body))
    mbs.Assemble()
    return SpatialExudynSystem(container=container, mbs=mbs, items=items, following=following, scenario=scenario,
                               options=options)


def simulate_spatial(scenario: SpatialScenario, *, progress: Callable[[float], None] | None = None,
                     options: ExudynOptions | None = None, **kwargs) -> SpatialSolution:
    """Run a spatial scenario with Exudyn.

    Parameters
    ----------
    scenario : SpatialScenario
    progress : callable, optional
        ``progress(t)`` at every output time.
    options : ExudynOptions, optional
    **kwargs
        Fields of :class:`ExudynOptions` instead of ``options``.

    Returns
    -------
    SpatialSolution
    """
    if options is not None and kwargs:
        raise ParameterError(f"give options= or keyword settings, not both (got {', '.join(sorted(kwargs))})")
    if options is None:
        known = {f.name for f in dataclasses.fields(ExudynOptions)}
        unknown = sorted(set(kwargs) - known)
        if unknown:
            raise ParameterError(f"engine 'exudyn' has no option {', '.join(unknown)}; expected some of "
                                 f"{', '.join(sorted(known))}")
        options = ExudynOptions(**kwargs)
    system = build_spatial_system(scenario, options)
    method = options.solver_for(scenario.head_feedback)
    t_eval = scenario.output_times()
    # the spatial loads are not held: a fixed implicit step (the planar engine's default unless given), the
    # explicit solvers at the scenario's tolerance in this engine's terms (ExudynOptions.explicit_tolerance)
    implicit_step = options.implicit_step or fitted_step(DEFAULT_IMPLICIT_STEP, scenario.output_step)
    tolerance = options.explicit_tolerance(scenario)
    step = implicit_step if method in IMPLICIT_SOLVERS else options.max_step
    start = time.perf_counter()
    states = integrate_trusted(system.mbs, system.items, t_eval, tolerance, step, method,
                               options.max_steps_per_interval, progress=progress,
                               breakpoints=scenario.breakpoint_times())
    wall = time.perf_counter() - start
    n = system.items.body.n_coordinates
    coordinates, velocities = states[:, :n], states[:, n:]
    with_quaternion = np.column_stack([coordinates[:, :3], rotation_vector_to_quaternion(coordinates[:, 3:6]),
                                       coordinates[:, 6:]])
    details = {"max_step": options.max_step, "compiled_loads": bool(system.following and system.following.compiled)}
    if method in IMPLICIT_SOLVERS:
        details["implicit_step"] = implicit_step
    info = RunInfo(engine="exudyn", deformation=scenario.deformation.name, method=method, rtol=0.0,
                   atol=0.0 if method in IMPLICIT_SOLVERS else tolerance, wall_time=wall,
                   versions=package_versions(), details=details)
    return SpatialSolution.from_coordinates(scenario, t_eval, with_quaternion, velocities, info)
