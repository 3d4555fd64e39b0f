"""The standalone solver of the spatial model: :class:`SpatialGalerkinModel` and :func:`simulate_spatial`.

State ``y = (d, p, q, v, omega, q_dot)``, ``n_state = 13 + 2 m``: the frame origin (global), the frame's unit
quaternion ``p`` (scalar first; the rotation is singularity-free), the elastic amplitudes, and the velocity
coordinates of :mod:`~exu_floatbeam.model.spatial_body` (``omega`` in body components). The rates are

    d_dot = v,   p_dot = 1/2 p (x) (0, omega),   q_dot,   M(R, q) nu_dot = Q_v + Q_c(t) + Q_e(q),

with ``R = R(p / |p|)``: the exact flow keeps ``|p| = 1`` (``p . p_dot = 0``), the normalization removes the
integrator's drift from the physics, and the quaternion is normalized at the output times. Integration is split
at the substrate's curvature breakpoints as in the planar engine; the compiled backend
(:mod:`exu_floatbeam.kernels.spatial_packing`) runs the package's DOP853 and Radau loops, the numpy backend
scipy's ``solve_ivp`` on the reference model.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from .._validate import instance
from ..errors import ParameterError, SolverError
from ..model.rotations import quaternion_rate, quaternion_to_matrix
from ..results import RunInfo, package_versions
from ..spatial_discretization import spatial_discrete_model
from ..spatial_results import SpatialSolution
from ..spatial_scenario import SpatialScenario
from ..variant_choices import OFF_ON
from .budget import Budget
from .engine import IMPLICIT, GalerkinOptions, scipy_segments

# the compiled step loops the spatial state can use: DOP853. The compiled Radau loop solves its Newton systems at
# half size, which needs a state (x, x_dot) whose first half's rate is its second half; the spatial state's
# quaternion rate is not its angular velocity, so the stiff spatial runs take scipy's Radau with the compiled
# right-hand side and Jacobian
SPATIAL_COMPILED_LOOPS = ("DOP853",)

SPATIAL_SUPPORTED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": ("dynamic",),
    "head_feedback": ("frame", "section"),
    "shape_feedback": ("modal", "nodal"),
    "basis": ("free_free", "curvature", "attachment", "krylov"),
    "elastic": ("linear", "exact_strain"),
    "path_following": OFF_ON,
}
"""The choices of each SpatialScenario field the standalone solver runs."""


class _SpatialBudget(Budget):
    """The evaluation budget, its message without the planar model's contact hint."""

    def _message(self) -> str:
        m = self.model
        return (f"{m.integrator} took more than {self.limit} right-hand sides to advance by one output step "
                f"({self.step:g}) and was stopped at t = {self.t_max:.6g} (of {m.scenario.t_end:.6g}); the step size "
                f"collapsed (a stiff head feedback with an explicit integrator, or tolerances too tight); the budget "
                f"is GalerkinOptions.max_evaluations_per_interval")


def resolve_spatial_integrator(scenario: SpatialScenario) -> str:
    """The method of ``scenario``: ``"auto"`` is Radau for the stiff section head, DOP853 otherwise.

    Parameters
    ----------
    scenario : SpatialScenario

    Returns
    -------
    str
    """
    if scenario.integrator != "auto":
        return scenario.integrator
    return "Radau" if scenario.head_feedback.stiff else "DOP853"


