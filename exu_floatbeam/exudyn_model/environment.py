"""The environment in Exudyn: gravity, modal damping, plane friction and contact (the laws of
:mod:`exu_floatbeam.model.loads`), and :func:`add_body_load` for any load beyond the feedback.

* :func:`add_gravity`: a ``LoadMassProportional`` on a ``MarkerBodyMass`` of
  the FFRF object (Exudyn forms it from the nodal masses, in C++);
* :func:`set_modal_damping`: the object's ``dampingMatrixReduced`` (also
  ``add_float_beam(..., modal_damping=zeta)``);
* :func:`add_plane_friction`: the anisotropic law as one compiled
  contribution to the object's ``forceUserFunction``, or held with the body's other loads where they are
  (:mod:`~exu_floatbeam.exudyn_model.held_loads`);
* :func:`add_substrate_contact`, :func:`add_contact`: held with the body's other loads where they are (the
  compiled law on the contact's geometry, :class:`HeldContact`), or GeneralContact spheres on the stations, the
  substrate as triangles (below; ``form="general_contact"``, and wherever the loads are not held);
* :func:`add_body_load`: a :class:`~exu_floatbeam.model.loads.BodyLoad` through the adapter of its type
  (:data:`LOAD_ADAPTERS`: the four above), or else as a generic ``forceUserFunction`` contribution
  (:class:`BodyLoadForce`), e.g. a user's own load.

Held contact (``form="held"``, the default where the body's loads are held): the law of
:class:`~exu_floatbeam.model.loads.contact.SubstrateContact` on the ``Contact.geometry`` asked (the exact curve,
or facets; a substrate without a closed form on its facets, as GeneralContact sees it), compiled with its analytic
tangent (:func:`~exu_floatbeam.kernels.substrate_contact.station_contact`) in the held loads'
``ObjectGenericODE2`` (:mod:`~exu_floatbeam.exudyn_model.held_loads`): no Python at Newton's iterations, and the
standalone engine's law exactly.

GeneralContact (``form="general_contact"``; contact with other Exudyn bodies of a user's scene needs it):
:func:`add_substrate_contact` puts one sphere of radius R on every station
marker (``MarkerSuperElementPosition`` of the station's axis point) and the
substrate's facets (:class:`~exu_floatbeam.model.loads.facets.Facets`), extruded in
z to a strip of triangles with normals toward the body, on a ground
``MarkerBodyRigid`` (``staticTriangles=True``). The settings that matter in
Exudyn 1.13.6 (measured; docs/contact.md):

* ``sphereSphereContact = False``: the station spacing is below the sphere
  diameter, and sphere-sphere contact would push the stations apart;
* ``computeContactForces = True``, or the contact forces read back empty;
* ``SetFrictionPairings`` even for mu = 0;
* sphere and triangle stiffnesses act in series and the dampings in parallel:
  the triangles get a stiffness 1e3 times the largest station's and no damping,
  each sphere the stiffness that makes the series value k w_j exactly and the damping c w_j;
* friction acts at the sphere centre, the axis point: the station markers are position markers, for
  which Exudyn takes the sphere's rotation and rotation Jacobian as zero, so the contact point slides with
  the axis point and the moment R F_t about the axis is left out, as in the model layer's law;
* two friction materials: the spheres' (index 0, no friction among themselves: sphere-sphere contact is
  off) and the substrate's (index 1), with mu only between the two. Exudyn's ``FinalizeContact`` warns
  ("... will not work as intended with friction!") when the pairings among the spheres' materials are
  nonzero and a sphere sits on a position marker, meaning that such a sphere cannot roll; the spheres here
  rub the substrate only, and sliding at the axis point is the law intended, so the warning does not apply.

The law is the model layer's :class:`~exu_floatbeam.model.loads.contact.SubstrateContact`
on the same facets; :class:`ContactItems` evaluates it at the current state (the
forces per station) and reads Exudyn's generalized contact forces back.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.graphics as gfx
import exudyn.itemInterface as eii
import numpy as np

from .._validate import choice, instance, nonnegative
from ..errors import ParameterError
from ..kernels.curves import curve_spec
from ..model.loads.base import BodyLoad
from ..model.loads.body_forces import (
    Gravity,
    ModalDamping,
    PlaneFriction,
    PlaneFrictionLaw,
    gravity_vector,
    modal_damping_matrix,
)
from ..model.loads.contact import Contact, ContactState, SubstrateContact
from ..substrate import Curve
from .body import PLANE, FloatBeamItems, check_items
from .graphics import SUBSTRATE_COLOR, shows_body
from .options import CONTACT_FORMS

STRIP_HALF_WIDTH = 1.0        # z extent of the triangle strip, beyond any contact radius used
TRIANGLE_STIFFNESS_FACTOR = 1e3
SPHERE_MATERIAL, SUBSTRATE_MATERIAL = 0, 1   # GeneralContact friction materials (module docstring)
SEARCH_TREE_CELLS = 200       # most cells along the longer side of the search box


class BodyLoadForce:
    """A :class:`~exu_floatbeam.model.loads.BodyLoad` as a contribution to the body's forceUserFunction.

    Parameters
    ----------
    load : BodyLoad
    """

    def __init__(self, load: BodyLoad):
        self.load = load

    def __call__(self, t, q, q_t, out) -> None:
        qa, qa_t = np.asarray(q), np.asarray(q_t)
        gen = self.load.generalized_force(t, np.concatenate([qa[list(PLANE)], qa[6:]]),
                                          np.concatenate([qa_t[list(PLANE)], qa_t[6:]]))
        out[0] += gen[0]
        out[1] += gen[1]
        out[5] += gen[2]
        out[6:] += gen[3:]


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
    check_items(mbs, items)
    return _add_gravity(mbs, items, gravity_vector(g, direction))


def _add_gravity(mbs, items: FloatBeamItems, vector: np.ndarray) -> GravityItems:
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
    check_items(mbs, items)
    return _set_damping(mbs, items, modal_damping_matrix(items.body, nonnegative("ratio", ratio)))


def _set_damping(mbs, items: FloatBeamItems, damping: np.ndarray) -> np.ndarray:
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
    BodyLoadForce or HeldFriction
        The contribution to the object's ``forceUserFunction`` (or the held load, where the body's loads are
        held); ``.load.station_forces(*items.coordinates(mbs))`` gives the forces per station.
    """
    check_items(mbs, items)
    law = PlaneFrictionLaw(forward=forward, backward=backward, lateral=lateral, gravity=gravity,
                           regularization_velocity=regularization_velocity)
    return _add_friction(mbs, items, PlaneFriction(items.body, law))


