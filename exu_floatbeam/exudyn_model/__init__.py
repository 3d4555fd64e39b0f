"""The Exudyn plug-in: the floating Timoshenko beam as an ``ObjectFFRFreducedOrder`` with feedback loads.

The only part of the package that imports Exudyn; it never imports the
standalone engine. Typical use in a user's own script::

    import exudyn as exu
    import exu_floatbeam as fb
    from exu_floatbeam.exudyn_model import add_float_beam, add_path_following

    SC = exu.SystemContainer(); mbs = SC.AddSystem()
    beam = fb.paper_beam(); basis = fb.modal_basis(beam, 2)
    items = add_float_beam(mbs, beam, basis, position=(0.0, 10.0), angle=-1.107)
    add_path_following(mbs, items, fb.PaperPath(), fb.ControlGains(), speed=0.03)
    mbs.Assemble()
    ... mbs.SolveDynamic(settings) ...

Modules, bottom up: :mod:`~exu_floatbeam.exudyn_model.user_functions` (how Python
user functions live in Exudyn), :mod:`~exu_floatbeam.exudyn_model.options`
(:class:`ExudynOptions`), :mod:`~exu_floatbeam.exudyn_model.supported`
(:data:`SUPPORTED_VARIANTS`), :mod:`~exu_floatbeam.exudyn_model.body`
(:func:`add_float_beam`, the force composer),
:mod:`~exu_floatbeam.exudyn_model.environment` (gravity, damping, friction,
contact, :func:`add_body_load`), :mod:`~exu_floatbeam.exudyn_model.feedback`
(:func:`add_path_following` and the variants' adapters, with their C++-side
forms in :mod:`~exu_floatbeam.exudyn_model.symbolic_head` and
:mod:`~exu_floatbeam.exudyn_model.shape_hold`),
:mod:`~exu_floatbeam.exudyn_model.solver` (settings, :func:`integrate`, the
step budget), :mod:`~exu_floatbeam.exudyn_model.run` (:func:`build_system`,
:func:`simulate`); the spatial body in :mod:`~exu_floatbeam.exudyn_model.spatial_body`
(:func:`add_spatial_float_beam`), its feedback in :mod:`~exu_floatbeam.exudyn_model.spatial_feedback`
(:func:`add_spatial_path_following`) and a SpatialScenario's run in
:mod:`~exu_floatbeam.exudyn_model.spatial_run`. The builders check every argument; :func:`build_system`
builds from a checked Scenario through their trusting cores.
"""

from .body import FloatBeamItems, ForceComposer, add_float_beam, add_floating_body
from .environment import (
    LOAD_ADAPTERS,
    ContactItems,
    GravityItems,
    add_body_load,
    add_contact,
    add_gravity,
    add_plane_friction,
    add_substrate_contact,
    set_modal_damping,
)
from .feedback import PathFollowingItems, add_path_following
from .options import ExudynOptions
from .run import ExudynSystem, build_system, simulate
from .solver import integrate, simulation_settings
from .spatial_body import SpatialFloatBeamItems, add_spatial_float_beam
from .spatial_feedback import SpatialPathFollowingItems, add_spatial_path_following
from .spatial_run import SPATIAL_SUPPORTED_VARIANTS, build_spatial_system
from .supported import SUPPORTED_VARIANTS

__all__ = ["add_float_beam", "add_floating_body", "add_path_following", "add_body_load", "build_system", "simulate",
           "integrate", "simulation_settings", "FloatBeamItems", "PathFollowingItems", "ExudynSystem", "ExudynOptions",
           "ForceComposer", "add_substrate_contact", "add_contact", "ContactItems", "add_gravity", "GravityItems",
           "add_plane_friction", "set_modal_damping", "SUPPORTED_VARIANTS", "LOAD_ADAPTERS",
           "add_spatial_float_beam", "add_spatial_path_following", "build_spatial_system", "SpatialFloatBeamItems",
           "SpatialPathFollowingItems", "SPATIAL_SUPPORTED_VARIANTS"]
