"""Issue 22's headline figures: the accurate model's case in Exudyn, the default implicit step, the paper run.

1. The case of ``bench/bench_vs_pyelastica.py`` (section head, nodal springs, start 0.02 off the path and
   0.03 rad turned, t in [0, 30]) with krylov/exact_strain n = 4: wall time of ``fb.simulate(sc, "exudyn")`` at
   the engine's defaults and of ``fb.simulate(sc)`` (standalone), and their errors against the 128-element
   geometrically exact reference (max over the outputs of the tail/middle/head position difference; cached as
   in ``bench_vs_pyelastica.py``).
2. The default implicit step's table: Exudyn at the fixed steps ``--steps`` (``implicit_step=h``), wall, error
   against the reference and against the standalone engine at rtol 1e-10 -- the default is the largest step
   whose error against the reference stays at the standalone engine's.
3. The paper run (``paper_scenario(deformation="dynamic")``, n = 1, t in [0, 500]) in both engines, and what
   ``exu-floatbeam paper --engine both`` runs (both engines at rtol 1e-10, atol 1e-12, Exudyn's shape feedback
   held to 1e-9; ``cli._paper_runs``) against the two engines alone at their defaults.

Every timing is warm (a short run compiles first) and the least of ``--repeat`` runs; the machine's load is
printed first and last.

    python bench/bench_exudyn_case.py [--repeat 3] [--steps 0.02,0.01,0.005,0.0025] [--skip-steps] [--skip-paper]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import numpy as np  # noqa: E402

import exu_floatbeam as fb  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_vs_pyelastica import POINTS, case, default_cache_dir, max_error, reference  # noqa: E402

T_END = 30.0
ACCURATE = dict(basis="krylov", elastic="exact_strain", n_modes=4)


def load_text() -> str:
    one, five, _ = os.getloadavg()
    return f"machine load {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


CPU: dict = {}     # the least CPU seconds (time.process_time) of the last timed() call, by its label


def timed(function, repeat: int, label: str = "last"):
    best, best_cpu, result = float("inf"), float("inf"), None
    for _ in range(repeat):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = function()
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
    CPU[label] = best_cpu
    return result, best


def points(sol, ref) -> np.ndarray:
    return np.stack([sol.centerline(t, POINTS) for t in ref.t])


def headline(args, ref) -> None:
    sc = case(T_END, **ACCURATE)
    fb.simulate(sc.replace(t_end=1.0))                      # compile the kernels of this variant
    fb.simulate(sc.replace(t_end=1.0), "exudyn")
    exudyn, t_exudyn = timed(lambda: fb.simulate(sc, "exudyn"), args.repeat, "exudyn")
    standalone, t_standalone = timed(lambda: fb.simulate(sc), args.repeat, "standalone")
    d = exudyn.info.details
    print(f"case (section/nodal, krylov/exact_strain n = 4, start (0, 0.02)/0.03, t in [0, {T_END:g}]):")
    print(f"  Exudyn default ({exudyn.info.method}, step {d.get('implicit_step')}, loads {d.get('loads')}): "
          f"{t_exudyn:.2f} s (CPU {CPU['exudyn']:.2f} s; Python {d.get('hold_python_seconds', 0.0):.2f} s, Newton "
          f"{d.get('newton_iterations')} iterations), error {max_error(points(exudyn, ref), ref):.1e} vs the "
          f"{ref.n_elements}-element "
          f"exact beam")
    print(f"  standalone default ({standalone.info.method}, rtol {standalone.info.rtol:g}): {t_standalone:.2f} s "
          f"(CPU {CPU['standalone']:.2f} s), "
          f"error {max_error(points(standalone, ref), ref):.1e}; ratio Exudyn / standalone "
          f"{t_exudyn / t_standalone:.1f}", flush=True)
    if args.skip_steps:
        return
    tight = fb.simulate(sc.replace(rtol=1e-10, atol=1e-12))
    tight_points = points(tight, ref)
    print(f"  standalone rtol 1e-10: error {max_error(tight_points, ref):.1e} vs the exact beam")
    print("  | implicit step | Exudyn wall (CPU) | vs exact beam | vs standalone rtol 1e-10 |")
    print("  |---|---|---|---|")
    for h in args.steps:
        sol, wall = timed(lambda h=h: fb.simulate(sc, "exudyn", implicit_step=h), args.repeat)
        p = points(sol, ref)
        print(f"  | {h:g} | {wall:.2f} s ({CPU['last']:.2f} s) | {max_error(p, ref):.1e} | "
              f"{float(np.linalg.norm(p - tight_points, axis=2).max()):.1e} |", flush=True)


def paper(args) -> None:
    from exu_floatbeam.cli import CROSS_CHECK_HOLD_TOLERANCE
    from exu_floatbeam.galerkin.warm_up import warm_up

    sc = fb.paper_scenario(deformation="dynamic", n_modes=1)
    warm_up([sc.replace(t_end=1.0)])
    fb.simulate(sc.replace(t_end=1.0), "exudyn")
    _, t_exudyn = timed(lambda: fb.simulate(sc, "exudyn"), args.repeat, "exudyn")
    _, t_standalone = timed(lambda: fb.simulate(sc), args.repeat, "standalone")
    print(f"paper run n = 1, t in [0, {sc.t_end:g}]: Exudyn {t_exudyn:.2f} s (CPU {CPU['exudyn']:.2f} s), "
          f"standalone {t_standalone:.2f} s (CPU {CPU['standalone']:.2f} s)")
    tight = sc.replace(rtol=1e-10, atol=1e-12)             # what --engine both runs (cli._paper_runs)
    a, t_a = timed(lambda: fb.simulate(tight), args.repeat, "a")
    b, t_b = timed(lambda: fb.simulate(tight, "exudyn", hold_tolerance=CROSS_CHECK_HOLD_TOLERANCE), args.repeat, "b")
    agree = fb.agreement(a, b)
    print(f"  --engine both's runs: standalone {t_a:.2f} s + Exudyn {t_b:.2f} s = {t_a + t_b:.2f} s, against "
          f"{t_standalone + t_exudyn:.2f} s for the two engines alone at their defaults "
          f"({(t_a + t_b) / (t_standalone + t_exudyn):.1f}x; CPU {CPU['a'] + CPU['b']:.2f} s against "
          f"{CPU['standalone'] + CPU['exudyn']:.2f} s); agreement head {agree.head:.1e}, theta "
          f"{agree.theta:.1e}", flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing (the least counts)")
    parser.add_argument("--steps", default="0.02,0.01,0.005,0.0025", help="implicit steps of the step table")
    parser.add_argument("--skip-steps", action="store_true", help="no step table")
    parser.add_argument("--skip-paper", action="store_true", help="no paper run")
    parser.add_argument("--cache-dir", type=Path, default=None, help="reference cache (bench_vs_pyelastica's)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")
    args.steps = [float(s) for s in args.steps.split(",")]
    print(load_text(), flush=True)
    cache = args.cache_dir or default_cache_dir()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        headline(args, reference(case(T_END), 128, cache))
        if not args.skip_paper:
            paper(args)
    print(load_text(), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
