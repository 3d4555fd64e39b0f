"""Cost of the feedback user functions in the Exudyn model (paper scenario, n = 1, t in [0, 500]).

In one run it measures:
  1. the paper scenario with the Exudyn engine (tolerance = scenario rtol) for each combination of the
     levers: head loads as Python or symbolic (C++) user functions, the closest substrate points exact at
     every stage or once per step, and the DOPRI5 or ODE23 solver; each with its time and its difference
     to a tight standalone reference (rtol 1e-10);
  2. the same Exudyn model and solver settings without user-function loads (a fixed-step RK67 run of both,
     so that both take the same steps), giving overhead_ratio = with loads / without;
  3. the standalone solver on the same scenario (dynamic, default settings).
It prints the times, differences and ratios, and last a line ``overhead_ratio=<x>`` (the engine's default
configuration: symbolic head loads, the modal feedback's closest points once per step; the lines before it give
the other configurations, and the head loads alone).

    python bench/bench_exudyn.py [--n 1] [--step 0.02]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import exu_floatbeam as fb
from exu_floatbeam.analysis import agreement
from exu_floatbeam.exudyn_model import build_system, simulate, simulation_settings

# (closest_points, head_loads, solver); DEFAULT is what exudyn_model.simulate does for the paper scenario
DEFAULT = ("step", "auto", "DOPRI5")
ENGINE_CONFIGS = (("stage", "python", "DOPRI5"), ("stage", "auto", "DOPRI5"), DEFAULT,
                  ("stage", "auto", "ODE23"), ("step", "auto", "ODE23"))
# (closest_points, head_loads, shape feedback on); the last is the engine default
RATIO_CONFIGS = (("stage", "python", True), ("stage", "auto", True), ("stage", "auto", False), ("step", "auto", True))


def fixed_step_run(scenario, step: float, loads: bool, closest_points: str = "stage", head_loads: str = "auto",
                   shape: bool = True) -> float:
    if not shape:
        scenario = scenario.replace(gains=dataclasses.replace(scenario.gains, shape_gain=0.0))
    system = build_system(scenario, path_following=loads, closest_points=closest_points, head_loads=head_loads)
    settings = simulation_settings(scenario.t_end, max_step=step, solver="RK67")
    start = time.perf_counter()
    system.mbs.SolveDynamic(settings)
    return time.perf_counter() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n", type=int, default=1)
    parser.add_argument("--step", type=float, default=0.02, help="fixed RK67 step of the overhead comparison")
    args = parser.parse_args(argv)
    print(f"machine load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores", flush=True)
    sc = fb.paper_scenario(deformation="dynamic", n_modes=args.n)

    start = time.perf_counter()
    fb.simulate(sc, "galerkin")
    t_galerkin = time.perf_counter() - start
    reference = fb.simulate(dataclasses.replace(sc, rtol=1e-10, atol=1e-12), "galerkin")
    print(f"standalone solver, paper scenario n = {args.n}, default settings: {t_galerkin:.2f} s", flush=True)

    for cp, hl, solver in ENGINE_CONFIGS:
        start = time.perf_counter()
        sol = simulate(sc, closest_points=cp, head_loads=hl, solver=solver)
        took = time.perf_counter() - start
        agree = agreement(reference, sol)
        label = " (the engine's default)" if (cp, hl, solver) == DEFAULT else ""
        print(f"Exudyn engine{label}, {solver} tol {sc.rtol:g}, {sol.info.details['head_loads']} head loads, closest points per "
              f"{cp}: {took:.2f} s (goal < 5 s: {'met' if took < 5 else 'NOT met'}; {took / t_galerkin:.2f} x the "
              f"standalone solver); vs reference: head {agree.head:.1e}, theta {agree.theta:.1e}, "
              f"modal {agree.modal_absolute:.1e} absolute", flush=True)

    without = fixed_step_run(sc, args.step, loads=False)
    ratios = {}
    for cp, hl, shape in RATIO_CONFIGS:
        with_loads = fixed_step_run(sc, args.step, loads=True, closest_points=cp, head_loads=hl, shape=shape)
        ratios[cp, hl, shape] = with_loads / without
        what = f"closest points per {cp}" if shape else "head loads only (shape gain 0)"
        print(f"fixed-step RK67 h = {args.step:g}, {hl} head loads, {what}: with feedback user "
              f"functions {with_loads:.2f} s, without {without:.2f} s, ratio {ratios[cp, hl, shape]:.2f}", flush=True)
    print(f"overhead_ratio_python_head_loads={ratios['stage', 'python', True]:.2f}")
    print(f"overhead_ratio_closest_per_stage={ratios['stage', 'auto', True]:.2f}")
    print(f"overhead_ratio_head_loads_only={ratios['stage', 'auto', False]:.2f}")
    print(f"overhead_ratio={ratios['step', 'auto', True]:.2f}")

if __name__ == "__main__":
    main()
