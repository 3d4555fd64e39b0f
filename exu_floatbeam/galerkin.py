"""Standalone Galerkin solver of the floating Timoshenko beam (numpy/scipy).

``deformation="dynamic"``: the projected eq. (9) in the form derived from the
Lagrangian (see :mod:`exu_floatbeam.model.body` and docs/model.md),

    M(theta, q) zeta_ddot = Q_v(zeta, zeta_dot) + Q_e(q) + Q_c(t, zeta, zeta_dot),

with the elastic forces ``Q_e`` (``-Kbar q`` for the linear law) and the
feedback loads ``Q_c`` of :mod:`exu_floatbeam.model.feedback`.

``deformation="quasi_static"`` (paper Sec. 5): the deformation rows lose all
inertia terms, so ``q`` is the static response at every instant
(:class:`~exu_floatbeam.model.quasi_static.QuasiStaticDeformation`); the rigid
rows keep ``M_rr(theta, q)`` and the centrifugal term at that deformation and
drop every ``q_dot``, ``q_ddot`` term.

Each deformation variant has an adapter here (:data:`DEFORMATION_ADAPTERS`);
the head and shape feedback variants need none.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ._validate import instance, integer
from .errors import FloatBeamDeprecationWarning, ParameterError, SolverError
from .model.body import FloatingBody
from .model.contact import contact_step_hint, stiff_step
from .model.deformation import Dynamic, QuasiStatic
from .model.system import discrete_model
from .results import RunInfo, Solution, package_versions
from .scenario import Scenario

EXPLICIT = ("DOP853", "RK45")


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
    """

    max_evaluations_per_interval: int = 50_000

    def __post_init__(self):
        integer("max_evaluations_per_interval", self.max_evaluations_per_interval, 1)


def resolve_integrator(scenario: Scenario) -> str:
    """The scipy method of ``scenario`` (``"auto"`` resolved; see :class:`~exu_floatbeam.Scenario`).

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    str
    """
    if scenario.integrator != "auto":
        return scenario.integrator
    if not scenario.deformation.inertia:
        return "BDF"
    return "Radau" if scenario.head_feedback.stiff else "DOP853"


