"""Speed and accuracy of the Exudyn engine (paper scenario, dynamic), in one run.

It prints, with the machine's load (``os.getloadavg``) at the start and the end:

  1. the paper scenario (n = 1, t in [0, 500]) in Exudyn for each configuration -- the engine's default
     (symbolic head loads, the shape feedback on the C++ side, ``closest_points="hold"``, DOPRI5 at its default
     tolerance), the default at two other tolerances, and the exact per-stage Python shape feedback
     (``"stage"``, with symbolic and with Python head loads: today's implementation before the C++-side
     feedback) -- each with its wall and CPU time and its difference to a tight standalone reference
     (rtol 1e-10, atol 1e-12);
  2. the overhead ratio: the same Exudyn model and solver with the feedback and without any user-function
     loads, a fixed-step RK67 run of both (so both take the same steps), CPU time, the least of five
     interleaved runs each:
     for today's implementation (n = 1) and for the engine's default at n = 4 and, last, at n = 1;
  3. the physical variant (section head feedback, nodal shape feedback) against frame/modal on the scenario of
     the speed check: n = 1, head 0.2 off the path, 0.3 rad turned, t in [0, 100], with their differences to
     standalone references (DOP853 and Radau, rtol 1e-10), interleaved runs, the least wall and CPU time of
     each, and the n = 3 section/nodal run.

The last line is ``overhead_ratio=<x>``: the engine default's, n = 1.

    python bench/bench_exudyn.py [--step 0.02] [--repeat 5] [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

# single-threaded BLAS: idle OpenBLAS threads spin after the reference runs and would be counted as CPU time
for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.analysis import agreement  # noqa: E402
from exu_floatbeam.exudyn_model import build_system, simulate, simulation_settings  # noqa: E402

TODAY = dict(closest_points="stage", head_loads="python")     # before the C++-side shape feedback
CONFIGS = (("engine default", {}), ("default, tolerance 1e-9", dict(tolerance=1e-9)),
           ("default, tolerance 1e-11", dict(tolerance=1e-11)),
           ("exact per-stage shape feedback (closest_points='stage')", dict(closest_points="stage")),
           ("today: per-stage shape feedback, Python head loads", TODAY))
OFFSET = dict(initial_head_offset=(0.0, 0.2), initial_angle_offset=0.3, t_end=100.0)


def load_text() -> str:
    one, five, _ = os.getloadavg()
    return f"machine load {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def timed(function):
    """(result, wall seconds, CPU seconds) of ``function()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def difference(reference, solution) -> str:
    agree = agreement(reference, solution)
    peak = float(np.abs(reference.modal).max())
    return (f"head {agree.head:.1e}, theta {agree.theta:.1e}, modal {agree.modal_absolute:.1e} "
            f"({agree.modal_absolute / peak:.1e} of the largest modal peak {peak:.1e})")


def reference(scenario):
    return fb.simulate(dataclasses.replace(scenario, rtol=1e-10, atol=1e-12), "galerkin")


def fixed_step_cpu(scenario, step: float, loads: bool, **options) -> float:
    """CPU time of one fixed-step RK67 run of the Exudyn model, with or without its feedback."""
    system = build_system(scenario, path_following=loads, **options)
    settings = simulation_settings(scenario.t_end, max_step=step, solver="RK67")
    start = time.process_time()
    system.mbs.SolveDynamic(settings)
    return time.process_time() - start


def overhead(n: int, step: float, repeat: int, label: str, **options) -> float:
    """With loads / without, the least of ``repeat`` interleaved runs each (both see the same machine load)."""
    sc = fb.paper_scenario(deformation="dynamic", n_modes=n)
    runs = [(fixed_step_cpu(sc, step, loads=False), fixed_step_cpu(sc, step, loads=True, **options))
            for _ in range(repeat)]
    without, with_loads = min(r[0] for r in runs), min(r[1] for r in runs)
    ratio = with_loads / without
    print(f"overhead, {label}, n = {n}: fixed-step RK67 h = {step:g}, t in [0, 500], CPU time with the feedback "
          f"{with_loads:.2f} s, without {without:.2f} s: ratio {ratio:.2f}", flush=True)
    return ratio


