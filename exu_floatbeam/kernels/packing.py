"""The discrete model packed for the compiled kernels (:mod:`exu_floatbeam.kernels.rhs`), or why it cannot be.

:data:`COMPILED_VARIANTS` declares, per Scenario field, the choices the kernels cover: both deformation
variants, the frame and section head feedback, the modal and nodal shape feedback, any basis (the body is
arrays), the linear and the exact-strain elastic laws, the paper's and the mean-axis orientation targets
(:mod:`~exu_floatbeam.kernels.targets`, with its acceleration feedforward), the curvature feedforward and the
springs' reaction, the ramped start, gravity, modal damping, plane friction, muscle couples, rotation damping and
the substrate contact on the exact curve or on facets (:mod:`~exu_floatbeam.kernels.body_loads`), with or without
path following. :func:`unsupported` names what a model asks beyond that (also a substrate without a closed form,
:func:`~exu_floatbeam.kernels.curves.curve_spec`, and a body load of another type); the standalone solver keeps
the numpy reference path for it, with a :class:`~exu_floatbeam.errors.PerformanceWarning` naming it once per
process. :func:`compile_model` packs a covered :class:`~exu_floatbeam.discretization.DiscreteModel` into the named
tuples below (:class:`PackedModel`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import ParameterError, PerformanceWarning
from ..model.loads.feedback import FeedbackLoads
from ..variant_choices import USER_DEFINED, choice_name, first_unsupported
from . import rhs as kernels
from . import targets
from .body_loads import COMPILED_LOADS, LoadArrays, load_arrays, uncovered_part
from .curves import curve_spec

if TYPE_CHECKING:
    from ..discretization import DiscreteModel

# the kernels' codes of the variants they cover, by choice name
DEFORMATION_KINDS = {"quasi_static": kernels.QUASI_STATIC, "dynamic": kernels.DYNAMIC}
HEAD_KINDS = {"frame": kernels.FRAME, "section": kernels.SECTION}
SHAPE_KINDS = {"modal": kernels.MODAL, "nodal": kernels.NODAL}
EXACT_STRAIN = {"linear": False, "exact_strain": True}
TARGET_KINDS = {"head_tangent": targets.HEAD_TANGENT, "mean_axis": targets.MEAN_AXIS}

COMPILED_VARIANTS: dict[str, tuple[str, ...]] = {
    "deformation": tuple(DEFORMATION_KINDS),
    "head_feedback": tuple(HEAD_KINDS),
    "shape_feedback": tuple(SHAPE_KINDS),
    "basis": ("free_free", "curvature", "attachment", "krylov", "custom", USER_DEFINED),
    "elastic": tuple(EXACT_STRAIN),
    "orientation_target": tuple(TARGET_KINDS),
    "curvature_feedforward": ("off", "on"),
    "spring_reaction": ("off", "on"),
    "gravity": ("off", "on"),
    "contact": ("off", "on"),
    "plane_friction": ("off", "on"),
    "modal_damping": ("off", "on"),
    "muscle_torques": ("off", "on"),
    "rotation_damping": ("off", "on"),
    "path_following": ("on", "off"),
    "head_ramp": ("off", "on"),
}


class BodyArrays(NamedTuple):
    """The floating body's inertia and kinematics (:class:`~exu_floatbeam.model.body.FloatingBody`).

    Attributes
    ----------
    mass, inertia0 : float
        Mass and rotary inertia I0 of the undeformed body about the frame origin.
    first_moment : ndarray, shape (2,)
        I1.
    shape_sum : ndarray, shape (2, m)
        Sbar.
    modal_mass : ndarray, shape (m, m)
        M_ff.
    h0, g0 : ndarray, shape (m,)
    gyro : ndarray, shape (m, m)
        G.
    modal_mass_inv : ndarray, shape (m, m)
        M_ff^-1.
    shape_sum_inv_t : ndarray, shape (m, 2)
        M_ff^-1 Sbar^T.
    schur_translation_inv : ndarray, shape (2, 2)
        (m I - Sbar M_ff^-1 Sbar^T)^-1.
    head_shape : ndarray, shape (2, m)
    head_rotation : ndarray, shape (m,)
        The head section's displacement and rotation rows on q.
    axis_shapes : ndarray, shape (N, 2, m)
    stations, weights : ndarray, shape (N,)
        The stations X_i and their quadrature weights.
    """

    mass: float
    inertia0: float
    first_moment: np.ndarray
    shape_sum: np.ndarray
    modal_mass: np.ndarray
    h0: np.ndarray
    g0: np.ndarray
    gyro: np.ndarray
    modal_mass_inv: np.ndarray
    shape_sum_inv_t: np.ndarray
    schur_translation_inv: np.ndarray
    head_shape: np.ndarray
    head_rotation: np.ndarray
    axis_shapes: np.ndarray
    stations: np.ndarray
    weights: np.ndarray


class ElasticArrays(NamedTuple):
    """The elastic law: ``-Kbar q``, or the exact strains at K quadrature points
    (:class:`~exu_floatbeam.model.elastic.ExactStrainForce`; for the linear law the arrays after ``stiffness``
    are placeholders).

    Attributes
    ----------
    exact_strain : bool
    stiffness : ndarray, shape (m, m)
        Kbar.
    u_start, n_u, w_start, n_w, psi_start, n_psi : int
        Where the u, w and psi amplitudes lie in q.
    du, dw, psi, dpsi : ndarray, shape (K, n_u), (K, n_w), (K, n_psi), (K, n_psi)
        u', w', psi and psi' of the basis at the quadrature points.
    weights : ndarray, shape (K,)
    alpha1, alpha2 : float
        The beam's alpha1, alpha2.
    """

    exact_strain: bool
    stiffness: np.ndarray
    u_start: int
    n_u: int
    w_start: int
    n_w: int
    psi_start: int
    n_psi: int
    du: np.ndarray
    dw: np.ndarray
    psi: np.ndarray
    dpsi: np.ndarray
    weights: np.ndarray
    alpha1: float
    alpha2: float


class FeedbackLaw(NamedTuple):
    """The scalars of the feedback (10a)-(10c): which variants, the gains, the speed and the gap.

    Attributes
    ----------
    head, shape, curve_kind : int
        :data:`~exu_floatbeam.kernels.rhs.FRAME` or ``SECTION``; ``MODAL`` or ``NODAL``; the
        :class:`~exu_floatbeam.kernels.curves.CurveSpec` kind.
    position_gain, velocity_gain, angle_gain, angular_velocity_gain, shape_gain : float
        kd, kbd, kt, kbt, kb.
    speed : float
    gap1, gap2 : float
        The gap vector g in body-frame components.
    path_following : bool
        False: no feedback loads on the dynamic deformation (``Scenario.path_following``).
    target : int
        The orientation target, :data:`~exu_floatbeam.kernels.targets.HEAD_TANGENT` or ``MEAN_AXIS``.
    acceleration_feedforward : float
        The target's acceleration feedforward gain (0: off).
    curvature_feedforward, spring_reaction : bool
        The conforming terms of the modal shape feedback (:mod:`~exu_floatbeam.model.conform`) on.
    head_ramp : float
        The head loads' ramp time (0: off; :func:`~exu_floatbeam.model.control.head_ramp`).
    """

    head: int
    shape: int
    curve_kind: int
    position_gain: float
    velocity_gain: float
    angle_gain: float
    angular_velocity_gain: float
    shape_gain: float
    speed: float
    gap1: float
    gap2: float
    path_following: bool
    target: int
    acceleration_feedforward: float
    curvature_feedforward: bool
    spring_reaction: bool
    head_ramp: float


class FeedbackArrays(NamedTuple):
    """The feedback loads (:class:`~exu_floatbeam.model.loads.feedback.FeedbackLoads`).

    Attributes
    ----------
    law : FeedbackLaw
    curve : ndarray, shape (8,)
        The substrate's :class:`~exu_floatbeam.kernels.curves.CurveSpec` parameters.
    modal_w, modal_w_weighted : ndarray, shape (N, n_w)
        The modal shape feedback's W and diag(l) W (placeholders for the nodal one).
    modal_offsets : ndarray, shape (N,)
        X_i - 1, the stations from the head.
    modal_rows : ndarray, shape (n_w,), int64
        The w-amplitudes' rows in q.
    conform_moment : ndarray, shape (N, n_psi)
        The curvature feedforward's ``k_ff alpha1 alpha2 diag(l) psibar'`` (placeholder when off).
    conform_psi_rows : ndarray, shape (n_psi,), int64
        The psi-amplitudes' rows in q.
    arc_nodes, arc_cumulative : ndarray, shape (K,)
        The mean-axis target's arc-length table (:class:`~exu_floatbeam.model.target.ArcLength`; placeholders for
        the head tangent).
    arc_ends : ndarray, shape (2,)
        ``|eta'|`` at the curve's start and end.
    """

    law: FeedbackLaw
    curve: np.ndarray
    modal_w: np.ndarray
    modal_w_weighted: np.ndarray
    modal_offsets: np.ndarray
    modal_rows: np.ndarray
    conform_moment: np.ndarray
    conform_psi_rows: np.ndarray
    arc_nodes: np.ndarray
    arc_cumulative: np.ndarray
    arc_ends: np.ndarray


class StaticArrays(NamedTuple):
    """The quasi-static solve (placeholders for the dynamic deformation).

    Attributes
    ----------
    lu : ndarray, shape (m, m)
    pivots : ndarray, shape (m,), int64
        scipy's ``lu_factor`` of ``Kbar + kb W^T diag(l) W``.
    """

    lu: np.ndarray
    pivots: np.ndarray


class PackedModel(NamedTuple):
    """Everything a right-hand side kernel takes.

    Attributes
    ----------
    kind : int
        :data:`~exu_floatbeam.kernels.rhs.DYNAMIC` or ``QUASI_STATIC``.
    body : BodyArrays
    elastic : ElasticArrays
    feedback : FeedbackArrays
    static : StaticArrays
    loads : LoadArrays
        The body loads beyond the feedback (:mod:`exu_floatbeam.kernels.body_loads`).
    """

    kind: int
    body: BodyArrays
    elastic: ElasticArrays
    feedback: FeedbackArrays
    static: StaticArrays
    loads: LoadArrays


def unsupported(model: DiscreteModel) -> str | None:
    """What of ``model`` the compiled kernels do not cover (``None``: everything is covered).

    Parameters
    ----------
    model : DiscreteModel

    Returns
    -------
    str or None
        A phrase naming the part, e.g. ``"orientation_target='mean_axis'"`` or ``"the substrate SplineCurve"``.
    """
    reason = first_unsupported(model.scenario, COMPILED_VARIANTS)
    if reason is not None:
        return reason
    fb = model.feedback
    for load in model.loads:
        if type(load) not in COMPILED_LOADS:
            owner = "the user-defined body load" if choice_name(load) == USER_DEFINED else "the body load"
            return f"{owner} {type(load).__name__} ({load.name!r})"
        part = uncovered_part(load)
        if part is not None:
            return part
    if type(fb) is not FeedbackLoads:
        return f"the feedback {type(fb).__name__}"
    if fb.projector is not fb.substrate:
        return f"the closest-point projector {type(fb.projector).__name__}"
    if curve_spec(fb.substrate) is None:
        return f"the substrate {type(fb.substrate).__name__}"
    return None


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """A discrete model as the compiled kernels take it (build with :func:`compile_model`).

    Attributes
    ----------
    packed : PackedModel
    n_state : int
        Length of the state vector.
    """

    packed: PackedModel
    n_state: int

    def __post_init__(self):
        object.__setattr__(self, "packed", read_only(self.packed))

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state's rate (the compiled twin of the standalone solver's ``rows.rhs``).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
            A new array.
        """
        out = np.empty(self.n_state)
        kernels.rhs(self.packed, float(t), np.ascontiguousarray(y, dtype=float), out, np.empty(self.work_size))
        return out

    @property
    def work_size(self) -> int:
        """Scratch values a right-hand side needs."""
        return kernels.work_size(len(self.packed.body.h0))

    def feedback_loads(self, t: float, zeta: np.ndarray, zeta_dot: np.ndarray) -> np.ndarray:
        """The feedback generalized forces (the compiled twin of :meth:`FeedbackLoads.loads`).

        Parameters
        ----------
        t : float
        zeta, zeta_dot : ndarray, shape (3+m,)

        Returns
        -------
        ndarray, shape (3+m,)
        """
        out = np.empty(len(zeta))
        kernels.feedback_loads(float(t), np.ascontiguousarray(zeta, dtype=float),
                               np.ascontiguousarray(zeta_dot, dtype=float), self.packed.body, self.packed.feedback,
                               out)
        return out


