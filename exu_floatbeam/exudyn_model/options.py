"""The Exudyn engine's settings beyond the scenario: :class:`ExudynOptions` and the defaults it starts from.

The defaults were chosen by the accuracy they deliver against a tight
standalone reference (``bench/bench_exudyn.py`` prints both; docs/performance.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validate import choice, integer, positive

ADAPTIVE_SOLVERS = ("DOPRI5", "ODE23")
IMPLICIT_SOLVERS = ("GeneralizedAlpha",)
FIXED_STEP_SOLVERS = ("RK67",)
SOLVERS = ("auto",) + ADAPTIVE_SOLVERS + IMPLICIT_SOLVERS
# The engine's defaults, chosen by the accuracy they deliver against a tight standalone reference
# (bench/bench_exudyn.py prints both): DOPRI5's absolute tolerance, the implicit solver's fixed step,
# and the C++-side shape feedback's window tolerance (exudyn_model.shape_hold)
DEFAULT_TOLERANCE = 1e-10
DEFAULT_IMPLICIT_STEP = 0.01
HOLD_TOLERANCE = 1e-7
# How the head loads (10a), (10b) and the shape feedback's closest points are implemented
# (add_path_following documents each)
HEAD_LOADS = ("auto", "python", "symbolic")
CLOSEST_POINTS = ("auto", "hold", "stage", "step")


@dataclass(frozen=True)
class ExudynOptions:
    """Settings of the Exudyn engine beyond the scenario (``simulate(..., engine="exudyn", **options)``).

    The defaults do not follow the scenario's ``rtol``/``atol`` (those are the
    standalone solver's); they were chosen by the accuracy they deliver against
    a tight standalone reference (``bench/bench_exudyn.py``, README).

    Parameters
    ----------
    tolerance : float or None
        Absolute tolerance of the explicit solvers' step-size control (None: the default, 1e-10).
    max_step : float
        Largest step of the explicit solvers.
    closest_points : {"auto", "hold", "stage", "step"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following` (the same default).
    head_loads : {"auto", "python", "symbolic"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following`.
    solver : {"auto", "DOPRI5", "ODE23", "GeneralizedAlpha"}
        See :func:`integrate`. "auto": "GeneralizedAlpha" for a stiff head feedback
        (``HeadFeedback.stiff``, the section PD with its pole near -1e4), "DOPRI5" otherwise.
    implicit_step : float
        The implicit solver's step (it is second order: its error falls as the step squared).
    hold_tolerance : float
        See :func:`~exu_floatbeam.exudyn_model.add_path_following`.
    max_steps_per_interval : int
        See :func:`integrate`.
    """

    tolerance: float | None = DEFAULT_TOLERANCE
    max_step: float = 0.05
    closest_points: str = "auto"
    head_loads: str = "auto"
    solver: str = "auto"
    implicit_step: float = DEFAULT_IMPLICIT_STEP
    hold_tolerance: float = HOLD_TOLERANCE
    max_steps_per_interval: int = 20_000

    def __post_init__(self):
        tolerance = DEFAULT_TOLERANCE if self.tolerance is None else self.tolerance
        object.__setattr__(self, "tolerance", positive("tolerance", tolerance))
        for name in ("max_step", "implicit_step", "hold_tolerance"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        choice("closest_points", self.closest_points, CLOSEST_POINTS)
        choice("head_loads", self.head_loads, HEAD_LOADS)
        choice("solver", self.solver, SOLVERS)
        integer("max_steps_per_interval", self.max_steps_per_interval, 1)

    def solver_for(self, head_feedback) -> str:
        """The solver to use for ``head_feedback`` ("auto" resolved).

        Parameters
        ----------
        head_feedback : HeadFeedback

        Returns
        -------
        str
        """
        if self.solver != "auto":
            return self.solver
        return IMPLICIT_SOLVERS[0] if head_feedback.stiff else "DOPRI5"
