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

from .body import FloatBeamItems, ForceComposer, add_float_beam
from .body_loads import add_body_load
from .loads import PathFollowingItems, add_path_following
from .run import ExudynSystem, build_system, simulate
from .solver import ExudynOptions, integrate, simulation_settings

__all__ = ["add_float_beam", "add_path_following", "add_body_load", "build_system", "simulate", "integrate",
           "simulation_settings", "FloatBeamItems", "PathFollowingItems", "ExudynSystem", "ExudynOptions",
           "ForceComposer"]
