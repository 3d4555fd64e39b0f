"""What the Exudyn engine's Python calls cost: the held loads' post-Newton call and the modal shape hold's refresh.

It prints, with the machine's load (``os.getloadavg``) at the start and the end:

1. for the held variants of ``bench_exudyn_variants.py`` (n = 2, the large start): microseconds per post-Newton
   call of an accepted step (``HeldLoads._post_newton``, called in a loop on a built system, each call the step
   after the last), and its parts: the compiled loads with their Jacobians (``held_loads_flat``), the three
   ``SetObjectParameter`` (stiffness, damping, force) and the two ``GetODE2Coordinates``; numba's dispatch of 28
   array arguments to a function that does nothing;
2. the paper scenario's C++-side modal hold (n = 1): microseconds per refresh, compiled
   (``kernels.shape_expansion``) and on the numpy reference (``ModalRestExpansion.at``, what a curve without a
   closed form uses);
3. the paper scene on RK67 at the fixed step 0.01 (t in [0, 30], CPU, least of ``--repeat`` interleaved runs): the
   bare body, the scene, the scene with the numpy refresh, and the scene with its post-step function removed
   (the shape hold then stops refreshing: the time of its C++ items alone);
4. the paper run (n = 1, t in [0, 500]) in Exudyn with the compiled and with the numpy refresh, alternating, CPU,
   least and median of ``2 * --repeat`` runs each, and their difference to the standalone engine at rtol 1e-10.

    python bench/bench_exudyn_calls.py [--repeat 4]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import warnings  # noqa: E402

import numpy as np  # noqa: E402
from bench_exudyn_variants import VARIANTS, load_text, scenario  # noqa: E402
from numba import njit  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.exudyn_model import build_system  # noqa: E402
from exu_floatbeam.exudyn_model import shape_hold as shape_hold_module  # noqa: E402
from exu_floatbeam.exudyn_model.solver import _settings  # noqa: E402
from exu_floatbeam.kernels.hold_step import HOLD_T, held_loads_flat  # noqa: E402

CALLS = 5000
HELD = ("section/nodal (physical)", "section/modal", "section/nodal, krylov exact_strain (accurate)",
        "conforming, section head", "section/nodal, plane friction", "section/nodal, substrate contact + gravity")


def per_call(function, calls: int = CALLS) -> float:
    """Microseconds per call of ``function()`` (after one call that warms it up)."""
    function()
    start = time.perf_counter()
    for _ in range(calls):
        function()
    return (time.perf_counter() - start) / calls * 1e6


@njit
def _nothing(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18, a19, a20, a21,
             a22, a23, a24, a25, a26, a27):
    return a0[0]


def held_call(name: str) -> str:
    """One variant's line of :func:`held_calls`."""
    system = build_system(scenario(VARIANTS[name], 2, 10.0), solver="GeneralizedAlpha", implicit_step=0.01)
    held, mbs = system.held, system.mbs
    held.step, held.interval_end = 0.01, 1e9
    ev, data = held.evaluator, mbs.systemData
    call = per_call(lambda: held._post_newton(mbs, float(held._hold[HOLD_T])))   # the step the hold is for
    zeta, zeta_dot = held._zeta.copy(), held._zeta_dot.copy()
    loads = per_call(lambda: held_loads_flat(0.1, zeta, zeta_dot, ev.ints, ev.floats, ev.target, ev.points,
                                             ev.projection, ev.force, ev.jq, ev.jv, ev.work, 31))
    sets = [per_call(lambda k=k, v=v: mbs.SetObjectParameter(held.generic, k, v))
            for k, v in (("stiffnessMatrix", held.stiffness), ("dampingMatrix", held.damping),
                         ("forceVector", held.force))]
    gets = per_call(lambda: (data.GetODE2Coordinates(), data.GetODE2Coordinates_t()))
    return (f"{name}: post-Newton call {call:.1f} us (repeats {held.corrections} of {held.calls}); loads with "
            f"Jacobians {loads:.1f} us, SetObjectParameter {sets[0]:.1f} + {sets[1]:.1f} + {sets[2]:.1f} us, "
            f"two GetODE2Coordinates {gets:.1f} us")


def held_calls() -> None:
    arrays = [np.zeros(4) for _ in range(28)]
    print(f"numba's dispatch of 28 arrays: {per_call(lambda: _nothing(*arrays)):.1f} us", flush=True)
    for name in HELD:
        print(held_call(name), flush=True)


def _paper_hold(n_modes: int = 1, t_end: float = 500.0, compiled: bool = True, path_following: bool = True):
    """The paper scene's system, its modal hold's refresh compiled or on the numpy reference."""
    real = shape_hold_module.curve_spec
    shape_hold_module.curve_spec = real if compiled else (lambda curve: None)
    try:
        return build_system(fb.paper_scenario(deformation="dynamic", n_modes=n_modes, t_end=t_end),
                            path_following=path_following)
    finally:
        shape_hold_module.curve_spec = real


def refresh_call(compiled: bool) -> float:
    """Microseconds per refresh of the paper scene's modal hold."""
    system = _paper_hold(compiled=compiled)
    hold, mbs = system.following.hold, system.mbs
    return per_call(lambda: hold.refresh(mbs, 1.0, initial=True), 2000)


def refresh_calls() -> None:
    for compiled in (True, False):
        print(f"modal hold refresh ({'compiled' if compiled else 'numpy reference'}): {refresh_call(compiled):.1f} us",
              flush=True)


def paper_scene_parts(repeat: int) -> None:
    def run(what: str) -> float:
        system = _paper_hold(t_end=30.0, compiled=what != "numpy refresh", path_following=what != "bare body")
        if what == "no post-step":
            system.mbs.SetPostStepUserFunction(0)
        start = time.process_time()
        system.mbs.SolveDynamic(_settings(30.0, 0.0, 0.01, "RK67"))
        return time.process_time() - start

    parts = ("bare body", "scene", "numpy refresh", "no post-step")
    times = {what: [] for what in parts}
    for _ in range(repeat + 1):       # the first round warms up
        for what in parts:
            times[what].append(run(what))
    print("paper scene, RK67 h = 0.01, t in [0, 30] (CPU, least): "
          + ", ".join(f"{what} {min(times[what][1:]):.4f} s" for what in parts), flush=True)


def paper_run(repeat: int) -> None:
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1)
    reference = fb.simulate(sc.replace(rtol=1e-10, atol=1e-12))
    cpu, agree = {True: [], False: []}, {}
    for _ in range(2 * repeat):
        for compiled in (True, False):
            real = shape_hold_module.curve_spec
            shape_hold_module.curve_spec = real if compiled else (lambda curve: None)
            try:
                start = time.process_time()
                solution = fb.simulate(sc, "exudyn")
                cpu[compiled].append(time.process_time() - start)
            finally:
                shape_hold_module.curve_spec = real
            agree[compiled] = fb.agreement(reference, solution)
    for compiled in (True, False):
        a = agree[compiled]
        print(f"paper run n = 1, t in [0, 500], refresh {'compiled' if compiled else 'numpy'}: CPU least "
              f"{min(cpu[compiled]):.3f} s, median {statistics.median(cpu[compiled]):.3f} s; off the standalone "
              f"engine {a.head:.1e} / {a.theta:.1e}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=4, help="runs per timing")
    args = parser.parse_args(argv)
    print(load_text(), flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        held_calls()
        refresh_calls()
        paper_scene_parts(args.repeat)
        paper_run(args.repeat)
    print(load_text(), flush=True)


if __name__ == "__main__":
    main()
