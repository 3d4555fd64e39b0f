"""The spatial floating beam as an Exudyn ``ObjectFFRFreducedOrder``: :func:`add_spatial_float_beam`.

The body is the standalone engine's :class:`~exu_floatbeam.model.spatial_body.SpatialBody`: its four-point
section cloud at the Gauss-Lobatto stations (a quarter of the station mass each) is the mesh (a station's axis
point, where its marker sits, is the mean of its four points: their shapes are linear in X2 and X3; no
massless axis nodes, which would cost the FFRF terms a fifth more); the six fields of the spatial basis are the
mode vectors; the reduced stiffness is the elastic law's linear part (Kbar). Exudyn forms the FFRF inertia
terms itself from the nodal masses and modes.

The rigid node is a ``NodeRigidBodyRotVecLG``: its rotation coordinates are the rotation vector, updated by
Exudyn's Lie-group integration (explicit solvers and generalized-alpha), so the orientation has no singularity
(a Tait-Bryan node, the planar body's ``RotationRxyz``, has one where the body's e3 axis meets the global x
axis; Euler parameters carry an algebraic constraint that Exudyn's explicit solvers refuse). Its velocity
coordinates are the velocity and the body-frame angular velocity, and the generalized forces on them the force
and the body-frame moment: the velocity coordinates ``(v, omega, q_dot)`` of the spatial body, so the package's
generalized forces go into the object's ``forceUserFunction`` as they are (checked against
``LoadTorqueVector(bodyFixed=True)`` in tests/cross_validation/test_spatial_engines.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
import scipy.sparse as sp
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

from .._validate import instance, real_vector
from ..errors import ParameterError
from ..model.elastic import ElasticForce, ElasticLaw
from ..model.rotations import log_so3, rotation_vector_to_quaternion
from ..model.spatial_basis import SpatialBasis
from ..model.spatial_beam import SpatialBeamParameters
from ..model.spatial_body import SpatialBody, make_spatial_body
from ..model.spatial_elastic import bind_spatial_elastic
from .body import OVT, ForceComposer, check_mbs

SPATIAL_ELASTIC = ("linear", "exact_strain")


@dataclass(frozen=True)
class SpatialFloatBeamItems:
    """Indices of the Exudyn items that :func:`add_spatial_float_beam` added.

    Attributes
    ----------
    body : SpatialBody
    elastic : ElasticForce
        Its linear part is the object's reduced stiffness.
    forces : ForceComposer
        The object's ``forceUserFunction`` (the spatial body's coordinates: 6 rigid-node ones, then m modal).
    rigid_node, modal_node, object : int
        ``NodeRigidBodyRotVecLG``, ``NodeGenericODE2`` (m modal coordinates), ``ObjectFFRFreducedOrder``.
    rigid_marker : int
        ``MarkerNodeRigid`` of the frame (its origin is the undeformed head point).
    head_marker : int
        ``MarkerSuperElementPosition`` of the head axis point.
    station_markers : tuple of int
        Of every station's axis point, tail first.
    head_node_markers : tuple of int
        Of the four section points of the head station.
    """

    body: SpatialBody
    elastic: ElasticForce
    forces: ForceComposer
    rigid_node: int
    modal_node: int
    object: int
    rigid_marker: int
    head_marker: int
    station_markers: tuple
    head_node_markers: tuple

    def coordinates(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """The body's coordinates ``(d, rotation vector, q)`` and velocities ``(v, omega, q_dot)``.

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        coordinates, velocities : ndarray, shape (6 + m,)
        """
        return (np.concatenate([mbs.GetNodeOutput(self.rigid_node, OVT.Coordinates),
                                mbs.GetNodeOutput(self.modal_node, OVT.Coordinates)]),
                np.concatenate([mbs.GetNodeOutput(self.rigid_node, OVT.Coordinates_t),
                                mbs.GetNodeOutput(self.modal_node, OVT.Coordinates_t)]))

    def quaternion_coordinates(self, mbs) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`coordinates`, the rotation as a unit quaternion: ``(d, p, q)`` (7 + m) and the velocities.

        Parameters
        ----------
        mbs : exudyn.MainSystem

        Returns
        -------
        coordinates : ndarray, shape (7 + m,)
        velocities : ndarray, shape (6 + m,)
        """
        c, v = self.coordinates(mbs)
        return np.concatenate([c[:3], rotation_vector_to_quaternion(c[3:6]), c[6:]]), v


