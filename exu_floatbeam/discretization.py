"""The discrete model of one Scenario, as both engines build it: body, elastic forces, feedback, loads.

This is the one place where a :class:`~exu_floatbeam.scenario.Scenario`'s
variants turn into the objects of :mod:`exu_floatbeam.model` that the engines
use: the basis (``scenario.basis``) and the body on its Gauss-Lobatto stations
(:func:`build_body`), the bound elastic law (``scenario.elastic``), the
feedback loads (``scenario.head_feedback``, ``scenario.shape_feedback``, ...),
the loads beyond the feedback (:func:`scenario_loads`) and, for the
quasi-static deformation, its static solver (:func:`discrete_model`). It sits
above the scenario, which sits above the model: the model never sees a
Scenario, only the checked values it carries, so its constructors trust them.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ._validate import instance
from .errors import ParameterError, SolverError
from .model.body import FloatingBody, assemble_body
from .model.elastic import ElasticForce
from .model.loads.base import BodyLoad
from .model.loads.body_forces import Gravity, ModalDamping, PlaneFriction
from .model.loads.contact import SubstrateContact
from .model.loads.feedback import FeedbackLoads
from .model.loads.muscle import MuscleCouple, RotationDamping
from .model.quasi_static import QuasiStaticDeformation
from .scenario import Scenario
from .variant_choices import USER_DEFINED, choice_name

# The standalone solver's default budget (GalerkinOptions.max_evaluations_per_interval) and the fewest right-hand
# sides a step of each of its methods takes (DOP853: 12 stages, RK45: 6; an implicit step at least one).
DEFAULT_EVALUATIONS_PER_INTERVAL = 50_000
_EVALUATIONS_PER_STEP = {"DOP853": 12, "RK45": 6}



@dataclass(frozen=True, eq=False)
class DiscreteModel:
    """The objects both engines build from a Scenario (see :func:`discrete_model`).

    Attributes
    ----------
    scenario : Scenario
    body : FloatingBody
    elastic : ElasticForce
    feedback : FeedbackLoads
    quasi_static : QuasiStaticDeformation or None
        The static solver (``deformation="quasi_static"`` only).
    loads : tuple of BodyLoad
        Loads beyond the feedback (the load catalogue, :mod:`exu_floatbeam.model.loads`).
    """

    scenario: Scenario
    body: FloatingBody
    elastic: ElasticForce
    feedback: FeedbackLoads
    quasi_static: QuasiStaticDeformation | None
    loads: tuple[BodyLoad, ...] = ()

    def load_forces(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The sum of :attr:`loads`' generalized forces.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3 + m,)

        Returns
        -------
        ndarray, shape (3 + m,)
        """
        out = np.zeros(self.body.n_coordinates)
        for load in self.loads:
            out += load.generalized_force(t, zeta, zeta_dot)
        return out

    def initial_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """At rest and undeformed at the scenario's initial placement.

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (3+m,)
        """
        head, angle = self.scenario.initial_placement()
        zeta = np.zeros(self.body.n_coordinates)
        zeta[:3] = head[0], head[1], angle
        zeta_dot = np.zeros_like(zeta)
        zeta_dot[:2] = self.scenario.initial_velocity
        return zeta, zeta_dot

    def load_outputs(self, zeta: np.ndarray, zeta_dot: np.ndarray) -> dict:
        """What the loads report at the output times (contact forces, friction), for the Solution's ``outputs``.

        Parameters
        ----------
        zeta, zeta_dot : ndarray, shape (T, 3 + m)

        Returns
        -------
        dict of str to ndarray
            Arrays of leading dimension T (empty when no load reports anything).
        """
        return load_outputs(self.loads, zeta, zeta_dot)


def load_outputs(loads, zeta: np.ndarray, zeta_dot: np.ndarray) -> dict:
    """The ``outputs(zeta, zeta_dot)`` of every load that has them, merged.

    Parameters
    ----------
    loads : iterable of BodyLoad
    zeta, zeta_dot : ndarray, shape (T, 3 + m)

    Returns
    -------
    dict of str to ndarray
    """
    out = {}
    for load in loads:
        if hasattr(load, "outputs"):
            out.update(load.outputs(np.atleast_2d(zeta), np.atleast_2d(zeta_dot)))
    return out


def build_body(scenario: Scenario) -> FloatingBody:
    """The discrete body of ``scenario``: its basis built for its beam, on its stations.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    FloatingBody
    """
    return _body(instance("scenario", scenario, Scenario))


