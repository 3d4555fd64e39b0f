"""The head feedback (10a), (10b) as Exudyn items with symbolic user functions (evaluated in C++).

The Cartesian connector from a ground point at the origin to the measured
point (the frame origin d for ``head_feedback="frame"``, the head axis point
``x_h`` for ``"section"``) measures ``displacement`` and ``velocity`` of that
point and applies minus its force there; the law is (10a) with the target in
closed form in t (:meth:`~exu_floatbeam.substrate.Curve.frame_expressions`).
The torque (10b): at the frame, a coordinate connector on theta. At the head
section it acts on the section angle ``theta + psi(1)``, ``psi(1) = rho . q``
(``rho`` = ``FloatingBody.head_rotation``), with the generalized force
``v tau``, ``v = e_theta + rho``; it is linear in the state,

    v tau = -kt v v^T zeta - kbt v v^T zeta_dot + v (kt theta_eta(t) + kbt speed dtheta_eta/ds),

so an ``ObjectGenericODE2`` on the rigid and modal nodes carries the stiffness
``kt v v^T`` and damping ``kbt v v^T`` (constant, exact Jacobian for implicit
solvers) and one symbolic ``LoadCoordinate`` per nonzero entry of ``v`` the
moving target's part. They apply for a zero gap and a substrate in closed form.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from .._validate import finite_float
from ..errors import ParameterError
from ..parameters import ControlGains
from ..substrate import Curve, ScalarOps
from .body import PLANE, FloatBeamItems

_esym = exu.symbolic


class SymbolicOps:
    """The ``ops`` of :meth:`Curve.frame_expressions` as Exudyn symbolic expressions."""

    min, max = staticmethod(_esym.min), staticmethod(_esym.max)
    atan, sin, cos = staticmethod(_esym.atan), staticmethod(_esym.sin), staticmethod(_esym.cos)

    @staticmethod
    def where(condition, a, b):
        """``IfThenElse(condition, a, b)`` with numbers made symbolic reals.

        Parameters
        ----------
        condition : symbolic expression
        a, b : float or symbolic expression

        Returns
        -------
        symbolic expression
        """
        real = _esym.Real
        return _esym.IfThenElse(condition, a if isinstance(a, real) else real(a),
                                b if isinstance(b, real) else real(b))


def has_closed_form(substrate: Curve) -> bool:
    """True when the substrate's moving target exists in closed form (PaperPath, StraightLine, CircularArc).

    Parameters
    ----------
    substrate : Curve

    Returns
    -------
    bool
    """
    return substrate.frame_expressions(0.0, ScalarOps) is not None


def symbolic_function(mbs, function, name: str, item_type: str):
    """``function`` recorded as a symbolic user function, with recording on for the call (and restored after):
    functions recorded with it off would silently apply nothing.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    function : callable
        The user function in Python, written with ``exudyn.symbolic`` operations.
    name : str
        The item's parameter it is for (e.g. ``"loadUserFunction"``).
    item_type : str
        The item's type name (e.g. ``"LoadCoordinate"``).

    Returns
    -------
    exudyn symbolic UserFunction
    """
    recording = _esym.GetRecording()
    _esym.SetRecording(True)
    try:
        return CreateSymbolicUserFunction(mbs, function, name, itemTypeName=item_type)
    finally:
        _esym.SetRecording(recording)


def named_matrix(name: str, values):
    """A named symbolic Matrix, made with recording on (made with it off, the functions would freeze its values).

    Parameters
    ----------
    name : str
        Unique among the symbolic variables of the process.
    values : array_like, shape (r, c)

    Returns
    -------
    exudyn.symbolic.Matrix
        Its ``SetMatrix`` changes what the functions that use it see, with no new recording.
    """
    recording = _esym.GetRecording()
    _esym.SetRecording(True)
    try:
        return _esym.Matrix(name, values)
    finally:
        _esym.SetRecording(recording)


class TargetPiece:
    """Which side of a curvature jump the head loads' target takes, per ``SolveSteps`` call (symbolic and Python).

    Where the target passes a curvature jump of the substrate
    (``Scenario.breakpoint_times``) its angular rate jumps. The engine ends a
    ``SolveSteps`` call there, but the last stage of the step before and the
    first stage of the step after both evaluate the target at that time (up to
    the 1e-10 within which Exudyn ends a call), and with the time itself both
    take the same side of the jump, one of them the wrong one: a one-step
    error of ``O(h)`` that a fixed-step solver keeps (RK44 through the kink of
    the paper's path: first order instead of fourth) and an adaptive one pays
    for in rejected steps and accuracy. The side is therefore taken at the
    stage time clamped into the call's span moved :attr:`NUDGE` inward at an
    end that is a jump (:meth:`begin_interval` sets the span; the conditions
    of ``Curve.frame_expressions`` test it, ``branch``), the values at the
    stage time itself. Away from a jump (and until :meth:`begin_interval` is
    called, e.g. in a script that calls ``SolveDynamic`` itself) the side is
    that of the stage time.

    Parameters
    ----------
    break_times : sequence of float
        The times (nondimensional, as the solver's) at which the target passes a curvature jump; finite.
    """

    NUDGE = 1e-9        # above the 1e-10 within which SolveSteps ends a call before its endTime
    _OPEN = 1e300

    def __init__(self, break_times=()):
        times = np.asarray(break_times, dtype=float).ravel()
        if not np.all(np.isfinite(times)):
            raise ParameterError(f"break_times must be finite times, got {times.tolist()}")
        self.break_times = np.sort(times)
        self.low, self.high = -self._OPEN, self._OPEN
        self._matrix = named_matrix(f"target_piece_{id(self)}", [[self.low, self.high]])

    def time(self, t: float) -> float:
        """The time whose side of a curvature jump the target takes at the stage time ``t``.

        Parameters
        ----------
        t : float

        Returns
        -------
        float
        """
        return min(max(t, self.low), self.high)

    def symbolic_time(self, t):
        """:meth:`time` as an Exudyn symbolic expression (of a named Matrix ``[[low, high]]``).

        Parameters
        ----------
        t : symbolic Real

        Returns
        -------
        symbolic Real
        """
        m = self._matrix
        return _esym.min(_esym.max(t, m[0, 0]), m[0, 1])

    def begin_interval(self, t_start: float, t_end: float) -> None:
        """Keep the target on the pieces of the span ``(t_start, t_end)`` where its ends are curvature jumps.

        Parameters
        ----------
        t_start, t_end : float
            The ``SolveSteps`` call's start and end time (nondimensional), ``t_start < t_end``; no jump strictly
            between them.
        """
        t_start, t_end = finite_float("t_start", t_start), finite_float("t_end", t_end)
        if not t_end > t_start:
            raise ParameterError(f"t_end must be > t_start, got t_start={t_start!r}, t_end={t_end!r}")
        nudge = min(self.NUDGE + 64.0 * float(np.spacing(max(abs(t_start), abs(t_end)))), 0.25 * (t_end - t_start))
        low = t_start + nudge if self._at_jump(t_start) else -self._OPEN
        high = t_end - nudge if self._at_jump(t_end) else self._OPEN
        if (low, high) != (self.low, self.high):
            self.low, self.high = low, high
            self._matrix.SetMatrix([[low, high]])

    def _at_jump(self, t: float) -> bool:
        return bool(self.break_times.size) and bool(np.abs(self.break_times - t).min() <= 1e-9 * (1.0 + abs(t)))

    def check(self, t: float) -> None:
        """Nothing to check after an interval (the watcher protocol of ``integrate``).

        Parameters
        ----------
        t : float
        """


def add_symbolic_head(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float,
                      piece: TargetPiece, section: bool = False):
    """(10a), (10b) (zero gap) as Exudyn items with symbolic laws, at the frame or at the head section.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    substrate : Curve
        With a closed form (:func:`has_closed_form`).
    gains : ControlGains
    speed : float
    piece : TargetPiece
        The target's time inside each ``SolveSteps`` call.
    section : bool
        False: measured and applied at the frame (d, theta); True: at the head section (module docstring).

    Returns
    -------
    connectors : tuple of int
        The Cartesian connector (force), then the coordinate connector on theta (frame) or the
        ``ObjectGenericODE2`` of the torque's linear part (section).
    functions : tuple
        The symbolic user functions; they must live as long as ``mbs``.
    loads : tuple of int
        Section: the ``LoadCoordinate`` items of the torque's target part; frame: ``()``.
    """
    kd, kbd = gains.position_gain, gains.velocity_gain
    kt, kbt = gains.angle_gain, gains.angular_velocity_gain

    def _target(t):
        x, y, dx, dy, angle, rate = substrate.frame_expressions(speed * t, SymbolicOps,
                                                                speed * piece.symbolic_time(t))
        return x, y, speed * dx, speed * dy, angle, speed * rate

    def _head_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        x, y, vx, vy, _, _ = _target(t)
        return [kd * (displacement[0] - x) + kbd * (velocity[0] - vx),
                kd * (displacement[1] - y) + kbd * (velocity[1] - vy), 0.0]

    force_fn = symbolic_function(mbs, _head_force, "springForceUserFunction", "ObjectConnectorCartesianSpringDamper")
    ground = mbs.AddObject(eii.ObjectGround())
    origin = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    measured = items.head_marker if section else mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=items.rigid_node))
    force = mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[origin, measured], stiffness=[0.0] * 3, damping=[0.0] * 3, springForceUserFunction=force_fn))
    if section:
        return _section_torque(mbs, items, _target, kt, kbt, force, force_fn)

    def _head_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        _, _, _, _, angle, angular_velocity = _target(t)
        return kt * (displacement - angle) + kbt * (velocity - angular_velocity)

    torque_fn = symbolic_function(mbs, _head_torque, "springForceUserFunction", "ObjectConnectorCoordinateSpringDamper")
    ground_coordinate = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.ground_node, coordinate=0))
    theta = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.rigid_node, coordinate=PLANE[2]))
    torque = mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[ground_coordinate, theta], stiffness=0.0, damping=0.0, springForceUserFunction=torque_fn))
    return (force, torque), (force_fn, torque_fn), ()


def _target_torque(target, weight: float, kt: float, kbt: float):
    """``weight (kt theta_eta(t) + kbt theta_eta_dot(t))`` as a LoadCoordinate user function."""
    def _torque(mbs, t, load):
        _, _, _, _, angle, angular_velocity = target(t)
        return weight * (kt * angle + kbt * angular_velocity)
    return _torque


def _section_torque(mbs, items: FloatBeamItems, target, kt: float, kbt: float, force: int, force_fn):
    """The torque on the section angle theta + psi(1): its linear part as a GenericODE2, its target part as loads."""
    rho = items.body.head_rotation
    size = 6 + len(rho)
    v = np.zeros(size)
    v[PLANE[2]], v[6:] = 1.0, rho
    vv = np.outer(v, v)
    generic = mbs.AddObject(eii.ObjectGenericODE2(
        nodeNumbers=[items.rigid_node, items.modal_node], massMatrix=exu.MatrixContainer(),
        stiffnessMatrix=exu.MatrixContainer(kt * vv), dampingMatrix=exu.MatrixContainer(kbt * vv),
        forceVector=[0.0] * size))
    functions, loads = [force_fn], []
    for index in np.flatnonzero(v):
        node, coordinate = (items.rigid_node, int(index)) if index < 6 else (items.modal_node, int(index) - 6)

        symbolic = symbolic_function(mbs, _target_torque(target, float(v[index]), kt, kbt), "loadUserFunction",
                             "LoadCoordinate")
        marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        loads.append(mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=0.0, loadUserFunction=symbolic)))
        functions.append(symbolic)
    return (force, generic), tuple(functions), tuple(loads)