def add_plane_friction_load(mbs, items: FloatBeamItems, load: PlaneFriction) -> BodyLoadForce:
    """Add a :class:`~exu_floatbeam.model.loads.body_forces.PlaneFriction` load (a forceUserFunction contribution).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    load : PlaneFriction

    Returns
    -------
    BodyLoadForce
    """
    check_items(mbs, items)
    return _add_friction(mbs, items, instance("load", load, PlaneFriction))


@dataclass(frozen=True)
class HeldFriction:
    """A plane friction held with the body's other loads (:mod:`~exu_floatbeam.exudyn_model.held_loads`).

    Attributes
    ----------
    load : PlaneFriction
    """

    load: PlaneFriction


def _add_friction(mbs, items: FloatBeamItems, load: PlaneFriction) -> BodyLoadForce | HeldFriction:
    """The plane friction: into the body's held loads where it has them, else a forceUserFunction contribution with
    the compiled law (numba loaded on first use)."""
    if items.forces.held is not None:
        items.forces.held.add_friction(load)
        return HeldFriction(load)
    from ..kernels.plane_friction import compiled_load

    return _add_force(mbs, items, compiled_load(load))


def _add_force(mbs, items: FloatBeamItems, load: BodyLoad) -> BodyLoadForce:
    force = BodyLoadForce(load)
    items.forces.add(load.name, force)
    return force