class DeformationRows:
    """The standalone solver's adapter of a deformation variant: its state vector and right-hand side.

    Parameters
    ----------
    model : GalerkinModel
    """

    def __init__(self, model: GalerkinModel):
        self.model = model

    def initial_state(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The integrator state of the generalized coordinates and velocities.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        raise NotImplementedError

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state's rate.

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        raise NotImplementedError

    def coordinates(self, states: np.ndarray):
        """``(zeta, zeta_dot)`` of integrator states.

        Parameters
        ----------
        states : ndarray, shape (T, n_state)

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)
        """
        raise NotImplementedError


class DynamicRows(DeformationRows):
    """State ``y = (zeta, zeta_dot)``; the full equations of motion."""

    def initial_state(self, zeta, zeta_dot):
        """See :meth:`DeformationRows.initial_state`."""
        return np.concatenate([zeta, zeta_dot])

    def rhs(self, t, y):
        """See :meth:`DeformationRows.rhs`."""
        m, nc = self.model, self.model.n_coordinates
        zeta, zeta_dot = y[:nc], y[nc:]
        q = zeta[3:]
        force = m.body.quadratic_velocity(zeta[2], q, zeta_dot[2], zeta_dot[3:])
        if m.scenario.path_following:
            force += m.loads.loads(t, zeta, zeta_dot)
        force[3:] += m.elastic.force(q)
        if m.model.loads:
            force += m.model.load_forces(t, zeta, zeta_dot)
        return np.concatenate([zeta_dot, m.body.accelerations(zeta[2], q, force)])

    def coordinates(self, states):
        """See :meth:`DeformationRows.coordinates`."""
        nc = self.model.n_coordinates
        return states[:, :nc], states[:, nc:]


class QuasiStaticRows(DeformationRows):
    """State ``y = (d1, d2, theta, rates)``; the deformation is the static response (paper Sec. 5)."""

    def initial_state(self, zeta, zeta_dot):
        """See :meth:`DeformationRows.initial_state`."""
        return np.concatenate([zeta[:3], zeta_dot[:3]])

    def rhs(self, t, y):
        """See :meth:`DeformationRows.rhs`."""
        m = self.model
        rigid, rigid_dot = y[:3], y[3:]
        q = m.quasi_static.deformation(rigid)
        mass, force = m.body.rigid_rows(rigid[2], q, rigid_dot[2])
        # a quasi-static head variant reads and loads the frame only; the linear shape feedback loads the q-rows
        head_force, head_torque = m.loads.head_force_torque(t, rigid, rigid_dot)
        force[:2] += head_force
        force[2] += head_torque
        return np.concatenate([rigid_dot, np.linalg.solve(mass, force)])

    def coordinates(self, states):
        """See :meth:`DeformationRows.coordinates`."""
        nc = self.model.n_coordinates
        zeta = np.column_stack([states[:, :3], self.model.quasi_static.deformations(states[:, :3])])
        # the deformation is slaved to the rigid state and has no state velocity
        zeta_dot = np.column_stack([states[:, 3:], np.full((len(states), nc - 3), np.nan)])
        return zeta, zeta_dot


DEFORMATION_ADAPTERS = {Dynamic: DynamicRows, QuasiStatic: QuasiStaticRows}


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
    """

    def __init__(self, scenario: Scenario, body: FloatingBody | None = None, options: GalerkinOptions | None = None,
                 loads: tuple = ()):
        instance("scenario", scenario, Scenario)
        adapter = DEFORMATION_ADAPTERS.get(type(scenario.deformation))
        if adapter is None:
            raise ParameterError(f"the standalone solver has no adapter for deformation={scenario.deformation!r}; "
                                 f"it supports {', '.join(c.name for c in DEFORMATION_ADAPTERS)}")
        self.scenario = scenario
        self.options = options or GalerkinOptions()
        self.model = discrete_model(scenario, body, loads)
        self.body, self.loads, self.elastic = self.model.body, self.model.feedback, self.model.elastic
        self.quasi_static = self.model.quasi_static
        self.n_coordinates = self.body.n_coordinates
        self.integrator = resolve_integrator(scenario)
        # contact: steps that resolve a station's contact vibration (or a step from free flight tunnels the layer)
        self.max_step = stiff_step(scenario) or np.inf
        self.rows = adapter(self)
        self.n_rhs = 0
        self._progress: Callable[[float], None] | None = None
        self._budget = _Budget(self)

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
        y_dot = self.rows.rhs(t, y)
        if not np.isfinite(y_dot).all():
            raise SolverError(f"the state's rate became non-finite at t = {t:.6g} (of {self.scenario.t_end:.6g}); "
                              f"the motion diverged")
        return y_dot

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

    def static_deformations(self, rigid: np.ndarray) -> np.ndarray:
        """Deprecated: ``model.quasi_static.deformations(rigid)`` (the static solve moved to the model layer).

        Parameters
        ----------
        rigid : ndarray, shape (T, 3)

        Returns
        -------
        ndarray, shape (T, m)
        """
        import warnings
        warnings.warn("GalerkinModel.static_deformations is deprecated; use model.quasi_static.deformations",
                      FloatBeamDeprecationWarning, stacklevel=2)
        return self.quasi_static.deformations(rigid)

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
            ``progress(t)`` at every right-hand side.

        Returns
        -------
        ndarray, shape (T, n_state)
        """
        sc = self.scenario
        t_eval = np.asarray(t_eval, dtype=float)
        t0, t1 = float(t_eval[0]), float(t_eval[-1])
        cuts = [tb for tb in sc.breakpoint_times() if t0 < tb < t1]
        edges = [t0, *cuts, t1]
        out = np.empty((len(t_eval), len(y0)))
        out[0] = y0
        y = np.asarray(y0, dtype=float)
        self._progress = progress
        self._budget.start(t0)
        try:
            for lo, hi in zip(edges[:-1], edges[1:]):
                inside = (t_eval > lo) & (t_eval <= hi)
                seg_t = t_eval[inside]
                if seg_t.size == 0 or seg_t[-1] < hi:
                    seg_t = np.append(seg_t, hi)  # the next segment restarts from the exact end state
                sol = solve_ivp(self.rhs, (lo, hi), y, method=self.integrator, t_eval=seg_t,
                                rtol=sc.rtol, atol=sc.atol, max_step=self.max_step)
                if sol.status != 0:
                    reached = sol.t[-1] if sol.t.size else lo
                    raise SolverError(f"{self.integrator} failed at t = {reached:.6g} (of {t1:.6g}): {sol.message}")
                out[inside] = sol.y.T[:np.count_nonzero(inside)]
                y = sol.y[:, -1]
        finally:
            self._progress = None
        return out


class _Budget:
    """Counts right-hand sides while the integrator advances by one output step; raises when they run out."""

    def __init__(self, model: GalerkinModel):
        self.model = model
        self.limit = model.options.max_evaluations_per_interval
        self.step = model.scenario.output_step
        self.start(0.0)

    def start(self, t0: float) -> None:
        """Begin counting at ``t0``.

        Parameters
        ----------
        t0 : float
        """
        self.mark, self.since, self.t_max = t0 + self.step, 0, t0

    def count(self, t: float) -> None:
        """Count one right-hand side at ``t``; raise a SolverError once the budget of the interval is spent.

        Parameters
        ----------
        t : float
        """
        self.t_max = max(self.t_max, t)
        if self.t_max >= self.mark:
            self.mark, self.since = self.t_max + self.step, 0
        self.since += 1
        if self.since > self.limit:
            raise SolverError(self._message())

    def _message(self) -> str:
        m = self.model
        hint = (f"; the system is stiff for the explicit {m.integrator}: use an implicit integrator "
                f"(Scenario(integrator='Radau') or 'BDF'), or smaller gains" if m.integrator in EXPLICIT else
                "; the step size collapsed (tolerances too tight for the motion, or the motion diverges)")
        return (f"{m.integrator} took more than {self.limit} right-hand sides to advance by one output step "
                f"({self.step:g}) and was stopped at t = {self.t_max:.6g} (of {m.scenario.t_end:.6g}){hint}"
                f"{contact_step_hint(m.scenario)}; the budget is GalerkinOptions.max_evaluations_per_interval")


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
                   rtol=scenario.rtol, atol=scenario.atol, wall_time=wall, versions=package_versions(),
                   details={"n_rhs": model.n_rhs})
    return Solution.from_coordinates(scenario, t_eval, zeta, zeta_dot, info,
                                     outputs=model.model.load_outputs(zeta, zeta_dot))


