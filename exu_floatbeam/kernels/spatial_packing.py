"""The spatial discrete model packed for the compiled kernel (:mod:`exu_floatbeam.kernels.spatial_rhs`).

:data:`SPATIAL_COMPILED_VARIANTS` declares the choices the kernel covers: every choice of the spatial model
(both head and shape variants, every basis family, both elastic laws), on a substrate with a closed form
(:func:`~exu_floatbeam.kernels.space_curves.space_curve_spec`: a line, a helix, a planar closed-form curve in
the plane z = 0); :func:`spatial_unsupported` names what a model asks beyond that (a spline or a curve on a
cylinder keep the numpy path). The sparse inertia tensors enter as lists of their nonzero entries.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..errors import ParameterError
from ..model.spatial_elastic import SpatialExactStrainForce
from . import spatial_rhs as kernels
from .packing import read_only
from .space_curves import space_curve_spec

if TYPE_CHECKING:
    from ..spatial_discretization import SpatialDiscreteModel

HEAD_KINDS = {"frame": kernels.FRAME, "section": kernels.SECTION}
SHAPE_KINDS = {"modal": kernels.MODAL, "nodal": kernels.NODAL}
_ZERO = 1e-15       # entries below this times the largest are dropped from the sparse lists


class SpatialBodyArrays(NamedTuple):
    """The spatial body's invariants (:class:`~exu_floatbeam.model.spatial_body.SpatialBody`).

    Attributes
    ----------
    mass : float
    first_moment : ndarray, shape (3,)
    shape_sum : ndarray, shape (3, m)
    second_moment : ndarray, shape (3, 3)
    shape_moment : ndarray, shape (3, 3, m)
        ``E0``.
    p_i, p_j, p_k, p_l : ndarray, int64; p_v : ndarray
        The nonzero entries of ``P[i, j, k, l]``.
    g_a, g_k, g_l : ndarray, int64; g_v : ndarray
        The nonzero entries of ``G_a[k, l]``.
    minv_i, minv_j : ndarray, int64; minv_v : ndarray
        The nonzero entries of ``M_ff^-1``.
    head_shape, head_rotation : ndarray, shape (3, m)
    axis_shapes : ndarray, shape (N, 3, m)
    stations, weights : ndarray, shape (N,)
    """

    mass: float
    first_moment: np.ndarray
    shape_sum: np.ndarray
    second_moment: np.ndarray
    shape_moment: np.ndarray
    p_i: np.ndarray
    p_j: np.ndarray
    p_k: np.ndarray
    p_l: np.ndarray
    p_v: np.ndarray
    g_a: np.ndarray
    g_k: np.ndarray
    g_l: np.ndarray
    g_v: np.ndarray
    minv_i: np.ndarray
    minv_j: np.ndarray
    minv_v: np.ndarray
    head_shape: np.ndarray
    head_rotation: np.ndarray
    axis_shapes: np.ndarray
    stations: np.ndarray
    weights: np.ndarray


class SpatialElasticArrays(NamedTuple):
    """The elastic law: the nonzero entries of Kbar (``k_i, k_j, k_v``), or the exact strains' fields.

    Attributes
    ----------
    exact_strain : bool
    k_i, k_j : ndarray, int64; k_v : ndarray
    starts : ndarray, shape (6,), int64
        Where u, w2, w3, phi, psi2, psi3 start in q.
    du, dw2, dw3, phi, dphi, psi2, dpsi2, psi3, dpsi3 : ndarray, shape (K, count)
        The fields at the quadrature points (placeholders for the linear law).
    weights : ndarray, shape (K,)
    c_gamma, c_kappa : ndarray, shape (3,)
    """

    exact_strain: bool
    k_i: np.ndarray
    k_j: np.ndarray
    k_v: np.ndarray
    starts: np.ndarray
    du: np.ndarray
    dw2: np.ndarray
    dw3: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    psi2: np.ndarray
    dpsi2: np.ndarray
    psi3: np.ndarray
    dpsi3: np.ndarray
    weights: np.ndarray
    c_gamma: np.ndarray
    c_kappa: np.ndarray


class SpatialFeedbackLaw(NamedTuple):
    """The scalars of the spatial feedback.

    Attributes
    ----------
    head, shape, curve_kind : int
    position_gain, velocity_gain, angle_gain, angular_velocity_gain, shape_gain, speed : float
    gap1, gap2, gap3 : float
    roll_scale : float
        The factor of the orientation gains about the target's tangent.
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
    gap3: float
    roll_scale: float


class SpatialFeedbackArrays(NamedTuple):
    """The spatial feedback (:class:`~exu_floatbeam.model.loads.spatial_feedback.SpatialFeedbackLoads`).

    Attributes
    ----------
    law : SpatialFeedbackLaw
    curve : ndarray, shape (24,)
    w2, w2_weighted, w3, w3_weighted : ndarray, shape (N, n)
    p_local : ndarray, shape (N,)
    start2, start3 : int
        Where the w2- and w3-amplitudes start in q.
    """

    law: SpatialFeedbackLaw
    curve: np.ndarray
    w2: np.ndarray
    w2_weighted: np.ndarray
    w3: np.ndarray
    w3_weighted: np.ndarray
    p_local: np.ndarray
    start2: int
    start3: int


