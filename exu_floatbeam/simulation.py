"""One entry point for both engines and both models: :func:`simulate` (a planar Scenario or a SpatialScenario)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Literal

from ._validate import choice, instance
from .errors import ParameterError
from .results import Solution
from .scenario import Scenario
from .spatial_results import SpatialSolution
from .spatial_scenario import SpatialScenario

ENGINES = ("galerkin", "exudyn")


def engine_options(engine: str, options: dict):
    """The options object of ``engine`` from keyword settings (unknown names named in the error).

    Parameters
    ----------
    engine : {"galerkin", "exudyn"}
    options : dict
        Field names of :class:`~exu_floatbeam.galerkin.GalerkinOptions` or
        :class:`~exu_floatbeam.exudyn_model.ExudynOptions`.

    Returns
    -------
    GalerkinOptions or ExudynOptions
    """
    if engine == "galerkin":
        from .galerkin import GalerkinOptions as cls
    else:
        from .exudyn_model import ExudynOptions as cls
    allowed = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise ParameterError(f"engine {engine!r} has no option {', '.join(unknown)}; expected some of "
                             f"{', '.join(sorted(allowed))}")
    return cls(**options)


def simulate(scenario: Scenario | SpatialScenario, engine: Literal["galerkin", "exudyn"] = "galerkin", *,
             progress: Callable[[float], None] | None = None, **options) -> Solution | SpatialSolution:
    """Simulate ``scenario`` with the chosen engine.

    Parameters
    ----------
    scenario : Scenario or SpatialScenario
        The planar model or the spatial one (:func:`~exu_floatbeam.spatial_scenario.spatial_scenario`).
    engine : {"galerkin", "exudyn"}
        The standalone solver or the Exudyn FFRF model.
    progress : callable, optional
        ``progress(t)`` is called as the integration advances.
    **options
        Engine settings beyond the scenario: the fields of
        :class:`~exu_floatbeam.galerkin.GalerkinOptions` (``max_evaluations_per_interval``, ``backend``) or of
        :class:`~exu_floatbeam.exudyn_model.ExudynOptions` (``tolerance``, ``max_step``, ``closest_points``,
        ``head_loads``, ``solver``, ``implicit_step``, ``hold_tolerance``, ``max_steps_per_interval``).

    Returns
    -------
    Solution or SpatialSolution
        The same type from both engines (a SpatialSolution of a SpatialScenario).
    """
    instance("scenario", scenario, (Scenario, SpatialScenario), "Scenario or SpatialScenario")
    choice("engine", engine, ENGINES)
    opts = engine_options(engine, options)
    if isinstance(scenario, SpatialScenario):
        if engine == "galerkin":
            from .galerkin.spatial_engine import simulate_spatial as run
        else:
            from .exudyn_model.spatial_run import simulate_spatial as run
        return run(scenario, progress=progress, options=opts)
    if engine == "galerkin":
        from .galerkin import simulate as run
    else:
        from .exudyn_model import simulate as run
    return run(scenario, progress=progress, options=opts)
