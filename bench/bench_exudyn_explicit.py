"""The frame head's explicit route in Exudyn: what a Python call per stage costs, and the held route against it.

It prints, with the machine's load (``os.getloadavg``) at the start and the end:

1. the per-stage floor: the bare FFRF body (paper scenario, n = 2, no feedback, t in [0, 30]) on RK67 at the fixed
   step 0.01, with and without one no-op Python contribution to the object's ``forceUserFunction`` (called at every
   stage), CPU seconds, the least of ``--repeat`` interleaved runs, and their ratio -- the overhead a per-stage
   Python law adds before it does any work;
2. for each frame-head variant of ``bench_exudyn_variants.py`` (the large start, n = 2, t in [0, 10]; the small
   start, t in [0, 100] with ``--long``): the engine's default (DOPRI5) and the held route
   (``solver="GeneralizedAlpha"``, h = 0.01, 0.005, 0.0025), CPU seconds (least of ``--repeat``), each one's
   difference to the standalone engine at rtol 1e-10 (head, angle, the modal coordinates' largest absolute
   difference, and the largest relative to each coordinate's peak), and the standalone engine's default's own
   difference to that reference (the level the Exudyn default keeps);
3. with ``--paper-fixed`` only: the paper run's (n = 1, t in [0, 500]) linearized closed loop at t = 100 and 400
   (its fastest eigenvalues) and the largest step at which DOPRI5, RK44 and ODE23 are stable on it, DOPRI5's
   accepted and rejected steps; then the run on DOPRI5 (the default), on ODE23 at tolerances 1e-8, 1e-9 and
   1e-10 (and at 1e-9 with max_step 0.03, 0.025, 0.02) and on fixed-step RK44 at h = 0.05, 0.04, 0.03, 0.02 (the
   paper scene's C++-side forms, no step control), CPU
   seconds (least of ``--repeat``), each one's difference to the standalone engine at rtol 1e-12 (head, angle,
   the modal coordinates' largest absolute difference, also relative to their largest peak);
4. with ``--richardson`` only: the frame head with plane friction (large start, n = 2, t in [0, 10]) on
   ``solver="GeneralizedAlpha"`` at rtol 1e-8 and 1e-9: Richardson's runs, its estimate and whether it says met,
   against the largest difference (head, angle, modal) to the standalone engine at rtol 1e-11.

    python bench/bench_exudyn_explicit.py [--repeat 3] [--long] [--paper-fixed] [--richardson]
"""

from __future__ import annotations

import argparse
import os
import time

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import math  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from bench_exudyn_variants import VARIANTS, load_text, scenario  # noqa: E402

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.errors import SolverError  # noqa: E402
from exu_floatbeam.exudyn_model import build_system  # noqa: E402
from exu_floatbeam.exudyn_model.options import DEFAULT_TOLERANCE  # noqa: E402
from exu_floatbeam.exudyn_model.run import _solution  # noqa: E402
from exu_floatbeam.exudyn_model.solver import _settings, integrate_trusted  # noqa: E402
from exu_floatbeam.exudyn_model.user_functions import chain_post_step  # noqa: E402
from exu_floatbeam.galerkin.engine import GalerkinModel  # noqa: E402

STEP = 0.01
# the default (DOPRI5) and the held route at three steps
ROUTES = (("DOPRI5", dict(solver="DOPRI5")),) + tuple(
    (f"held h = {h:g}", dict(solver="GeneralizedAlpha", implicit_step=h)) for h in (0.01, 0.005, 0.0025))


def per_stage_floor(repeat: int) -> None:
    sc = scenario({}, 2, 30.0)
    calls = [0]

    def no_op_law(t, q, q_t, out):
        calls[0] += 1

    def run(no_op: bool) -> float:
        system = build_system(sc, solver="DOPRI5", path_following=False)
        if no_op:
            system.items.forces.add("no-op", no_op_law)
            system.mbs.Assemble()
        calls[0] = 0
        start = time.process_time()
        system.mbs.SolveDynamic(_settings(sc.t_end, 0.0, STEP, "RK67"))
        return time.process_time() - start

    times = {False: [], True: []}
    for _ in range(repeat + 1):          # the first round warms up
        for no_op in times:
            times[no_op].append(run(no_op))
    bare, no_op = min(times[False][1:]), min(times[True][1:])
    stages = calls[0]
    print(f"per-stage floor (RK67, h = {STEP:g}, {int(round(sc.t_end / STEP))} steps, {stages} stages): bare body "
          f"{bare:.4f} s CPU, with a no-op Python contribution per stage {no_op:.4f} s: ratio {no_op / bare:.2f}, "
          f"{(no_op - bare) / stages * 1e6:.2f} us a stage of {bare / stages * 1e6:.2f}", flush=True)


