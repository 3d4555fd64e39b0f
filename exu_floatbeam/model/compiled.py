"""The discrete model packed for the compiled kernels (:mod:`exu_floatbeam.model._compiled`), or why it cannot be.

:func:`compile_model` turns a :class:`~exu_floatbeam.model.system.DiscreteModel` into a
:class:`CompiledModel` when every part of it has a kernel: the frame or section head feedback, the modal or
nodal shape feedback projecting onto the substrate itself, a closed-form substrate
(:func:`~exu_floatbeam.substrate._compiled.curve_spec`), the linear and the exact-strain elastic laws and no
extra body loads.
Any basis is covered (the body is arrays). Anything else is named by :func:`unsupported`, and the
standalone solver keeps the numpy reference path for it: among them the conforming controller's
``orientation_target="mean_axis"``, ``curvature_feedforward`` and ``spring_reaction``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError
from ..substrate._compiled import curve_spec
from . import _compiled as kernels
from .elastic import ExactStrainForce, LinearElasticForce
from .head import FrameHead, SectionHead
from .loads.feedback import FeedbackLoads
from .shape import ModalShapeLoad, NodalShapeLoad

if TYPE_CHECKING:
    from ..discretization import DiscreteModel

_HEADS = {FrameHead: kernels.FRAME, SectionHead: kernels.SECTION}
_SHAPES = {ModalShapeLoad: kernels.MODAL, NodalShapeLoad: kernels.NODAL}


def unsupported(model: DiscreteModel) -> str | None:
    """What of ``model`` the compiled kernels do not cover (``None``: everything is covered).

    Parameters
    ----------
    model : DiscreteModel

    Returns
    -------
    str or None
        A phrase naming the part, e.g. ``"the substrate SplineCurve"``.
    """
    fb = model.feedback
    if not model.scenario.path_following:
        return "a scenario without path following (path_following=False)"
    if model.loads:
        return f"the extra body loads {', '.join(load.name for load in model.loads)}"
    if type(model.elastic) not in (LinearElasticForce, ExactStrainForce):
        return f"the elastic force {type(model.elastic).__name__}"
    if type(fb) is not FeedbackLoads:
        return f"the feedback {type(fb).__name__}"
    if fb.orientation != "head_tangent":
        return f"orientation_target={fb.orientation.name!r}"
    if fb.conforming:
        return "curvature_feedforward or spring_reaction"
    if type(fb.head) not in _HEADS:
        return f"the head feedback {type(fb.head).__name__}"
    if type(fb.shape_load) not in _SHAPES:
        return f"the shape feedback {type(fb.shape_load).__name__}"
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
    kind : int
        ``DYNAMIC`` or ``QUASI_STATIC`` of :mod:`exu_floatbeam.model._compiled`.
    body, feedback, static : tuple
        The packed arrays (layouts in :mod:`exu_floatbeam.model._compiled`).
    n_state : int
        Length of the state vector.
    """

    kind: int
    body: tuple
    feedback: tuple
    static: tuple
    n_state: int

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
        kernels.rhs(self.kind, float(t), np.ascontiguousarray(y, dtype=float), self.body, self.feedback,
                    self.static, out, np.empty(self.work_size))
        return out

    @property
    def work_size(self) -> int:
        """Scratch values a right-hand side needs."""
        return kernels.work_size(len(self.body[4]))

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
                               np.ascontiguousarray(zeta_dot, dtype=float), self.body, self.feedback, out)
        return out


def _c(a, dtype=float):
    return np.ascontiguousarray(a, dtype=dtype)


def _elastic_arrays(model: DiscreteModel) -> tuple:
    """The elastic law's part of the ``body`` tuple (see :mod:`exu_floatbeam.model._compiled`)."""
    e, lay = model.elastic, model.body.layout
    if isinstance(e, ExactStrainForce):
        spec = [1, lay.u.start, lay.n_u, lay.w.start, lay.n_w, lay.psi.start, lay.n_psi]
        return (_c(spec, np.int64), _c(e.du), _c(e.dw), _c(e.p), _c(e.dp), _c(e.wq), _c([e.a1, e.a2]))
    empty = np.zeros((1, 1))
    return (_c([0, 0, 0, 0, 0, 0, 0], np.int64), empty, empty, empty, empty, np.zeros(1), _c([0.0, 0.0]))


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
    b, fb = model.body, model.feedback
    body = (_c([b.mass, b.inertia0]), _c(b.first_moment), _c(b.shape_sum), _c(b.modal_mass), _c(b.h0), _c(b.g0),
            _c(b.gyro), _c(b._modal_mass_inv), _c(b._shape_sum_inv_t), _c(b._schur_translation_inv),
            _c(b.head_shape), _c(b.head_rotation), _c(b.axis_shapes), _c(b.stations), _c(b.weights),
            _c(model.elastic.stiffness), *_elastic_arrays(model))
    g, kind_curve = fb.gains, curve_spec(fb.substrate)
    load = fb.shape_load
    if isinstance(load, ModalShapeLoad):
        modal = (_c(load.w_stations), _c(load.w_weighted), _c(load.p_local),
                 _c(np.arange(b.n_elastic)[load.rows], np.int64))
    else:
        modal = (np.zeros((1, 1)), np.zeros((1, 1)), np.zeros(1), np.zeros(1, np.int64))
    feedback = (_c([_HEADS[type(fb.head)], _SHAPES[type(load)], kind_curve[0]], np.int64),
                _c([g.position_gain, g.velocity_gain, g.angle_gain, g.angular_velocity_gain, g.shape_gain,
                    fb.speed, fb.gap[0], fb.gap[1]]), _c(kind_curve[1]), *modal)
    if model.quasi_static is None:
        kind, static, n_state = kernels.DYNAMIC, (np.zeros((1, 1)), np.zeros(1, np.int64)), 2 * b.n_coordinates
    else:
        lu, piv = model.quasi_static._factor
        kind, static, n_state = kernels.QUASI_STATIC, (_c(lu), _c(piv, np.int64)), 6
    return CompiledModel(kind=kind, body=body, feedback=feedback, static=static, n_state=n_state)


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
    return None
