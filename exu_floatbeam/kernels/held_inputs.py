"""The held loads of one body packed for :mod:`~exu_floatbeam.kernels.linearized_loads`, and the inputs the kernel
does not compute itself.

:func:`held_arrays` packs a body's elastic law, feedback, plane friction and substrate contact, :func:`held_target` a
mean-axis target on a closed-form curve (compiled, :func:`~exu_floatbeam.kernels.targets.mean_axis_target`);
:class:`HeldEvaluator` evaluates them (with or without their Jacobians) at a state, filling first what the kernel
takes as arrays where it has no closed form: the commanded pose of an orientation target other than these, or on
a curve without a closed form (``FeedbackLoads.target``, and its feedforward), and the closest points on such a
curve (numpy:
:meth:`~exu_floatbeam.substrate.Curve.closest`, the curvature from the curve's derivatives, its slope by central
differences that do not straddle a curvature jump).
"""

from __future__ import annotations

import numpy as np

from ..model.elastic import ExactStrainForce
from ..model.stations import station_psi
from ..model.target import HeadTangent, MeanAxis
from .body_loads import _contact_fields as contact_fields  # the standalone kernels' packing of the law
from .curves import curve_spec
from .hold_step import fill_target, flatten, held_loads_flat, shift_head
from .linearized_loads import (
    ALL_PARTS,
    FRAME,
    MODAL,
    NODAL,
    NONE,
    PROJECTION_COLUMNS,
    SECTION,
    TARGET_SIZE,
    HeldArrays,
    HeldLaw,
    shape_points,
    work_rows,
)
from .packing import ElasticArrays
from .targets import TARGET_COMPILED, TARGET_KIND, mean_axis_target, no_target, pack_mean_axis

CURVATURE_STEP = 1e-6       # the central difference of the curvature on curves without a closed form


def _c(a, dtype=float):
    return np.ascontiguousarray(a, dtype=dtype)


def elastic_arrays(body, elastic_force) -> ElasticArrays:
    """The :class:`~exu_floatbeam.kernels.packing.ElasticArrays` of a bound elastic law (the exact-strain law's
    quadrature, placeholders for any other).

    Parameters
    ----------
    body : FloatingBody
    elastic_force : ElasticForce

    Returns
    -------
    ElasticArrays
    """
    lay, stiffness = body.layout, _c(elastic_force.stiffness)
    if type(elastic_force) is ExactStrainForce:
        e = elastic_force
        return ElasticArrays(exact_strain=True, stiffness=stiffness, u_start=int(lay.u.start), n_u=int(lay.n_u),
                             w_start=int(lay.w.start), n_w=int(lay.n_w), psi_start=int(lay.psi.start),
                             n_psi=int(lay.n_psi), du=_c(e.du), dw=_c(e.dw), psi=_c(e.p), dpsi=_c(e.dp),
                             weights=_c(e.wq), alpha1=float(e.a1), alpha2=float(e.a2))
    empty = np.zeros((1, 1))
    return ElasticArrays(exact_strain=False, stiffness=stiffness, u_start=0, n_u=0, w_start=0, n_w=0, psi_start=0,
                         n_psi=0, du=empty, dw=empty, psi=empty, dpsi=empty, weights=np.zeros(1), alpha1=0.0,
                         alpha2=0.0)


