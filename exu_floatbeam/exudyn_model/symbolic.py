"""The frame head feedback (10a), (10b) as Exudyn symbolic user functions (evaluated in C++).

The Cartesian connector from a ground point at the origin to the frame origin
d measures ``displacement = d`` and ``velocity = d_dot`` and applies minus its
force to d; the coordinate connector does the same on theta. Both laws are
(10a), (10b) with the target in closed form in t
(:meth:`~exu_floatbeam.substrate.Curve.frame_expressions`). They apply for the
frame head feedback, a zero gap and a substrate in closed form.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.advancedUtilities import CreateSymbolicUserFunction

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


def add_symbolic_head(mbs, items: FloatBeamItems, substrate: Curve, gains: ControlGains, speed: float):
    """(10a), (10b) at the frame (zero gap) as spring-dampers to ground with symbolic force laws.

    Recording is switched on for the call (and restored after): functions recorded with it off would
    silently apply nothing.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    substrate : Curve
        With a closed form (:func:`has_closed_form`).
    gains : ControlGains
    speed : float

    Returns
    -------
    connectors : tuple of int
        The Cartesian (force) and coordinate (torque) connectors.
    functions : tuple
        The symbolic user functions; they must live as long as ``mbs``.
    """
    kd, kbd = gains.position_gain, gains.velocity_gain
    kt, kbt = gains.angle_gain, gains.angular_velocity_gain

    def _target(t):
        x, y, dx, dy, angle, rate = substrate.frame_expressions(speed * t, SymbolicOps)
        return x, y, speed * dx, speed * dy, angle, speed * rate

    def _head_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        x, y, vx, vy, _, _ = _target(t)
        return [kd * (displacement[0] - x) + kbd * (velocity[0] - vx),
                kd * (displacement[1] - y) + kbd * (velocity[1] - vy), 0.0]

    def _head_torque(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        _, _, _, _, angle, angular_velocity = _target(t)
        return kt * (displacement - angle) + kbt * (velocity - angular_velocity)

    recording = _esym.GetRecording()
    _esym.SetRecording(True)
    try:
        force_fn = CreateSymbolicUserFunction(mbs, _head_force, "springForceUserFunction",
                                              itemTypeName="ObjectConnectorCartesianSpringDamper")
        torque_fn = CreateSymbolicUserFunction(mbs, _head_torque, "springForceUserFunction",
                                               itemTypeName="ObjectConnectorCoordinateSpringDamper")
    finally:
        _esym.SetRecording(recording)
    ground = mbs.AddObject(eii.ObjectGround())
    origin = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
    frame_origin = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=items.rigid_node))
    force = mbs.AddObject(eii.ObjectConnectorCartesianSpringDamper(
        markerNumbers=[origin, frame_origin], stiffness=[0.0] * 3, damping=[0.0] * 3,
        springForceUserFunction=force_fn))
    ground_coordinate = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.ground_node, coordinate=0))
    theta = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=items.rigid_node, coordinate=PLANE[2]))
    torque = mbs.AddObject(eii.ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[ground_coordinate, theta], stiffness=0.0, damping=0.0, springForceUserFunction=torque_fn))
    return (force, torque), (force_fn, torque_fn)