@dataclass(frozen=True, eq=False)
class ContactItems:
    """What :func:`add_substrate_contact` added; keep it alive with ``mbs``.

    Attributes
    ----------
    general_contact : exudyn GeneralContact
    ground, ground_marker : int
        ``ObjectGround`` and the ``MarkerBodyRigid`` the triangles sit on.
    spheres : tuple of int
        GeneralContact's local sphere indices, tail (X1 = 0) first.
    law : SubstrateContact
        The model layer's law on the same facets (``geometry="facets"``).
    items : FloatBeamItems
    """

    general_contact: object
    ground: int
    ground_marker: int
    spheres: tuple
    law: SubstrateContact
    items: FloatBeamItems

    def state(self, mbs) -> ContactState:
        """The contact forces per station at the current state of ``mbs`` (after a run: at its end).

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        ContactState
            Normal forces, friction, total force per station (``.total_force`` sums them).
        """
        return self.law.state(*self.items.coordinates(mbs))

    def generalized_forces(self, mbs) -> np.ndarray:
        """Exudyn's contact forces on the body's coordinates at the last contact evaluation.

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        ndarray, shape (3 + m,)
            In the package's layout (d1, d2, theta, q).
        """
        vector = np.asarray(self.general_contact.GetSystemODE2RhsContactForces(copy=True))
        ltg = np.asarray(mbs.systemData.GetObjectLTGODE2(self.items.object))
        local = vector[ltg]
        return np.concatenate([local[[0, 1, 5]], local[6:]])


@dataclass(frozen=True, eq=False)
class HeldContact:
    """A substrate contact held with the body's other loads (module docstring).

    Attributes
    ----------
    law : SubstrateContact
        The law held (its ``geometry``: "exact" or "facets").
    items : FloatBeamItems
    """

    law: SubstrateContact
    items: FloatBeamItems

    def state(self, mbs) -> ContactState:
        """The contact forces per station at the current state of ``mbs`` (after a run: at its end).

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        ContactState
        """
        return self.law.state(*self.items.coordinates(mbs))


def strip_triangles(vertices: np.ndarray, side_sign: float, half_width: float = STRIP_HALF_WIDTH):
    """The facets extruded in z: points and triangles with normals toward the body's side.

    Parameters
    ----------
    vertices : ndarray, shape (K + 1, 2)
    side_sign : float
        +1: the body is left of the polyline (seen along it), -1: right.
    half_width : float

    Returns
    -------
    points : ndarray, shape (2 (K + 1), 3)
        Vertex k at z = -half_width is point 2k, at +half_width point 2k + 1.
    triangles : ndarray of int, shape (2 K, 3)
    """
    n = len(vertices)
    points = np.zeros((2 * n, 3))
    points[0::2, :2] = vertices
    points[1::2, :2] = vertices
    points[0::2, 2] = -half_width
    points[1::2, 2] = half_width
    k = np.arange(n - 1)
    lo, hi, lo_next, hi_next = 2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3
    if side_sign > 0:    # (p1 - p0) x (p2 - p0) = e_z x t: the left normal
        triangles = np.concatenate([np.column_stack([lo, hi, lo_next]), np.column_stack([hi, hi_next, lo_next])])
    else:
        triangles = np.concatenate([np.column_stack([lo, lo_next, hi]), np.column_stack([hi, lo_next, hi_next])])
    return points, triangles


def add_substrate_contact(mbs, items: FloatBeamItems, substrate: Curve, *, side: str = "left",
                          stiffness: float = 1e4, damping_ratio: float = 0.5, friction: float = 0.0,
                          regularization_velocity: float = 1e-3, segment_length: float | None = None,
                          radius: float | None = None, form: str = "auto") -> ContactItems | HeldContact:
    """Add unilateral contact and friction between the body's stations and ``substrate`` (on its facets).

    Every argument is checked before anything is added; a body takes contact once.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
        From :func:`~exu_floatbeam.exudyn_model.add_float_beam` on the same ``mbs``.
    substrate : Curve
    side : {"left", "right"}
        The side of the substrate (along increasing s) the body is on.
    stiffness : float
        k per unit length: the static penetration under the weight g is g / k.
    damping_ratio : float
        Of each station's normal vibration (omega = sqrt(k)).
    friction : float
        Coulomb coefficient mu.
    regularization_velocity : float
        v_reg (GeneralContact's ``frictionProportionalZone``).
    segment_length : float, optional
        Facet length (default: sagitta 1e-5 on the most curved part); at most the substrate's length.
    radius : float, optional
        Contact radius R about the axis; default the half-thickness sqrt(3 alpha2).
    form : {"auto", "held", "general_contact"}
        As for :func:`add_contact`.

    Returns
    -------
    ContactItems or HeldContact
    """
    contact = Contact(stiffness=stiffness, damping_ratio=damping_ratio, friction=friction,
                      regularization_velocity=regularization_velocity, radius=radius, side=side,
                      segment_length=segment_length, geometry="facets")
    return add_contact(mbs, items, substrate, contact, form=form)


