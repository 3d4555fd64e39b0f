"""What pose the head PD (10a), (10b) tracks: the orientation-target variants.

* :class:`HeadTangent` (``"head_tangent"``, the paper): the frame origin
  ``p(1) = d`` tracks the target point ``eta(s)`` and the angle tracks the
  substrate's tangent angle there, ``theta_eta(s)``;
* :class:`MeanAxis` (``"mean_axis"``): the frame tracks the pose ``(d*, theta*)``
  of the weighted least-squares chord of the substrate arc of length 1 behind
  the target. Station ``X_i`` (weight ``l_i``, the body's Gauss-Lobatto
  stations) is paired with the substrate point ``P_i`` at arc length
  ``1 - X_i`` behind ``s``; with ``Pbar = sum l_i P_i``,

      e1* = v / |v|,  v = sum l_i (X_i - 1/2) (P_i - Pbar),
      d* = Pbar + e1* / 2,  theta* = angle of e1*,

  the line ``Pbar + (X1 - 1/2) e1*`` that minimizes ``sum l_i |P_i - x(X_i)|^2``
  over rigid placements of the straight body. The rates follow by
  differentiation: the arc lengths behind ``s`` are fixed, so
  ``dP_i/dt = speed |eta'(s)| eta'(s_i) / |eta'(s_i)|``.

Acceleration feedforward (``MeanAxis(acceleration_feedforward=k)``, ``k >= 0``,
default 0: the paper's PD laws): the commanded pose also carries its
accelerations, with ``sigma`` the head target's arc length
(``sigma_dot = speed |eta'(s)|``) and ``T_i``, ``N_i``, ``kappa_i`` the unit
tangent, normal and curvature at ``P_i``,

    P_i_ddot = sigma_ddot T_i + sigma_dot^2 kappa_i N_i,
    theta*_ddot = (v x v_ddot) / |v|^2 - 2 (v . v_dot)(v x v_dot) / |v|^4,
    d*_ddot = Pbar_ddot + (theta*_ddot e2* - theta*_dot^2 e1*) / 2,

and the head loads add ``k`` times the rigid body's inverse dynamics of the
commanded motion (:meth:`~exu_floatbeam.model.loads.feedback.FeedbackLoads.feedforward`),
so that the PD only corrects what the rigid inertia does not explain: its lag
behind the accelerating commanded pose falls.

Rule before the substrate's start: an arc point behind ``s_start`` lies on the
start's tangent extension (the substrate's own extension for closest points).
``MeanAxis(extend_start=False)`` refuses a scenario that needs it (the body is
longer than the arc behind the first target point).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from .._validate import nonnegative
from ..errors import ParameterError
from .control import Target, target_state
from .variants import Variant

if TYPE_CHECKING:
    from ..substrate import Curve
    from .body import FloatingBody

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)
_TABLE_INTERVALS = 4096


class ArcLength:
    """Arc length along a curve (its extensions included) and its inverse.

    ``length(s)`` is measured from ``s_start`` (negative before it). Inside the
    domain it is tabulated on ``_TABLE_INTERVALS`` intervals (the breakpoints
    are table nodes) with 8-point Gauss-Legendre sums, and evaluated between
    nodes by the same rule on the partial interval (relative error ~1e-15 for
    the package's curves); on the extensions it is linear with the end speeds.

    Parameters
    ----------
    curve : Curve
    """

    def __init__(self, curve: Curve):
        self.curve = curve
        a, b = float(curve.s_start), float(curve.s_end)
        nodes = np.union1d(np.linspace(a, b, _TABLE_INTERVALS + 1),
                           [bp for bp in curve.breakpoints if a < bp < b])
        self.nodes = nodes
        self.cumulative = np.concatenate([[0.0], np.cumsum(self._pieces(nodes[:-1], nodes[1:]))])
        self.start_speed = float(np.abs(curve.evaluate_complex(np.array([a]))[1][0]))
        self.end_speed = float(np.abs(curve.evaluate_complex(np.array([b]))[1][0]))

    def _pieces(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        half = 0.5 * (hi - lo)
        x = (0.5 * (hi + lo))[:, None] + half[:, None] * _GAUSS_X[None, :]
        speed = np.abs(self.curve.evaluate_complex(x.reshape(-1))[1]).reshape(x.shape)
        return half * (speed @ _GAUSS_W)

    def speed(self, s: np.ndarray) -> np.ndarray:
        """``|eta'(s)|``.

        Parameters
        ----------
        s : ndarray, shape (k,)

        Returns
        -------
        ndarray, shape (k,)
        """
        return np.abs(self.curve.evaluate_complex(np.asarray(s, dtype=float))[1])

    def length(self, s) -> np.ndarray:
        """Arc length from ``s_start`` to ``s`` (negative before ``s_start``).

        Parameters
        ----------
        s : ndarray, shape (k,)

        Returns
        -------
        ndarray, shape (k,)
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        a, b = self.nodes[0], self.nodes[-1]
        inside = np.clip(s, a, b)
        i = np.clip(np.searchsorted(self.nodes, inside, side="right") - 1, 0, len(self.nodes) - 2)
        out = self.cumulative[i] + self._pieces(self.nodes[i], inside)
        out = np.where(s < a, (s - a) * self.start_speed, out)
        return np.where(s > b, self.cumulative[-1] + (s - b) * self.end_speed, out)

    def parameter(self, length) -> np.ndarray:
        """The inverse of :meth:`length`: the parameter ``s`` at the given arc lengths.

        Parameters
        ----------
        length : ndarray, shape (k,)

        Returns
        -------
        ndarray, shape (k,)
        """
        length = np.atleast_1d(np.asarray(length, dtype=float))
        s = np.interp(length, self.cumulative, self.nodes)
        a, b = self.nodes[0], self.nodes[-1]
        s = np.where(length < 0.0, a + length / self.start_speed, s)
        s = np.where(length > self.cumulative[-1], b + (length - self.cumulative[-1]) / self.end_speed, s)
        for _ in range(2):          # Newton on length(s) = length: the table's interpolation is within ~1e-6
            s = s - (self.length(s) - length) / self.speed(s)
        return s


@dataclass(frozen=True)
class ChordPose:
    """The commanded frame pose of the mean-axis target, with the arc it was fitted to.

    Attributes
    ----------
    target : Target
        ``position`` = d*, ``velocity`` = d*_dot, ``angle`` = theta*, ``angular_velocity`` = theta*_dot.
    points : ndarray, shape (N, 2)
        The substrate points ``P_i`` paired with the stations.
    """

    target: Target
    points: np.ndarray


class OrientationTarget(Variant):
    """An orientation-target variant (``Scenario(orientation_target=...)``).

    Attributes
    ----------
    acceleration_feedforward : float
        Gain of the commanded pose's rigid-body inverse dynamics added to the head loads (0: the paper's PD laws;
        a variant that sets it > 0 provides the accelerations in its :class:`~exu_floatbeam.model.control.Target`).
    """

    _registry: ClassVar[dict] = {}
    acceleration_feedforward = 0.0

    @abc.abstractmethod
    def bind(self, substrate: Curve, speed: float, body: FloatingBody):
        """The commanded pose as a function of time for one body.

        Parameters
        ----------
        substrate : Curve
        speed : float
            ``s = speed * t``.
        body : FloatingBody

        Returns
        -------
        callable
            ``target(t) -> Target``.
        """

    def check(self, substrate: Curve, speed: float, t_start: float = 0.0) -> None:
        """Raise a ParameterError if the target cannot be formed on ``substrate``.

        Parameters
        ----------
        substrate : Curve
        speed : float
        t_start : float
        """


class HeadTangent(OrientationTarget):
    """The paper's (10a), (10b): the target point and the substrate's tangent angle there."""

    name = "head_tangent"

    def bind(self, substrate, speed, body):
        """:func:`~exu_floatbeam.model.control.target_state` of the substrate.

        Parameters
        ----------
        substrate : Curve
        speed : float
        body : FloatingBody

        Returns
        -------
        callable
        """
        return lambda t: target_state(substrate, speed, t)


@dataclass(frozen=True, eq=False)
class MeanAxis(OrientationTarget):
    """The pose of the least-squares chord of the arc of length 1 behind the target (module docstring).

    Parameters
    ----------
    extend_start : bool
        Arc points behind the substrate's start lie on its start tangent (default). False: a scenario whose
        first target point has less than the body's length of substrate behind it is refused.
    acceleration_feedforward : float
        Gain ``k >= 0`` of the commanded pose's rigid-body inverse dynamics in the head loads (module docstring);
        0 (default): the paper's PD laws (10a), (10b) on the chord pose; 1: the full rigid inertia.
    """

    name = "mean_axis"
    extend_start: bool = True
    acceleration_feedforward: float = 0.0

    def __post_init__(self):
        if not isinstance(self.extend_start, bool):
            raise ParameterError(f"extend_start must be True or False, got {self.extend_start!r}")
        object.__setattr__(self, "acceleration_feedforward",
                           nonnegative("acceleration_feedforward", self.acceleration_feedforward))

    def _parameters(self) -> dict:
        # the defaults are no parameters: MeanAxis() == "mean_axis", and to_dict() gives the name
        out = {} if self.extend_start else {"extend_start": False}
        if self.acceleration_feedforward != 0.0:
            out["acceleration_feedforward"] = self.acceleration_feedforward
        return out

    def check(self, substrate, speed, t_start=0.0) -> None:
        """Refuse a start with less than the body's length of substrate behind the target (``extend_start=False``).

        Parameters
        ----------
        substrate : Curve
        speed : float
        t_start : float
        """
        if self.extend_start:
            return
        behind = float(ArcLength(substrate).length(speed * t_start)[0])
        if behind < 1.0:
            raise ParameterError(
                f"orientation_target='mean_axis' with extend_start=False needs substrate arc length >= 1 (the "
                f"body) behind the target; at t = {t_start:g} (s = {speed * t_start:g}) there is {behind:.6g} "
                f"behind it. Use MeanAxis(extend_start=True), which puts the missing part on the start's "
                f"tangent extension, or start the target further along the substrate")

    def bind(self, substrate, speed, body):
        """The chord pose of ``body``'s stations on ``substrate`` (:class:`MeanAxisTarget`).

        Parameters
        ----------
        substrate : Curve
        speed : float
        body : FloatingBody

        Returns
        -------
        MeanAxisTarget
        """
        return MeanAxisTarget(substrate, speed, body.stations, body.weights)


class MeanAxisTarget:
    """The mean-axis commanded pose on given stations (see the module docstring).

    Parameters
    ----------
    substrate : Curve
    speed : float
    stations, weights : ndarray, shape (N,)
        ``X_i`` and ``l_i`` (``sum l_i = 1``).
    """

    def __init__(self, substrate: Curve, speed: float, stations, weights):
        self.substrate, self.speed = substrate, float(speed)
        self.stations = np.asarray(stations, dtype=float)
        self.weights = np.asarray(weights, dtype=float)
        self.arc = ArcLength(substrate)
        self.lever = self.weights * (self.stations - 0.5)       # l_i (X_i - 1/2)

    def __call__(self, t: float) -> Target:
        """The commanded pose at ``t``.

        Parameters
        ----------
        t : float

        Returns
        -------
        Target
        """
        return self.pose(t).target

    def pose(self, t: float) -> ChordPose:
        """The commanded pose at ``t`` with the fitted substrate points.

        Parameters
        ----------
        t : float

        Returns
        -------
        ChordPose
        """
        s = self.speed * float(t)
        head_length = self.arc.length(s)[0]
        s_i = self.arc.parameter(head_length - (1.0 - self.stations))
        z, dz, ddz = self.substrate.evaluate_complex(s_i)
        _, dz_head, ddz_head = self.substrate.evaluate_complex(np.array([s]))
        head_speed = abs(dz_head[0])
        speed_i = np.abs(dz)
        tangent = dz / speed_i                                         # T_i (complex)
        arc_rate = self.speed * head_speed                             # sigma_dot (fixed arc lengths behind s)
        arc_accel = self.speed ** 2 * (dz_head[0].conjugate() * ddz_head[0]).real / head_speed   # sigma_ddot
        kappa = (dz.conjugate() * ddz).imag / speed_i ** 3             # zero on the extensions (ddz = 0)
        p_ddot_c = (arc_accel + 1j * arc_rate ** 2 * kappa) * tangent  # sigma_ddot T_i + sigma_dot^2 kappa_i N_i
        p = np.column_stack([z.real, z.imag])
        p_dot = arc_rate * np.column_stack([tangent.real, tangent.imag])
        p_ddot = np.column_stack([p_ddot_c.real, p_ddot_c.imag])
        mean, mean_dot, mean_ddot = self.weights @ p, self.weights @ p_dot, self.weights @ p_ddot
        v = self.lever @ (p - mean)                                    # sum l_i (X_i - 1/2) (P_i - Pbar)
        v_dot = self.lever @ (p_dot - mean_dot)
        v_ddot = self.lever @ (p_ddot - mean_ddot)
        norm2 = v @ v
        if not norm2 > 0.0:
            raise ParameterError(f"the substrate arc behind s = {s:g} has no chord direction (all points coincide)")
        e1 = v / math.sqrt(norm2)
        e2 = np.array([-e1[1], e1[0]])
        cross_dot = v[0] * v_dot[1] - v[1] * v_dot[0]
        angle_rate = cross_dot / norm2
        angle_accel = ((v[0] * v_ddot[1] - v[1] * v_ddot[0]) / norm2
                       - 2.0 * float(v @ v_dot) * cross_dot / norm2 ** 2)
        angle = math.atan2(e1[1], e1[0])
        reference = float(self.substrate.angle(s))               # continuous like theta_eta: the nearest branch
        angle += 2.0 * math.pi * round((reference - angle) / (2.0 * math.pi))
        target = Target(s=s, position=mean + 0.5 * e1, velocity=mean_dot + 0.5 * angle_rate * e2, angle=angle,
                        angular_velocity=angle_rate,
                        acceleration=mean_ddot + 0.5 * (angle_accel * e2 - angle_rate ** 2 * e1),
                        angular_acceleration=angle_accel)
        return ChordPose(target=target, points=p)