def _c(a, dtype=float):
    return np.ascontiguousarray(a, dtype=dtype)


def read_only(packed):
    """``packed`` (a named tuple of arrays, scalars and named tuples) with every array a read-only view.

    Numba types a read-only array apart from a writeable one, and a named tuple by its fields' types: a model whose
    arrays come from the body cache (read-only) and one built from a user's basis (writeable) would each compile
    every kernel (minutes). Packing every array read-only gives all models one type (the kernels only read them).

    Parameters
    ----------
    packed : NamedTuple

    Returns
    -------
    NamedTuple
        Of the same type; arrays already read-only are kept, others are viewed (not copied).
    """
    fields = {}
    for name, value in zip(packed._fields, packed):
        if isinstance(value, np.ndarray) and value.flags.writeable:
            value = value.view()
            value.flags.writeable = False
        elif isinstance(value, tuple) and hasattr(value, "_fields"):
            value = read_only(value)
        fields[name] = value
    return type(packed)(**fields)


def _body_arrays(model: DiscreteModel) -> BodyArrays:
    b = model.body
    return BodyArrays(
        mass=float(b.mass), inertia0=float(b.inertia0), first_moment=_c(b.first_moment), shape_sum=_c(b.shape_sum),
        modal_mass=_c(b.modal_mass), h0=_c(b.h0), g0=_c(b.g0), gyro=_c(b.gyro), modal_mass_inv=_c(b._modal_mass_inv),
        shape_sum_inv_t=_c(b._shape_sum_inv_t), schur_translation_inv=_c(b._schur_translation_inv),
        head_shape=_c(b.head_shape), head_rotation=_c(b.head_rotation), axis_shapes=_c(b.axis_shapes),
        stations=_c(b.stations), weights=_c(b.weights))