class _BuiltCache:
    """The bodies (and their bound elastic laws) built for the package's own bases, most recent first.

    Building the body of a Krylov or free-free basis evaluates its fields on the stations and on the
    quadrature points (0.1-0.2 s); a run built it twice (the engine's model, the Solution's assembly) and a third
    time for :attr:`~exu_floatbeam.results.Solution.body`, and every further run of the same beam and basis again.
    The key is what the body depends on, all immutable: the beam, the basis family (a frozen variant, compared by
    its parameters), ``n_modes`` and the station count. A user's basis family or :class:`~exu_floatbeam.model.basis.
    Basis` object is built anew each time (the package cannot know that it stays unchanged). The cached bodies'
    arrays are read-only, so that no caller can change another run's body.
    """

    def __init__(self, size: int):
        self.size = size
        self.entries: OrderedDict = OrderedDict()

    def get(self, key, build):
        """The entry of ``key``, built by ``build()`` (and kept, the least recently used dropped) where it is missing.

        Parameters
        ----------
        key : hashable
        build : callable
            ``build()`` returns the entry.

        Returns
        -------
        object
        """
        if key in self.entries:
            self.entries.move_to_end(key)
            return self.entries[key]
        value = build()
        self.entries[key] = value
        while len(self.entries) > self.size:
            self.entries.popitem(last=False)
        return value

    def clear(self) -> None:
        self.entries.clear()


_BODIES = _BuiltCache(16)
_ELASTIC = _BuiltCache(16)


def clear_caches() -> None:
    """Forget the bodies and bound elastic laws built so far (they are rebuilt on the next use)."""
    _BODIES.clear()
    _ELASTIC.clear()


def _freeze(body: FloatingBody) -> FloatingBody:
    for value in vars(body).values():
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return body


def _body(scenario: Scenario) -> FloatingBody:
    family = scenario.basis
    if choice_name(family) == USER_DEFINED or family.name == "custom":
        return _build_body(scenario)
    key = (scenario.beam, family, scenario.n_modes, scenario.n_stations)
    return _BODIES.get(key, lambda: _freeze(_build_body(scenario)))


def _build_body(scenario: Scenario) -> FloatingBody:
    basis = scenario.basis.build(scenario.beam, scenario.n_modes)
    n_stations = basis.default_station_count() if scenario.n_stations is None else scenario.n_stations
    return assemble_body(scenario.beam, basis, n_stations)


def bound_elastic(scenario: Scenario, body: FloatingBody) -> ElasticForce:
    """The elastic forces of ``scenario.elastic`` for ``body`` (reused for a body of the cache; trusts them).

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody
        Built for ``scenario`` (:func:`build_body`).

    Returns
    -------
    ElasticForce
    """
    law = scenario.elastic
    if choice_name(law) == USER_DEFINED or not any(b is body for b in _BODIES.entries.values()):
        return law.bind(body)
    return _ELASTIC.get((law, body), lambda: law.bind(body))   # the body by identity (eq=False)


def scenario_loads(scenario: Scenario, body: FloatingBody) -> tuple[BodyLoad, ...]:
    """The loads beyond the feedback that ``scenario`` asks for (none in the paper's model); trusts its arguments.

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody
        Built for ``scenario`` (:func:`build_body`).

    Returns
    -------
    tuple of BodyLoad
        Gravity, substrate contact (on ``scenario.contact.geometry``), plane friction, modal damping, muscle
        couples and rotation damping, those the scenario asks for, in this order.
    """
    loads: list[BodyLoad] = []
    if scenario.gravity > 0.0:
        loads.append(Gravity(body, scenario.gravity, scenario.gravity_direction))
    if scenario.contact is not None:
        loads.append(SubstrateContact(body, scenario.substrate, scenario.contact))
    if scenario.plane_friction is not None:
        loads.append(PlaneFriction(body, scenario.plane_friction))
    if scenario.modal_damping > 0.0:
        loads.append(ModalDamping(body, scenario.modal_damping))
    if scenario.muscle_torques is not None:
        loads.append(MuscleCouple(body, scenario.muscle_torques))
    if scenario.rotation_damping > 0.0:
        loads.append(RotationDamping(body, scenario.rotation_damping))
    return tuple(loads)


def feedback_loads(scenario: Scenario, body: FloatingBody) -> FeedbackLoads:
    """The path-following feedback (10a)-(10c) of ``scenario`` on ``body``; trusts its arguments.

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody
        Built for ``scenario`` (:func:`build_body`).

    Returns
    -------
    FeedbackLoads
    """
    return FeedbackLoads(body, scenario.substrate, scenario.gains, scenario.speed,
                         head_feedback=scenario.head_feedback, shape_feedback=scenario.shape_feedback,
                         gap=np.array(scenario.gap), orientation_target=scenario.orientation_target,
                         curvature_feedforward=scenario.curvature_feedforward,
                         spring_reaction=scenario.spring_reaction, head_ramp=scenario.head_ramp)


