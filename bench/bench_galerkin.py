"""Wall time of the paper scenario (t in [0, 500]) with the standalone solver.

Prints the median of several runs for quasi-static n = 1 and dynamic n = 1, 4.
Goals on the 2-core reference machine: quasi-static n = 1 < 1 s, dynamic n = 4 < 10 s.
Then, once each, dynamic n = 4 at looser tolerances than the defaults (rtol 1e-8, atol 1e-10) with their
difference to the default run: what a user trades for speed.

    python bench/bench_galerkin.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np

from exu_floatbeam import paper_scenario, simulate
from exu_floatbeam.analysis import agreement

CASES = (("quasi_static", 1, 1.0), ("dynamic", 1, None), ("dynamic", 4, 10.0))
LOOSER = ((1e-8, 1e-8), (1e-6, 1e-7))   # (rtol, atol) for dynamic n = 4


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    for mode, n, goal in CASES:
        times, evals = [], None
        for _ in range(args.repeat):
            start = time.perf_counter()
            sol = simulate(paper_scenario(deformation=mode, n_modes=n))
            times.append(time.perf_counter() - start)
            evals = sol.info.get("n_rhs")
        med = statistics.median(times)
        verdict = "" if goal is None else f"  goal < {goal:g} s: {'met' if med < goal else 'NOT met'}"
        print(f"{mode:12s} n = {n}: median {med:7.2f} s over {args.repeat} runs "
              f"(min {min(times):.2f}, max {max(times):.2f}), {evals} rhs evaluations{verdict}", flush=True)
    default = sol   # dynamic n = 4 at the default tolerances
    for rtol, atol in LOOSER:
        start = time.perf_counter()
        loose = simulate(dataclasses.replace(default.scenario, rtol=rtol, atol=atol))
        took = time.perf_counter() - start
        agree = agreement(default, loose)
        tracking = np.abs(loose.tracking_error - default.tracking_error).max()
        print(f"dynamic      n = 4 at rtol {rtol:g}, atol {atol:g}: {took:7.2f} s, {loose.info.get('n_rhs')} rhs "
              f"evaluations; vs the default run: head {agree.head:.1e}, theta {agree.theta:.1e}, tracking errors "
              f"{tracking:.1e}, modal {agree.modal_absolute:.1e} absolute", flush=True)


if __name__ == "__main__":
    main()