def _elastic_arrays(model: DiscreteModel) -> ElasticArrays:
    e, lay = model.elastic, model.body.layout
    stiffness = _c(e.stiffness)
    if EXACT_STRAIN[model.scenario.elastic.name]:
        return ElasticArrays(exact_strain=True, stiffness=stiffness, u_start=int(lay.u.start), n_u=int(lay.n_u),
                             w_start=int(lay.w.start), n_w=int(lay.n_w), psi_start=int(lay.psi.start),
                             n_psi=int(lay.n_psi), du=_c(e.du), dw=_c(e.dw), psi=_c(e.p), dpsi=_c(e.dp),
                             weights=_c(e.wq), alpha1=float(e.a1), alpha2=float(e.a2))
    empty = np.zeros((1, 1))
    return ElasticArrays(exact_strain=False, stiffness=stiffness, u_start=0, n_u=0, w_start=0, n_w=0, psi_start=0,
                         n_psi=0, du=empty, dw=empty, psi=empty, dpsi=empty, weights=np.zeros(1), alpha1=0.0,
                         alpha2=0.0)


def _target_arrays(fb: FeedbackLoads) -> dict:
    """The orientation target's fields of :class:`FeedbackArrays` (the mean axis: the reference's own table)."""
    if TARGET_KINDS[fb.orientation.name] == targets.MEAN_AXIS:
        arc = fb._commanded.arc
        return dict(arc_nodes=_c(arc.nodes), arc_cumulative=_c(arc.cumulative),
                    arc_ends=_c([arc.start_speed, arc.end_speed]))
    return dict(arc_nodes=np.zeros(2), arc_cumulative=np.zeros(2), arc_ends=np.ones(2))


