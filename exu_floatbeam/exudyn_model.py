"""The Exudyn plug-in: the floating Timoshenko beam as an ``ObjectFFRFreducedOrder`` with feedback loads.

The only module of the package that imports Exudyn. Typical use in a user's
own script::

    import exudyn as exu
    import exu_floatbeam as fb
    from exu_floatbeam.exudyn_model import add_float_beam, add_path_following

    SC = exu.SystemContainer(); mbs = SC.AddSystem()
    beam = fb.paper_beam(); basis = fb.modal_basis(beam, 2)
    items = add_float_beam(mbs, beam, basis, position=(0.0, 10.0), angle=-1.107)
    add_path_following(mbs, items, fb.PaperPath(), fb.ControlGains(), speed=0.03)
    mbs.Assemble()
    ... mbs.SolveDynamic(settings) ...

The body (DESIGN Sec. 5): Gauss-Lobatto stations along X1, two mesh nodes per
station at X2 = -r and +r (``r = sqrt(alpha2)``, the radius of gyration) with
half the station mass each, mode basis with separate u, w, psi amplitudes
(the same :class:`~exu_floatbeam.body.FloatingBody` as the standalone solver),
reduced stiffness overwritten with the Galerkin Kbar, a ``RotationRxyz`` rigid
node whose z, rotX and rotY are constrained to keep the motion planar. The
rigid node's position is the frame origin, the head X1 = 1; its rotZ is theta.
Exudyn forms the FFRF inertia terms itself from the nodal masses and modes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

from .body import FloatingBody, make_body, rotation
from .control import tracking_errors
from .errors import FloatBeamError, ParameterError, SolverError
from .loads import FeedbackLoads, FrozenModalFeedback, TangentLineProjector
from .modes import ModalBasis
from .parameters import (HEAD_FEEDBACKS, SHAPE_FEEDBACKS, BeamParameters, ControlGains, Scenario, check_choice,
                         check_finite, check_int, check_vector2)
from .results import Solution
from .substrate import Curve, ScalarOps

_OVT = exu.OutputVariableType
_esym = exu.symbolic
_PLANE = (0, 1, 5)  # rigid-node coordinates of (d1, d2, theta)


@dataclass(frozen=True)
class FloatBeamItems:
    """Indices of the Exudyn items that :func:`add_float_beam` added.

    Attributes
    ----------
    body : FloatingBody
        The discrete body (stations, point cloud, Kbar) the object was built from.
    rigid_node, modal_node, object, ground_node : int
        ``NodeRigidBodyRxyz`` (frame), ``NodeGenericODE2`` (3n modal coordinates),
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
        """Current ``(zeta, zeta_dot)`` of the body in the package's layout (d1, d2, theta, q)."""
        c = mbs.GetNodeOutput(self.rigid_node, _OVT.Coordinates)
        c_t = mbs.GetNodeOutput(self.rigid_node, _OVT.Coordinates_t)
        q = mbs.GetNodeOutput(self.modal_node, _OVT.Coordinates)
        q_t = mbs.GetNodeOutput(self.modal_node, _OVT.Coordinates_t)
        return (np.concatenate([np.asarray(c)[list(_PLANE)], q]),
                np.concatenate([np.asarray(c_t)[list(_PLANE)], q_t]))


@dataclass(frozen=True)
class PathFollowingItems:
    """Loads that :func:`add_path_following` added (``None`` where a variant needs none).

    Attributes
    ----------
    feedback : FeedbackLoads
        The shared feedback implementation (measurement, force and torque laws).
    head_force_load : int
        ``LoadForceVector`` on the rigid marker ("frame") or the head marker ("section").
    head_torque_load : int or None
        ``LoadTorqueVector`` on the rigid marker ("frame").
    head_couple_loads : tuple of int
        Two ``LoadForceVector`` on the head nodes forming the section torque ("section").
    head_loads : {"python", "symbolic"}
        How the head force and torque were added (see :func:`add_path_following`).
    head_connectors : tuple of int
        "symbolic": the ``ObjectConnectorCartesianSpringDamper`` (head force) and
        ``ObjectConnectorCoordinateSpringDamper`` (torque on theta); the head loads are then ``None``.
    symbolic_functions : tuple
        The symbolic user functions; they must live as long as ``mbs`` (this object keeps them).
    """

    feedback: FeedbackLoads
    head_force_load: int | None
    head_torque_load: int | None
    head_couple_loads: tuple
    head_loads: str = "python"
    head_connectors: tuple = ()
    symbolic_functions: tuple = ()