def least_cpu(function, repeat: int):
    best, result = float("inf"), None
    for _ in range(repeat):
        start = time.process_time()
        result = function()
        best = min(best, time.process_time() - start)
    return result, best


def frame_head_routes(repeat: int, long: bool) -> None:
    names = [name for name in VARIANTS if name.startswith(("paper", "frame"))]
    for name in names:
        sc = scenario(VARIANTS[name], 2, 100.0 if long else 10.0)
        if long:
            sc = sc.replace(initial_head_offset=(0.0, 0.02), initial_angle_offset=0.03)
        reference = fb.simulate(sc.replace(rtol=1e-10, atol=1e-12))
        level = fb.agreement(reference, fb.simulate(sc))
        parts = []
        for label, kwargs in ROUTES:
            solution, cpu = least_cpu(lambda sc=sc, kwargs=kwargs: fb.simulate(sc, "exudyn", **kwargs), repeat)
            off = fb.agreement(reference, solution)
            parts.append(f"{label} {cpu:.3f} s CPU, off {off.head:.1e} / {off.theta:.1e} / modal "
                         f"{off.modal_absolute:.1e} ({off.modal:.1e} of its peak)")
        print(f"{name} ({'small start, t in [0, 100]' if long else 'large start, t in [0, 10]'}): "
              + "; ".join(parts) + f"; the standalone default off {level.head:.1e} / {level.theta:.1e}", flush=True)


# the stability polynomials R(z) of the propagating solutions (DOPRI5: its sixth-degree term 1/600; ODE23, the
# Bogacki-Shampine pair: its third-order solution)
STABILITY = {"DOPRI5": [1.0, 1.0, 1 / 2, 1 / 6, 1 / 24, 1 / 120, 1 / 600], "RK44": [1.0, 1.0, 1 / 2, 1 / 6, 1 / 24],
             "ODE23": [1.0, 1.0, 1 / 2, 1 / 6]}


def largest_stable_step(coefficients, eigenvalues) -> float:
    """The first step on a grid of 1e-5 at which ``|R(h lambda)| > 1`` for one of ``eigenvalues`` (their real
    parts clipped at 0: the finite differences leave ~1e-8 on the undamped modes)."""
    lam = np.minimum(eigenvalues.real, 0.0) + 1j * eigenvalues.imag
    for h in np.arange(1e-5, 0.5, 1e-5):
        if np.abs(np.polyval(coefficients[::-1], h * lam)).max() > 1.0 + 1e-12:
            return float(h)
    return math.inf


def stability_bounds(sc) -> None:
    """The paper run's linearized closed loop (the standalone model's compiled Jacobian at its states at
    t = 100 and 400) and each explicit method's largest stable step on it; DOPRI5's accepted and rejected steps."""
    model, solution = GalerkinModel(sc), fb.simulate(sc)
    for t in (100.0, 400.0):
        y = np.concatenate([solution.state_at(t), solution.velocity[int(round(t / sc.output_step))]])
        eigenvalues = np.linalg.eigvals(model.jacobian(t, y))
        fastest = sorted(eigenvalues, key=abs)[-3:]
        bounds = ", ".join(f"{name} {largest_stable_step(c, eigenvalues):.4f}" for name, c in STABILITY.items())
        print(f"paper run, the closed loop at t = {t:g}: fastest eigenvalues "
              + ", ".join(f"{z.real:.2f}{z.imag:+.2f}i" for z in fastest) + f"; largest stable step: {bounds}",
              flush=True)
    system, steps = build_system(sc), [0]
    chain_post_step(system.mbs, lambda mbs, t: steps.__setitem__(0, steps[0] + 1) or True)
    integrate_trusted(system.mbs, system.items, sc.output_times(), DEFAULT_TOLERANCE, 0.05, "DOPRI5", 10 ** 6,
                      breakpoints=sc.breakpoint_times(), watch=system.following.watchers)
    rejected = system.mbs.sys["dynamicSolver"].it.rejectedAutomaticStepSizeSteps
    print(f"paper run, DOPRI5 (default): {steps[0]} steps accepted (mean {sc.t_end / steps[0]:.4f}), {rejected} "
          f"rejected", flush=True)


