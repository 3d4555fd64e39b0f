"""Loads beyond the feedback in Exudyn (the load seam): :func:`add_body_load`."""

from __future__ import annotations

import numpy as np

from .._validate import instance
from ..model.loads.base import BodyLoad
from .body import PLANE, FloatBeamItems, check_items


class BodyLoadForce:
    """A :class:`~exu_floatbeam.model.loads.BodyLoad` as a contribution to the body's forceUserFunction.

    Parameters
    ----------
    load : BodyLoad
    """

    def __init__(self, load: BodyLoad):
        self.load = load

    def __call__(self, t, q, q_t, out) -> None:
        qa, qa_t = np.asarray(q), np.asarray(q_t)
        gen = self.load.generalized_force(t, np.concatenate([qa[list(PLANE)], qa[6:]]),
                                          np.concatenate([qa_t[list(PLANE)], qa_t[6:]]))
        out[0] += gen[0]
        out[1] += gen[1]
        out[5] += gen[2]
        out[6:] += gen[3:]


# load type -> function(mbs, items, load) adding it to Exudyn; a type without one goes through BodyLoadForce
LOAD_ADAPTERS: dict = {}


def add_body_load(mbs, items: FloatBeamItems, load: BodyLoad):
    """Add a body load to the Exudyn body: through its type's adapter, else as a forceUserFunction contribution.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    items : FloatBeamItems
    load : BodyLoad

    Returns
    -------
    object
        What the adapter returns (the :class:`BodyLoadForce` for the generic path).
    """
    check_items(mbs, items)
    instance("load", load, BodyLoad)
    adapter = LOAD_ADAPTERS.get(type(load))
    if adapter is not None:
        return adapter(mbs, items, load)
    force = BodyLoadForce(load)
    items.forces.add(load.name, force)
    return force