def add_contact(mbs, items: FloatBeamItems, substrate: Curve, contact: Contact,
                form: str = "auto") -> ContactItems | HeldContact:
    """:func:`add_substrate_contact` with the settings as a :class:`~exu_floatbeam.model.loads.contact.Contact`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    substrate : Curve
    contact : Contact
        Held, on its ``geometry`` (a substrate without a closed form: its facets); GeneralContact always sees the
        facets.
    form : {"auto", "held", "general_contact"}
        "held": with the body's held loads (they must be held: ``add_path_following(..., loads="held")`` or
        :func:`~exu_floatbeam.exudyn_model.held_loads.held_loads_of` first); "general_contact": Exudyn's
        GeneralContact (for contact with other Exudyn bodies); "auto": "held" where the body's loads are held.

    Returns
    -------
    ContactItems or HeldContact
    """
    check_items(mbs, items)
    instance("substrate", substrate, Curve, "substrate Curve")
    instance("contact", contact, Contact)
    return _add_contact(mbs, items, substrate, contact, form)


def _add_contact(mbs, items: FloatBeamItems, substrate: Curve, contact: Contact,
                 form: str = "auto") -> ContactItems | HeldContact:
    choice("form", form, CONTACT_FORMS)
    if form == "held" and items.forces.held is None:
        raise ParameterError("form='held' holds the contact with the body's loads, but this body's loads are not "
                             "held: add the path following with loads='held' (the implicit solver) first, or use "
                             "form='general_contact'")
    if form != "general_contact" and items.forces.held is not None:
        return _hold_contact(mbs, items, substrate, contact)
    return _add_general_contact(mbs, items, substrate, contact)


def _hold_contact(mbs, items: FloatBeamItems, substrate: Curve, contact: Contact) -> HeldContact:
    """The contact into the body's held loads, on its geometry (facets where the curve has no closed form)."""
    geometry = contact.geometry if curve_spec(substrate) is not None else "facets"
    law = SubstrateContact(items.body, substrate, contact, geometry=geometry)
    law.check_start(_initial_zeta(mbs, items))
    items.forces.claim("substrate contact")
    items.forces.held.add_contact(law)
    return HeldContact(law=law, items=items)


def _add_general_contact(mbs, items: FloatBeamItems, substrate: Curve, contact: Contact) -> ContactItems:
    law = SubstrateContact(items.body, substrate, contact, geometry="facets")
    law.check_start(_initial_zeta(mbs, items))
    items.forces.claim("substrate contact")
    ground = mbs.AddObject(eii.ObjectGround(visualization=facet_graphics(mbs, items, law.facets.vertices)))
    ground_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    gc = mbs.AddGeneralContact()
    gc.verboseMode = 0
    gc.sphereSphereContact = False
    gc.computeContactForces = True
    gc.frictionProportionalZone = contact.regularization_velocity
    mu = contact.friction
    gc.SetFrictionPairings(np.array([[0.0, mu], [mu, 0.0]]))   # spheres (0) rub the substrate (1) only
    k_station, c_station = law.stiffness, law.damping
    k_triangle = TRIANGLE_STIFFNESS_FACTOR * float(k_station.max())
    spheres = tuple(
        gc.AddSphereWithMarker(marker, radius=law.radius,
                               contactStiffness=float(k * k_triangle / (k_triangle - k)),   # series: k_eff = k
                               contactDamping=float(c), frictionMaterialIndex=SPHERE_MATERIAL)
        for marker, k, c in zip(items.station_markers, k_station, c_station))
    points, triangles = strip_triangles(law.facets.vertices, law.side_sign)
    gc.AddTrianglesRigidBodyBased(rigidBodyMarkerIndex=ground_marker, contactStiffness=k_triangle,
                                  contactDamping=0.0, frictionMaterialIndex=SUBSTRATE_MATERIAL,
                                  pointList=points.tolist(),
                                  triangleList=triangles.tolist(), staticTriangles=True)
    _search_tree(gc, law)
    return ContactItems(general_contact=gc, ground=ground, ground_marker=ground_marker, spheres=spheres, law=law,
                        items=items)


