"""The standalone solver on the paper scenario (t in [0, 500]): compiled defaults against the numpy backend.

Prints, in one run:

* the first run after installing (numba compiles the kernels into a fresh cache, in a subprocess) and the
  first run of a process with the cache warm (loading the kernels);
* for quasi-static n = 1 and dynamic n = 1, 4: the median wall time of the defaults (``backend="auto"``,
  i.e. compiled) and of ``backend="numpy"`` (the reference implementation, the solver before the compiled
  path), their ratio, and the right-hand sides each took;
* the accuracy of the defaults: the largest difference of the tracking errors, and of the modal coordinates
  as a fraction of their peak, to a run at rtol 1e-12, atol 1e-14 (compiled; the kernels agree with numpy to
  1e-12, tests/unit/test_compiled.py);
* the stiff section head feedback (n = 1, dynamic): Radau with the compiled right-hand side and Jacobian
  against the numpy backend's Radau;
* the machine's load (``os.getloadavg``) before and after: with other jobs on the two cores the absolute
  times grow, the ratios much less.

Goals: dynamic n = 4 <= 1 s, n = 1 <= 0.3 s, quasi-static n = 1 <= 0.1 s at the defaults.

    python bench/bench_galerkin.py [--repeat 3] [--numpy-repeat 1] [--no-numpy]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from exu_floatbeam import paper_scenario, simulate

CASES = (("quasi_static", 1, 0.1), ("dynamic", 1, 0.3), ("dynamic", 4, 1.0))
FIRST_RUN = ("import time; t0 = time.perf_counter(); import exu_floatbeam as fb; "
             "fb.simulate(fb.paper_scenario(n_modes=1, deformation='dynamic', t_end=5.0)); "
             "fb.simulate(fb.paper_scenario(n_modes=1, t_end=5.0)); "
             "fb.simulate(fb.paper_scenario(n_modes=1, deformation='dynamic', head_feedback='section', t_end=1.0)); "
             "print(time.perf_counter() - t0)")


def load() -> str:
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


def first_runs() -> None:
    """The first run after installing (fresh numba cache) and the first with the cache warm, in subprocesses."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        took = [float(subprocess.run([sys.executable, "-c", FIRST_RUN], env=env, check=True, capture_output=True,
                                     text=True).stdout.split()[-1]) for _ in range(2)]
    print(f"first run after installing (import, compile the kernels, three short runs): {took[0]:.1f} s; "
          f"the same with the kernels cached: {took[1]:.2f} s", flush=True)


def timed(scenario, repeat, **options):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        sol = simulate(scenario, **options)
        times.append(time.perf_counter() - start)
    return statistics.median(times), sol


def accuracy(sol, scenario) -> str:
    ref = simulate(scenario.replace(rtol=1e-12, atol=1e-14))
    tracking = np.abs(sol.tracking_error - ref.tracking_error).max()
    modal = np.abs(sol.modal - ref.modal).max() / np.abs(ref.modal).max()
    return f"off rtol 1e-12: tracking {tracking:.1e}, modal {modal:.1e} of peak"


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="runs of the defaults (median)")
    parser.add_argument("--numpy-repeat", type=int, default=1, help="runs of the numpy backend (median)")
    parser.add_argument("--no-numpy", action="store_true", help="skip the numpy backend (and the ratios)")
    args = parser.parse_args(argv)
    print(load(), flush=True)
    first_runs()
    simulate(paper_scenario(n_modes=1, deformation="dynamic", t_end=5.0))      # kernels loaded in this process
    for mode, n, goal in CASES:
        sc = paper_scenario(deformation=mode, n_modes=n)
        fast, sol = timed(sc, args.repeat)
        line = (f"{mode:12s} n = {n}: defaults {fast:6.3f} s ({sol.info.method}, {sol.info.details['n_rhs']} rhs, "
                f"goal <= {goal:g} s: {'met' if fast <= goal else 'NOT met'}); {accuracy(sol, sc)}")
        if not args.no_numpy:
            slow, ref = timed(sc, args.numpy_repeat, backend="numpy")
            line += (f"; numpy backend {slow:6.2f} s ({ref.info.method}, {ref.info.details['n_rhs']} rhs): "
                     f"{slow / fast:.0f}x")
        print(line, flush=True)
    sc = paper_scenario(deformation="dynamic", n_modes=1, head_feedback="section")
    fast, sol = timed(sc, 1)
    line = (f"section head, dynamic n = 1: Radau, compiled rhs and Jacobian {fast:.2f} s "
            f"({sol.info.details['n_rhs']} rhs)")
    if not args.no_numpy:
        slow, ref = timed(sc, 1, backend="numpy")
        line += f"; numpy backend {slow:.2f} s ({ref.info.details['n_rhs']} rhs): {slow / fast:.1f}x"
    print(line, flush=True)
    print(load(), flush=True)


if __name__ == "__main__":
    main()