def solution_from_states(model: GalerkinModel, t_eval: np.ndarray, states: np.ndarray, wall_time: float) -> Solution:
    """Deprecated: a Solution from integrator states; use ``Solution.from_coordinates``.

    Parameters
    ----------
    model : GalerkinModel
    t_eval : ndarray, shape (T,)
    states : ndarray, shape (T, n_state)
    wall_time : float

    Returns
    -------
    Solution
    """
    import warnings
    warnings.warn("galerkin.solution_from_states is deprecated; use Solution.from_coordinates(scenario, t, "
                  "*model.coordinates(states), info)", FloatBeamDeprecationWarning, stacklevel=2)
    zeta, zeta_dot = model.coordinates(states)
    info = RunInfo(engine="galerkin", deformation=model.scenario.deformation.name, method=model.integrator,
                   rtol=model.scenario.rtol, atol=model.scenario.atol, wall_time=wall_time)
    return Solution.from_coordinates(model.scenario, t_eval, zeta, zeta_dot, info)


def __getattr__(name: str):
    if name == "output_times":   # moved to Scenario.output_times
        import warnings
        warnings.warn("exu_floatbeam.galerkin.output_times(scenario) is deprecated; use scenario.output_times()",
                      FloatBeamDeprecationWarning, stacklevel=2)
        return Scenario.output_times
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