def _conform_arrays(fb: FeedbackLoads) -> dict:
    """The curvature feedforward's fields of :class:`FeedbackArrays`."""
    load = fb.shape_load
    if fb.curvature_feedforward > 0.0:
        return dict(conform_moment=_c(load.moment_weighted),
                    conform_psi_rows=_c(np.arange(fb.body.n_elastic)[load.psi_rows], np.int64))
    return dict(conform_moment=np.zeros((1, 1)), conform_psi_rows=np.zeros(1, np.int64))


def _feedback_arrays(model: DiscreteModel) -> FeedbackArrays:
    fb, b = model.feedback, model.body
    g, curve, shape = fb.gains, curve_spec(fb.substrate), fb.shape.name
    law = FeedbackLaw(head=HEAD_KINDS[fb.head.name], shape=SHAPE_KINDS[shape], curve_kind=int(curve.kind),
                      position_gain=float(g.position_gain), velocity_gain=float(g.velocity_gain),
                      angle_gain=float(g.angle_gain), angular_velocity_gain=float(g.angular_velocity_gain),
                      shape_gain=float(g.shape_gain), speed=float(fb.speed), gap1=float(fb.gap[0]),
                      gap2=float(fb.gap[1]), path_following=bool(model.scenario.path_following),
                      target=int(TARGET_KINDS[fb.orientation.name]),
                      acceleration_feedforward=float(fb.orientation.acceleration_feedforward),
                      curvature_feedforward=bool(fb.curvature_feedforward > 0.0),
                      spring_reaction=bool(fb.spring_reaction), head_ramp=float(fb.head_ramp))
    extra = {**_target_arrays(fb), **_conform_arrays(fb)}
    if SHAPE_KINDS[shape] == kernels.MODAL:
        load = fb.shape_load
        return FeedbackArrays(law=law, curve=_c(curve.parameters), modal_w=_c(load.w_stations),
                              modal_w_weighted=_c(load.w_weighted), modal_offsets=_c(load.p_local),
                              modal_rows=_c(np.arange(b.n_elastic)[load.rows], np.int64), **extra)
    return FeedbackArrays(law=law, curve=_c(curve.parameters), modal_w=np.zeros((1, 1)),
                          modal_w_weighted=np.zeros((1, 1)), modal_offsets=np.zeros(1),
                          modal_rows=np.zeros(1, np.int64), **extra)


