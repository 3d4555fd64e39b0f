"""The discrete model of one SpatialScenario, as both engines build it: body, elastic forces, feedback.

The spatial twin of :mod:`exu_floatbeam.discretization`: the scenario's basis family built for each bending
plane and the body on its stations (:func:`build_spatial_body`), the bound elastic law and the feedback loads
(:func:`spatial_discrete_model`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import instance
from .model.elastic import ElasticForce
from .model.loads.spatial_feedback import SpatialFeedbackLoads, roll_inertia_ratio
from .model.rotations import matrix_to_quaternion
from .model.spatial_basis import build_spatial_basis
from .model.spatial_body import SpatialBody, assemble_spatial_body
from .model.spatial_elastic import bind_spatial_elastic
from .spatial_scenario import SpatialScenario


@dataclass(frozen=True, eq=False)
class SpatialDiscreteModel:
    """The objects both engines build from a SpatialScenario (:func:`spatial_discrete_model`).

    Attributes
    ----------
    scenario : SpatialScenario
    body : SpatialBody
    elastic : ElasticForce
    feedback : SpatialFeedbackLoads
    """

    scenario: SpatialScenario
    body: SpatialBody
    elastic: ElasticForce
    feedback: SpatialFeedbackLoads

    def initial_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """At rest (or with the scenario's initial velocity) and undeformed at the initial placement.

        Returns
        -------
        coordinates : ndarray, shape (7 + m,)
            ``(d, p, q)`` with the unit quaternion ``p`` (scalar first) of the orientation.
        velocities : ndarray, shape (6 + m,)
            ``(v, omega, q_dot)``.
        """
        head, rotation = self.scenario.initial_placement()
        m = self.body.n_elastic
        coordinates = np.concatenate([head, matrix_to_quaternion(rotation), np.zeros(m)])
        velocities = np.zeros(6 + m)
        velocities[:3] = self.scenario.initial_velocity
        return coordinates, velocities


def build_spatial_body(scenario: SpatialScenario) -> SpatialBody:
    """The discrete body of ``scenario``: its basis family built for both planes, on its stations.

    Parameters
    ----------
    scenario : SpatialScenario

    Returns
    -------
    SpatialBody
    """
    sc = instance("scenario", scenario, SpatialScenario)
    basis = build_spatial_basis(sc.beam, sc.n_modes, sc.basis)
    n_stations = basis.default_station_count() if sc.n_stations is None else sc.n_stations
    return assemble_spatial_body(sc.beam, basis, n_stations)


def spatial_feedback_loads(scenario: SpatialScenario, body: SpatialBody) -> SpatialFeedbackLoads:
    """The feedback of ``scenario`` on ``body`` (trusts its arguments).

    Parameters
    ----------
    scenario : SpatialScenario
    body : SpatialBody

    Returns
    -------
    SpatialFeedbackLoads
    """
    scale = roll_inertia_ratio(body) if scenario.roll_gain_scale == "inertia" else scenario.roll_gain_scale
    return SpatialFeedbackLoads(body, scenario.substrate, scenario.gains, scenario.speed,
                                head=scenario.head_feedback.name, shape=scenario.shape_feedback.name,
                                gap=scenario.gap, roll_scale=scale)


def spatial_discrete_model(scenario: SpatialScenario, body: SpatialBody | None = None) -> SpatialDiscreteModel:
    """Everything an engine needs of ``scenario`` (the body rebuilt unless given).

    Parameters
    ----------
    scenario : SpatialScenario
    body : SpatialBody, optional

    Returns
    -------
    SpatialDiscreteModel
    """
    instance("scenario", scenario, SpatialScenario)
    body = build_spatial_body(scenario) if body is None else instance("body", body, SpatialBody)
    return SpatialDiscreteModel(scenario=scenario, body=body, elastic=bind_spatial_elastic(scenario.elastic, body),
                                feedback=spatial_feedback_loads(scenario, body))
