"""The package's loads held to first order over each time step in one ``ObjectGenericODE2`` (``loads="held"``).

For the implicit solver (generalized-alpha): every load the package computes itself -- the exact-strain law's
part beyond the reduced stiffness, the head feedback (10a), (10b), the shape feedback (10c) with its conforming
terms, the plane friction, the substrate contact (its penalty and regularized friction, on the exact curve or the
facets: :func:`~exu_floatbeam.kernels.substrate_contact.station_contact`) -- goes into one ``ObjectGenericODE2``
on the body's rigid and modal nodes as

    forceVector = f0 - Jq zeta0 - Jv zeta_dot0,   stiffnessMatrix = -Jq,   dampingMatrix = -Jv,

the loads' first-order expansion about ``(t_{n+1}, zeta0, zeta_dot0)``, with ``f0``, ``Jq = df/dzeta``,
``Jv = df/dzeta_dot`` from one compiled call (:mod:`exu_floatbeam.kernels.linearized_loads`, analytic Jacobians).
Newton then sees the loads as linear C++ terms: no Python at its iterations. One Python call per step, Exudyn's
post-Newton user function, at the converged state of step n+1 (:meth:`HeldLoads.post_newton`):

* evaluates the loads and their Jacobians and compares the loads with the hold there; above ``tolerance``
  (largest difference of a generalized force, nondimensional) -- or if the step ended at another time than the
  hold was prepared for -- it re-expands the hold about the converged state and asks Exudyn to repeat the step's
  Newton (its discontinuous iteration, at most ``MAX_REPEATS`` times);
* otherwise expands the hold about the converged state for the next step, at ``t_{n+1} + h`` (only the head
  feedback depends on t: its part is re-evaluated there), plus the expansion's defect at the end of this step
  (the loads minus their first-order expansion there, ``f'' dzeta^2 / 2`` and smooth in time) as the estimate of
  the next one's (``extrapolate``): measured on the large-deformation start (n = 2, h = 0.01) the difference to
  the per-iteration laws fell from 5.0e-5 to 1.9e-5 without the check, the corrections at tolerance 1e-3 from
  192 to 22 in 300 steps; with the plane friction from 1.6e-5 to 1.0e-6.

Gravity stays Exudyn's ``LoadMassProportional``, modal damping the object's damping matrix; the contact can
instead be Exudyn's GeneralContact (``ExudynOptions.contact="general_contact"``, for contact with other Exudyn
bodies; slower, docs/performance.md). A user's elastic law or :class:`~exu_floatbeam.model.loads.BodyLoad` has
no compiled Jacobian: it stays an exact per-iteration contribution to the object's ``forceUserFunction``
(:attr:`HeldLoads.per_iteration` names them): a hold with finite-difference Jacobians would call the law 2n + 1
times per step (n = 3 + m), more than the 4-8 calls per step of the per-iteration form.
"""

from __future__ import annotations

import time

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from ..errors import ParameterError
from ..kernels.held_inputs import HeldEvaluator
from ..kernels.hold_step import (
    HOLD_EXTRAPOLATE,
    HOLD_MAX_ERROR,
    HOLD_MAX_REPEATS,
    HOLD_STATE_SIZE,
    HOLD_T,
    HOLD_T_LAST,
    HOLD_TOLERANCE,
    NOT_FINITE,
    REPEAT,
    REPEAT_DAMPING_CHANGED,
    gather_state,
    hand_over,
    hold_decision,
    hold_error,
    post_newton_step,
)
from ..model.elastic import ExactStrainForce, LinearElasticForce
from ..model.loads.body_forces import PlaneFriction
from ..model.loads.contact import SubstrateContact
from .body import PLANE, FloatBeamItems
from .user_functions import chain_post_newton, check_finite_state

MAX_REPEATS = 2          # re-expansions of one step's hold (Exudyn's discontinuous iterations: MAX_REPEATS + 1)
HELD_ELASTIC = (LinearElasticForce, ExactStrainForce)


