"""The standalone solver: the Galerkin equations of one scenario integrated with numpy/scipy or compiled loops.

Typical use goes through :func:`exu_floatbeam.simulate` (``engine="galerkin"``, the default); this package
is the engine behind it. Modules: :mod:`~exu_floatbeam.galerkin.engine` (:class:`GalerkinModel`,
:func:`simulate`, :class:`GalerkinOptions`, :data:`SUPPORTED_VARIANTS`),
:mod:`~exu_floatbeam.galerkin.deformation_rows` (the state vector and right-hand side of each deformation
variant), :mod:`~exu_floatbeam.galerkin.budget` (right-hand sides allowed per output interval), the compiled
step loops :mod:`~exu_floatbeam.galerkin.dop853` (with its tableau,
:mod:`~exu_floatbeam.galerkin.dop853_tableau`) and :mod:`~exu_floatbeam.galerkin.radau`, what they share
(:mod:`~exu_floatbeam.galerkin.loop_shared`: status codes, the finite-difference Jacobian) and their run
through an output grid (:mod:`~exu_floatbeam.galerkin.compiled_loops`), the default tolerances chosen by
accuracy (:mod:`~exu_floatbeam.galerkin.tolerances`) and the kernels' compilation before a run
(:mod:`~exu_floatbeam.galerkin.warm_up`). The compiled right-hand sides are
those of :mod:`exu_floatbeam.kernels`; the loops are the only numba code here.
"""

from .engine import SUPPORTED_VARIANTS, GalerkinModel, GalerkinOptions, resolve_integrator, simulate

__all__ = ["SUPPORTED_VARIANTS", "GalerkinModel", "GalerkinOptions", "resolve_integrator", "simulate"]