def held_arrays(body, elastic_force, feedback=None, friction=None, contact=None) -> HeldArrays:
    """Pack the loads of one body for :func:`held_loads`.

    Parameters
    ----------
    body : FloatingBody
    elastic_force : ElasticForce
        Its part beyond ``Kbar q`` is held if it is the exact-strain law (any other: nothing of it here).
    feedback : FeedbackLoads, optional
        The path following (None: no head or shape feedback).
    friction : PlaneFriction, optional
    contact : SubstrateContact, optional
        On facets, or on the exact geometry of a closed-form curve.

    Returns
    -------
    HeldArrays
    """
    n_st, m = len(body.stations), body.n_elastic
    head = shape = kind = NONE
    gains = speed = gap = None
    target_in_kernel = projection_in_kernel = curvature_ff = reaction = False
    curve = np.zeros(8)
    w = ww = np.zeros((n_st, 1))
    w_rows, psi_rows = np.zeros(1, np.int64), np.zeros(1, np.int64)
    stiffness, moment = np.zeros((1, 1)), np.zeros((n_st, 1))
    if feedback is not None:
        head = {"frame": FRAME, "section": SECTION}[feedback.head.name]
        gains, speed, gap = feedback.gains, feedback.speed, feedback.gap
        spec = curve_spec(feedback.substrate)
        if spec is not None:
            kind, curve = int(spec.kind), _c(spec.parameters)
        projection_in_kernel = spec is not None
        target_in_kernel = spec is not None and type(feedback.orientation) is HeadTangent
        if feedback.has_shape_loads:
            load = feedback.shape_load
            shape = {"modal": MODAL, "nodal": NODAL}[feedback.shape.name]
            if shape == MODAL:
                w, ww, stiffness = _c(load.w_stations), _c(load.w_weighted), _c(load.stiffness)
                w_rows = _c(np.arange(m)[load.rows], np.int64)
                curvature_ff = getattr(load, "curvature_feedforward", 0.0) > 0.0
                reaction = bool(getattr(load, "spring_reaction", False))
                if curvature_ff:
                    moment, psi_rows = _c(load.moment_weighted), _c(np.arange(m)[load.psi_rows], np.int64)
    spring = (gains.shape_gain if shape == NODAL else 0.0) * body.weights
    nodal_sum = np.einsum("i,ikm->km", spring, body.axis_shapes)
    nodal_gram = np.einsum("i,ikm,ikn->mn", spring, body.axis_shapes, body.axis_shapes)
    fl = None if friction is None else friction.law
    touch = contact_fields(contact)
    law = HeldLaw(
        head=head, shape=shape, curve_kind=kind,
        position_gain=float(gains.position_gain) if gains else 0.0,
        velocity_gain=float(gains.velocity_gain) if gains else 0.0,
        angle_gain=float(gains.angle_gain) if gains else 0.0,
        angular_velocity_gain=float(gains.angular_velocity_gain) if gains else 0.0,
        shape_gain=float(gains.shape_gain) if gains else 0.0, speed=float(speed or 0.0),
        gap1=float(gap[0]) if gap is not None else 0.0, gap2=float(gap[1]) if gap is not None else 0.0,
        target_in_kernel=target_in_kernel, projection_in_kernel=projection_in_kernel,
        curvature_feedforward=curvature_ff, spring_reaction=reaction,
        exact_strain=type(elastic_force) is ExactStrainForce, friction=fl is not None,
        forward=float(fl.forward) if fl else 0.0, backward=float(fl.backward) if fl else 0.0,
        lateral=float(fl.lateral) if fl else 0.0, friction_gravity=float(fl.gravity) if fl else 0.0,
        regularization_velocity=float(fl.regularization_velocity) if fl else 1.0,
        contact=bool(touch["contact_on"]), contact_kind=int(touch["contact_kind"]))
    return HeldArrays(law=law, curve=curve, elastic=elastic_arrays(body, elastic_force), stations=_c(body.stations),
                      weights=_c(body.weights), axis_shapes=_c(body.axis_shapes), head_shape=_c(body.head_shape),
                      head_rotation=_c(body.head_rotation), modal_w=w, modal_w_weighted=ww, modal_rows=w_rows,
                      modal_stiffness=stiffness, moment_weighted=moment, psi_rows=psi_rows,
                      station_psi=_c(station_psi(body)), nodal_shape_sum=_c(nodal_sum), nodal_gram=_c(nodal_gram),
                      contact=_c(touch["contact"]), contact_curve=_c(touch["contact_curve"]),
                      contact_vertices=_c(touch["contact_vertices"]))