def _check_mbs(mbs) -> None:
    if not isinstance(mbs, exu.MainSystem):
        raise ParameterError(f"mbs must be an exudyn MainSystem (SystemContainer().AddSystem()), "
                             f"got {type(mbs).__name__}")


def _sensor(mbs, node, variable):
    return mbs.AddSensor(eii.SensorNode(nodeNumber=node, outputVariableType=variable, storeInternal=True,
                                        writeToFile=False))


def add_float_beam(mbs, beam: BeamParameters, basis: ModalBasis, *, position=(0.0, 0.0), angle: float = 0.0,
                   velocity=(0.0, 0.0), angular_velocity: float = 0.0, modal_coordinates=None,
                   modal_velocities=None, n_stations: int | None = None) -> FloatBeamItems:
    """Add a floating Timoshenko beam to the user's ``mbs``.

    Nothing else happens: no SystemContainer is created, nothing is assembled,
    solved, plotted or written.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    beam : BeamParameters
    basis : ModalBasis
        Built for ``beam`` (:func:`exu_floatbeam.modal_basis`); its ``n`` sets 3n modal coordinates.
    position : (float, float)
        Initial global head position (the frame origin), nondimensional.
    angle : float
        Initial body angle theta [rad]; the body lies along -e1 behind the head.
    velocity : (float, float)
        Initial head (frame origin) velocity, global.
    angular_velocity : float
        Initial theta_dot.
    modal_coordinates, modal_velocities : array_like, shape (3n,), optional
        Initial modal amplitudes (a, b, c) and their rates; default zero.
    n_stations : int, optional
        Gauss-Lobatto stations (default as the standalone solver).

    Returns
    -------
    FloatBeamItems
    """
    _check_mbs(mbs)
    if not isinstance(basis, ModalBasis):
        raise ParameterError(f"basis must be a ModalBasis (exu_floatbeam.modal_basis), got {type(basis).__name__}")
    if not isinstance(beam, BeamParameters):
        raise ParameterError(f"beam must be a BeamParameters, got {type(beam).__name__}")
    body = make_body(beam, basis.n, n_stations=n_stations, basis=basis)  # raises if the basis is another beam's
    m = 3 * body.n
    pos = check_vector2("position", position)
    vel = check_vector2("velocity", velocity)
    theta0 = check_finite("angle", angle)
    omega0 = check_finite("angular_velocity", angular_velocity)
    q0 = _modal_vector("modal_coordinates", modal_coordinates, m)
    q0_t = _modal_vector("modal_velocities", modal_velocities, m)

    n_points = len(body.point_mass)
    fem = FEMinterface()
    fem.nodes = {"Position": np.column_stack([body.local_positions, np.zeros(n_points)])}
    fem.massMatrix = sp.csr_matrix(sp.diags(np.repeat(body.point_mass, 3)))
    fem.stiffnessMatrix = sp.csr_matrix((3 * n_points, 3 * n_points))  # unused: Kbar is set below
    modes = np.zeros((3 * n_points, m))
    modes[0::3] = body.shapes[:, 0, :]
    modes[1::3] = body.shapes[:, 1, :]
    fem.modeBasis = {"matrix": modes, "type": "NormalModes"}
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationRxyz)
    cms.stiffnessMatrixReduced = body.stiffness
    handles = cms.AddObjectFFRFreducedOrder(mbs, positionRef=[0.0, 0.0, 0.0],
                                            initialVelocity=[vel[0], vel[1], 0.0],
                                            initialAngularVelocity=[0.0, 0.0, omega0])
    rigid, modal, obj = handles["nRigidBody"], handles["nGenericODE2"], handles["oFFRFreducedOrder"]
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

    def axis_marker(j):  # the two nodes of station j; their mean is the axis point (X2 = 0)
        return mbs.AddMarker(eii.MarkerSuperElementPosition(bodyNumber=obj, meshNodeNumbers=[j, n_st + j],
                                                            weightingFactors=[0.5, 0.5]))

    stations = tuple(axis_marker(j) for j in range(n_st))
    head_nodes = tuple(mbs.AddMarker(eii.MarkerSuperElementPosition(bodyNumber=obj, meshNodeNumbers=[k],
                                                                    weightingFactors=[1.0]))
                       for k in (n_st - 1, 2 * n_st - 1))
    return FloatBeamItems(
        body=body, rigid_node=rigid, modal_node=modal, object=obj, ground_node=ground, constraints=constraints,
        rigid_marker=mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=rigid)), head_marker=stations[-1],
        station_markers=stations, head_node_markers=head_nodes,
        rigid_sensor=_sensor(mbs, rigid, _OVT.Coordinates), modal_sensor=_sensor(mbs, modal, _OVT.Coordinates),
        rigid_velocity_sensor=_sensor(mbs, rigid, _OVT.Coordinates_t),
        modal_velocity_sensor=_sensor(mbs, modal, _OVT.Coordinates_t))