def _initial_state(mbs, items: FloatBeamItems):
    """The object's coordinates and velocities (6 + m) from its nodes' initial values (before Assemble)."""
    rigid = np.asarray(mbs.GetNodeParameter(items.rigid_node, "initialCoordinates"), dtype=float)
    rigid_t = np.asarray(mbs.GetNodeParameter(items.rigid_node, "initialVelocities"), dtype=float)
    modal = np.asarray(mbs.GetNodeParameter(items.modal_node, "initialCoordinates"), dtype=float)
    modal_t = np.asarray(mbs.GetNodeParameter(items.modal_node, "initialCoordinates_t"), dtype=float)
    return np.concatenate([rigid, modal]), np.concatenate([rigid_t, modal_t])


class HeldLoads:
    """The held loads of one body (module docstring): its ``ObjectGenericODE2`` and the post-Newton refresh.

    Built by :func:`add_held_loads` (or the engine); parts are added before ``Assemble``
    (:meth:`set_feedback`, :meth:`add_friction`, :meth:`add_contact`).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    tolerance : float
        Largest accepted difference between the loads and their hold at a step's end (module docstring).

    Attributes
    ----------
    generic : int
        The ``ObjectGenericODE2``.
    step : float or None
        The solver's step (None: the first step's size, read from the solver).
    solver : exudyn solver or None
        The solver running (None: ``mbs.sys['dynamicSolver']``, which ``SolveDynamic`` sets).
    calls, steps, corrections : int
        Post-Newton calls, accepted steps, repeated Newton solves.
    max_error : float
        Largest accepted difference between the loads and their hold.
    python_time : float
        Seconds spent in :meth:`post_newton` (the run's Python).
    extrapolate : bool
        Add the last step's expansion defect to the next step's hold (module docstring; default True).
    per_iteration : tuple of str
        The body's loads that stay per-iteration Python (a user's law or load).
    """

    def __init__(self, mbs, items: FloatBeamItems, tolerance: float):
        self._hold = np.zeros(HOLD_STATE_SIZE)      # the compiled step's bookkeeping (kernels.hold_step)
        self._hold[HOLD_T_LAST], self._hold[HOLD_MAX_REPEATS] = np.nan, MAX_REPEATS
        self.mbs, self.items, self.tolerance = mbs, items, float(tolerance)
        body = items.body
        self.size = 6 + body.n_elastic
        self.index = np.concatenate([PLANE, 6 + np.arange(body.n_elastic)]).astype(np.int64)
        self.force = np.zeros(self.size)
        self.stiffness = np.zeros((self.size, self.size))
        self.damping = np.zeros((self.size, self.size))
        self.elastic = items.elastic if type(items.elastic) in HELD_ELASTIC else None
        if self.elastic is not None and "elastic law" in items.forces.names():
            items.forces.remove("elastic law")                 # now held
        self.feedback, self.friction, self.contact = None, None, None
        self.generic = mbs.AddObject(eii.ObjectGenericODE2(
            nodeNumbers=[items.rigid_node, items.modal_node], massMatrix=exu.MatrixContainer(),
            stiffnessMatrix=exu.MatrixContainer(self.stiffness), dampingMatrix=exu.MatrixContainer(self.damping),
            forceVector=self.force.tolist()))
        self.step, self.solver, self.interval_end = None, None, None
        self.calls = self.steps = self.corrections = 0
        self.python_time = 0.0
        self._ltg = None
        self._last_jv = np.full((body.n_coordinates,) * 2, np.nan)
        self.extrapolate = True
        n = body.n_coordinates
        self._defect, self._added, self._expansion_defect = np.zeros(n), np.zeros(n), np.full(n, np.nan)
        self._zeta, self._zeta_dot = np.zeros(n), np.zeros(n)
        self._where_zeta = None
        self._repack()
        chain_post_newton(mbs, self.post_newton)

    @property
    def tolerance(self) -> float:
        """Largest accepted difference between the loads and their hold at a step's end."""
        return float(self._hold[HOLD_TOLERANCE])

    @tolerance.setter
    def tolerance(self, value: float) -> None:
        """Set the accepted difference.

        Parameters
        ----------
        value : float
        """
        self._hold[HOLD_TOLERANCE] = value

    @property
    def extrapolate(self) -> bool:
        """Add the last step's expansion defect to the next step's hold."""
        return bool(self._hold[HOLD_EXTRAPOLATE])

    @extrapolate.setter
    def extrapolate(self, value: bool) -> None:
        """Switch the defect's extrapolation.

        Parameters
        ----------
        value : bool
        """
        self._hold[HOLD_EXTRAPOLATE] = 1.0 if value else 0.0

    @property
    def max_error(self) -> float:
        """Largest accepted difference between the loads and their hold."""
        return float(self._hold[HOLD_MAX_ERROR])

    @property
    def per_iteration(self) -> tuple[str, ...]:
        """Names of the body's loads that stay per-iteration Python contributions."""
        return self.items.forces.names()

    def set_feedback(self, feedback) -> None:
        """Hold the path following ``feedback`` (a :class:`~exu_floatbeam.model.loads.feedback.FeedbackLoads`).

        Parameters
        ----------
        feedback : FeedbackLoads
        """
        self.feedback = feedback
        self._repack()

    def add_friction(self, load: PlaneFriction) -> None:
        """Hold the plane friction ``load``.

        Parameters
        ----------
        load : PlaneFriction
        """
        if self.friction is not None:
            raise ParameterError("this body already holds a plane friction; adding a second would sum the loads")
        self.friction = load
        self._repack()

    def add_contact(self, load: SubstrateContact) -> None:
        """Hold the substrate contact ``load`` (on facets, or on the exact geometry of a closed-form curve).

        Parameters
        ----------
        load : SubstrateContact
        """
        if self.contact is not None:
            raise ParameterError("this body already holds a substrate contact; adding a second would sum the loads")
        self.contact = load
        self._repack()

    def _repack(self) -> None:
        self._last_jv[:] = np.nan
        self.evaluator = HeldEvaluator(self.items.body, self.elastic if self.elastic is not None else
                                       LinearElasticForce(self.items.elastic.stiffness), self.feedback, self.friction,
                                       self.contact)
        self.prepare(0.0, *_initial_state(self.mbs, self.items))

    def prepare(self, t: float, coordinates: np.ndarray, velocities: np.ndarray) -> None:
        """Expand the loads about a state for a step ending at ``t`` and hand the expansion to Exudyn.

        Parameters
        ----------
        t : float
        coordinates, velocities : ndarray, shape (6 + m,)
            The object's coordinates (rigid node, then modal) and their rates.
        """
        zeta, zeta_dot = self._zeta, self._zeta_dot
        gather_state(coordinates, velocities, self.index, zeta, zeta_dot)
        self.evaluator.evaluate(t, zeta, zeta_dot, jacobian=True)
        self._added[:] = 0.0
        self._hand_over(t)

    def _hand_over(self, t: float) -> None:
        """The evaluator's last forces and Jacobians (at :attr:`_zeta`, time ``t``) to the GenericODE2."""
        ev = self.evaluator
        changed = hand_over(self._zeta, self._zeta_dot, ev.force, ev.jq, ev.jv, self._added, self.index, self.force,
                            self.stiffness, self.damping, self._last_jv)
        self._set(t, changed)

    def _set(self, t: float, damping_changed: bool) -> None:
        """Hand the hold's data to the GenericODE2 (prepared for a step ending at ``t``)."""
        mbs = self.mbs
        mbs.SetObjectParameter(self.generic, "stiffnessMatrix", self.stiffness)
        if damping_changed:
            mbs.SetObjectParameter(self.generic, "dampingMatrix", self.damping)
        mbs.SetObjectParameter(self.generic, "forceVector", self.force)
        self._hold[HOLD_T] = t

    def _where(self, mbs) -> np.ndarray:
        if self._ltg is None:
            ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(self.items.object), dtype=np.int64)
            self._ltg, self._where_zeta = ltg, np.ascontiguousarray(ltg[self.index])
        return self._where_zeta

    def _state(self, mbs):
        """The object's coordinates and velocities (6 + m) in the system."""
        self._where(mbs)
        data = mbs.systemData
        return data.GetODE2Coordinates()[self._ltg], data.GetODE2Coordinates_t()[self._ltg]

    def _solver_times(self, t: float):
        solver = self.solver if self.solver is not None else self.mbs.sys.get("dynamicSolver")
        it = solver.it if solver is not None else None
        if self.step is None and it is not None:
            self.step = float(it.currentStepSize)
        end = self.interval_end if self.interval_end is not None else (float(it.endTime) if it is not None else None)
        return self.step, end

    def next_time(self, t: float) -> float:
        """When the step after one ending at ``t`` ends (the step, cut at the interval's end).

        Parameters
        ----------
        t : float

        Returns
        -------
        float
        """
        step, end = self._solver_times(t)
        step = step if step else 0.0
        if end is not None and t < end - 1e-12 * (1.0 + abs(end)):
            return min(t + step, end)
        return t + step

    def post_newton(self, mbs, t) -> list:
        """Exudyn's post-Newton user function (module docstring).

        Parameters
        ----------
        mbs : exudyn.MainSystem
        t : float
            The end of the step (the converged state).

        Returns
        -------
        list of float
            ``[error, -1]``: an error above 1 repeats the step's Newton.
        """
        start = time.perf_counter()
        try:
            return self._post_newton(mbs, t)
        finally:
            self.python_time += time.perf_counter() - start

    def _post_newton(self, mbs, t) -> list:
        self.calls += 1
        data, ev = mbs.systemData, self.evaluator
        coordinates, velocities = data.GetODE2Coordinates(), data.GetODE2Coordinates_t()
        where, t_next = self._where(mbs), self.next_time(t)
        if ev.compiled:     # one compiled call: the check, the decision and the hold it leads to
            outcome = post_newton_step(t, t_next, coordinates, velocities, where, self._ltg, self.index, ev.ints,
                                       ev.floats, ev.target_model, ev.target, ev.target_next, ev.points,
                                       ev.projection, ev.force, ev.jq, ev.jv, ev.work, self.force, self.stiffness,
                                       self.damping, self._defect, self._added, self._expansion_defect,
                                       self._last_jv, self._zeta, self._zeta_dot, self._hold)
            if outcome == NOT_FINITE:
                check_finite_state(coordinates[where] + velocities[where], t)
            repeat = outcome in (REPEAT, REPEAT_DAMPING_CHANGED)
            self._set(t if repeat else t_next, outcome % 2 == 1)
        else:
            zeta, zeta_dot = self._zeta, self._zeta_dot
            if not gather_state(coordinates, velocities, where, zeta, zeta_dot):
                check_finite_state(zeta + zeta_dot, t)
            f = ev.evaluate(t, zeta, zeta_dot, jacobian=True)
            error = hold_error(self.index, self._ltg, coordinates, velocities, self.force, self.stiffness,
                               self.damping, f, self._defect)
            repeat = hold_decision(t, t_next, error, self._defect, self._added, self._expansion_defect, self._hold)
            if not repeat:
                ev.shift_time(t, t_next, zeta, zeta_dot)
            self._hand_over(t if repeat else t_next)
        if repeat:
            self.corrections += 1
            return [2.0, -1.0]
        self.steps += 1
        return [0.0, -1.0]

    def start_interval(self, solver, step: float, end: float) -> None:
        """Before a ``SolveSteps`` call: the hold of its first step from the system's current state.

        Parameters
        ----------
        solver : exudyn.MainSolverImplicitSecondOrder
        step : float
            The solver's step.
        end : float
            The interval's end.
        """
        self.solver, self.step, self.interval_end = solver, float(step), float(end)
        t = self.mbs.systemData.GetTime()
        coordinates, velocities = self._state(self.mbs)
        self.prepare(min(t + self.step, end), coordinates, velocities)

    def details(self) -> dict:
        """What the run's ``RunInfo.details`` reports of the hold.

        Returns
        -------
        dict
        """
        return {"hold_check_tolerance": self.tolerance, "hold_steps": self.steps, "hold_corrections":
                self.corrections, "hold_max_error": self.max_error, "hold_python_seconds": self.python_time,
                "per_iteration_loads": list(self.per_iteration),
                "held_contact": None if self.contact is None else self.contact.geometry}


def held_loads_of(mbs, items: FloatBeamItems, tolerance: float) -> HeldLoads:
    """The body's :class:`HeldLoads`, added at the first call (its tolerance is the first call's).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    tolerance : float

    Returns
    -------
    HeldLoads
    """
    held = items.forces.held
    if held is None:
        held = HeldLoads(mbs, items, tolerance)
        items.forces.held = held
    return held