def paper_configurations(quick: bool) -> None:
    sc = fb.paper_scenario(deformation="dynamic", n_modes=1)
    ref, wall, _ = timed(lambda: reference(sc))
    print(f"standalone reference, paper scenario n = 1 (rtol 1e-10, atol 1e-12): {wall:.1f} s", flush=True)
    for label, options in CONFIGS[:2] if quick else CONFIGS:
        sol, wall, cpu = timed(lambda options=options: simulate(sc, **options))
        d = sol.info.details
        extra = f", {d['hold_refreshes']} refreshes" if "hold_refreshes" in d else ""
        print(f"paper scenario n = 1 in Exudyn, {label} ({sol.info.method}, tolerance {sol.info.atol:g}, "
              f"closest points {d['closest_points']}, {d['head_loads']} head loads{extra}): {wall:.2f} s "
              f"(CPU {cpu:.2f} s); vs reference: {difference(ref, sol)}", flush=True)


def physical_variant(quick: bool, repeat: int) -> None:
    variants = (("frame", "modal"), ("section", "nodal"))
    scenarios = {head: fb.paper_scenario(deformation="dynamic", n_modes=1, head_feedback=head, shape_feedback=shape,
                                         **OFFSET) for head, shape in variants}
    runs = {head: [] for head, _ in variants}
    for _ in range(repeat):          # interleaved: both see the same machine load
        for head, _ in variants:
            runs[head].append(timed(lambda head=head: simulate(scenarios[head])))
    walls, cpus = {}, {}
    for head, shape in variants:
        sol = runs[head][0][0]
        walls[head], cpus[head] = min(r[1] for r in runs[head]), min(r[2] for r in runs[head])
        vs = "" if quick else f"; vs reference: {difference(reference(scenarios[head]), sol)}"
        print(f"check scenario (n = 1, head 0.2 off, 0.3 rad, t in [0, 100]) {head}/{shape}: {walls[head]:.2f} s "
              f"(CPU {cpus[head]:.2f} s, least of {repeat}, {sol.info.method}){vs}", flush=True)
    print(f"section/nodal vs frame/modal in Exudyn: {walls['section'] / walls['frame']:.1f}x wall, "
          f"{cpus['section'] / cpus['frame']:.1f}x CPU (goal <= 5)", flush=True)
    sc3 = fb.paper_scenario(deformation="dynamic", n_modes=3, head_feedback="section", shape_feedback="nodal",
                            rtol=1e-10, **OFFSET)
    sol, wall, cpu = timed(lambda: simulate(sc3))
    print(f"n = 3 section/nodal, t in [0, 100]: runs, {wall:.2f} s (CPU {cpu:.2f} s, {sol.info.method}, step "
          f"{sol.info.details['implicit_step']:g})", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--step", type=float, default=0.02, help="fixed RK67 step of the overhead comparison")
    parser.add_argument("--repeat", type=int, default=5, help="interleaved runs per timing (the least counts)")
    parser.add_argument("--quick", action="store_true", help="skip the slow configurations and references")
    args = parser.parse_args(argv)
    print(load_text(), flush=True)
    paper_configurations(args.quick)
    physical_variant(args.quick, args.repeat)
    if not args.quick:
        overhead(1, args.step, 1, "today's implementation (per-stage shape feedback, Python head loads)", **TODAY)
    overhead(4, args.step, args.repeat, "engine default")
    ratio = overhead(1, args.step, args.repeat, "engine default")
    print(load_text(), flush=True)
    print(f"overhead_ratio={ratio:.2f}")


if __name__ == "__main__":
    main()