def _modal_vector(name, value, m):
    if value is None:
        return np.zeros(m)
    arr = np.asarray(value, dtype=float)
    if arr.shape != (m,) or not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be {m} finite values (3n for the basis), got shape {arr.shape}")
    return arr


class _StateCache:
    """Reads (zeta, zeta_dot) of the body once per (time, solver stage) and shares it among user functions."""

    def __init__(self, mbs, items: FloatBeamItems):
        self.mbs, self.items = mbs, items
        self.key = None
        self.value = None

    def get(self, t):
        mbs, it = self.mbs, self.items
        c = mbs.GetNodeOutput(it.rigid_node, _OVT.Coordinates)
        q = mbs.GetNodeOutput(it.modal_node, _OVT.Coordinates)
        c_t = mbs.GetNodeOutput(it.rigid_node, _OVT.Coordinates_t)
        q_t = mbs.GetNodeOutput(it.modal_node, _OVT.Coordinates_t)
        key = (t, c.tobytes(), q.tobytes(), c_t.tobytes(), q_t.tobytes())
        if key != self.key:
            zeta = np.concatenate([c[list(_PLANE)], q])
            zeta_dot = np.concatenate([c_t[list(_PLANE)], q_t])
            self.key, self.value = key, (zeta, zeta_dot)
        return self.value


HEAD_LOADS = ("auto", "python", "symbolic")
# closest_points="step": more force evaluations than this without a pre-step refresh mean it was unhooked
# (an explicit step takes at most 13 stages, an implicit one a few Newton iterations with a Jacobian)
_STALE_EVALUATIONS = 20_000
EXPLICIT_SOLVERS = ("DOPRI5", "ODE23", "RK67")


class _SymbolicOps:
    """The ``ops`` of :meth:`Curve.frame_expressions` as Exudyn symbolic expressions (evaluated in C++)."""

    min, max = staticmethod(_esym.min), staticmethod(_esym.max)
    atan, sin, cos = staticmethod(_esym.atan), staticmethod(_esym.sin), staticmethod(_esym.cos)

    @staticmethod
    def where(condition, a, b):
        real = _esym.Real
        return _esym.IfThenElse(condition, a if isinstance(a, real) else real(a),
                                b if isinstance(b, real) else real(b))


def _resolve_head_loads(head_loads, head_feedback, gap, substrate) -> str:
    """The head-load implementation to use; the reason when "symbolic" cannot be."""
    check_choice("head_loads", head_loads, HEAD_LOADS)
    if head_loads == "python":
        return "python"
    reason = None
    if head_feedback != "frame":
        reason = f"head_feedback={head_feedback!r} (the section couple needs the section angle: Python only)"
    elif tuple(gap) != (0.0, 0.0):
        reason = f"gap={tuple(gap)} (a nonzero gap makes the force depend on theta: Python only)"
    elif substrate.frame_expressions(0.0, ScalarOps) is None:
        reason = f"the substrate {type(substrate).__name__} has no closed form (frame_expressions)"
    if reason is None:
        return "symbolic"
    if head_loads == "symbolic":
        raise ParameterError(f"head_loads='symbolic' needs head_feedback='frame', a zero gap and a substrate in "
                             f"closed form (PaperPath, StraightLine, CircularArc); got {reason}")
    return "python"


