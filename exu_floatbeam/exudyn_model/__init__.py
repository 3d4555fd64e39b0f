"""The Exudyn plug-in: the floating Timoshenko beam as an ``ObjectFFRFreducedOrder`` with feedback loads.

The only part of the package that imports Exudyn; it never imports the
standalone solver. Typical use in a user's own script::

    import exudyn as exu
    import exu_floatbeam as fb
    from exu_floatbeam.exudyn_model import add_float_beam, add_path_following

    SC = exu.SystemContainer(); mbs = SC.AddSystem()
    beam = fb.paper_beam(); basis = fb.modal_basis(beam, 2)
    items = add_float_beam(mbs, beam, basis, position=(0.0, 10.0), angle=-1.107)
    add_path_following(mbs, items, fb.PaperPath(), fb.ControlGains(), speed=0.03)
    mbs.Assemble()
    ... mbs.SolveDynamic(settings) ...

Modules: :mod:`~exu_floatbeam.exudyn_model.body` (:func:`add_float_beam`, the
force composer), :mod:`~exu_floatbeam.exudyn_model.loads`
(:func:`add_path_following` and the variants' adapters),
:mod:`~exu_floatbeam.exudyn_model.symbolic` (C++-side head loads),
:mod:`~exu_floatbeam.exudyn_model.solver` (settings, :func:`integrate`, the
step budget), :mod:`~exu_floatbeam.exudyn_model.run` (:func:`build_system`,
:func:`simulate`).
"""

import numpy as np

from .body import FloatBeamItems, ForceComposer, add_float_beam, add_floating_body
from .body_forces import GravityItems, add_gravity, add_plane_friction, set_modal_damping
from .body_loads import LOAD_ADAPTERS, add_body_load
from .contact import ContactItems, add_contact, add_substrate_contact
from .loads import PathFollowingItems, add_path_following
from .run import ExudynSystem, build_system, simulate
from .solver import ExudynOptions, integrate, simulation_settings

__all__ = ["add_float_beam", "add_floating_body", "add_path_following", "add_body_load", "build_system", "simulate",
           "integrate", "simulation_settings", "FloatBeamItems", "PathFollowingItems", "ExudynSystem", "ExudynOptions",
           "ForceComposer", "add_substrate_contact", "add_contact", "ContactItems", "add_gravity", "GravityItems",
           "add_plane_friction", "set_modal_damping"]


def _register_adapters() -> None:
    """Register the Exudyn adapters of the environment loads in ``body_loads.LOAD_ADAPTERS``."""
    from ..model.loads.body_forces import Gravity, ModalDamping, PlaneFriction
    from ..model.loads.contact import SubstrateContact
    from .body_forces import add_plane_friction_load

    LOAD_ADAPTERS[Gravity] = lambda mbs, items, load: add_gravity(mbs, items, float(np.linalg.norm(load.vector)),
                                                                  load.vector if load.vector.any() else (0.0, -1.0))
    LOAD_ADAPTERS[SubstrateContact] = lambda mbs, items, load: add_contact(mbs, items, load.substrate, load.contact)
    LOAD_ADAPTERS[ModalDamping] = lambda mbs, items, load: set_modal_damping(mbs, items, load.ratio)
    LOAD_ADAPTERS[PlaneFriction] = add_plane_friction_load


_register_adapters()