class SpatialPackedModel(NamedTuple):
    """Everything :func:`~exu_floatbeam.kernels.spatial_rhs.spatial_rhs` takes.

    Attributes
    ----------
    path_following : bool
    body : SpatialBodyArrays
    elastic : SpatialElasticArrays
    feedback : SpatialFeedbackArrays
    """

    path_following: bool
    body: SpatialBodyArrays
    elastic: SpatialElasticArrays
    feedback: SpatialFeedbackArrays


def _c(a, dtype=float):
    return np.ascontiguousarray(a, dtype=dtype)


def _sparse(array: np.ndarray):
    """Index arrays (int64) and values of the entries of ``array`` above round-off."""
    scale = np.abs(array).max() if array.size else 0.0
    index = np.nonzero(np.abs(array) > _ZERO * scale)
    return tuple(_c(i, np.int64) for i in index) + (_c(array[index]),)


def spatial_unsupported(model: SpatialDiscreteModel) -> str | None:
    """What of ``model`` the compiled kernel does not cover (None: everything).

    Parameters
    ----------
    model : SpatialDiscreteModel

    Returns
    -------
    str or None
    """
    if space_curve_spec(model.scenario.substrate) is None:
        return f"the substrate {type(model.scenario.substrate).__name__} (no closed form)"
    return None


def body_arrays(body) -> SpatialBodyArrays:
    """The body's invariants for the kernels, the sparse tensors as lists of their nonzero entries.

    Parameters
    ----------
    body : SpatialBody

    Returns
    -------
    SpatialBodyArrays
    """
    p_i, p_j, p_k, p_l, p_v = _sparse(body.shape_products)
    g_a, g_k, g_l, g_v = _sparse(body._gyro)
    minv_i, minv_j, minv_v = _sparse(body._modal_mass_inv)
    return SpatialBodyArrays(
        mass=float(body.mass), first_moment=_c(body.first_moment), shape_sum=_c(body.shape_sum),
        second_moment=_c(body.second_moment), shape_moment=_c(body.shape_moment), p_i=p_i, p_j=p_j, p_k=p_k,
        p_l=p_l, p_v=p_v, g_a=g_a, g_k=g_k, g_l=g_l, g_v=g_v, minv_i=minv_i, minv_j=minv_j, minv_v=minv_v,
        head_shape=_c(body.head_shape), head_rotation=_c(body.head_rotation), axis_shapes=_c(body.axis_shapes),
        stations=_c(body.stations), weights=_c(body.weights))


def elastic_arrays(elastic, layout) -> SpatialElasticArrays:
    """The elastic law for the kernels: Kbar's nonzero entries, or the exact strains' fields.

    Parameters
    ----------
    elastic : ElasticForce
        :class:`~exu_floatbeam.model.elastic.LinearElasticForce` or
        :class:`~exu_floatbeam.model.spatial_elastic.SpatialExactStrainForce`.
    layout : SpatialFieldLayout

    Returns
    -------
    SpatialElasticArrays
    """
    e, lay = elastic, layout
    k_i, k_j, k_v = _sparse(e.stiffness)
    starts = _c([lay.slice(name).start for name in ("u", "w2", "w3", "phi", "psi2", "psi3")], np.int64)
    if isinstance(e, SpatialExactStrainForce):
        f = e.fields
        return SpatialElasticArrays(
            exact_strain=True, k_i=k_i, k_j=k_j, k_v=k_v, starts=starts, du=_c(f["u"][1]), dw2=_c(f["w2"][1]),
            dw3=_c(f["w3"][1]), phi=_c(f["phi"][0]), dphi=_c(f["phi"][1]), psi2=_c(f["psi2"][0]),
            dpsi2=_c(f["psi2"][1]), psi3=_c(f["psi3"][0]), dpsi3=_c(f["psi3"][1]), weights=_c(e.wq),
            c_gamma=_c(e.c_gamma), c_kappa=_c(e.c_kappa))
    empty = np.zeros((1, 0))
    return SpatialElasticArrays(exact_strain=False, k_i=k_i, k_j=k_j, k_v=k_v, starts=starts, du=empty, dw2=empty,
                                dw3=empty, phi=empty, dphi=empty, psi2=empty, dpsi2=empty, psi3=empty, dpsi3=empty,
                                weights=np.zeros(0), c_gamma=np.zeros(3), c_kappa=np.zeros(3))