def _add_symbolic_head(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float):
    """(10a), (10b) ("frame", zero gap) as spring-dampers to ground with symbolic force laws.

    The Cartesian connector from a ground point at the origin to the frame
    origin d measures ``displacement = d`` and ``velocity = d_dot`` and applies
    minus its force to d; the coordinate connector does the same on theta.
    Both laws are (10a), (10b) with the target in closed form in t.
    """
    kd, kbd = gains.position_gain, gains.velocity_gain
    kt, kbt = gains.angle_gain, gains.angular_velocity_gain

    def target(t):
        x, y, dx, dy, angle, rate = substrate.frame_expressions(speed * t, _SymbolicOps)
        return x, y, speed * dx, speed * dy, angle, speed * rate

    def head_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        x, y, vx, vy, _, _ = target(t)
        return [kd * (displacement[0] - x) + kbd * (velocity[0] - vx),
                kd * (displacement[1] - y) + kbd * (velocity[1] - vy), 0.0]

    def head_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        _, _, _, _, angle, angular_velocity = target(t)
        return kt * (displacement - angle) + kbt * (velocity - angular_velocity)

    force_fn = CreateSymbolicUserFunction(mbs, head_force, "springForceUserFunction",
                                          itemTypeName="ObjectConnectorCartesianSpringDamper")
    torque_fn = CreateSymbolicUserFunction(mbs, head_torque, "springForceUserFunction",
                                           itemTypeName="ObjectConnectorCoordinateSpringDamper")
    ground = mbs.AddObject(eii.ObjectGround())
    origin = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    frame_origin = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=items.rigid_node))
    force = mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[origin, frame_origin], stiffness=[0.0] * 3, damping=[0.0] * 3,
        springForceUserFunction=force_fn))
    ground_coordinate = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.ground_node, coordinate=0))
    theta = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.rigid_node, coordinate=_PLANE[2]))
    torque = mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[ground_coordinate, theta], stiffness=0.0, damping=0.0, springForceUserFunction=torque_fn))
    return (force, torque), (force_fn, torque_fn)


