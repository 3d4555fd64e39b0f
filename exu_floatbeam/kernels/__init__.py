"""The compiled (numba) physics: the twins of the numpy reference model that the engines run on.

Every numba kernel of the package's model lives here; :mod:`exu_floatbeam.model` and
:mod:`exu_floatbeam.substrate` stay the readable numpy reference the kernels are tested against
(tests/unit/test_compiled.py), and never import this package. Either engine may use it.

Modules: :mod:`~exu_floatbeam.kernels.rhs` (the right-hand sides of both deformation variants),
:mod:`~exu_floatbeam.kernels.packing` (a :class:`~exu_floatbeam.discretization.DiscreteModel` packed into the
named tuples the kernels take, :data:`COMPILED_VARIANTS` and :func:`unsupported`),
:mod:`~exu_floatbeam.kernels.body_loads` (gravity, modal damping, plane friction, muscle couples and rotation
damping in the right-hand side, and how to add a compiled load), :mod:`~exu_floatbeam.kernels.curves` (closest
points, frames and curvatures of the closed-form curves), :mod:`~exu_floatbeam.kernels.targets` (the orientation
targets' commanded pose and its acceleration feedforward), :mod:`~exu_floatbeam.kernels.plane_friction` (the plane
friction's generalized force), :mod:`~exu_floatbeam.kernels.substrate_contact` (the substrate contact on the exact
closed-form curves and on facets) and :mod:`~exu_floatbeam.kernels.jacobian` (the approximate Jacobian of the implicit
loop).
"""

from .packing import COMPILED_VARIANTS, CompiledModel, compile_model, compiled_for, unsupported
from .plane_friction import compiled_loads

__all__ = ["COMPILED_VARIANTS", "CompiledModel", "compile_model", "compiled_for", "compiled_loads", "unsupported"]