def feedback_arrays(feedback) -> SpatialFeedbackArrays:
    """The spatial feedback for the kernels (its substrate must have a closed form, :func:`space_curve_spec`).

    Parameters
    ----------
    feedback : SpatialFeedbackLoads

    Returns
    -------
    SpatialFeedbackArrays
    """
    fb, g = feedback, feedback.gains
    spec = space_curve_spec(fb.substrate)
    law = SpatialFeedbackLaw(head=HEAD_KINDS[fb.head], shape=SHAPE_KINDS[fb.shape], curve_kind=int(spec.kind),
                             position_gain=float(g.position_gain), velocity_gain=float(g.velocity_gain),
                             angle_gain=float(g.angle_gain), angular_velocity_gain=float(g.angular_velocity_gain),
                             shape_gain=float(g.shape_gain), speed=float(fb.speed), gap1=float(fb.gap[0]),
                             gap2=float(fb.gap[1]), gap3=float(fb.gap[2]),
                             roll_scale=float(fb.roll_scale))
    return SpatialFeedbackArrays(law=law, curve=_c(spec.parameters), w2=_c(fb.w2), w2_weighted=_c(fb.w2_weighted),
                                 w3=_c(fb.w3), w3_weighted=_c(fb.w3_weighted), p_local=_c(fb.p_local),
                                 start2=int(fb.rows2.start), start3=int(fb.rows3.start))


class CompiledSpatialLoads:
    """The compiled spatial feedback and elastic forces of one body, for the Exudyn engine's force user function.

    Parameters
    ----------
    body : SpatialBody
    feedback : SpatialFeedbackLoads or None
        With a closed-form substrate (:func:`space_curve_spec`); None: no feedback.
    elastic : ElasticForce or None
        An exact-strain law (its nonlinear part is computed); None: none.
    """

    def __init__(self, body, feedback=None, elastic=None):
        m = body.n_elastic
        self.body = body_arrays(body)
        self.feedback = None if feedback is None else feedback_arrays(feedback)
        self.elastic = None if elastic is None else elastic_arrays(elastic, body.layout)
        self.work = np.empty(int(kernels.spatial_work_size(m)))
        self.scratch = np.empty((3, 3))

    def add_feedback(self, t: float, q: np.ndarray, q_t: np.ndarray, out: np.ndarray) -> None:
        """Add the feedback's generalized forces to ``out`` (6 + m,), the Exudyn object's coordinates.

        Parameters
        ----------
        t : float
        q, q_t : ndarray, shape (6 + m,)
            ``(d, rotation vector, q)`` and ``(v, omega, q_dot)`` (the Lie-group node's and the modal ones).
        out : ndarray, shape (6 + m,)
        """
        kernels.exudyn_feedback(float(t), q, q_t, self.body, self.feedback, self.work, out)

    def add_elastic(self, q: np.ndarray, out: np.ndarray) -> None:
        """Add the exact strains' forces beyond Kbar q to ``out[6:]``.

        Parameters
        ----------
        q : ndarray, shape (6 + m,)
        out : ndarray, shape (6 + m,)
        """
        kernels.exact_strain_beyond_linear(q, self.elastic, out, self.scratch)


@dataclass(frozen=True, eq=False)
class CompiledSpatialModel:
    """A spatial model as the compiled kernel takes it (:func:`compile_spatial_model`).

    Attributes
    ----------
    packed : SpatialPackedModel
    n_state : int
    """

    packed: SpatialPackedModel
    n_state: int

    def __post_init__(self):
        object.__setattr__(self, "packed", read_only(self.packed))

    @property
    def work_size(self) -> int:
        """Scratch values a right-hand side needs."""
        return int(kernels.spatial_work_size(self.packed.body.shape_sum.shape[1]))

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """The state's rate (the compiled twin of :meth:`SpatialGalerkinModel.reference_rhs`).

        Parameters
        ----------
        t : float
        y : ndarray, shape (n_state,)

        Returns
        -------
        ndarray, shape (n_state,)
        """
        out = np.empty(self.n_state)
        kernels.spatial_rhs(self.packed, float(t), np.ascontiguousarray(y, dtype=float), out,
                            np.empty(self.work_size))
        return out


def compile_spatial_model(model: SpatialDiscreteModel) -> CompiledSpatialModel:
    """Pack ``model`` for the kernel.

    Parameters
    ----------
    model : SpatialDiscreteModel

    Returns
    -------
    CompiledSpatialModel
    """
    reason = spatial_unsupported(model)
    if reason is not None:
        raise ValueError(f"the compiled spatial kernel does not cover {reason}")
    packed = SpatialPackedModel(path_following=bool(model.scenario.path_following), body=body_arrays(model.body),
                                elastic=elastic_arrays(model.elastic, model.body.layout),
                                feedback=feedback_arrays(model.feedback))
    return CompiledSpatialModel(packed=packed, n_state=13 + 2 * model.body.n_elastic)


def spatial_compiled_for(backend: str, model: SpatialDiscreteModel) -> CompiledSpatialModel | None:
    """The compiled twin of ``model`` for ``backend`` (None: the numpy path).

    Parameters
    ----------
    backend : {"auto", "compiled", "numpy"}
    model : SpatialDiscreteModel

    Returns
    -------
    CompiledSpatialModel or None
    """
    if backend == "numpy":
        return None
    reason = spatial_unsupported(model)
    if reason is None:
        return compile_spatial_model(model)
    if backend == "compiled":
        raise ParameterError(f"backend='compiled' does not cover {reason}; use backend='auto' or 'numpy'")
    return None