def add_path_following(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float, *,
                       head_feedback: str = "frame", shape_feedback: str = "modal",
                       gap=(0.0, 0.0), closest_points: str = "stage", head_loads: str = "auto") -> PathFollowingItems:
    """Add the paper's feedback (10a)-(10c) as Exudyn user-function loads.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
        From :func:`add_float_beam` on the same ``mbs``.
    substrate : Curve
    gains : ControlGains
    speed : float
        Forward speed ``s_dot`` of the target point (``s = speed * t``).
    head_feedback : {"frame", "section"}
        "frame" (paper): ``LoadForceVector`` and ``LoadTorqueVector`` on the
        frame's ``MarkerNodeRigid``, measured at p(1) and theta. "section": a
        ``LoadForceVector`` on the head axis point and the torque as a force
        couple on the two head nodes, measured at the head cross-section.
    shape_feedback : {"modal", "nodal"}
        (10c) in the object's ``forceUserFunction`` (one vectorized call for all
        stations): a generalized force on the w-amplitudes ("modal", paper) or
        springs at the stations' axis points pulling toward the substrate ("nodal").
    gap : (float, float)
        The gap vector g in body-frame components.
    closest_points : {"stage", "step"}
        "stage" (default): exact closest substrate points at every solver
        stage. "step": exact once per time step (in a pre-step user function,
        chained to any the user set before; set yours before this call),
        projected onto the tangent lines there during the step's stages:
        cheaper, with an error O(curvature * (speed * step)^2) in the gaps
        (``bench/bench_exudyn.py`` measures both). For "modal" the stages then
        evaluate the closed form of
        :class:`~exu_floatbeam.loads.FrozenModalFeedback`. If the pre-step
        function is replaced later, the run stops with a SolverError after
        20 000 force evaluations without a refresh.
    head_loads : {"auto", "python", "symbolic"}
        "python": Python load user functions as above. "symbolic": the same
        laws (10a), (10b) as symbolic user functions evaluated in C++, on an
        ``ObjectConnectorCartesianSpringDamper`` (ground origin to the frame
        origin) and an ``ObjectConnectorCoordinateSpringDamper`` (on theta),
        with the target in closed form (:meth:`Curve.frame_expressions`); it
        needs head_feedback="frame", a zero gap and a PaperPath, StraightLine
        or CircularArc. "auto" (default): "symbolic" where it applies.

    Returns
    -------
    PathFollowingItems
    """
    _check_mbs(mbs)
    if not isinstance(items, FloatBeamItems):
        raise ParameterError(f"items must be the FloatBeamItems of add_float_beam, got {type(items).__name__}")
    check_choice("head_feedback", head_feedback, HEAD_FEEDBACKS)
    check_choice("shape_feedback", shape_feedback, SHAPE_FEEDBACKS)
    check_choice("closest_points", closest_points, ("stage", "step"))
    head_loads = _resolve_head_loads(head_loads, head_feedback, check_vector2("gap", gap), substrate)
    feedback = FeedbackLoads(items.body, substrate, gains, speed, head_feedback=head_feedback,
                             shape_feedback=shape_feedback, gap=gap)
    state = _StateCache(mbs, items)
    frozen = None
    unrefreshed = [0]   # force evaluations since the last per-step refresh of the closest points

    def check_refreshed(t):
        unrefreshed[0] += 1
        if unrefreshed[0] > _STALE_EVALUATIONS:
            raise SolverError(
                f"closest_points='step': the closest substrate points were not refreshed for {_STALE_EVALUATIONS} "
                f"force evaluations (t = {t:.6g}). Either the pre-step user function that add_path_following "
                f"chained was replaced (set your own before add_path_following, it is chained, or use "
                f"closest_points='stage'), or the solver keeps rejecting its step (Exudyn 1.13.6's explicit solvers "
                f"do when a coordinate passes through -1.0 at tolerances of 1e-11 and below)")
    if closest_points == "step" and gains.shape_gain != 0.0:
        projector = TangentLineProjector(substrate)
        feedback.projector = projector
        if shape_feedback == "modal":
            frozen = FrozenModalFeedback(feedback, projector)

        def refresh(mbs_, t):
            unrefreshed[0] = 0
            if frozen is None:
                zeta, _ = items.coordinates(mbs_)
                projector.refresh(feedback.shape_points(zeta))
            else:   # the modal feedback projects the undeformed axis: the frame pose is all it needs
                frozen.refresh(mbs_.GetNodeOutput(items.rigid_node, _OVT.Coordinates)[list(_PLANE)])
            return True

        _chain_pre_step(mbs, refresh)
    head_cache = {"key": None, "value": None}

    def head(t):
        zeta, zeta_dot = state.get(t)
        if head_cache["key"] is not state.value:
            head_cache["key"], head_cache["value"] = state.value, feedback.head_force_torque(t, zeta, zeta_dot)
        return head_cache["value"]

    def force_uf(mbs_, t, load_vector):
        force, _ = head(t)
        return [force[0], force[1], 0.0]

    force_load, torque_load, couple, connectors, symbolic = None, None, (), (), ()
    if head_loads == "symbolic":
        connectors, symbolic = _add_symbolic_head(mbs, items, substrate, gains, feedback.speed)
    elif head_feedback == "frame":
        force_load = mbs.AddLoad(eii.LoadForceVector(markerNumber=items.rigid_marker, loadVector=[0.0, 0.0, 0.0],
                                                     loadVectorUserFunction=force_uf))

        def torque_uf(mbs_, t, load_vector):
            return [0.0, 0.0, head(t)[1]]

        torque_load = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=items.rigid_marker, loadVector=[0.0, 0.0, 0.0],
                                                       loadVectorUserFunction=torque_uf))
    else:
        force_load = mbs.AddLoad(eii.LoadForceVector(markerNumber=items.head_marker, loadVector=[0.0, 0.0, 0.0],
                                                     loadVectorUserFunction=force_uf))
        # torque tau on the section angle theta + psi(1) as the couple +-f e1 on the nodes at X2 = -r, +r:
        # its virtual work is 2 r f (d theta + psibar(1) . dc), so f = tau / (2 r)
        half_arm = 2.0 * items.body.radius

        def couple_uf(sign):
            def uf(mbs_, t, load_vector):
                _, torque = head(t)
                e1 = rotation(state.value[0][2])[:, 0]
                f = sign * torque / half_arm
                return [f * e1[0], f * e1[1], 0.0]
            return uf

        couple = tuple(mbs.AddLoad(eii.LoadForceVector(markerNumber=mk, loadVector=[0.0, 0.0, 0.0],
                                                       loadVectorUserFunction=couple_uf(sign)))
                       for mk, sign in zip(items.head_node_markers, (1.0, -1.0)))

    n = items.body.n
    out = np.zeros(6 + 3 * n)
    w_amplitudes = slice(6 + n, 6 + 2 * n)

    def frozen_shape_uf(mbs_, t, item_index, q, q_t):
        check_refreshed(t)
        if frozen.coefficients is None:      # called before the first step (initial accelerations)
            frozen.refresh([q[0], q[1], q[5]])
        out[w_amplitudes] = frozen.generalized_force(q[0], q[1], q[5], q[w_amplitudes])
        return out

    def shape_uf(mbs_, t, item_index, q, q_t):
        if closest_points == "step":
            check_refreshed(t)
        qa = np.asarray(q)
        zeta = np.concatenate([qa[list(_PLANE)], qa[6:]])
        gen = feedback.shape_loads(zeta)
        out[0], out[1], out[5] = gen[0], gen[1], gen[2]
        out[6:] = gen[3:]
        return out

    if gains.shape_gain != 0.0:
        mbs.SetObjectParameter(items.object, "forceUserFunction", shape_uf if frozen is None else frozen_shape_uf)
    return PathFollowingItems(feedback=feedback, head_force_load=force_load, head_torque_load=torque_load,
                              head_couple_loads=couple, head_loads=head_loads, head_connectors=connectors,
                              symbolic_functions=symbolic)


