"""The spatial feedback on the discrete spatial body: physical loads and generalized forces.

One implementation for both engines (:mod:`~exu_floatbeam.model.spatial_control` has the laws). The variants
are those of the planar model, by name:

The orientation gains act about the target's tangent scaled by ``roll_scale``
(:func:`roll_inertia_ratio` is the scenario's default).

* head ``"frame"``: measured at the frame (``d``, ``v``, ``R``, ``omega``) and applied there: the force on the
  v-rows, the torque on the omega-rows (``R^T tau``);
* head ``"section"``: measured at the head cross-section, its axis point ``x_h = d + R S_h q``, velocity
  ``v + R (omega x S_h q + S_h q_dot)``, orientation ``R exp([Theta_h q]x)`` and angular velocity
  ``R (omega + Theta_h q_dot)`` (``Theta_h`` the section rotation rows at X1 = 1, the FFRF kinematics' small
  section rotation), and applied there: the force at ``x_h``, the torque on the frame and on the section
  rotation (``Theta_h^T R^T tau`` on q), whose virtual work is ``tau . R (delta pi + Theta_h delta q)``;
* shape ``"modal"``: ``Q_b2 = W2^T diag(l) b2``, ``Q_b3 = W3^T diag(l) b3`` with the gaps of the undeformed axis
  points ``p_i = d + (X_i - 1) e1`` along e2 and e3 (affine in q at a fixed pose);
* shape ``"nodal"``: a spring ``kb l_i (eta(s_bar(x_i)) - x_i)`` at each station's current axis point.

On a planar substrate in the plane z = 0 with a motion in that plane these are the planar loads.
"""

from __future__ import annotations

import numpy as np

from ...errors import ParameterError
from ...parameters import ControlGains
from ...substrate.space_curves import SpaceCurve
from ..rotations import exp_so3
from ..spatial_body import SpatialBody
from ..spatial_control import SpatialTarget, spatial_head_force, spatial_head_torque, spatial_target

HEADS = ("frame", "section")
SHAPES = ("modal", "nodal")


