"""One entry point for both engines: :func:`simulate`."""

from __future__ import annotations

from typing import Callable

from .errors import ParameterError
from .parameters import Scenario, check_choice
from .results import Solution

ENGINES = ("galerkin", "exudyn")


def simulate(scenario: Scenario, engine: str = "galerkin", *,
             progress: Callable[[float], None] | None = None, **options) -> Solution:
    """Simulate ``scenario`` with the chosen engine.

    Parameters
    ----------
    scenario : Scenario
    engine : {"galerkin", "exudyn"}
        The standalone solver or the Exudyn FFRF model.
    progress : callable, optional
        ``progress(t)`` is called as the integration advances.
    **options
        Engine settings beyond the scenario, for ``engine="exudyn"`` only: the keyword arguments of
        :func:`exu_floatbeam.exudyn_model.simulate` (``tolerance``, ``max_step``, ``closest_points``,
        ``head_loads``, ``solver``, ``max_steps_per_interval``). The standalone solver takes all its settings
        from the scenario.

    Returns
    -------
    Solution
        The same type from both engines.
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    check_choice("engine", engine, ENGINES)
    if engine == "galerkin":
        if options:
            raise ParameterError(f"engine 'galerkin' takes its settings from the scenario, not as options; got "
                                 f"{', '.join(sorted(options))}")
        from .galerkin import simulate as run
    else:
        import inspect

        from .exudyn_model import simulate as run
        allowed = set(inspect.signature(run).parameters) - {"scenario", "progress"}
        unknown = sorted(set(options) - allowed)
        if unknown:
            raise ParameterError(f"engine 'exudyn' has no option {', '.join(unknown)}; expected some of "
                                 f"{', '.join(sorted(allowed))}")
    return run(scenario, progress=progress, **options)
