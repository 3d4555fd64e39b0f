"""Compile (or load) the numba kernels the Exudyn engine's runs use, before the first run needs them.

The standalone engine's step loops are compiled by :func:`exu_floatbeam.galerkin.warm_up.warm_up`; the Exudyn
engine has its own compiled entry points: the held loads' per-step kernels (implicit runs), the exact-strain law
and plane friction per stage (explicit runs) and the spatial body's feedback. Without this, the first Exudyn run
of a fresh install compiles them inside its first time step (one to three minutes on two cores). :func:`warm_up`
runs one very short scene of each kind; ``exu-floatbeam warm-up`` (run by ``make`` after installing) calls it.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

from ..kernels import hold_step
from ..model.loads.body_forces import PlaneFrictionLaw
from ..scenario import paper_scenario
from ..spatial_scenario import SpatialScenario, spatial_scenario


def _scenes():
    """The short scenes whose runs compile the Exudyn engine's kernels: (name, scenario)."""
    accurate = dict(basis="krylov", elastic="exact_strain", n_modes=2, deformation="dynamic", t_end=0.02,
                    output_step=0.01)
    friction = PlaneFrictionLaw(forward=0.1, backward=0.15, lateral=0.2)
    return (("held loads", paper_scenario(head_feedback="section", shape_feedback="nodal", plane_friction=friction,
                                          **accurate)),
            ("per-stage loads", paper_scenario(plane_friction=friction, **accurate)),
            ("spatial body", spatial_scenario(t_end=0.02, output_step=0.01)))


def kernels_cached() -> bool | None:
    """Whether numba's disk cache holds the held loads' step kernel (None: cannot tell).

    Returns
    -------
    bool or None
    """
    try:
        index = Path(hold_step.post_newton_step._cache._cache_file._index_path)
    except AttributeError:
        return None
    return index.is_file()


def warm_up(*, announce: Callable[[str], None] | None = None) -> float:
    """Compile or load the Exudyn engine's kernels (a very short run of each kind of scene).

    Parameters
    ----------
    announce : callable, optional
        ``announce(line)`` before a compilation that the disk cache cannot spare, and after it with the time it
        took; default: print to stderr.

    Returns
    -------
    float
        Seconds spent.
    """
    from .run import simulate
    from .spatial_run import simulate_spatial

    say = announce or (lambda line: print(line, file=sys.stderr, flush=True))
    start, told = time.perf_counter(), False
    if kernels_cached() is False:
        say("compiling the Exudyn engine's kernels (once) ...")
        told = True
    for _, scenario in _scenes():
        (simulate_spatial if isinstance(scenario, SpatialScenario) else simulate)(scenario)
    spent = time.perf_counter() - start
    if told:
        say(f"compiled the Exudyn engine's kernels in {spent:.0f} s")
    return spent