class SpatialGalerkinModel:
    """Right-hand side and helpers of one spatial scenario.

    Parameters
    ----------
    scenario : SpatialScenario
    options : GalerkinOptions, optional
    """

    def __init__(self, scenario: SpatialScenario, options: GalerkinOptions | None = None):
        instance("scenario", scenario, SpatialScenario)
        for name, choice in scenario.variant_choices().items():
            if choice not in SPATIAL_SUPPORTED_VARIANTS[name]:
                raise ParameterError(f"the standalone solver does not run the spatial {name}={choice!r} (its "
                                     f"choices: exu_floatbeam.galerkin.spatial_engine.SPATIAL_SUPPORTED_VARIANTS)")
        self.scenario = scenario
        self.options = options or GalerkinOptions()
        self.model = spatial_discrete_model(scenario)
        self.body, self.feedback, self.elastic = self.model.body, self.model.feedback, self.model.elastic
        self.m = self.body.n_elastic
        self.n_state = 13 + 2 * self.m
        self.compiled = self._compiled(self.options.backend)
        self.backend = "numpy" if self.compiled is None else "compiled"
        self.integrator = resolve_spatial_integrator(scenario)
        self.counts: dict = {}
        self.n_rhs = 0
        self._progress: Callable[[float], None] | None = None
        self._budget = _SpatialBudget(self)

    def _compiled(self, backend: str):
        if backend == "numpy":
            return None
        try:
            from ..kernels.spatial_packing import spatial_compiled_for
        except ImportError as err:
            if backend == "compiled":
                raise ParameterError(f"backend='compiled' needs numba, which cannot be imported ({err}); use "
                                     f"backend='numpy' or 'auto'") from err
            return None
        return spatial_compiled_for(backend, self.model)

    # -------------------------------------------------------------------- rhs
    def reference_rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state's rate by the numpy reference model (module docstring).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        m = self.m
        d, p, q = y[:3], y[3:7], y[7:7 + m]
        nu = y[7 + m:]
        rotation = quaternion_to_matrix(p)
        force = self.body.quadratic_velocity(rotation, q, nu[3:6], nu[6:])
        if self.scenario.path_following:
            force += self.feedback.loads(t, d, rotation, q, nu)
        force[6:] += self.elastic.force(q)
        out = np.empty(self.n_state)
        out[:3] = nu[:3]
        out[3:7] = quaternion_rate(p, nu[3:6])
        out[7:7 + m] = nu[6:]
        out[7 + m:] = self.body.accelerations(rotation, q, force)
        return out

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """First-order right-hand side for ``solve_ivp`` (compiled where it is, else the reference).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        self.n_rhs += 1
        if not np.isfinite(y).all():
            raise SolverError(f"the state became non-finite at t = {t:.6g} (of {self.scenario.t_end:.6g}); the motion "
                              f"diverged")
        self._budget.count(t)
        if self._progress is not None:
            self._progress(t)
        rate = self.reference_rhs(t, y) if self.compiled is None else self.compiled.rhs(t, y)
        if not np.isfinite(rate).all():
            raise SolverError(f"the state's rate became non-finite at t = {t:.6g} (of {self.scenario.t_end:.6g}); "
                              f"the motion diverged")
        return rate

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """Forward-difference Jacobian of the compiled right-hand side (for scipy's implicit methods).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state, n_state)
        """
        from .loop_shared import jacobian

        out = np.empty((self.n_state, self.n_state))
        jacobian(self.compiled.packed, float(t), np.asarray(y, dtype=float), self.compiled.rhs(t, y), out)
        self.n_rhs += self.n_state + 1
        return out

    # --------------------------------------------------------------- helpers
    def initial_state(self) -> np.ndarray:
        """The scenario's start: ``(d, p, q, v, omega, q_dot)``.

        Returns
        -------
        ndarray, shape (n_state,)
        """
        coordinates, velocities = self.model.initial_coordinates()
        return np.concatenate([coordinates, velocities])

    def coordinates(self, states: np.ndarray):
        """``(coordinates, velocities)`` of states, the quaternion normalized.

        Parameters
        ----------
        states : ndarray, shape (T, n_state)

        Returns
        -------
        coordinates : ndarray, shape (T, 7 + m)
        velocities : ndarray, shape (T, 6 + m)
        """
        states = np.atleast_2d(states)
        coordinates = states[:, :7 + self.m].copy()
        coordinates[:, 3:7] /= np.linalg.norm(coordinates[:, 3:7], axis=1, keepdims=True)
        return coordinates, states[:, 7 + self.m:].copy()

    def energy(self, y: np.ndarray) -> float:
        """Kinetic plus strain energy of a state.

        Parameters
        ----------
        y : ndarray, shape (n_state,)

        Returns
        -------
        float
        """
        m = self.m
        q = y[7:7 + m]
        return self.body.kinetic_energy(quaternion_to_matrix(y[3:7]), q, y[7 + m:]) + self.elastic.energy(q)

    def integrate(self, y0: np.ndarray, t_eval: np.ndarray, *, progress: Callable[[float], None] | None = None):
        """Integrate from ``t_eval[0]`` through ``t_eval``, split at the substrate's breakpoints.

        Parameters
        ----------
        y0 : ndarray, shape (n_state,)
        t_eval : ndarray, shape (T,)
        progress : callable, optional

        Returns
        -------
        ndarray, shape (T, n_state)
        """
        sc = self.scenario
        t_eval = np.asarray(t_eval, dtype=float)
        t0, t1 = float(t_eval[0]), float(t_eval[-1])
        cuts = [tb for tb in sc.breakpoint_times() if t0 < tb < t1]
        if self.compiled is not None and self.integrator in SPATIAL_COMPILED_LOOPS:
            return self._integrate_compiled(y0, t_eval, cuts, progress)
        jac = self.jacobian if self.compiled is not None and self.integrator in IMPLICIT else None
        self._progress = progress
        self._budget.start(t0)
        try:
            return scipy_segments(self.rhs, y0, t_eval, cuts, self.integrator, rtol=sc.rtol, atol=sc.atol, jac=jac)
        finally:
            self._progress = None

    def _integrate_compiled(self, y0, t_eval, cuts, progress):
        from . import compiled_loops
        from .loop_shared import BUDGET, NON_FINITE, OK

        stats = np.zeros(5, dtype=np.int64)
        atol = np.full(len(y0), self.scenario.atol)
        states, status, reached = compiled_loops.integrate(
            self.compiled, np.asarray(y0, dtype=float), t_eval, cuts, rtol=self.scenario.rtol, atol=atol,
            budget=self._budget.limit, stats=stats, progress=progress, method=self.integrator)
        self.n_rhs += int(stats[0])
        self.counts = dict(zip(("steps", "rejected", "jacobians", "factorizations"), map(int, stats[1:])))
        if status == BUDGET:
            raise self._budget.stopped(reached)
        if status != OK:
            why = ("the state's rate became non-finite; the motion diverged" if status == NON_FINITE
                   else "the required step size is less than the spacing between numbers")
            raise SolverError(f"{self.integrator} failed at t = {reached:.6g} (of {float(t_eval[-1]):.6g}): {why}")
        return states


def simulate_spatial(scenario: SpatialScenario, *, progress: Callable[[float], None] | None = None,
                     options: GalerkinOptions | None = None) -> SpatialSolution:
    """Run a spatial scenario with the standalone solver.

    Parameters
    ----------
    scenario : SpatialScenario
    progress : callable, optional
        ``progress(t)`` as the integration advances.
    options : GalerkinOptions, optional

    Returns
    -------
    SpatialSolution
    """
    model = SpatialGalerkinModel(scenario, options=options)
    t_eval = scenario.output_times()
    start = time.perf_counter()
    states = model.integrate(model.initial_state(), t_eval, progress=progress)
    wall = time.perf_counter() - start
    coordinates, velocities = model.coordinates(states)
    info = RunInfo(engine="galerkin", deformation=scenario.deformation.name, method=model.integrator,
                   rtol=scenario.rtol, atol=scenario.atol, wall_time=wall, versions=package_versions(),
                   details={"n_rhs": model.n_rhs, "backend": model.backend, **model.counts})
    return SpatialSolution.from_coordinates(scenario, t_eval, coordinates, velocities, info)
