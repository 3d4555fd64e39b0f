"""The right-hand side of any packed model, planar or spatial, for the compiled step loops.

The DOP853 and Radau loops (:mod:`exu_floatbeam.galerkin.dop853`, :mod:`exu_floatbeam.galerkin.radau`) and
their shared Jacobian call :func:`rhs` and :func:`model_work_size`; numba picks the kernel by the type of the
packed model when it compiles a loop for it: :func:`exu_floatbeam.kernels.rhs.rhs` for a
:class:`~exu_floatbeam.kernels.packing.PackedModel`, :func:`exu_floatbeam.kernels.spatial_rhs.spatial_rhs` for
a :class:`~exu_floatbeam.kernels.spatial_packing.SpatialPackedModel`. Called from Python they dispatch the same
way.
"""

from __future__ import annotations

from numba.extending import overload

from . import rhs as planar
from . import spatial_rhs as spatial
from .spatial_packing import SpatialPackedModel


def _is_spatial(model) -> bool:
    return getattr(model, "instance_class", None) is SpatialPackedModel


def rhs(model, t, y, out, work):
    """The state's rate of a packed model into ``out`` (the planar or the spatial kernel).

    Parameters
    ----------
    model : PackedModel or SpatialPackedModel
    t : float
    y, out : ndarray, shape (n_state,)
    work : ndarray
        Scratch space of :func:`model_work_size`.
    """
    if isinstance(model, SpatialPackedModel):
        spatial.spatial_rhs(model, t, y, out, work)
    else:
        planar.rhs(model, t, y, out, work)


def model_work_size(model) -> int:
    """Scratch values :func:`rhs` needs for ``model``.

    Parameters
    ----------
    model : PackedModel or SpatialPackedModel

    Returns
    -------
    int
    """
    if isinstance(model, SpatialPackedModel):
        return int(spatial.spatial_work_size(model.body.shape_sum.shape[1]))
    return int(planar.work_size(model.body.h0.shape[0]))


@overload(rhs, jit_options=dict(cache=True, error_model="numpy"))
def _rhs_overload(model, t, y, out, work):
    if _is_spatial(model):
        def _spatial_impl(model, t, y, out, work):
            spatial.spatial_rhs(model, t, y, out, work)
        return _spatial_impl

    def _planar_impl(model, t, y, out, work):
        planar.rhs(model, t, y, out, work)
    return _planar_impl


@overload(model_work_size, jit_options=dict(cache=True, error_model="numpy"))
def _work_size_overload(model):
    if _is_spatial(model):
        def _spatial_impl(model):
            return spatial.spatial_work_size(model.body.shape_sum.shape[1])
        return _spatial_impl

    def _planar_impl(model):
        return planar.work_size(model.body.h0.shape[0])
    return _planar_impl