def simulation_settings(end_time: float, *, tolerance: float = 1e-10, max_step: float = 0.05,
                        solver: str = "DOPRI5"):
    """Exudyn settings that write nothing to disk; an adaptive (DOPRI5, ODE23) or fixed-step (RK67) explicit solver.

    Parameters
    ----------
    end_time : float
    tolerance : float
        Absolute and relative tolerance of the step-size control (DOPRI5, ODE23).
    max_step : float
        Largest step; for "RK67" the fixed step.
    solver : {"DOPRI5", "ODE23", "RK67"}
    """
    check_choice("solver", solver, EXPLICIT_SOLVERS)
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = max_step
    s.timeIntegration.verboseMode = 0
    s.timeIntegration.verboseModeFile = 0
    s.timeIntegration.endTime = end_time
    s.timeIntegration.numberOfSteps = max(1, int(np.ceil(end_time / max_step - 1e-9)))
    s.timeIntegration.solverType = getattr(exu.DynamicSolverType, solver)
    if solver != "RK67":
        s.timeIntegration.automaticStepSize = True
        s.timeIntegration.absoluteTolerance = tolerance
        s.timeIntegration.relativeTolerance = tolerance
        s.timeIntegration.minimumStepSize = 1e-12  # stiff variants (section feedback) need steps ~1e-4 and below
    else:
        s.timeIntegration.solverType = exu.DynamicSolverType.RK67
        s.timeIntegration.automaticStepSize = False
    return s


def integrate(mbs, items: FloatBeamItems, t_eval, *, tolerance: float = 1e-10, max_step: float = 0.05,
              progress: Callable[[float], None] | None = None, solver: str = "DOPRI5",
              max_steps_per_interval: int = 200_000) -> np.ndarray:
    """Integrate an assembled ``mbs`` with an adaptive explicit Exudyn solver and sample the body on ``t_eval``.

    Each output interval is integrated by one ``MainSolverExplicit.SolveSteps``
    call (adaptive steps inside), so the samples sit exactly on ``t_eval``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        Assembled, at its initial state at ``t_eval[0] = 0``.
    items : FloatBeamItems
    t_eval : array_like, shape (N,)
        Increasing output times starting at 0.
    tolerance : float
        Absolute and relative tolerance of the step-size control.
    max_step : float
        Largest step.
    solver : {"DOPRI5", "ODE23"}
        DOPRI5 (default) or Bogacki-Shampine ODE23. With the feedback, steps
        at loose tolerances are bounded by stability (the closed-loop pole near
        -56), where ODE23 takes about half the evaluations; its accuracy is
        lower, by how much depends on the run (``bench/bench_exudyn.py``).
    max_steps_per_interval : int
        Steps allowed per output interval. More means the step size has
        collapsed (Exudyn 1.13.6's explicit solvers stall where a coordinate
        passes through -1.0 at tolerances of 1e-11 and below): the run stops
        with a SolverError that names the time and such a coordinate, instead
        of crawling or hanging. A pre-step user function counts them, chained
        to any set before.

    Returns
    -------
    ndarray, shape (N, 2 (3 + 3n))
        ``(zeta, zeta_dot)`` of the body at every output time.
    """
    _check_mbs(mbs)
    t_eval = np.asarray(t_eval, dtype=float)
    if t_eval.ndim != 1 or t_eval.size < 2 or t_eval[0] != 0.0 or np.any(np.diff(t_eval) <= 0.0):
        raise ParameterError("t_eval must be an increasing 1-D array of at least two times starting at 0")
    method = check_choice("solver", solver, ("DOPRI5", "ODE23"))
    budget = check_int("max_steps_per_interval", max_steps_per_interval, 1)
    settings = simulation_settings(float(t_eval[-1]), tolerance=tolerance, max_step=max_step, solver=method)
    states = np.empty((len(t_eval), 2 * items.body.n_coordinates))
    guard = _StepBudget(mbs, budget, items, method, float(t_eval[-1]))
    explicit = exu.MainSolverExplicit()
    explicit.InitializeSolver(mbs, settings)
    states[0] = np.concatenate(items.coordinates(mbs))
    try:
        for k, t_next in enumerate(t_eval[1:], start=1):
            settings.timeIntegration.endTime = float(t_next)
            explicit.it.endTime = float(t_next)  # the explicit solver keeps its own copy from InitializeSolver
            guard.steps, guard.interval_end = 0, float(t_next)
            try:
                ok = explicit.SolveSteps(mbs, settings)
            except (RuntimeError, ValueError, FloatBeamError) as err:
                if guard.message is not None:    # raised by the step budget inside the solver
                    raise SolverError(guard.message) from err
                raise SolverError(f"Exudyn {method} failed at t = {mbs.systemData.GetTime():.6g} "
                                  f"(of {t_eval[-1]:.6g}): {err}") from err
            states[k] = np.concatenate(items.coordinates(mbs))
            if not ok or not np.all(np.isfinite(states[k])) or mbs.systemData.GetTime() < t_next - 1e-9 * (1 + t_next):
                raise SolverError(f"Exudyn {method} failed at t = {mbs.systemData.GetTime():.6g} "
                                  f"(of {t_eval[-1]:.6g}): {explicit.GetErrorString() or 'non-finite state or stopped'}")
            if progress is not None:
                progress(float(t_next))
    finally:
        explicit.FinalizeSolver(mbs, settings)
        guard.remove()
    return states


