"""The standalone Galerkin solver of the floating Timoshenko beam: its model of one scenario and ``simulate``.

``deformation="dynamic"``: the projected eq. (9) in the form derived from the
Lagrangian (see :mod:`exu_floatbeam.model.body` and docs/model.md),

    M(theta, q) zeta_ddot = Q_v(zeta, zeta_dot) + Q_e(q) + Q_c(t, zeta, zeta_dot),

with the elastic forces ``Q_e`` (``-Kbar q`` for the linear law) and the
feedback loads ``Q_c`` of :mod:`exu_floatbeam.model.loads.feedback`.

``deformation="quasi_static"`` (paper Sec. 5): the deformation rows lose all
inertia terms, so ``q`` is the static response at every instant
(:class:`~exu_floatbeam.model.quasi_static.QuasiStaticDeformation`); the rigid
rows keep ``M_rr(theta, q)`` and the centrifugal term at that deformation and
drop every ``q_dot``, ``q_ddot`` term.

Each deformation variant has an adapter
(:data:`~exu_floatbeam.galerkin.deformation_rows.DEFORMATION_ADAPTERS`); the head and shape feedback variants
need none. :data:`SUPPORTED_VARIANTS` declares the choices this engine runs; those the compiled kernels also
cover (:data:`exu_floatbeam.kernels.COMPILED_VARIANTS`) run on them with the compiled DOP853 and Radau loops
(:mod:`~exu_floatbeam.galerkin.dop853`, :mod:`~exu_floatbeam.galerkin.radau`), the others on numpy.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.integrate import solve_ivp

from .._validate import choice, instance, integer
from ..discretization import discrete_model, stiff_step
from ..errors import ParameterError, SolverError
from ..model.body import FloatingBody
from ..results import RunInfo, Solution, package_versions
from ..scenario import Scenario
from ..variant_choices import OFF_ON, USER_DEFINED, first_unsupported
from .budget import Budget
from .deformation_rows import DEFORMATION_ADAPTERS
from .tolerances import resolved_tolerances

IMPLICIT = ("Radau", "BDF", "LSODA")
COMPILED_LOOPS = ("DOP853", "Radau")     # methods with a compiled step loop (the others: scipy's, compiled rhs)
BACKENDS = ("auto", "compiled", "numpy")

SUPPORTED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": tuple(DEFORMATION_ADAPTERS),
    "head_feedback": ("frame", "section", USER_DEFINED),
    "shape_feedback": ("modal", "nodal", USER_DEFINED),
    "basis": ("free_free", "curvature", "attachment", "krylov", "custom", USER_DEFINED),
    "elastic": ("linear", "exact_strain", USER_DEFINED),
    "orientation_target": ("head_tangent", "mean_axis", USER_DEFINED),
    "curvature_feedforward": OFF_ON,
    "spring_reaction": OFF_ON,
    "gravity": OFF_ON,
    "contact": OFF_ON,
    "plane_friction": OFF_ON,
    "modal_damping": OFF_ON,
    "muscle_torques": OFF_ON,
    "rotation_damping": OFF_ON,
    "path_following": OFF_ON,
    "head_ramp": OFF_ON,
}
"""The choices of each Scenario field the standalone solver runs (:mod:`exu_floatbeam.variant_choices`; the
user-defined variants of a family through the family's interface)."""


@dataclass(frozen=True)
class GalerkinOptions:
    """Settings of the standalone solver beyond the scenario (``simulate(..., engine="galerkin", **options)``).

    Parameters
    ----------
    max_evaluations_per_interval : int
        Right-hand sides allowed while the integrator advances by one output
        step. A healthy run takes a few hundred; many more mean the step size
        collapsed (stiff gains with an explicit method, or tolerances beyond
        what the motion allows), and the run stops with a SolverError that
        names the time reached instead of crawling for minutes.
    backend : {"auto", "compiled", "numpy"}
        How the right-hand side is evaluated. ``"numpy"``: the reference
        implementation of :mod:`exu_floatbeam.model`; ``"compiled"``: the numba
        kernels (:mod:`exu_floatbeam.kernels`) and, for DOP853 and Radau, a compiled
        step loop (:mod:`~exu_floatbeam.galerkin.dop853`, :mod:`~exu_floatbeam.galerkin.radau`),
        an error naming what they do not cover if the scenario has such a part
        (:data:`exu_floatbeam.kernels.COMPILED_VARIANTS`); ``"auto"``: compiled where
        covered, else numpy (with a :class:`~exu_floatbeam.errors.PerformanceWarning`
        naming what is not covered, once per process). The kernels are compiled once
        per machine and cached (``exu-floatbeam warm-up``; the first run after
        installing otherwise takes about a minute more: docs/performance.md).
    """

    max_evaluations_per_interval: int = 50_000
    backend: Literal["auto", "compiled", "numpy"] = "auto"

    def __post_init__(self):
        integer("max_evaluations_per_interval", self.max_evaluations_per_interval, 1)
        choice("backend", self.backend, BACKENDS)


def resolve_integrator(scenario: Scenario, compiled: bool = False) -> str:
    """The method of ``scenario`` (``"auto"`` resolved; see :class:`~exu_floatbeam.Scenario`).

    Parameters
    ----------
    scenario : Scenario
    compiled : bool
        The compiled backend runs: ``"auto"`` then takes its Radau loop for the quasi-static deformation
        (1.4k steps for the paper run against BDF's Python-bound steps on the numpy backend).

    Returns
    -------
    str
    """
    if scenario.integrator != "auto":
        return scenario.integrator
    if scenario.head_feedback.stiff:
        return "Radau"
    if scenario.deformation.inertia:
        return "DOP853"
    return "Radau" if compiled else "BDF"


def compiled_for_backend(backend: str, model):
    """The compiled twin of ``model`` for ``backend`` (None: the numpy path); numba missing falls back unless forced.

    Parameters
    ----------
    backend : {"auto", "compiled", "numpy"}
    model : DiscreteModel

    Returns
    -------
    CompiledModel or None
    """
    if backend == "numpy":
        return None
    try:
        from ..kernels import compiled_for
    except ImportError as err:
        if backend == "compiled":
            raise ParameterError(f"backend='compiled' needs numba, which cannot be imported ({err}); "
                                 f"use backend='numpy' or 'auto'") from err
        return None
    return compiled_for(backend, model)


def loads_for_backend(backend: str, loads: tuple) -> tuple:
    """The body loads the right-hand side evaluates: their compiled twins (plane friction) unless numpy.

    Parameters
    ----------
    backend : {"auto", "compiled", "numpy"}
    loads : tuple of BodyLoad

    Returns
    -------
    tuple of BodyLoad
    """
    if backend == "numpy" or not loads:
        return loads
    try:
        from ..kernels import compiled_loads
    except ImportError:        # numba missing: compiled_for_backend has already refused backend="compiled"
        return loads
    return compiled_loads(loads)



def scipy_segments(fun, y0, t_eval: np.ndarray, cuts, method: str, *, rtol, atol, jac=None,
                   max_step: float = np.inf) -> np.ndarray:
    """``solve_ivp`` from ``t_eval[0]`` through ``t_eval``, restarted at each time of ``cuts`` (both engines'
    scipy path: the substrate's breakpoints, where the rates jump).

    Parameters
    ----------
    fun : callable
        ``fun(t, y)``, the state's rate.
    y0 : ndarray, shape (n_state,)
    t_eval : ndarray, shape (T,)
        Increasing output times (nondimensional).
    cuts : sequence of float
        Restart times strictly inside ``(t_eval[0], t_eval[-1])``, increasing.
    method : str
        ``solve_ivp``'s method.
    rtol, atol : float or ndarray
    jac : callable, optional
        ``jac(t, y)`` for the implicit methods.
    max_step : float

    Returns
    -------
    ndarray, shape (T, n_state)

    Raises
    ------
    SolverError
        Where ``solve_ivp`` fails, naming the time it reached.
    """
    t0, t1 = float(t_eval[0]), float(t_eval[-1])
    edges = [t0, *cuts, t1]
    extra = {} if jac is None else {"jac": jac}
    out = np.empty((len(t_eval), len(y0)))
    out[0] = y0
    y = np.asarray(y0, dtype=float)
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (t_eval > lo) & (t_eval <= hi)
        seg_t = t_eval[inside]
        if seg_t.size == 0 or seg_t[-1] < hi:
            seg_t = np.append(seg_t, hi)  # the next segment restarts from the exact end state
        sol = solve_ivp(fun, (lo, hi), y, method=method, t_eval=seg_t, rtol=rtol, atol=atol, max_step=max_step,
                        **extra)
        if sol.status != 0:
            reached = sol.t[-1] if len(sol.t) else lo     # solve_ivp's t is a list when it fails
            raise SolverError(f"{method} failed at t = {reached:.6g} (of {t1:.6g}): {sol.message}")
        out[inside] = sol.y.T[:np.count_nonzero(inside)]
        y = sol.y[:, -1]
    return out

class GalerkinModel:
    """Right-hand side and helpers of one scenario (both deformation variants).

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody, optional
        A body already built for ``scenario`` (its basis and stations).
    options : GalerkinOptions, optional
    loads : tuple of BodyLoad
        Loads beyond the feedback and the scenario's (:mod:`exu_floatbeam.model.loads`).

    Attributes
    ----------
    integrator : str
        The method that runs (``scenario.integrator`` with ``"auto"`` resolved).
    rtol, atol : float
        The tolerances it runs with: the scenario's, or the engine's default where the scenario has None
        (:mod:`~exu_floatbeam.galerkin.tolerances`); ``tolerance_choice`` says which.
    """

    def __init__(self, scenario: Scenario, body: FloatingBody | None = None, options: GalerkinOptions | None = None,
                 loads: tuple = ()):
        instance("scenario", scenario, Scenario)
        reason = first_unsupported(scenario, SUPPORTED_VARIANTS)
        if reason is not None:
            raise ParameterError(f"the standalone solver does not run {reason} (its choices: "
                                 f"exu_floatbeam.galerkin.SUPPORTED_VARIANTS)")
        self.scenario = scenario
        self.options = options or GalerkinOptions()
        self.model = discrete_model(scenario, body, loads)
        self.body, self.loads, self.elastic = self.model.body, self.model.feedback, self.model.elastic
        self.quasi_static = self.model.quasi_static
        self.n_coordinates = self.body.n_coordinates
        # contact: steps that resolve a station's contact vibration (or a step from free flight tunnels the layer)
        self.max_step = stiff_step(scenario) or np.inf
        self.rows = DEFORMATION_ADAPTERS[scenario.deformation.name](self)
        self.compiled = compiled_for_backend(self.options.backend, self.model)
        self.body_loads = loads_for_backend(self.options.backend, self.model.loads)
        self.backend = "numpy" if self.compiled is None else "compiled"
        self.counts: dict = {}     # steps, rejections, Jacobians, LU factorizations of a compiled loop
        self.integrator = resolve_integrator(scenario, self.compiled is not None)
        self.rtol, self.atol, self.tolerance_choice = resolved_tolerances(scenario, self.integrator)
        self.n_rhs = 0
        self._progress: Callable[[float], None] | None = None
        self._budget = Budget(self)

    # -------------------------------------------------------------------- rhs
    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """First-order right-hand side for ``solve_ivp``.

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)

        Raises
        ------
        SolverError
            On non-finite values, or when the evaluation budget of an output interval is spent.
        """
        self.n_rhs += 1
        if not np.isfinite(y).all():
            raise SolverError(f"the state became non-finite at t = {t:.6g} (of {self.scenario.t_end:.6g}); "
                              f"the motion diverged")
        self._budget.count(t)
        if self._progress is not None:
            self._progress(t)
        y_dot = self.rows.rhs(t, y) if self.compiled is None else self.compiled.rhs(t, y)
        if not np.isfinite(y_dot).all():
            raise SolverError(f"the state's rate became non-finite at t = {t:.6g} (of {self.scenario.t_end:.6g}); "
                              f"the motion diverged")
        return y_dot

    def load_forces(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The sum of the body loads' generalized forces (:attr:`body_loads`: compiled twins where they exist).

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (3 + m,)
        """
        out = np.zeros(self.n_coordinates)
        for load in self.body_loads:
            out += load.generalized_force(t, zeta, zeta_dot)
        return out

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """Forward-difference Jacobian of the compiled right-hand side (the implicit methods' ``jac``).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state, n_state)
        """
        from .loop_shared import jacobian

        c = self.compiled
        out = np.empty((c.n_state, c.n_state))
        jacobian(c.packed, float(t), np.asarray(y, dtype=float), c.rhs(t, y), out)
        self.n_rhs += c.n_state + 1
        return out

    # --------------------------------------------------------------- helpers
    def initial_state(self) -> np.ndarray:
        """At rest and undeformed, head at eta(0) plus the offsets, theta = theta_eta(0) + offset.

        Returns
        -------
        ndarray, shape (n_state,)
        """
        return self.rows.initial_state(*self.model.initial_coordinates())

    def coordinates(self, states: np.ndarray):
        """``(zeta, zeta_dot)`` of integrator states; quasi-static modal velocities are NaN.

        Parameters
        ----------
        states : ndarray, shape (T, n_state)

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)
        """
        return self.rows.coordinates(np.atleast_2d(states))

    def energy(self, y: np.ndarray) -> float:
        """Kinetic plus strain energy of a dynamic state.

        Parameters
        ----------
        y : ndarray, shape (2 (3 + m),)

        Returns
        -------
        float
        """
        nc = self.n_coordinates
        zeta, zeta_dot = y[:nc], y[nc:]
        return self.body.kinetic_energy(zeta, zeta_dot) + self.elastic.energy(zeta[3:])

    def integrate(self, y0: np.ndarray, t_eval: np.ndarray, *, progress: Callable[[float], None] | None = None):
        """Integrate from ``t_eval[0]`` through ``t_eval``, split at the substrate's breakpoints.

        Parameters
        ----------
        y0 : ndarray, shape (n_state,)
        t_eval : ndarray, shape (T,)
            Increasing output times.
        progress : callable, optional
            ``progress(t)`` at every right-hand side (scipy methods), or at every output time (the compiled
            DOP853 and Radau loops).

        Returns
        -------
        ndarray, shape (T, n_state)
        """
        sc = self.scenario
        t_eval = np.asarray(t_eval, dtype=float)
        t0, t1 = float(t_eval[0]), float(t_eval[-1])
        cuts = [tb for tb in sc.breakpoint_times() if t0 < tb < t1]
        if self.compiled is not None and self.integrator in COMPILED_LOOPS:
            return self._integrate_compiled(y0, t_eval, cuts, progress)
        jac = self.jacobian if self.compiled is not None and self.integrator in IMPLICIT else None
        self._progress = progress
        self._budget.start(t0)
        try:
            return scipy_segments(self.rhs, y0, t_eval, cuts, self.integrator, rtol=self.rtol, atol=self.atol,
                                  jac=jac, max_step=self.max_step)
        finally:
            self._progress = None

    def _past(self, t_break: float) -> float:
        """The first float time whose path parameter lies beyond the breakpoint passed at ``t_break``."""
        s_break = min(self.scenario.substrate.breakpoints, key=lambda bp: abs(bp - self.scenario.path_parameter(
            t_break)))
        t = t_break
        while self.scenario.path_parameter(t) <= s_break:
            t = float(np.nextafter(t, np.inf))
        return t

    def _integrate_compiled(self, y0, t_eval, cuts, progress):
        """:meth:`integrate` with the compiled DOP853 or Radau loop."""
        from . import compiled_loops
        from .loop_shared import BUDGET, NON_FINITE, OK

        stats = np.zeros(5, dtype=np.int64)
        atol = np.full(len(y0), self.atol)
        states, status, reached = compiled_loops.integrate(
            self.compiled, np.asarray(y0, dtype=float), t_eval, cuts, rtol=self.rtol, atol=atol,
            budget=self._budget.limit, stats=stats, progress=progress, method=self.integrator,
            rate_times=[float(t_eval[0]), *(self._past(tb) for tb in cuts)])
        self.n_rhs += int(stats[0])
        self.counts = dict(zip(("steps", "rejected", "jacobians", "factorizations"), map(int, stats[1:])))
        if status == BUDGET:
            raise self._budget.stopped(reached)
        if status != OK:
            why = ("the state's rate became non-finite; the motion diverged" if status == NON_FINITE
                   else "the required step size is less than the spacing between numbers")
            raise SolverError(f"{self.integrator} failed at t = {reached:.6g} (of {float(t_eval[-1]):.6g}): {why}")
        return states


def simulate(scenario: Scenario, *, progress: Callable[[float], None] | None = None,
             options: GalerkinOptions | None = None) -> Solution:
    """Run ``scenario`` with the standalone solver.

    Parameters
    ----------
    scenario : Scenario
    progress : callable, optional
        Called as ``progress(t)`` with the integrator's current time.
    options : GalerkinOptions, optional

    Returns
    -------
    Solution
    """
    model = GalerkinModel(scenario, options=options)
    t_eval = scenario.output_times()
    start = time.perf_counter()
    states = model.integrate(model.initial_state(), t_eval, progress=progress)
    wall = time.perf_counter() - start
    zeta, zeta_dot = model.coordinates(states)
    info = RunInfo(engine="galerkin", deformation=scenario.deformation.name, method=model.integrator,
                   rtol=model.rtol, atol=model.atol, wall_time=wall, versions=package_versions(),
                   details={"n_rhs": model.n_rhs, "backend": model.backend, "tolerances": model.tolerance_choice,
                            **model.counts})
    return Solution.from_coordinates(scenario, t_eval, zeta, zeta_dot, info,
                                     outputs=model.model.load_outputs(zeta, zeta_dot))

