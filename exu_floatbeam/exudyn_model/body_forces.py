"""Gravity, modal damping and anisotropic plane friction in Exudyn (the laws of :mod:`exu_floatbeam.model.body_forces`).

* :func:`add_gravity`: a ``LoadMassProportional`` on a ``MarkerBodyMass`` of
  the FFRF object (Exudyn forms it from the nodal masses, in C++);
* :func:`set_modal_damping`: the object's ``dampingMatrixReduced`` (also
  ``add_float_beam(..., modal_damping=zeta)``);
* :func:`add_plane_friction`: the anisotropic law as one vectorized
  contribution to the object's ``forceUserFunction``.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from .._validate import instance
from ..model.body_forces import PlaneFriction, PlaneFrictionLaw, gravity_vector, modal_damping_matrix
from .body import FloatBeamItems, check_items
from .body_loads import BodyLoadForce


def _check(mbs, items) -> None:
    check_items(mbs, items)


@dataclass(frozen=True)
class GravityItems:
    """What :func:`add_gravity` added.

    Attributes
    ----------
    marker, load : int
        The ``MarkerBodyMass`` and the ``LoadMassProportional``.
    vector : ndarray, shape (2,)
        g e_g.
    """

    marker: int
    load: int
    vector: np.ndarray


def add_gravity(mbs, items: FloatBeamItems, g: float, direction=(0.0, -1.0)) -> GravityItems:
    """Add a uniform gravity field on the body (a mass-proportional load); a body takes gravity once.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    g : float
        Per unit mass (>= 0, nondimensional).
    direction : (float, float)
        Direction of the field (normalized), default -y.

    Returns
    -------
    GravityItems
    """
    _check(mbs, items)
    vector = gravity_vector(g, direction)
    items.forces.claim("gravity")
    marker = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=items.object))
    load = mbs.AddLoad(eii.LoadMassProportional(markerNumber=marker, loadVector=[vector[0], vector[1], 0.0]))
    return GravityItems(marker=marker, load=load, vector=vector)


def set_modal_damping(mbs, items: FloatBeamItems, ratio: float) -> np.ndarray:
    """Give every elastic mode the damping ratio ``ratio`` (the object's ``dampingMatrixReduced``), before Assemble.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    ratio : float
        zeta >= 0.

    Returns
    -------
    ndarray, shape (m, m)
        The damping matrix D.
    """
    _check(mbs, items)
    damping = modal_damping_matrix(items.body, ratio)
    items.forces.claim("modal damping")
    mbs.SetObjectParameter(items.object, "dampingMatrixReduced", damping)
    return damping


def add_plane_friction(mbs, items: FloatBeamItems, *, forward: float, backward: float, lateral: float,
                       gravity: float = 1.0, regularization_velocity: float = 1e-3) -> BodyLoadForce:
    """Add anisotropic friction on a horizontal plane (the body's plane of motion) at the stations.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    forward, backward, lateral : float
        Kinetic coefficients against motion toward the head, toward the tail and across the section.
    gravity : float
        g pressing the body on the plane.
    regularization_velocity : float
        v_reg: below this speed friction grows linearly.

    Returns
    -------
    BodyLoadForce
        The contribution to the object's ``forceUserFunction``; ``.load.station_forces(*items.coordinates(mbs))``
        gives the forces per station.
    """
    _check(mbs, items)
    law = PlaneFrictionLaw(forward=forward, backward=backward, lateral=lateral, gravity=gravity,
                           regularization_velocity=regularization_velocity)
    return add_plane_friction_load(mbs, items, PlaneFriction(items.body, law))


def add_plane_friction_load(mbs, items: FloatBeamItems, load: PlaneFriction) -> BodyLoadForce:
    """The adapter of a :class:`~exu_floatbeam.model.body_forces.PlaneFriction` load.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    load : PlaneFriction

    Returns
    -------
    BodyLoadForce
    """
    from ..kernels.plane_friction import compiled_load  # the law compiled (numba loaded on first use)

    _check(mbs, items)
    force = BodyLoadForce(compiled_load(instance("load", load, PlaneFriction)))
    items.forces.add(load.name, force)
    return force