def held_target(body, feedback=None) -> np.ndarray:
    """The compiled target's array (:func:`~exu_floatbeam.kernels.targets.pack_mean_axis`) of a mean-axis target
    on a closed-form curve; :func:`~exu_floatbeam.kernels.targets.no_target`'s for any other.

    Parameters
    ----------
    body : FloatingBody
    feedback : FeedbackLoads, optional

    Returns
    -------
    ndarray, float64
    """
    if feedback is None or type(feedback.orientation) is not MeanAxis:
        return no_target()
    spec = curve_spec(feedback.substrate)
    if spec is None:
        return no_target()
    arc = feedback._commanded.arc            # the reference's own table: both pair the stations alike
    return pack_mean_axis(int(spec.kind), _c(spec.parameters), float(feedback.speed),
                          float(feedback.orientation.acceleration_feedforward), float(body.mass),
                          float(body.inertia0), _c(body.first_moment), _c(body.stations), _c(body.weights),
                          _c(arc.nodes), _c(arc.cumulative), _c([arc.start_speed, arc.end_speed]))


def project_on(substrate, points: np.ndarray, projection: np.ndarray, slope: bool) -> None:
    """The closest points of ``points`` on any curve, as the kernel's projection rows (numpy).

    Parameters
    ----------
    substrate : Curve
    points : ndarray, shape (N, 2)
    projection : ndarray, shape (N, PROJECTION_COLUMNS)
        Written in place.
    slope : bool
        Also the curvature's slope d kappa / ds (column 7; else zero).
    """
    s = np.atleast_1d(substrate.closest(points)).reshape(-1)
    z, dz, ddz = substrate.evaluate_complex(s)
    speed = np.abs(dz)
    projection[:, 0], projection[:, 1], projection[:, 2] = s, z.real, z.imag
    projection[:, 3], projection[:, 4] = dz.real / speed, dz.imag / speed
    projection[:, 5] = (dz.conj() * ddz).imag / speed ** 3
    projection[:, 6] = speed
    projection[:, 7] = curvature_slope(substrate, s) if slope else 0.0


def curvature_slope(substrate, s: np.ndarray) -> np.ndarray:
    """d kappa / ds by central differences, one-sided where a curvature jump lies within the difference.

    Parameters
    ----------
    substrate : Curve
    s : ndarray, shape (N,)

    Returns
    -------
    ndarray, shape (N,)
    """
    h = CURVATURE_STEP * np.maximum(1.0, np.abs(s))
    lo, hi = s - h, s + h
    for jump in tuple(substrate.breakpoints) + (substrate.s_start, substrate.s_end):
        inside = (lo < jump) & (jump < hi)
        below = inside & (s <= jump)
        lo = np.where(inside & ~below, s, lo)       # s above the jump: forward difference
        hi = np.where(below, s, hi)                 # s at or below it: backward difference
    return (substrate.curvature(hi) - substrate.curvature(lo)) / (hi - lo)