def discrete_model(scenario: Scenario, body: FloatingBody | None = None,
                   loads: tuple[BodyLoad, ...] = (), *,
                   max_evaluations_per_interval: int = DEFAULT_EVALUATIONS_PER_INTERVAL) -> DiscreteModel:
    """Everything an engine needs of ``scenario`` (the body rebuilt unless given).

    Parameters
    ----------
    scenario : Scenario
    body : FloatingBody, optional
        A body already built for ``scenario`` (:func:`build_body`).
    loads : tuple of BodyLoad
        Loads beyond the feedback and those the scenario asks for (:func:`scenario_loads`).
    max_evaluations_per_interval : int
        The standalone solver's budget of right-hand sides per output interval: a contact or plane friction
        whose stable step needs more is refused before anything is built (:func:`check_stiff_steps`).

    Returns
    -------
    DiscreteModel
    """
    instance("scenario", scenario, Scenario)
    check_stiff_steps(scenario, max_evaluations_per_interval)
    body = _body(scenario) if body is None else instance("body", body, FloatingBody)
    elastic = bound_elastic(scenario, body)
    feedback = feedback_loads(scenario, body)
    quasi = None if scenario.deformation.inertia else QuasiStaticDeformation(feedback, elastic)
    all_loads = scenario_loads(scenario, body) + tuple(instance("loads", load, BodyLoad) for load in loads)
    if all_loads and quasi is not None:
        raise ParameterError(f"deformation='quasi_static' carries the feedback only; the loads "
                             f"{', '.join(load.name for load in all_loads)} need deformation='dynamic'")
    names = [load.name for load in all_loads]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise ParameterError(f"the body has {', '.join(twice)} twice (a body takes one load of a name: the "
                             f"scenario's and the extra loads would add up)")
    model = DiscreteModel(scenario=scenario, body=body, elastic=elastic, feedback=feedback, quasi_static=quasi,
                          loads=all_loads)
    zeta0, _ = model.initial_coordinates()
    for load in all_loads:
        if hasattr(load, "check_start"):
            load.check_start(zeta0)
    return model


def stiff_step(scenario: Scenario) -> float | None:
    """The largest stable explicit step of a scenario's contact and plane friction, or None without them.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    float or None
    """
    steps = []
    if scenario.contact is not None:
        steps.append(scenario.contact.stable_step(scenario.gravity))
    if scenario.plane_friction is not None:
        steps.append(scenario.plane_friction.stable_step())
    return min(steps) if steps else None


def check_stiff_steps(scenario: Scenario, max_evaluations_per_interval: int = DEFAULT_EVALUATIONS_PER_INTERVAL
                      ) -> None:
    """Refuse up front a run whose contact or plane friction needs more steps per output interval than the budget.

    The standalone solver limits its steps to :func:`stiff_step`; with ``output_step / h`` steps of at least
    the method's stages each, a run beyond the budget would stop with the budget's error after spending it.

    Parameters
    ----------
    scenario : Scenario
    max_evaluations_per_interval : int
        Right-hand sides allowed per output interval.

    Raises
    ------
    SolverError
        Naming the stiffness (or friction), the step it needs, the steps per output interval and what fits.
    """
    step = stiff_step(scenario)
    if step is None:
        return
    method = scenario.integrator
    if method == "auto":
        method = "Radau" if scenario.head_feedback.stiff else "DOP853"
    per_step = _EVALUATIONS_PER_STEP.get(method, 1)
    steps = scenario.output_step / step
    if steps * per_step <= max_evaluations_per_interval:
        return
    fits = per_step * scenario.output_step / max_evaluations_per_interval     # the smallest step the budget allows
    causes = []
    contact = scenario.contact
    if contact is not None:
        zeta = contact.damping_ratio
        k_max = (2.8 / (fits * (zeta + np.sqrt(1.0 + zeta ** 2)))) ** 2
        if contact.stiffness > k_max:
            causes.append(f"Contact(stiffness={contact.stiffness:g}) (at most {k_max:.3g} fits)")
        rate = contact.friction * max(scenario.gravity, 0.0) / contact.regularization_velocity
        if rate * fits > 2.8:
            v_min = fits * rate / 2.8 * contact.regularization_velocity
            causes.append(f"friction={contact.friction:g} with regularization_velocity="
                          f"{contact.regularization_velocity:g} (at least {v_min:.3g} fits)")
    if scenario.plane_friction is not None and scenario.plane_friction.stable_step() < fits:
        causes.append("the plane friction's regularization")
    raise SolverError(
        f"{' and '.join(causes) or 'the contact'} makes the motion stiff: an explicit solver needs steps below "
        f"h = {step:.3g}, {steps:.3g} steps per output interval of {scenario.output_step:g} ({method}: "
        f"{steps * per_step:.3g} right-hand sides, more than the budget of {max_evaluations_per_interval}); "
        f"refused before the run (docs/contact.md): lower the stiffness, raise regularization_velocity, or a "
        f"smaller output_step with a larger budget")


def contact_step_hint(scenario: Scenario) -> str:
    """The clause an integrator failure of a contact scenario adds: the step size an explicit solver needs.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    str
        Empty without contact and plane friction.
    """
    step = stiff_step(scenario)
    if step is None:
        return ""
    return (f"; contact makes the motion stiff: an explicit solver needs steps below h = {step:.3g} (contact "
            f"stiffness sqrt(k) and friction mu g / v_reg, docs/contact.md); lower the stiffness, raise "
            f"regularization_velocity, or allow more steps")
