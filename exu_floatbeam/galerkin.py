"""Standalone Galerkin solver of the floating Timoshenko beam (numpy/scipy).

``mode="dynamic"``: the projected eq. (9) in the form derived from the
Lagrangian (DESIGN E2, E3; see :mod:`exu_floatbeam.body`),

    M(theta, q) zeta_ddot = Q_v(zeta, zeta_dot) - (0, 0, Kbar q) + Q_c(t, zeta, zeta_dot),

with the feedback loads Q_c of :mod:`exu_floatbeam.control`.

``mode="quasi_static"`` (paper Sec. 5, DESIGN E11): the deformation rows lose
all inertia terms, so ``q`` solves ``Kbar q = Q_c,q(t, rigid state, q)`` at every
instant (linear in q for the paper's modal shape feedback:
``(Kbar + K_b) q = f_b``); the rigid rows keep ``M_rr(theta, q)`` and the
centrifugal term at that deformation and drop every ``q_dot``, ``q_ddot`` term.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import lu_factor, lu_solve

from .body import FloatingBody, make_body, rotation
from .control import shape_load, substrate_gap, tracking_errors
from .loads import FeedbackLoads
from .errors import ParameterError, SolverError
from .parameters import Scenario
from .results import Solution


class GalerkinModel:
    """Right-hand side and helpers of one scenario (both modes).

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody, optional
        A body already built for ``scenario`` (its beam, n and stations).
    """

    def __init__(self, scenario: Scenario, body: FloatingBody | None = None):
        if not isinstance(scenario, Scenario):
            raise ParameterError(f"scenario must be a Scenario, got {type(scenario).__name__}")
        if scenario.mode == "quasi_static" and (scenario.head_feedback, scenario.shape_feedback) != ("frame", "modal"):
            raise ParameterError(
                "mode='quasi_static' is the paper's Sec. 5 model and supports only head_feedback='frame' with "
                f"shape_feedback='modal', got head_feedback={scenario.head_feedback!r}, "
                f"shape_feedback={scenario.shape_feedback!r}; use mode='dynamic' for the physical variants")
        self.scenario = scenario
        self.integrator = scenario.integrator
        if self.integrator == "auto":
            if scenario.mode == "quasi_static":
                self.integrator = "BDF"
            else:  # the section PD acts on the tiny rotary inertia of the head section: a pole near -1e4
                self.integrator = "Radau" if scenario.head_feedback == "section" else "DOP853"
        self.body = body if body is not None else make_body(scenario.beam, scenario.n, n_stations=scenario.n_stations)
        b = self.body
        n = b.n
        self.n = n
        self.n_coordinates = b.n_coordinates
        self.loads = FeedbackLoads(b, scenario.substrate, scenario.gains, scenario.speed,
                                   head_feedback=scenario.head_feedback, shape_feedback=scenario.shape_feedback,
                                   gap=scenario.gap)
        # quasi-static: (Kbar + K_b) q = f_b with a constant matrix
        k_qs = b.stiffness.copy()
        k_qs[n:2 * n, n:2 * n] += scenario.gains.shape_gain * self.loads.w_stations.T @ self.loads.w_weighted
        self._qs_factor = lu_factor(k_qs)
        self.n_rhs = 0
        self._progress: Callable[[float], None] | None = None

    def control_loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """Generalized feedback forces ``Q_c`` (head plus shape feedback), shape (3+3n,)."""
        return self.loads.loads(t, zeta, zeta_dot)

    def static_load(self, rigid: np.ndarray) -> np.ndarray:
        """Right-hand side ``f_b`` of the quasi-static problem ``(Kbar + K_b) q = f`` at frame ``rigid``, shape (3n,)."""
        n = self.n
        rhs = np.zeros(3 * n)
        if self.scenario.gains.shape_gain != 0.0:
            zeta = np.concatenate([rigid, np.zeros(3 * n)])
            load = self.loads.modal_shape_load(zeta, np.zeros(len(self.body.stations)))
            rhs[n:2 * n] = self.loads.w_weighted.T @ load
        return rhs

    def static_deformation(self, t: float, rigid: np.ndarray) -> np.ndarray:
        """Quasi-static modal amplitudes q for frame coordinates ``rigid = (d1, d2, theta)``, shape (3n,).

        ``t`` is unused (the paper's feedback (10c) does not depend on time); it keeps the signature of a state map.
        """
        return lu_solve(self._qs_factor, self.static_load(rigid))

    def static_deformations(self, rigid: np.ndarray) -> np.ndarray:
        """:meth:`static_deformation` for many frame states at once: rigid (T, 3) -> q (T, 3n)."""
        n, loads = self.n, self.loads
        rigid = np.asarray(rigid, dtype=float)
        rhs = np.zeros((len(rigid), 3 * n))
        if self.scenario.gains.shape_gain != 0.0:
            e1 = np.column_stack([np.cos(rigid[:, 2]), np.sin(rigid[:, 2])])
            e2 = np.column_stack([-e1[:, 1], e1[:, 0]])
            points = rigid[:, None, :2] + loads.p_local[None, :, None] * e1[:, None, :]      # (T, N, 2)
            normals = np.broadcast_to(e2[:, None, :], points.shape)
            gap = substrate_gap(self.scenario.substrate, points.reshape(-1, 2), normals.reshape(-1, 2))
            load = shape_load(self.scenario.gains, gap.reshape(points.shape[:2]), 0.0, loads.gap[1])
            rhs[:, n:2 * n] = load @ loads.w_weighted
        return lu_solve(self._qs_factor, rhs.T).T

    # -------------------------------------------------------------------- rhs
    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """First-order right-hand side for ``solve_ivp`` (raises SolverError on non-finite values)."""
        y_dot = self._rhs(t, y)   # a non-finite y comes back as y_dot = y
        if not np.isfinite(y_dot).all():
            raise SolverError(f"the state or its rate became non-finite at t = {t:.6g} "
                              f"(of {self.scenario.t_end:.6g}); the motion diverged")
        return y_dot

    def _rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.n_rhs += 1
        if not np.isfinite(y).all():
            return y  # reported by rhs()
        if self._progress is not None:
            self._progress(t)
        nc = self.n_coordinates
        b = self.body
        if self.scenario.mode == "dynamic":
            zeta, zeta_dot = y[:nc], y[nc:]
            q = zeta[3:]
            force = (b.quadratic_velocity(zeta[2], q, zeta_dot[2], zeta_dot[3:])
                     + self.loads.loads(t, zeta, zeta_dot))
            force[3:] -= b.stiffness @ q
            acc = b.accelerations(zeta[2], q, force)
            return np.concatenate([zeta_dot, acc])
        rigid, rigid_dot = y[:3], y[3:]
        q = self.static_deformation(t, rigid)
        mass, force = b.rigid_rows(rigid[2], q, rigid_dot[2])
        # quasi-static supports the paper's variants only: the head force acts at d, the torque on theta,
        # and the modal shape feedback acts on the b-rows, not on the rigid rows
        head_force, head_torque = self.loads.head_force_torque(t, rigid, rigid_dot)
        force[:2] += head_force
        force[2] += head_torque
        return np.concatenate([rigid_dot, np.linalg.solve(mass, force)])

    # --------------------------------------------------------------- helpers
    def initial_state(self) -> np.ndarray:
        """At rest and undeformed, head at eta(0) plus the offsets, theta = theta_eta(0) + offset."""
        sc = self.scenario
        head, angle = sc.initial_placement()
        rigid = np.array([head[0], head[1], angle])
        if sc.mode == "dynamic":
            return np.concatenate([rigid, np.zeros(3 * self.n), np.zeros(self.n_coordinates)])
        return np.concatenate([rigid, np.zeros(3)])

    def coordinates(self, t: float, y: np.ndarray):
        """``(zeta, zeta_dot)`` of a state; quasi-static modal velocities are NaN."""
        nc = self.n_coordinates
        if self.scenario.mode == "dynamic":
            return y[:nc], y[nc:]
        q = self.static_deformation(t, y[:3])
        return np.concatenate([y[:3], q]), np.concatenate([y[3:], np.full(3 * self.n, np.nan)])

    def energy(self, y: np.ndarray) -> float:
        """Kinetic plus strain energy of a dynamic state."""
        nc = self.n_coordinates
        zeta, zeta_dot = y[:nc], y[nc:]
        return self.body.kinetic_energy(zeta, zeta_dot) + self.body.strain_energy(zeta[3:])

    def integrate(self, y0: np.ndarray, t_eval: np.ndarray, *, progress: Callable[[float], None] | None = None):
        """Integrate from ``t_eval[0]`` through ``t_eval``, split at the substrate's breakpoints.

        Returns
        -------
        ndarray, shape (len(t_eval), len(y0))
        """
        sc = self.scenario
        t0, t1 = float(t_eval[0]), float(t_eval[-1])
        cuts = sorted(bp / sc.speed for bp in sc.substrate.breakpoints if t0 < bp / sc.speed < t1)
        edges = [t0, *cuts, t1]
        out = np.empty((len(t_eval), len(y0)))
        out[0] = y0
        y = np.asarray(y0, dtype=float)
        self._progress = progress
        try:
            for lo, hi in zip(edges[:-1], edges[1:]):
                inside = (t_eval > lo) & (t_eval <= hi)
                seg_t = t_eval[inside]
                if seg_t.size == 0 or seg_t[-1] < hi:
                    seg_t = np.append(seg_t, hi)  # the next segment restarts from the exact end state
                sol = solve_ivp(self.rhs, (lo, hi), y, method=self.integrator, t_eval=seg_t,
                                rtol=sc.rtol, atol=sc.atol)
                if sol.status != 0:
                    reached = sol.t[-1] if sol.t.size else lo
                    raise SolverError(f"{self.integrator} failed at t = {reached:.6g} (of {t1:.6g}): {sol.message}")
                if not np.all(np.isfinite(sol.y)):
                    bad = sol.t[np.argmax(~np.all(np.isfinite(sol.y), axis=0))]
                    raise SolverError(f"the state became non-finite at t = {bad:.6g} (of {t1:.6g})")
                out[inside] = sol.y.T[:np.count_nonzero(inside)]
                y = sol.y[:, -1]
        finally:
            self._progress = None
        return out


def output_times(scenario: Scenario) -> np.ndarray:
    """Output grid ``0, dt, 2 dt, ..., t_end`` (t_end always included)."""
    n = int(np.floor(scenario.t_end / scenario.output_step + 1e-9))
    t = np.arange(n + 1) * scenario.output_step
    if t[-1] < scenario.t_end - 1e-12:
        t = np.append(t, scenario.t_end)
    return t


def simulate(scenario: Scenario, *, progress: Callable[[float], None] | None = None) -> Solution:
    """Run ``scenario`` with the standalone solver.

    Parameters
    ----------
    scenario : Scenario
    progress : callable, optional
        Called as ``progress(t)`` with the integrator's current time.

    Returns
    -------
    Solution
    """
    model = GalerkinModel(scenario)
    t_eval = output_times(scenario)
    start = time.perf_counter()
    states = model.integrate(model.initial_state(), t_eval, progress=progress)
    wall = time.perf_counter() - start
    return solution_from_states(model, t_eval, states, wall)


def solution_from_states(model: GalerkinModel, t_eval: np.ndarray, states: np.ndarray, wall_time: float) -> Solution:
    """Assemble a :class:`Solution` from integrator states."""
    sc = model.scenario
    nc = model.n_coordinates
    if sc.mode == "dynamic":
        zeta, zeta_dot = states[:, :nc], states[:, nc:]
    else:  # the deformation is slaved to the rigid state and has no state velocity
        zeta = np.column_stack([states[:, :3], model.static_deformations(states[:, :3])])
        zeta_dot = np.column_stack([states[:, 3:], np.full((len(states), nc - 3), np.nan)])
    head_section = np.array([z[:2] + rotation(z[2]) @ (model.loads.head_shape @ z[3:]) for z in zeta])
    s = sc.speed * t_eval
    return Solution(t=t_eval, s=s, head=zeta[:, :2], theta=zeta[:, 2],
                    tracking_error=tracking_errors(sc.substrate, s, zeta[:, :2], zeta[:, 2]),
                    modal=zeta[:, 3:], velocity=zeta_dot, head_section=head_section, scenario=sc,
                    engine="galerkin", wall_time=wall_time, info={"n_rhs": model.n_rhs})