_COORDINATE_NAMES = ("x", "y", "z", "rotX", "rotY", "rotZ (theta)")


class _StepBudget:
    """A pre-step user function that stops a solver whose step size has collapsed; chains the one already set.

    It counts the steps of an output interval and raises a SolverError (which ends ``SolveSteps``) after
    ``budget``. Raising, not returning False: Exudyn 1.13.6's DOPRI5 and ODE23 can get stuck rejecting their
    step at the minimum step size, calling the pre-step function at every attempt but ignoring a False. They do
    when a coordinate passes through -1.0 at tolerances of 1e-11 or 1e-12 (not at 1e-10); for DOPRI5 a plain
    rigid body shows it too.
    """

    def __init__(self, mbs, budget: int, items: FloatBeamItems, method: str, t_end: float):
        self.mbs, self.budget, self.steps = mbs, budget, 0
        self.interval_end, self.message = t_end, None

        def count(mbs_, t):
            self.steps += 1
            if self.steps > self.budget:
                self.message = self._message(items, method, t, t_end)
                raise SolverError(self.message)
            return True

        self.previous = _chain_pre_step(mbs, count)

    def _message(self, items: FloatBeamItems, method: str, t: float, t_end: float) -> str:
        q = np.concatenate([self.mbs.GetNodeOutput(items.rigid_node, _OVT.Coordinates),
                            self.mbs.GetNodeOutput(items.modal_node, _OVT.Coordinates)])
        near = [f"{_COORDINATE_NAMES[i] if i < 6 else f'modal {i - 6}'} = {v:.9g}"
                for i, v in enumerate(q) if abs(v + 1.0) < 1e-3]
        cause = (f"; here the body's coordinate {', '.join(near)}: the step control of Exudyn 1.13.6's adaptive "
                 f"explicit solvers collapses when a coordinate passes through -1.0 at tight tolerances (seen at "
                 f"1e-11 and 1e-12, not at 1e-10), use tolerance 1e-10 or looser" if near else "")
        return (f"Exudyn {method} took more than {self.budget} steps in the output interval ending at "
                f"t = {self.interval_end:.6g} and was stopped at t = {t:.6g} (of {t_end:.6g}): the step size "
                f"collapsed (tolerance too tight, or the motion became stiff){cause}")

    def remove(self) -> None:
        """Put back the pre-step function that was set before."""
        self.mbs.SetPreStepUserFunction(self.previous if callable(self.previous) else 0)


