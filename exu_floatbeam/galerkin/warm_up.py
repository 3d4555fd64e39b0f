"""Compile (or load) the standalone solver's numba kernels before a run, saying so when it takes a while.

The compiled right-hand sides and step loops are compiled once per machine and cached by numba on disk
(``cache=True``); a process then loads them in about a second. The first run after installing compiles them:
tens of seconds, in the middle of the run's first step and so before its first progress line. :func:`warm_up`
does that work up front and announces it (``"compiling kernels (once) ..."``) only when the disk cache does not
hold the kernels yet; the command line calls it before the paper's runs (``exu-floatbeam paper``), and
``exu-floatbeam warm-up`` (run by ``make`` after installing) compiles everything once.

Every variant the kernels cover packs into the same named-tuple types, so one compilation of each loop serves
all of them: the Radau IIA loop (quasi-static and stiff runs) and the DOP853 loop (dynamic runs on the frame
head).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..scenario import Scenario, paper_scenario


def _loop(method: str):
    from . import dop853, radau
    return dop853.advance if method == "DOP853" else radau.advance


def kernels_cached(method: str) -> bool | None:
    """Whether numba's disk cache holds the step loop of ``method`` (None: cannot tell).

    Parameters
    ----------
    method : {"DOP853", "Radau"}

    Returns
    -------
    bool or None
    """
    try:
        index = Path(_loop(method)._cache._cache_file._index_path)   # numba's cache index of the dispatcher
    except AttributeError:
        return None
    return index.is_file()


def warm_up(scenarios=None, *, announce: Callable[[str], None] | None = None) -> float:
    """Compile or load the kernels the standalone runs of ``scenarios`` use (a very short run of each).

    Parameters
    ----------
    scenarios : iterable of Scenario, optional
        Default: the paper's quasi-static run (Radau), its dynamic form (DOP853) and the spatial model's default
        scenario.
    announce : callable, optional
        ``announce(line)`` before a compilation that the disk cache cannot spare, and after it with the time it
        took; default: print to stderr.

    Returns
    -------
    float
        Seconds spent.
    """
    from .engine import COMPILED_LOOPS, GalerkinModel

    say = announce or (lambda line: print(line, file=sys.stderr, flush=True))
    default = scenarios is None
    if default:
        scenarios = (paper_scenario(t_end=1.0), paper_scenario(deformation="dynamic", t_end=1.0))
    start, told = time.perf_counter(), False
    for scenario in scenarios:
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenarios must hold Scenario objects, got {type(scenario).__name__}")
        model = GalerkinModel(scenario)
        if model.compiled is None or model.integrator not in COMPILED_LOOPS:
            continue
        if _loop(model.integrator).signatures:          # compiled or loaded in this process already
            continue
        if not told and kernels_cached(model.integrator) is False:
            say("compiling kernels (once) ...")
            told = True
        y0 = model.initial_state()
        model.integrate(y0, np.array([0.0, 1e-6]))
        if model.scenario.deformation.name == "dynamic":      # the entry points scipy's integrators call
            nc = len(y0) // 2
            model.compiled.rhs(0.0, y0)
            model.compiled.feedback_loads(0.0, y0[:nc], y0[nc:])
    if default:
        from ..spatial_scenario import spatial_scenario
        from .spatial_engine import simulate_spatial
        simulate_spatial(spatial_scenario(t_end=0.02, output_step=0.01))     # the spatial right-hand side
    spent = time.perf_counter() - start
    if told:
        say(f"compiled the kernels in {spent:.0f} s (cached: later runs load them in about a second)")
    return spent