def compile_model(model: DiscreteModel) -> CompiledModel:
    """Pack ``model`` for the kernels.

    Parameters
    ----------
    model : DiscreteModel
        A model :func:`unsupported` accepts.

    Returns
    -------
    CompiledModel

    Raises
    ------
    ValueError
        If :func:`unsupported` names a part of ``model``.
    """
    reason = unsupported(model)
    if reason is not None:
        raise ValueError(f"the compiled kernels do not cover {reason}")
    kind = DEFORMATION_KINDS[model.scenario.deformation.name]
    if kind == kernels.QUASI_STATIC:
        lu, piv = model.quasi_static._factor
        static, n_state = StaticArrays(lu=_c(lu), pivots=_c(piv, np.int64)), 6
    else:
        static, n_state = StaticArrays(lu=np.zeros((1, 1)), pivots=np.zeros(1, np.int64)), 2 * model.body.n_coordinates
    packed = PackedModel(kind=int(kind), body=_body_arrays(model), elastic=_elastic_arrays(model),
                         feedback=_feedback_arrays(model), static=static, loads=load_arrays(model.loads, model.body))
    return CompiledModel(packed=packed, n_state=n_state)


def compiled_for(backend: str, model: DiscreteModel) -> CompiledModel | None:
    """The compiled twin of ``model`` for a solver ``backend`` (``None``: the numpy path).

    Parameters
    ----------
    backend : {"auto", "compiled", "numpy"}
        ``"auto"``: compiled where :func:`unsupported` names nothing, else ``None``.
    model : DiscreteModel

    Returns
    -------
    CompiledModel or None

    Raises
    ------
    ParameterError
        For ``backend="compiled"`` and a model the kernels do not cover.
    """
    if backend == "numpy":
        return None
    reason = unsupported(model)
    if reason is None:
        return compile_model(model)
    if backend == "compiled":
        raise ParameterError(f"backend='compiled' does not cover {reason}; use backend='auto' (compiled where "
                             f"covered, else numpy) or backend='numpy'")
    if reason not in _WARNED:
        _WARNED.add(reason)
        warnings.warn(f"the standalone solver runs this scenario on the numpy path (several times slower): the "
                      f"compiled kernels do not cover {reason} (exu_floatbeam.kernels.COMPILED_VARIANTS); "
                      f"backend='numpy' chooses that path without this warning", PerformanceWarning, stacklevel=4)
    return None


_WARNED: set = set()      # the reasons warned about in this process (each once)