def _chain_pre_step(mbs, first: Callable) -> Callable | None:
    """Set a pre-step user function that runs ``first(mbs, t)`` and then the one set before (if ``first`` goes on).

    Returns the previous function (None when there was none). A False from either stops the solver.
    """
    previous = mbs.GetPreStepUserFunction(asDict=True)  # 0 when none is set
    previous = previous.get("function") if isinstance(previous, dict) else None

    def pre_step(mbs_, t):
        if not first(mbs_, t):
            return False
        return previous(mbs_, t) if callable(previous) else True

    mbs.SetPreStepUserFunction(pre_step)
    return previous


def simulate(scenario: Scenario, *, progress: Callable[[float], None] | None = None,
             tolerance: float | None = None, max_step: float = 0.05, closest_points: str = "auto",
             head_loads: str = "auto", solver: str = "DOPRI5", max_steps_per_interval: int = 200_000) -> Solution:
    """Run ``scenario`` with Exudyn (``engine="exudyn"`` of :func:`exu_floatbeam.simulate`).

    The FFRF object carries the modal inertia, so only ``mode="dynamic"`` is
    available. An adaptive explicit solver integrates each output interval
    (tolerance from the scenario's ``rtol`` unless given), so the outputs sit
    exactly on the scenario's time grid.

    Parameters
    ----------
    scenario : Scenario
    progress : callable, optional
        Called as ``progress(t)`` at every output time.
    tolerance : float, optional
        Absolute and relative tolerance of the solver (default ``scenario.rtol``).
    max_step : float
        Largest step.
    closest_points : {"auto", "stage", "step"}
        See :func:`add_path_following`. "auto" (default): "step" for
        ``shape_feedback="modal"`` (the closed form of
        :class:`~exu_floatbeam.loads.FrozenModalFeedback`: at the default
        tolerance as accurate as "stage" against a tight reference, and about
        4x faster, ``bench/bench_exudyn.py``), "stage" for "nodal".
    head_loads : str
        See :func:`add_path_following`.
    solver : {"DOPRI5", "ODE23"}, max_steps_per_interval : int
        See :func:`integrate`.
    """
    check_choice("solver", solver, ("DOPRI5", "ODE23"))
    check_choice("closest_points", closest_points, ("auto", "stage", "step"))
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    if scenario.mode != "dynamic":
        raise ParameterError(
            f"engine 'exudyn' integrates the full dynamics (the FFRF object carries the modal inertia), so it "
            f"supports mode='dynamic' only, got mode={scenario.mode!r}; use engine='galerkin' for 'quasi_static'")
    from .galerkin import output_times
    from .modes import modal_basis

    sc = scenario
    if closest_points == "auto":
        closest_points = "step" if sc.shape_feedback == "modal" else "stage"
    basis = modal_basis(sc.beam, sc.n)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    head, angle = sc.initial_placement()
    items = add_float_beam(mbs, sc.beam, basis, position=head, angle=angle, n_stations=sc.n_stations)
    following = add_path_following(mbs, items, sc.substrate, sc.gains, sc.speed, head_feedback=sc.head_feedback,
                                   shape_feedback=sc.shape_feedback, gap=sc.gap, closest_points=closest_points,
                                   head_loads=head_loads)
    mbs.Assemble()
    t_eval = output_times(sc)
    tol = sc.rtol if tolerance is None else tolerance
    start = time.perf_counter()
    states = integrate(mbs, items, t_eval, tolerance=tol, max_step=max_step, progress=progress, solver=solver,
                       max_steps_per_interval=max_steps_per_interval)
    wall = time.perf_counter() - start
    nc = items.body.n_coordinates
    zeta, zeta_dot = states[:, :nc], states[:, nc:]
    head_shape = following.feedback.head_shape
    head_section = np.array([z[:2] + rotation(z[2]) @ (head_shape @ z[3:]) for z in zeta])
    s = sc.speed * t_eval
    return Solution(t=t_eval, s=s, head=zeta[:, :2], theta=zeta[:, 2],
                    tracking_error=tracking_errors(sc.substrate, s, zeta[:, :2], zeta[:, 2]),
                    modal=zeta[:, 3:], velocity=zeta_dot, head_section=head_section, scenario=sc,
                    engine="exudyn", wall_time=wall, info={"tolerance": tol, "max_step": max_step, "solver": solver,
                                                     "head_loads": following.head_loads,
                                                     "closest_points": closest_points})