def facet_graphics(mbs, items: FloatBeamItems, vertices: np.ndarray):
    """The contact's ground object's visualization: the facets Exudyn's contact sees, if the body is drawn.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    vertices : ndarray, shape (K + 1, 2)

    Returns
    -------
    exudyn.itemInterface.VObjectGround
    """
    if not shows_body(mbs, items.object):
        return eii.VObjectGround(show=False)
    points = np.column_stack([vertices, np.zeros(len(vertices))])
    return eii.VObjectGround(graphicsData=[gfx.Lines(points.tolist(), color=SUBSTRATE_COLOR)])


def _search_tree(gc, law: SubstrateContact) -> None:
    """A search box around the facets, padded by the body's length, with cells about one facet long."""
    vertices = law.facets.vertices
    pad = 2.0 + 2.0 * law.radius
    lo, hi = vertices.min(axis=0) - pad, vertices.max(axis=0) + pad
    size = hi - lo
    cell = max(law.facets.segment_length, float(size.max()) / SEARCH_TREE_CELLS)
    cells = [max(1, int(np.ceil(size[0] / cell))), max(1, int(np.ceil(size[1] / cell))), 1]
    gc.SetSearchTreeCellSize(numberOfCells=cells)
    gc.SetSearchTreeBox(pMin=[lo[0], lo[1], -2.0 * STRIP_HALF_WIDTH], pMax=[hi[0], hi[1], 2.0 * STRIP_HALF_WIDTH])


def _initial_zeta(mbs, items: FloatBeamItems) -> np.ndarray:
    """The body's initial coordinates from its nodes' initial values (before Assemble)."""
    rigid = np.asarray(mbs.GetNodeParameter(items.rigid_node, "initialCoordinates"), dtype=float)
    modal = np.asarray(mbs.GetNodeParameter(items.modal_node, "initialCoordinates"), dtype=float)
    return np.concatenate([rigid[list(PLANE)], modal])


# load type -> function(mbs, items, load) adding it to Exudyn; a type without one goes through BodyLoadForce
LOAD_ADAPTERS = {
    Gravity: lambda mbs, items, load: _add_gravity(mbs, items, load.vector),
    SubstrateContact: lambda mbs, items, load: _add_contact(mbs, items, load.substrate, load.contact),
    ModalDamping: lambda mbs, items, load: _set_damping(mbs, items, load.matrix),
    PlaneFriction: _add_friction,
}


def add_body_load(mbs, items: FloatBeamItems, load: BodyLoad):
    """Add a body load to the Exudyn body: through its type's adapter, else as a forceUserFunction contribution.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    load : BodyLoad

    Returns
    -------
    object
        What the adapter returns (the :class:`BodyLoadForce` for the generic path).
    """
    check_items(mbs, items)
    return add_load_trusted(mbs, items, instance("load", load, BodyLoad))


def add_load_trusted(mbs, items: FloatBeamItems, load: BodyLoad, contact: str = "auto"):
    """:func:`add_body_load` that trusts its arguments (the engine's own path, a Scenario's loads).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    load : BodyLoad
        On ``items.body``.
    contact : {"auto", "held", "general_contact"}
        The form of a :class:`~exu_floatbeam.model.loads.contact.SubstrateContact` (:func:`add_contact`).

    Returns
    -------
    object
    """
    if type(load) is SubstrateContact:
        return _add_contact(mbs, items, load.substrate, load.contact, contact)
    return LOAD_ADAPTERS.get(type(load), _add_force)(mbs, items, load)