def add_spatial_float_beam(mbs, beam: SpatialBeamParameters, basis: SpatialBasis, *, position=(0.0, 0.0, 0.0),
                           rotation=None, velocity=(0.0, 0.0, 0.0), angular_velocity=(0.0, 0.0, 0.0),
                           modal_coordinates=None, modal_velocities=None, n_stations: int | None = None,
                           elastic: ElasticLaw | str = "linear") -> SpatialFloatBeamItems:
    """Add a spatial floating Timoshenko beam to the user's ``mbs`` (nothing is assembled, solved or written).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    beam : SpatialBeamParameters
    basis : SpatialBasis
        Built for ``beam`` (e.g. :func:`~exu_floatbeam.model.spatial_modes.spatial_modal_basis`).
    position : (float, float, float)
        Initial head position (the frame origin), global.
    rotation : array_like, shape (3, 3), optional
        Initial frame orientation (columns e1, e2, e3; the body lies along -e1 behind the head); default identity.
    velocity : (float, float, float)
        Initial frame-origin velocity, global.
    angular_velocity : (float, float, float)
        Initial angular velocity, body-frame components.
    modal_coordinates, modal_velocities : array_like, shape (m,), optional
    n_stations : int, optional
        Gauss-Lobatto stations (default the basis').
    elastic : {"linear", "exact_strain"} or ElasticLaw

    Returns
    -------
    SpatialFloatBeamItems
    """
    check_mbs(mbs)
    instance("beam", beam, SpatialBeamParameters)
    instance("basis", basis, SpatialBasis, "SpatialBasis (exu_floatbeam.model.spatial_modes.spatial_modal_basis)")
    body = make_spatial_body(beam, basis, n_stations=n_stations)
    law = ElasticLaw.resolve("elastic", elastic)
    if law.name not in SPATIAL_ELASTIC:
        raise ParameterError(f"elastic must be one of {SPATIAL_ELASTIC} for the spatial body, got {law.name!r}")
    r0 = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    if r0.shape != (3, 3) or not np.all(np.isfinite(r0)) or not np.allclose(r0.T @ r0, np.eye(3), atol=1e-10) \
            or not np.linalg.det(r0) > 0.0:
        raise ParameterError(f"rotation must be a proper rotation matrix of shape (3, 3), got {rotation!r}")
    m = body.n_elastic
    q0 = np.zeros(m) if modal_coordinates is None else real_vector("modal_coordinates", modal_coordinates, m)
    q0_t = np.zeros(m) if modal_velocities is None else real_vector("modal_velocities", modal_velocities, m)
    return add_spatial_body_trusted(mbs, body, bind_spatial_elastic(law, body), real_vector("position", position, 3),
                                    r0, real_vector("velocity", velocity, 3),
                                    real_vector("angular_velocity", angular_velocity, 3), q0, q0_t)


def add_spatial_body_trusted(mbs, body: SpatialBody, elastic: ElasticForce, position, rotation, velocity,
                             angular_velocity, q0, q0_t) -> SpatialFloatBeamItems:
    """:func:`add_spatial_float_beam` of checked arguments (the engine's own path, from a SpatialScenario).

    Parameters
    ----------
    mbs : exudyn.MainSystem
    body : SpatialBody
    elastic : ElasticForce
        Bound to ``body``.
    position : ndarray, shape (3,)
    rotation : ndarray, shape (3, 3)
    velocity : ndarray, shape (3,)
    angular_velocity : ndarray, shape (3,)
        Body-frame components.
    q0, q0_t : ndarray, shape (m,)

    Returns
    -------
    SpatialFloatBeamItems
    """
    rigid, modal, obj = _add_object(mbs, body, elastic)
    mbs.SetNodeParameter(rigid, "initialCoordinates", [*map(float, position), *map(float, log_so3(rotation))])
    mbs.SetNodeParameter(rigid, "initialVelocities", [*map(float, velocity), *map(float, angular_velocity)])
    mbs.SetNodeParameter(modal, "initialCoordinates", list(map(float, q0)))
    mbs.SetNodeParameter(modal, "initialCoordinates_t", list(map(float, q0_t)))
    n_st = len(body.stations)

    def _marker(nodes):
        return mbs.AddMarker(eii.MarkerSuperElementPosition(bodyNumber=obj, meshNodeNumbers=list(nodes),
                                                            weightingFactors=[1.0 / len(nodes)] * len(nodes)))

    # a station's axis point is the mean of its four section points (their shapes are linear in X2, X3)
    stations = tuple(_marker([k * n_st + j for k in range(4)]) for j in range(n_st))
    forces = ForceComposer(mbs, obj, 6 + body.n_elastic)
    if not elastic.linear:
        compiled = _compiled_elastic(body, elastic)

        def _contribution(t, q, q_t, out):
            if compiled is None:
                out[6:] += elastic.nonlinear_part(np.asarray(q)[6:])
            else:
                compiled.add_elastic(np.asarray(q, dtype=float), out)
        forces.add("elastic law", _contribution)
    return SpatialFloatBeamItems(
        body=body, elastic=elastic, forces=forces, rigid_node=rigid, modal_node=modal, object=obj,
        rigid_marker=mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=rigid)), head_marker=stations[-1],
        station_markers=stations, head_node_markers=tuple(_marker([k * n_st + n_st - 1]) for k in range(4)))


def _compiled_elastic(body: SpatialBody, elastic: ElasticForce):
    """The compiled exact-strain law (None without numba: the numpy one serves)."""
    try:
        from ..kernels.spatial_packing import CompiledSpatialLoads
    except ImportError:
        return None
    return CompiledSpatialLoads(body, elastic=elastic)


def _add_object(mbs, body: SpatialBody, elastic: ElasticForce):
    """The FEM interface of the point cloud and the ObjectFFRFreducedOrder built from it (module docstring)."""
    m = body.n_elastic
    positions = body.local_positions
    fem = FEMinterface()
    fem.nodes = {"Position": positions}
    fem.massMatrix = sp.csr_matrix(sp.diags(np.repeat(body.point_mass, 3)))
    fem.stiffnessMatrix = sp.csr_matrix((3 * len(positions), 3 * len(positions)))   # the reduced one is set below
    shapes = body.shapes
    modes = np.zeros((3 * len(positions), m))
    for k in range(3):
        modes[k::3] = shapes[:, k, :]
    fem.modeBasis = {"matrix": modes, "type": "NormalModes"}
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationRotationVector)
    cms.stiffnessMatrixReduced = elastic.stiffness
    handles = cms.AddObjectFFRFreducedOrder(mbs, positionRef=[0.0, 0.0, 0.0])
    return handles["nRigidBody"], handles["nGenericODE2"], handles["oFFRFreducedOrder"]