class SpatialFeedbackLoads:
    """The spatial feedback (head PD on position and orientation, distributed springs) on a :class:`SpatialBody`.

    It trusts its arguments (a SpatialScenario or the Exudyn builder checked them).

    Parameters
    ----------
    body : SpatialBody
    substrate : SpaceCurve
    gains : ControlGains
    speed : float
        Forward speed of the target, ``s = speed t`` (> 0).
    head : {"frame", "section"}
    shape : {"modal", "nodal"}
    gap : array_like, shape (3,)
        The gap vector in body-frame components.
    roll_scale : float
        The factor of the orientation gains about the target's tangent (:mod:`~exu_floatbeam.model.spatial_control`).
    """

    def __init__(self, body: SpatialBody, substrate: SpaceCurve, gains: ControlGains, speed: float, *,
                 head: str = "frame", shape: str = "modal", gap=(0.0, 0.0, 0.0), roll_scale: float = 1.0):
        if head not in HEADS or shape not in SHAPES:
            raise ParameterError(f"the spatial feedback has the head variants {HEADS} and the shape variants "
                                 f"{SHAPES}, got head={head!r}, shape={shape!r}")
        self.body, self.substrate, self.gains, self.speed = body, substrate, gains, float(speed)
        self.head, self.shape = head, shape
        self.gap = np.array(gap, dtype=float)
        self.roll_scale = float(roll_scale)
        lay = body.layout
        self.w2, self.w3 = body.basis.field("w2", body.stations), body.basis.field("w3", body.stations)
        self.w2_weighted, self.w3_weighted = self.w2 * body.weights[:, None], self.w3 * body.weights[:, None]
        self.rows2, self.rows3 = lay.slice("w2"), lay.slice("w3")
        self.p_local = body.stations - 1.0
        self.projector = substrate
        self._target: tuple = (None, None)

    @property
    def has_shape_loads(self) -> bool:
        """True when the spring gain is nonzero."""
        return self.gains.shape_gain != 0.0

    def target(self, t: float) -> SpatialTarget:
        """The target at ``t`` (memoized for the last ``t``).

        Parameters
        ----------
        t : float

        Returns
        -------
        SpatialTarget
        """
        if self._target[0] != t:
            self._target = (t, spatial_target(self.substrate, self.speed, t))
        return self._target[1]

    def head_state(self, position, rotation, q, nu):
        """What the head variant measures: position, velocity, orientation and angular velocity (global).

        Parameters
        ----------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        tuple
            ``(x (3,), v (3,), R (3, 3), omega (3,))``.
        """
        if self.head == "frame":
            return position, nu[:3], rotation, rotation @ nu[3:6]
        b = self.body
        local = b.head_shape @ q
        x = position + rotation @ local
        v = nu[:3] + rotation @ (np.cross(nu[3:6], local) + b.head_shape @ nu[6:])
        return x, v, rotation @ exp_so3(b.head_rotation @ q), rotation @ (nu[3:6] + b.head_rotation @ nu[6:])

    def head_force_torque(self, t: float, position, rotation, q, nu):
        """The head force (10a) and torque (10b), both global.

        Parameters
        ----------
        t : float
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        force, torque : ndarray, shape (3,)
        """
        target = self.target(t)
        x, v, r_measured, w = self.head_state(position, rotation, q, nu)
        gap = rotation @ self.gap
        gap_rate = np.cross(rotation @ nu[3:6], gap)
        return (spatial_head_force(self.gains, target, x, v, gap, gap_rate),
                spatial_head_torque(self.gains, target, r_measured, w, self.roll_scale))

    def head_loads(self, t: float, position, rotation, q, nu) -> np.ndarray:
        """Generalized forces of the head force and torque.

        Parameters
        ----------
        t : float
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        force, torque = self.head_force_torque(t, position, rotation, q, nu)
        b = self.body
        local_torque = rotation.T @ torque
        if self.head == "frame":
            out = np.zeros(b.n_velocities)
            out[:3], out[3:6] = force, local_torque
            return out
        out = b.point_force(rotation, q, np.zeros(3), b.head_shape, force)
        out[3:6] += local_torque
        out[6:] += b.head_rotation.T @ local_torque
        return out

    def shape_points(self, position, rotation, q) -> np.ndarray:
        """The points the shape feedback projects: the undeformed (modal) or current (nodal) axis points.

        Parameters
        ----------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (N, 3)
        """
        if self.shape == "modal":
            return position + self.p_local[:, None] * rotation[:, 0]
        return self.body.axis_points(position, rotation, q)

    def shape_loads(self, position, rotation, q) -> np.ndarray:
        """Generalized forces of the distributed springs.

        Parameters
        ----------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        b = self.body
        out = np.zeros(b.n_velocities)
        if not self.has_shape_loads:
            return out
        points = self.shape_points(position, rotation, q)
        _, feet = self.projector.project(points)
        kb = self.gains.shape_gain
        if self.shape == "modal":
            gap = feet - points
            b2 = kb * (gap @ rotation[:, 1] - self.gap[1] - self.w2 @ q[self.rows2])
            b3 = kb * (gap @ rotation[:, 2] - self.gap[2] - self.w3 @ q[self.rows3])
            out[6:][self.rows2] = self.w2_weighted.T @ b2
            out[6:][self.rows3] = self.w3_weighted.T @ b3
            return out
        forces = kb * b.weights[:, None] * (feet - points)
        local = forces @ rotation                                       # R^T F_i
        ubar = np.column_stack([self.p_local, np.zeros((len(self.p_local), 2))]) + b.axis_shapes @ q
        out[:3] = forces.sum(axis=0)
        out[3:6] = np.cross(ubar, local).sum(axis=0)
        out[6:] = np.einsum("jim,ji->m", b.axis_shapes, local)
        return out

    def loads(self, t: float, position, rotation, q, nu) -> np.ndarray:
        """All feedback generalized forces.

        Parameters
        ----------
        t : float
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        q : ndarray, shape (m,)
        nu : ndarray, shape (6 + m,)

        Returns
        -------
        ndarray, shape (6 + m,)
        """
        return self.head_loads(t, position, rotation, q, nu) + self.shape_loads(position, rotation, q)


def roll_inertia_ratio(body: SpatialBody) -> float:
    """The ratio of the undeformed body's inertia about its axis to that about e3 at the head, ``J11 / J33``.

    With it as the roll scale the closed loop of the orientation PD about the axis has the poles of the one
    about e3 (``alpha_p / (1/3 + alpha2)`` for a uniform beam, 0.005 for the paper's).

    Parameters
    ----------
    body : SpatialBody

    Returns
    -------
    float
    """
    _, _, inertia, _ = body.inertia_terms(np.zeros(body.n_elastic))
    return float(inertia[0, 0] / inertia[2, 2])
