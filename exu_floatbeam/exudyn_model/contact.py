"""Contact with the substrate in Exudyn: GeneralContact spheres on the stations, the substrate as triangles.

:func:`add_substrate_contact` puts one sphere of radius R on every station
marker (``MarkerSuperElementPosition`` of the station's axis point) and the
substrate's facets (:class:`~exu_floatbeam.model.contact.Facets`), extruded in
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
* friction acts at the sphere centre, the axis point (Exudyn warns that position
  markers carry no orientation): the moment R F_t about the axis is left out, as in the model layer.

The law is the model layer's :class:`~exu_floatbeam.model.contact.SubstrateContact`
on the same facets; :class:`ContactItems` evaluates it at the current state (the
forces per station) and reads Exudyn's generalized contact forces back.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn.itemInterface as eii
import numpy as np

from .._validate import instance
from ..model.loads.contact import Contact, ContactState, SubstrateContact
from ..substrate import Curve
from .body import FloatBeamItems, check_items

STRIP_HALF_WIDTH = 1.0        # z extent of the triangle strip, beyond any contact radius used
TRIANGLE_STIFFNESS_FACTOR = 1e3
SEARCH_TREE_CELLS = 200       # most cells along the longer side of the search box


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
                          radius: float | None = None) -> ContactItems:
    """Add unilateral contact and friction between the body's stations and ``substrate`` (GeneralContact).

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

    Returns
    -------
    ContactItems
    """
    contact = Contact(stiffness=stiffness, damping_ratio=damping_ratio, friction=friction,
                      regularization_velocity=regularization_velocity, radius=radius, side=side,
                      segment_length=segment_length, geometry="facets")
    return add_contact(mbs, items, substrate, contact)


def add_contact(mbs, items: FloatBeamItems, substrate: Curve, contact: Contact) -> ContactItems:
    """:func:`add_substrate_contact` with the settings as a :class:`~exu_floatbeam.model.contact.Contact`.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    substrate : Curve
    contact : Contact
        Its ``geometry`` is ignored: Exudyn always sees the facets.

    Returns
    -------
    ContactItems
    """
    check_items(mbs, items)
    instance("contact", contact, Contact)
    law = SubstrateContact(items.body, substrate, contact, geometry="facets")
    law.check_start(_initial_zeta(mbs, items))
    items.forces.claim("substrate contact")
    ground = mbs.AddObject(eii.ObjectGround(visualization=eii.VObjectGround(show=False)))
    ground_marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    gc = mbs.AddGeneralContact()
    gc.verboseMode = 0
    gc.sphereSphereContact = False
    gc.computeContactForces = True
    gc.frictionProportionalZone = contact.regularization_velocity
    gc.SetFrictionPairings(np.array([[contact.friction]]))
    k_station, c_station = law.stiffness, law.damping
    k_triangle = TRIANGLE_STIFFNESS_FACTOR * float(k_station.max())
    spheres = tuple(
        gc.AddSphereWithMarker(marker, radius=law.radius,
                               contactStiffness=float(k * k_triangle / (k_triangle - k)),   # series: k_eff = k
                               contactDamping=float(c), frictionMaterialIndex=0)
        for marker, k, c in zip(items.station_markers, k_station, c_station))
    points, triangles = strip_triangles(law.facets.vertices, law.side_sign)
    gc.AddTrianglesRigidBodyBased(rigidBodyMarkerIndex=ground_marker, contactStiffness=k_triangle,
                                  contactDamping=0.0, frictionMaterialIndex=0, pointList=points.tolist(),
                                  triangleList=triangles.tolist(), staticTriangles=True)
    _search_tree(gc, law)
    return ContactItems(general_contact=gc, ground=ground, ground_marker=ground_marker, spheres=spheres, law=law,
                        items=items)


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
    from .body import PLANE
    rigid = np.asarray(mbs.GetNodeParameter(items.rigid_node, "initialCoordinates"), dtype=float)
    modal = np.asarray(mbs.GetNodeParameter(items.modal_node, "initialCoordinates"), dtype=float)
    return np.concatenate([rigid[list(PLANE)], modal])
