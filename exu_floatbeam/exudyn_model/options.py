"""The Exudyn engine's settings beyond the scenario: :class:`ExudynOptions`, its defaults, and how the scenario's
tolerances become this engine's.

The scenario's ``rtol``/``atol`` are honoured in this engine's own terms (``None``: this engine's default):

* the explicit solvers (DOPRI5, ODE23) control an absolute error only (their relative control is broken for
  signed values, :mod:`~exu_floatbeam.exudyn_model.solver`): their tolerance is ``min(rtol, atol)``, default
  :data:`DEFAULT_TOLERANCE` (the tolerance that keeps the paper run's tracking within 1e-7 and its modal
  coordinates within 1e-5 of their largest peak, docs/performance.md);
* the implicit generalized-alpha solver runs at a fixed step; a scenario tolerance asks it for a global accuracy
  ``ACCURACY_PER_RTOL * rtol`` in the coordinates (nondimensional, the largest difference over the outputs),
  delivered by Richardson extrapolation with the step halved until its estimate meets it
  (:mod:`~exu_floatbeam.exudyn_model.accuracy`); ``ExudynOptions.accuracy`` asks for one directly,
  ``ExudynOptions.implicit_step`` fixes the step instead (one run, no estimate). With no tolerance at all the
  engine runs :data:`DEFAULT_IMPLICIT_STEP`, the largest step whose error against the exact beam stays at the
  standalone engine's level (docs/performance.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validate import choice, integer, positive
from .supported import IMPLEMENTATIONS

ADAPTIVE_SOLVERS = ("DOPRI5", "ODE23")
IMPLICIT_SOLVERS = ("GeneralizedAlpha",)
FIXED_STEP_SOLVERS = ("RK67",)
SOLVERS = ("auto",) + ADAPTIVE_SOLVERS + IMPLICIT_SOLVERS
# The engine's defaults, chosen by the accuracy they deliver (bench/bench_exudyn.py, docs/performance.md):
# DOPRI5's absolute tolerance; the implicit solver's step without a tolerance; the C++-side shape feedback's window
# tolerance (exudyn_model.shape_hold); the held loads' post-Newton check (exudyn_model.held_loads)
DEFAULT_TOLERANCE = 1e-10
DEFAULT_IMPLICIT_STEP = 0.01
# Newton (generalized-alpha): converged when its increment of the (nondimensional) coordinates is below a tolerance
# (Exudyn's residualMode 1), at a fixed step 1e-9: Newton's error 1/200-1/1000 of the default step's in the held
# variants (docs/performance.md); the residual reduced 1e-8-fold instead (residualMode 0) took 20-30 % more
# iterations and left 1/7 of the step's error in the accurate variant. For an accuracy asked (Richardson's runs)
# NEWTON_PER_ACCURACY times it (1e-9 at most, not below NEWTON_FLOOR, round-off): Newton's error must stay below the
# step's, which Richardson extrapolation removes and Newton's does not; the many small steps add it up (at 1e-3
# times the accuracy the extrapolation missed the 1e-6 asked from the large start)
# (all at the step 0.01: exudyn_model.solver scales them by (h / 0.01)^2, the accelerations' error the same)
NEWTON_INCREMENT_TOLERANCE = 1e-9
NEWTON_PER_ACCURACY, NEWTON_FLOOR = 1e-5, 1e-13
HOLD_TOLERANCE = 1e-7
CHECK_TOLERANCE = 1e-3
# the implicit solver's global accuracy per unit of the scenario's rtol: rtol = 1e-10 asks 1e-6 (the cross-check
# bound), the standalone's default 1e-8 asks 1e-4 (about the default step's own error)
ACCURACY_PER_RTOL = 1e4
# How the loads, the head loads (10a), (10b) and the shape feedback's closest points are implemented
# (add_path_following documents each)
LOADS = ("auto", "held", "per_iteration")
# How the substrate contact is implemented (exudyn_model.environment.add_contact): held with the package's loads
# (compiled law and tangent, one Python call per step) or Exudyn's GeneralContact (C++; for contact with other
# Exudyn bodies in a user's scene)
CONTACT_FORMS = ("auto",) + IMPLEMENTATIONS["contact"]
HEAD_LOADS = ("auto", "python", "symbolic")
CLOSEST_POINTS = ("auto", "hold", "stage", "step")


@dataclass(frozen=True)
class ExudynOptions:
    """Settings of the Exudyn engine beyond the scenario (``simulate(..., engine="exudyn", **options)``).

    Parameters
    ----------
    tolerance : float or None
        Absolute tolerance of the explicit solvers' step-size control (None: from the scenario, module docstring).
    max_step : float
        Largest step of the explicit solvers.
    closest_points : {"auto", "hold", "stage", "step"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following` (the same default).
    head_loads : {"auto", "python", "symbolic"}
        See :func:`~exu_floatbeam.exudyn_model.add_path_following`.
    solver : {"auto", "DOPRI5", "ODE23", "GeneralizedAlpha"}
        See :func:`integrate`. "auto": "GeneralizedAlpha" for a stiff head feedback
        (``HeadFeedback.stiff``, the section PD with its pole near -1e4) and for substrate contact (held with the
        other loads: on the paper's path, head PD, n = 2, t in [0, 20], 0.12 s against 19.6 s for DOPRI5 with
        GeneralContact, 4.9e-6 against 8.1e-8 from the standalone engine's converged run;
        ``bench/bench_contact.py``) and for
        the mean-axis orientation target (its target compiled into the held step: 0.18 s against 24 s on DOPRI5,
        n = 2, t in [0, 10], 5e-6 from the standalone engine), "DOPRI5" otherwise.
    loads : {"auto", "held", "per_iteration"}
        "held": the package's loads held to first order per step in one C++ item, one Python call per step
        (:mod:`~exu_floatbeam.exudyn_model.held_loads`; the implicit solver only). "per_iteration": every load's
        exact law in Python at every solver stage or Newton iteration (``closest_points="stage"``,
        ``head_loads="python"``). "auto": "held" for the implicit solver unless ``closest_points`` or
        ``head_loads`` ask for another form; for the explicit solvers the C++-side forms where they apply.
    implicit_step : float or None
        The implicit solver's fixed step, one run (None: chosen by the accuracy, module docstring).
    accuracy : float or None
        The implicit solver's global accuracy (nondimensional; None: from the scenario's rtol).
    newton_tolerance : float or None
        The implicit solver's Newton tolerance on the increment of the coordinates (nondimensional) at the step
        0.01, times ``(h / 0.01) ** 2`` at another; None: 1e-9, or ``NEWTON_PER_ACCURACY`` times the accuracy
        asked where that is smaller (not below 1e-13).
    hold_tolerance : float
        See :func:`~exu_floatbeam.exudyn_model.add_path_following`.
    check_tolerance : float
        The held loads' post-Newton check (generalized forces, nondimensional).
    contact : {"auto", "held", "general_contact"}
        The substrate contact: "held" with the package's other loads (the compiled law of the scenario's
        ``Contact.geometry`` and its analytic tangent; a substrate without a closed form on its facets), or
        "general_contact" (Exudyn's GeneralContact spheres on the stations against the facets, C++, always on
        facets). "auto": "held" where the loads are held (the implicit solver), "general_contact" otherwise.
    max_steps_per_interval : int
        See :func:`integrate`.
    """

    tolerance: float | None = None
    max_step: float = 0.05
    closest_points: str = "auto"
    head_loads: str = "auto"
    solver: str = "auto"
    loads: str = "auto"
    implicit_step: float | None = None
    accuracy: float | None = None
    newton_tolerance: float | None = None
    hold_tolerance: float = HOLD_TOLERANCE
    check_tolerance: float = CHECK_TOLERANCE
    contact: str = "auto"
    max_steps_per_interval: int = 20_000

    def __post_init__(self):
        for name in ("tolerance", "implicit_step", "accuracy", "newton_tolerance"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, positive(name, getattr(self, name)))
        for name in ("max_step", "hold_tolerance", "check_tolerance"):
            object.__setattr__(self, name, positive(name, getattr(self, name)))
        choice("closest_points", self.closest_points, CLOSEST_POINTS)
        choice("head_loads", self.head_loads, HEAD_LOADS)
        choice("solver", self.solver, SOLVERS)
        choice("loads", self.loads, LOADS)
        choice("contact", self.contact, CONTACT_FORMS)
        integer("max_steps_per_interval", self.max_steps_per_interval, 1)

    def solver_for(self, head_feedback, *, contact: bool = False, mean_axis: bool = False) -> str:
        """The solver to use for ``head_feedback`` ("auto" resolved).

        Parameters
        ----------
        head_feedback : HeadFeedback
        contact : bool
            Whether the scene has substrate contact.
        mean_axis : bool
            Whether the orientation target is the mean axis.

        Returns
        -------
        str
        """
        if self.solver != "auto":
            return self.solver
        return IMPLICIT_SOLVERS[0] if head_feedback.stiff or contact or mean_axis else "DOPRI5"

    def explicit_tolerance(self, scenario) -> float:
        """The explicit solvers' absolute tolerance for ``scenario`` (module docstring).

        Parameters
        ----------
        scenario : Scenario

        Returns
        -------
        float
        """
        if self.tolerance is not None:
            return self.tolerance
        given = [v for v in (getattr(scenario, "rtol", None), getattr(scenario, "atol", None)) if v is not None]
        return min(given) if given else DEFAULT_TOLERANCE

    def implicit_accuracy(self, scenario) -> float | None:
        """The global accuracy the implicit solver is asked for, or None for one run at a fixed step.

        Parameters
        ----------
        scenario : Scenario

        Returns
        -------
        float or None
        """
        if self.implicit_step is not None:
            return None
        if self.accuracy is not None:
            return self.accuracy
        rtol = getattr(scenario, "rtol", None)
        return None if rtol is None else ACCURACY_PER_RTOL * float(rtol)

    def newton_tolerances(self, accuracy: float | None) -> tuple[float, float]:
        """The implicit solver's Newton tolerances on the increment for ``accuracy`` (None: a fixed step).

        Relative and absolute, equal (Exudyn's ``residualMode`` 1 compares both with the increment's norm).

        Parameters
        ----------
        accuracy : float or None

        Returns
        -------
        tuple of float
        """
        if self.newton_tolerance is not None:
            tolerance = self.newton_tolerance
        elif accuracy is None:
            tolerance = NEWTON_INCREMENT_TOLERANCE
        else:
            tolerance = max(NEWTON_FLOOR, min(NEWTON_INCREMENT_TOLERANCE, NEWTON_PER_ACCURACY * accuracy))
        return tolerance, tolerance

    def loads_for(self, method: str) -> str:
        """How the loads are implemented for ``method`` ("auto" resolved): "held", "per_iteration" or "forms".

        "forms": the C++-side forms of ``closest_points`` and ``head_loads`` where they apply, Python elsewhere.

        Parameters
        ----------
        method : str

        Returns
        -------
        str
        """
        from ..errors import ParameterError

        implicit = method in IMPLICIT_SOLVERS
        chosen = self.closest_points != "auto" or self.head_loads != "auto"
        if self.loads == "held":
            if not implicit:
                raise ParameterError(f"loads='held' needs the implicit solver (solver='GeneralizedAlpha'; its "
                                     f"post-Newton step refreshes the hold), got solver={method!r}")
            if chosen:
                raise ParameterError(f"loads='held' holds the head and shape feedback itself; it takes no "
                                     f"closest_points={self.closest_points!r} or head_loads={self.head_loads!r}")
            return "held"
        if self.loads == "per_iteration":
            if self.closest_points not in ("auto", "stage") or self.head_loads not in ("auto", "python"):
                raise ParameterError(f"loads='per_iteration' evaluates every law exactly in Python "
                                     f"(closest_points='stage', head_loads='python'), got closest_points="
                                     f"{self.closest_points!r}, head_loads={self.head_loads!r}")
            return "per_iteration"
        return "held" if implicit and not chosen else "forms"

    def contact_for(self, loads: str) -> str:
        """How the substrate contact is implemented when the loads are ``loads`` ("auto" resolved): "held" or
        "general_contact".

        Parameters
        ----------
        loads : str
            :meth:`loads_for`'s answer.

        Returns
        -------
        str
        """
        from ..errors import ParameterError

        if self.contact == "held" and loads != "held":
            raise ParameterError(f"contact='held' holds the contact with the package's loads, which needs them held "
                                 f"(solver='GeneralizedAlpha', loads 'auto' or 'held'), got loads {loads!r}; use "
                                 f"contact='general_contact' or 'auto'")
        if self.contact == "auto":
            return "held" if loads == "held" else "general_contact"
        return self.contact
