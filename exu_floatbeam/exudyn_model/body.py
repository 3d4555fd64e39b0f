"""The floating Timoshenko beam as an Exudyn ``ObjectFFRFreducedOrder``: :func:`add_float_beam`.

The body (the same :class:`~exu_floatbeam.model.body.FloatingBody` as the standalone solver): its inertia
invariants handed to Exudyn directly (:func:`ffrf_invariants`, those of the body's point cloud, two points per
Gauss-Lobatto station at X2 = -r and +r, ``r = sqrt(alpha2)``, with half the station mass each), the basis'
fields as mode vectors with separate u, w, psi amplitudes, reduced stiffness the elastic law's linear part (the
paper's Kbar), a ``RotationRxyz`` rigid node whose z, rotX and rotY are constrained to keep the motion planar. The
rigid node's position is the frame origin, the head X1 = 1; its rotZ is theta. The object's mesh
(:func:`mesh_nodes`) is massless: one node per station on the axis (where the station markers, contact and a
user's markers sit), then the head section's two nodes at X2 = -r, +r. Exudyn's FFRF object forms its mass
matrix and quadratic velocity terms from the invariants only, so the mesh costs nothing at run time.

Distributed loads evaluated in Python at every solver stage (a nonlinear elastic law, the per-iteration shape
feedback, a user's load) go through the object's one ``forceUserFunction``: :class:`ForceComposer` sums the
contributions registered on it; the held loads of the implicit solver (:mod:`~exu_floatbeam.exudyn_model.held_loads`)
take the package's own laws out of it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from exudyn.FEM import ComputeSkewMatrix

from .._validate import finite_float, instance, nonnegative, real_vector, vector2
from ..errors import ParameterError
from ..model.basis import Basis
from ..model.body import FloatingBody, make_body
from ..model.elastic import ElasticForce, ElasticLaw
from ..model.loads.body_forces import modal_damping_matrix
from ..parameters import BeamParameters
from .graphics import set_body_graphics
from .supported import check_supported
from .user_functions import recording_errors

OVT = exu.OutputVariableType
PLANE = (0, 1, 5)  # rigid-node coordinates of (d1, d2, theta)


class ForceComposer:
    """The FFRF object's one ``forceUserFunction``, as the sum of registered contributions.

    A contribution is ``f(t, q, q_t, out)`` that adds its generalized forces to
    ``out`` (the object's coordinates: 6 rigid-node coordinates, then the
    modal ones) in place. The user function is installed on the object when
    the first contribution is added.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    object_number : int
        The ``ObjectFFRFreducedOrder``.
    size : int
        Its coordinates, ``6 + m``.
    """

    def __init__(self, mbs, object_number: int, size: int):
        self.mbs, self.object_number, self.size = mbs, object_number, size
        self.contributions: list[tuple[str, Callable]] = []
        self.claims: set[str] = set()
        self.held = None          # the body's HeldLoads (exudyn_model.held_loads), where its loads are held
        self._out = np.zeros(size)

    def claim(self, what: str) -> None:
        """Record that ``what`` (e.g. ``"path following"``) was added to this body; refused the second time.

        Parameters
        ----------
        what : str
        """
        if what in self.claims:
            raise ParameterError(f"this body already has {what}; adding it twice would sum the loads")
        self.claims.add(what)

    def add(self, name: str, contribution: Callable) -> None:
        """Register ``contribution(t, q, q_t, out)`` under ``name`` (refused if the name is taken).

        Parameters
        ----------
        name : str
            What it is (e.g. ``"shape feedback"``); names must be unique per body.
        contribution : callable
            Adds its forces into ``out`` (ndarray, shape (6 + m,)).
        """
        if any(n == name for n, _ in self.contributions):
            raise ParameterError(f"the body already has a {name} contribution to its forceUserFunction; "
                                 f"a second one would add the same loads twice")
        self.contributions.append((name, contribution))
        self.mbs.SetObjectParameter(self.object_number, "forceUserFunction", recording_errors(self._force))

    def remove(self, name: str) -> None:
        """Drop the contribution ``name`` (the user function goes when the last one does).

        Parameters
        ----------
        name : str
        """
        self.contributions = [(n, c) for n, c in self.contributions if n != name]
        if not self.contributions:
            self.mbs.SetObjectParameter(self.object_number, "forceUserFunction", 0)

    def names(self) -> tuple[str, ...]:
        """Names of the registered contributions.

        Returns
        -------
        tuple of str
        """
        return tuple(n for n, _ in self.contributions)

    def _force(self, mbs, t, item_index, q, q_t):
        out = self._out
        out[:] = 0.0
        for _, contribution in self.contributions:
            contribution(t, q, q_t, out)
        return out


@dataclass(frozen=True)
class FloatBeamItems:
    """Indices of the Exudyn items that :func:`add_float_beam` added.

    Attributes
    ----------
    body : FloatingBody
        The discrete body (stations, point cloud, Kbar) the object was built from.
    elastic : ElasticForce
        The elastic law bound to the body (its linear part is the object's reduced stiffness).
    forces : ForceComposer
        The object's ``forceUserFunction`` (register distributed loads on it).
    rigid_node, modal_node, object, ground_node : int
        ``NodeRigidBodyRxyz`` (frame), ``NodeGenericODE2`` (m modal coordinates),
        ``ObjectFFRFreducedOrder``, and the ground node of the planar constraints.
    constraints : tuple of int
        ``ObjectConnectorCoordinate`` fixing z, rotX, rotY of the rigid node.
    rigid_marker : int
        ``MarkerNodeRigid`` of the frame (its origin is the undeformed head point p(1)).
    head_marker : int
        ``MarkerSuperElementPosition`` of the head axis point (X1 = 1, X2 = 0).
    station_markers : tuple of int
        ``MarkerSuperElementPosition`` of every station's axis point, tail (X1 = 0) first.
    head_node_markers : tuple of int
        ``MarkerSuperElementPosition`` of the two head mesh nodes (X2 = -r, +r).
    rigid_sensor, modal_sensor, rigid_velocity_sensor, modal_velocity_sensor : int
        ``SensorNode`` of coordinates and velocities (stored internally, never written to disk).
    """

    body: FloatingBody
    elastic: ElasticForce
    forces: ForceComposer
    rigid_node: int
    modal_node: int
    object: int
    ground_node: int
    constraints: tuple
    rigid_marker: int
    head_marker: int
    station_markers: tuple
    head_node_markers: tuple
    rigid_sensor: int
    modal_sensor: int
    rigid_velocity_sensor: int
    modal_velocity_sensor: int

    def coordinates(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """Current ``(zeta, zeta_dot)`` of the body in the package's layout (d1, d2, theta, q).

        Parameters
        ----------
        mbs : exudyn.MainSystem
            The system the items belong to.

        Returns
        -------
        zeta, zeta_dot : ndarray, shape (3 + m,)
        """
        c = mbs.GetNodeOutput(self.rigid_node, OVT.Coordinates)
        c_t = mbs.GetNodeOutput(self.rigid_node, OVT.Coordinates_t)
        q = mbs.GetNodeOutput(self.modal_node, OVT.Coordinates)
        q_t = mbs.GetNodeOutput(self.modal_node, OVT.Coordinates_t)
        return (np.concatenate([np.asarray(c)[list(PLANE)], q]),
                np.concatenate([np.asarray(c_t)[list(PLANE)], q_t]))

    def belongs_to(self, mbs) -> bool:
        """True when these items are in ``mbs`` (the object at ``self.object`` is this body's FFRF object).

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        bool
        """
        if int(self.object) >= mbs.systemData.NumberOfObjects():
            return False
        item = mbs.GetObject(self.object)
        return item["objectType"] == "FFRFreducedOrder" and \
            [int(n) for n in item["nodeNumbers"]] == [int(self.rigid_node), int(self.modal_node)]


def check_mbs(mbs) -> None:
    """Raise a ParameterTypeError unless ``mbs`` is an Exudyn MainSystem.

    Parameters
    ----------
    mbs : object
    """
    instance("mbs", mbs, exu.MainSystem, "exudyn MainSystem (SystemContainer().AddSystem())")


def check_items(mbs, items) -> None:
    """Raise a ParameterError unless ``mbs`` is a MainSystem and ``items`` a body that add_float_beam added to it.

    Parameters
    ----------
    mbs : object
    items : object
    """
    check_mbs(mbs)
    instance("items", items, FloatBeamItems, "FloatBeamItems of add_float_beam")
    if items.forces.mbs is not mbs:
        raise ParameterError("items belong to another MainSystem than mbs: pass the mbs that add_float_beam "
                             "added them to")


def _sensor(mbs, node, variable):
    return mbs.AddSensor(eii.SensorNode(nodeNumber=node, outputVariableType=variable, storeInternal=True,
                                        writeToFile=False))


def add_float_beam(mbs, beam: BeamParameters, basis: Basis, *, position=(0.0, 0.0), angle: float = 0.0,
                   velocity=(0.0, 0.0), angular_velocity: float = 0.0, modal_coordinates=None,
                   modal_velocities=None, n_stations: int | None = None,
                   elastic: ElasticLaw | str = "linear", modal_damping: float = 0.0,
                   graphics: bool = True) -> FloatBeamItems:
    """Add a floating Timoshenko beam to the user's ``mbs``.

    Nothing else happens: no SystemContainer is created, nothing is assembled,
    solved, plotted or written. Every argument is checked before the first item is added.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    beam : BeamParameters
    basis : Basis
        Built for ``beam`` (e.g. :func:`exu_floatbeam.modal_basis`); its layout sets the m modal coordinates.
    position : (float, float)
        Initial global head position (the frame origin), nondimensional.
    angle : float
        Initial body angle theta [rad]; the body lies along -e1 behind the head.
    velocity : (float, float)
        Initial head (frame origin) velocity, global.
    angular_velocity : float
        Initial theta_dot.
    modal_coordinates, modal_velocities : array_like, shape (m,), optional
        Initial modal amplitudes (a, b, c) and their rates; default zero.
    n_stations : int, optional
        Gauss-Lobatto stations (default as the standalone solver).
    elastic : {"linear"} or ElasticLaw
        The elastic law; its linear part becomes the object's reduced stiffness, the rest a
        ``forceUserFunction`` contribution.
    modal_damping : float
        Damping ratio of every elastic mode (the object's ``dampingMatrixReduced``,
        :func:`~exu_floatbeam.model.loads.body_forces.modal_damping_matrix`); 0: undamped.
    graphics : bool
        Draw the body in Exudyn's viewer (its surface through the stations), and with it the substrate and the
        head's target of its path following and contact (:mod:`~exu_floatbeam.exudyn_model.graphics`).

    Returns
    -------
    FloatBeamItems
    """
    check_mbs(mbs)
    instance("beam", beam, BeamParameters)
    instance("basis", basis, Basis, "Basis (e.g. exu_floatbeam.modal_basis(beam, n))")
    body = make_body(beam, basis, n_stations=n_stations)       # raises if the basis is another beam's
    law = ElasticLaw.resolve("elastic", elastic)
    check_supported("elastic", law)
    return add_floating_body(mbs, body, law.bind(body), position=position, angle=angle, velocity=velocity,
                             angular_velocity=angular_velocity, modal_coordinates=modal_coordinates,
                             modal_velocities=modal_velocities, modal_damping=modal_damping, graphics=graphics)


def add_floating_body(mbs, body: FloatingBody, elastic_force: ElasticForce, *, position=(0.0, 0.0),
                      angle: float = 0.0, velocity=(0.0, 0.0), angular_velocity: float = 0.0,
                      modal_coordinates=None, modal_velocities=None, modal_damping: float = 0.0,
                      graphics: bool = True) -> FloatBeamItems:
    """Add an already discretized floating body to ``mbs`` (what :func:`add_float_beam` does after ``make_body``).

    For bodies that :func:`~exu_floatbeam.model.body.make_body` does not build directly, e.g. a substructure of
    a longer beam in that beam's units (``validation/segments_trial.py``). The object is formed from the body's
    point cloud, shapes and masses as they are: ``body.stations - 1`` are the axis nodes' X1 offsets from the
    frame origin, ``body.local_positions``, ``body.point_mass`` and ``body.shapes`` the mesh, and
    ``elastic_force.stiffness`` the reduced stiffness. Every argument is checked before the first item is added.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    body : FloatingBody
    elastic_force : ElasticForce
        The elastic law bound to ``body``; its linear part becomes the object's reduced stiffness, the rest a
        ``forceUserFunction`` contribution.
    position, angle, velocity, angular_velocity, modal_coordinates, modal_velocities, modal_damping, graphics
        As in :func:`add_float_beam`.

    Returns
    -------
    FloatBeamItems
    """
    check_mbs(mbs)
    instance("body", body, FloatingBody)
    instance("elastic_force", elastic_force, ElasticForce)
    m = body.n_elastic
    if np.shape(elastic_force.stiffness) != (m, m):
        raise ParameterError(f"elastic_force has a {np.shape(elastic_force.stiffness)} stiffness, the body "
                             f"{m} elastic coordinates: bind the law to this body")
    pos, vel = vector2("position", position), vector2("velocity", velocity)
    theta0, omega0 = finite_float("angle", angle), finite_float("angular_velocity", angular_velocity)
    q0 = np.zeros(m) if modal_coordinates is None else real_vector("modal_coordinates", modal_coordinates, m)
    q0_t = np.zeros(m) if modal_velocities is None else real_vector("modal_velocities", modal_velocities, m)
    damping = modal_damping_matrix(body, modal_damping) if nonnegative("modal_damping", modal_damping) else None
    return add_body_trusted(mbs, body, elastic_force, pos, theta0, vel, omega0, q0, q0_t, damping,
                            graphics=bool(graphics))


def add_body_trusted(mbs, body: FloatingBody, elastic_force: ElasticForce, position, angle: float, velocity,
                     angular_velocity: float, q0: np.ndarray, q0_t: np.ndarray,
                     damping: np.ndarray | None, *, graphics: bool = True) -> FloatBeamItems:
    """:func:`add_floating_body` that trusts its arguments (the engine's own path, from a Scenario).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    body : FloatingBody
    elastic_force : ElasticForce
        Bound to ``body``.
    position : (float, float)
    angle : float
    velocity : (float, float)
    angular_velocity : float
    q0, q0_t : ndarray, shape (m,)
        Initial modal coordinates and rates.
    damping : ndarray, shape (m, m), or None
        The object's ``dampingMatrixReduced`` (None: undamped).
    graphics : bool
        The body's surface in Exudyn's viewer (:func:`~exu_floatbeam.exudyn_model.graphics.set_body_graphics`).

    Returns
    -------
    FloatBeamItems
    """
    m = body.n_elastic
    pos, theta0 = position, angle
    rigid, modal, obj = _add_object(mbs, body, elastic_force, velocity, angular_velocity)
    set_body_graphics(mbs, obj, body, rigid, modal, show=graphics)
    mbs.SetNodeParameter(rigid, "initialCoordinates", [pos[0], pos[1], 0.0, 0.0, 0.0, theta0])
    mbs.SetNodeParameter(modal, "initialCoordinates", list(q0))
    mbs.SetNodeParameter(modal, "initialCoordinates_t", list(q0_t))
    ground = mbs.AddNode(eii.NodePointGround())
    ground_marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    constraints = tuple(
        mbs.AddObject(eii.ObjectConnectorCoordinate(markerNumbers=[
            ground_marker, mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=rigid, coordinate=i))]))
        for i in (2, 3, 4))
    n_st = len(body.stations)

    def _node_marker(k):  # the mesh node k (mesh_nodes: the stations' axis points, then the head's two)
        return mbs.AddMarker(eii.MarkerSuperElementPosition(bodyNumber=obj, meshNodeNumbers=[k],
                                                            weightingFactors=[1.0]))

    stations = tuple(_node_marker(j) for j in range(n_st))
    head_nodes = tuple(_node_marker(k) for k in (n_st, n_st + 1))
    forces = ForceComposer(mbs, obj, 6 + m)
    if damping is not None:
        forces.claim("modal damping")
        mbs.SetObjectParameter(obj, "dampingMatrixReduced", damping)
    if not elastic_force.linear:
        _add_nonlinear_elasticity(forces, elastic_force)
    return FloatBeamItems(
        body=body, elastic=elastic_force, forces=forces, rigid_node=rigid, modal_node=modal, object=obj,
        ground_node=ground, constraints=constraints,
        rigid_marker=mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=rigid)), head_marker=stations[-1],
        station_markers=stations, head_node_markers=head_nodes,
        rigid_sensor=_sensor(mbs, rigid, OVT.Coordinates), modal_sensor=_sensor(mbs, modal, OVT.Coordinates),
        rigid_velocity_sensor=_sensor(mbs, rigid, OVT.Coordinates_t),
        modal_velocity_sensor=_sensor(mbs, modal, OVT.Coordinates_t))


def ffrf_invariants(body: FloatingBody) -> dict:
    """Exudyn's inertia invariants of the body (the ``ObjectFFRFreducedOrder`` parameters of that name).

    The formulas of Exudyn's ``ObjectFFRFreducedOrderInterface`` (``exudyn.FEM``) over the body's point cloud with
    its lumped masses (two points per station at X2 = -r, +r): ``W(A, B) = A^T M B`` with ``M`` the diagonal mass,
    ``Phi_t`` the nodes' translations, ``Psi`` the mode vectors, tildes their skew matrices. The object forms its
    mass matrix and quadratic velocity vector from these alone (not from its mesh), so its mesh carries only the
    nodes markers need.

    Parameters
    ----------
    body : FloatingBody

    Returns
    -------
    dict
        ``mass``, ``inertia`` (3, 3), ``centerOfMass`` (3,), ``massMatrixReduced`` (m, m), ``mPsiTildePsi``
        (3m, m), ``mPsiTildePsiTilde`` (3m, 3m), ``mPhitTPsi`` (3, m), ``mPhitTPsiTilde`` (3, 3m),
        ``mXRefTildePsi`` (3, m), ``mXRefTildePsiTilde`` (3, 3m).
    """
    n_points = len(body.point_mass)
    positions = np.zeros((n_points, 3))
    positions[:, :2] = body.local_positions
    modes = _mode_vectors(body.shapes)
    mass = np.repeat(body.point_mass, 3)
    phit = np.kron(np.ones(n_points), np.eye(3)).T
    xref = positions.ravel()
    xref_tilde, modes_tilde = ComputeSkewMatrix(xref), ComputeSkewMatrix(modes)

    def _weighted(a, b):
        return (a.T * mass) @ b

    total = float(body.point_mass.sum())
    return {"mass": total, "inertia": _weighted(xref_tilde, xref_tilde), "centerOfMass": _weighted(phit, xref) / total,
            "massMatrixReduced": np.array(body.modal_mass, dtype=float), "mPsiTildePsi": _weighted(modes_tilde, modes),
            "mPsiTildePsiTilde": _weighted(modes_tilde, modes_tilde), "mPhitTPsi": _weighted(phit, modes),
            "mPhitTPsiTilde": _weighted(phit, modes_tilde), "mXRefTildePsi": _weighted(xref_tilde, modes),
            "mXRefTildePsiTilde": _weighted(xref_tilde, modes_tilde)}


def _mode_vectors(shapes: np.ndarray) -> np.ndarray:
    """Mode vectors (3 P, m) of points with shape rows (P, 2, m) (z zero)."""
    modes = np.zeros((3 * shapes.shape[0], shapes.shape[2]))
    modes[0::3] = shapes[:, 0, :]
    modes[1::3] = shapes[:, 1, :]
    return modes


def mesh_nodes(body: FloatingBody):
    """The object's mesh: one node per station on the axis (tail first), then the head's two at X2 = -r, +r.

    Parameters
    ----------
    body : FloatingBody

    Returns
    -------
    positions : ndarray, shape (N + 2, 2)
        Reference positions in the frame (X1 - 1, X2).
    shapes : ndarray, shape (N + 2, 2, m)
    """
    n_st = len(body.stations)
    axis = np.column_stack([body.stations - 1.0, np.zeros(n_st)])
    head = np.array([[0.0, -body.radius], [0.0, body.radius]])
    head_shapes = np.stack([body.shapes[n_st - 1], body.shapes[2 * n_st - 1]])    # the cloud's head points
    return np.vstack([axis, head]), np.concatenate([body.axis_shapes, head_shapes])


def _add_object(mbs, body: FloatingBody, elastic: ElasticForce, velocity, angular_velocity):
    """The rigid and modal nodes and the ObjectFFRFreducedOrder with the body's invariants (:func:`ffrf_invariants`)
    on the mesh of :func:`mesh_nodes` (massless: the invariants carry the inertia)."""
    m = body.n_elastic
    rigid = mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=[0.0] * 6, initialVelocities=[
        float(velocity[0]), float(velocity[1]), 0.0, 0.0, 0.0, float(angular_velocity)]))
    modal = mbs.AddNode(eii.NodeGenericODE2(numberOfODE2Coordinates=m, referenceCoordinates=[0.0] * m,
                                            initialCoordinates=[0.0] * m, initialCoordinates_t=[0.0] * m))
    positions, shapes = mesh_nodes(body)
    reference = np.zeros((len(positions), 3))
    reference[:, :2] = positions
    inv = ffrf_invariants(body)
    stiffness, mass = exu.MatrixContainer(), exu.MatrixContainer()
    stiffness.SetWithDenseMatrix(np.asarray(elastic.stiffness, dtype=float), useDenseMatrix=False)
    mass.SetWithDenseMatrix(inv.pop("massMatrixReduced"), useDenseMatrix=False)
    obj = mbs.AddObject(eii.ObjectFFRFreducedOrder(
        nodeNumbers=[rigid, modal], stiffnessMatrixReduced=stiffness, massMatrixReduced=mass,
        modeBasis=_mode_vectors(shapes), referencePositions=reference.ravel(), computeFFRFterms=True, **inv))
    return rigid, modal, obj


def _add_nonlinear_elasticity(forces: ForceComposer, elastic: ElasticForce) -> None:
    """The part of a nonlinear elastic law beyond its reduced stiffness, as a force contribution."""
    def _contribution(t, q, q_t, out):
        out[6:] += elastic.nonlinear_part(np.asarray(q)[6:])
    forces.add("elastic law", _contribution)