class HeldEvaluator:
    """The held loads of one body at a state: generalized forces and, on request, their Jacobians.

    Parameters
    ----------
    body : FloatingBody
    elastic_force : ElasticForce
    feedback : FeedbackLoads, optional
    friction : PlaneFriction, optional
    contact : SubstrateContact, optional

    Attributes
    ----------
    arrays : HeldArrays
    compiled : bool
        Target (the paper's or the mean axis) and closest points are the kernel's own: a step's work is one compiled
        call (:func:`~exu_floatbeam.kernels.hold_step.post_newton_step`).
    force, jq, jv : ndarray, shapes (n,), (n, n), (n, n)
        The last evaluation (the Jacobians: the last one that asked for them).
    target, target_next : ndarray, shape (TARGET_SIZE,)
        The commanded pose of the last evaluation, and the one a time shift moved it to.
    points, projection : ndarray
        The shape feedback's points and closest points of the last evaluation.
    ints, floats : ndarray
        :func:`~exu_floatbeam.kernels.hold_step.flatten` of :attr:`arrays`.
    target_model : ndarray
        :func:`held_target`: the compiled mean-axis target's array, or a placeholder.
    work : ndarray, shape (4, work_rows(N), n)
        Scratch space of the kernels.
    """

    def __init__(self, body, elastic_force, feedback=None, friction=None, contact=None):
        self.body, self.feedback = body, feedback
        self.arrays = held_arrays(body, elastic_force, feedback, friction, contact)
        n, n_st = body.n_coordinates, len(body.stations)
        self.force, self.jq, self.jv = np.zeros(n), np.zeros((n, n)), np.zeros((n, n))
        self._no_jacobian = np.zeros((0, 0))
        self.target = np.zeros(TARGET_SIZE)
        self.points, self.projection = np.zeros((n_st, 2)), np.zeros((n_st, PROJECTION_COLUMNS))
        self.work = np.zeros((4, work_rows(n_st), n))
        self.ints, self.floats = flatten(self.arrays)
        self._targets = (np.zeros(TARGET_SIZE), np.zeros(TARGET_SIZE))
        self.target_next = np.zeros(TARGET_SIZE)
        law = self.arrays.law
        self.target_model = held_target(body, feedback)
        self._compiled_mean_axis = self.target_model[TARGET_KIND] == TARGET_COMPILED
        self._python_target = feedback is not None and not (law.target_in_kernel or self._compiled_mean_axis)
        self._python_projection = law.shape != NONE and not law.projection_in_kernel
        self._slope = law.curvature_feedforward
        self._target_times: dict = {}       # the last commanded poses by time (a Python target is costly)
        self.compiled = not (self._python_target or self._python_projection)

    def evaluate(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray, jacobian: bool = True) -> np.ndarray:
        """The loads at ``(t, zeta, zeta_dot)``; with ``jacobian`` also :attr:`jq`, :attr:`jv`.

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (n,), contiguous float
        jacobian : bool

        Returns
        -------
        ndarray, shape (n,)
            :attr:`force` (overwritten by the next call).
        """
        if self._python_target:
            self._fill_target(t)
        elif self._compiled_mean_axis:
            mean_axis_target(t, self.target_model, self.target)
        if self._python_projection:
            shape_points(zeta, self.arrays.law.shape, self.arrays.stations, self.arrays.axis_shapes, self.points)
            project_on(self.feedback.substrate, self.points, self.projection, self._slope)
        jq, jv = (self.jq, self.jv) if jacobian else (self._no_jacobian, self._no_jacobian)
        held_loads_flat(t, zeta, zeta_dot, self.ints, self.floats, self.target, self.points, self.projection,
                        self.force, jq, jv, self.work, ALL_PARTS)
        return self.force

    def shift_time(self, t_from: float, t_to: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> None:
        """Move the last evaluation (with Jacobians, at ``zeta``, ``zeta_dot``, time ``t_from``) to ``t_to``.

        Only the head feedback depends on time, linearly in its commanded pose
        (:func:`~exu_floatbeam.kernels.linearized_loads.shift_head`).

        Parameters
        ----------
        t_from, t_to : float
        zeta, zeta_dot : ndarray, shape (n,)
            The state of the last evaluation.
        """
        if self.feedback is None or t_from == t_to:
            return
        before, after = self._targets
        for t, target in ((t_from, before), (t_to, after)):
            if self._python_target:
                self._fill_target(t, target)
            else:
                fill_target(t, self.ints, self.floats, self.target_model, target)
        shift_head(zeta, zeta_dot, self.ints, self.floats, before, after, self.force, self.jq, self.work[0])

    def _fill_target(self, t: float, out: np.ndarray | None = None) -> None:
        out = self.target if out is None else out
        cached = self._target_times.get(t)
        if cached is None:
            fb = self.feedback
            target = fb.target(t)
            cached = np.empty(TARGET_SIZE)
            cached[:2], cached[2:4] = target.position, target.velocity
            cached[4], cached[5] = target.angle, target.angular_velocity
            cached[6:] = fb.feedforward(target) if fb.orientation.acceleration_feedforward > 0.0 else 0.0
            if len(self._target_times) >= 4:
                self._target_times.pop(next(iter(self._target_times)))
            self._target_times[t] = cached
        out[:] = cached