def paper_fixed_steps(repeat: int) -> None:
    sc = fb.paper_scenario(deformation="dynamic")
    stability_bounds(sc)
    reference = fb.simulate(sc.replace(rtol=1e-12, atol=1e-14))
    peak = float(np.abs(reference.modal).max())

    def fixed(step: float):
        system = build_system(sc, solver="DOPRI5")       # its C++-side forms, integrated by RK44 instead
        states = integrate_trusted(system.mbs, system.items, sc.output_times(), 0.0, step, "RK44", 10 ** 6,
                                   breakpoints=sc.breakpoint_times(), watch=system.following.watchers)
        return _solution(sc, system, "RK44", states, 0.0, {})

    runs = [("DOPRI5 (default)", lambda: fb.simulate(sc, "exudyn"))]
    runs += [(f"ODE23 at {tol:g}", lambda tol=tol: fb.simulate(sc, "exudyn", solver="ODE23", tolerance=tol))
             for tol in (1e-8, 1e-9, 1e-10)]
    runs += [(f"ODE23 at 1e-9, max_step {h:g}", lambda h=h: fb.simulate(sc, "exudyn", solver="ODE23", tolerance=1e-9,
                                                                       max_step=h)) for h in (0.03, 0.025, 0.02)]
    runs += [(f"RK44 h = {h:g}", lambda h=h: fixed(h)) for h in (0.05, 0.04, 0.03, 0.02)]
    for label, run in runs:
        try:
            solution, cpu = least_cpu(run, repeat)
        except SolverError as err:
            print(f"paper run, {label}: failed ({str(err).splitlines()[0][:100]})", flush=True)
            continue
        off = fb.agreement(reference, solution)
        print(f"paper run, {label}: {cpu:.3f} s CPU, off {off.head:.1e} / {off.theta:.1e} / modal "
              f"{off.modal_absolute:.1e} ({off.modal_absolute / peak:.1e} of the largest peak)", flush=True)


def richardson_estimates() -> None:
    sc = scenario(VARIANTS["frame/modal, plane friction"], 2, 10.0)
    reference = fb.simulate(sc.replace(rtol=1e-11, atol=1e-13))
    for rtol in (1e-8, 1e-9):
        solution = fb.simulate(sc.replace(rtol=rtol, atol=1e-2 * rtol), "exudyn", solver="GeneralizedAlpha")
        d, off = solution.info.details, fb.agreement(reference, solution)
        print(f"frame friction, rtol {rtol:g} (accuracy {d['accuracy_requested']:.0e}): {len(d['implicit_runs'])} "
              f"runs down to h = {d['implicit_runs'][-1]:.2g}, estimate {d['accuracy_estimate']:.1e} "
              f"({'met' if d['accuracy_met'] else 'NOT met'}); off head {off.head:.1e}, angle {off.theta:.1e}, "
              f"modal {off.modal_absolute:.1e}", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (the least counts)")
    parser.add_argument("--long", action="store_true", help="the small start, t in [0, 100]")
    parser.add_argument("--paper-fixed", action="store_true", help="only the paper run on fixed-step RK44")
    parser.add_argument("--richardson", action="store_true", help="only the friction run's Richardson estimates")
    args = parser.parse_args(argv)
    print(load_text(), flush=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if args.richardson:
            richardson_estimates()
        elif args.paper_fixed:
            paper_fixed_steps(args.repeat)
        else:
            per_stage_floor(args.repeat)
            frame_head_routes(args.repeat, args.long)
    print(load_text(), flush=True)


if __name__ == "__main__":
    main()
