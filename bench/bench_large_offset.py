"""The large start offset: the accurate reduced model's error against the exact beam, by n, with and without a
band-limited start (issue 21, goal 5).

The case: issue 21's (``head_feedback="section"``, ``shape_feedback="nodal"``, t in [0, 30], output step 0.5)
with the head started 0.2 off the paper's path and turned by 0.3 rad. Error as in ``bench/bench_vs_pyelastica.py``
(whose reference machinery this script reuses): the largest distance of the tail, middle and head axis points
to the 128-element geometrically exact reference (``validation/_lib/reference_beam.py``), over all output
times and over t >= 5 (after the start transient). The reference runs the same scenario, so a ramped start
(``Scenario(head_ramp=T)``: the head loads (10a), (10b) ramped in over T) is ramped in the reference too. Each
reference is computed once (about 2 minutes on 2 cores) and cached.

    python bench/bench_large_offset.py                          # the step start and head_ramp 0.5, 1, 2
    python bench/bench_large_offset.py --ramps 0 1 --n 4 8      # a subset
    python bench/bench_large_offset.py --rtol 1e-3 --atol 1e-5  # other tolerances (default 1e-6, 1e-8)
    python bench/bench_large_offset.py --basis krylov+tail      # another basis (BASES)
    python bench/bench_large_offset.py --check-reference        # also the 64-element mesh against the 128

Prints one markdown table: ramp, basis, n, coordinates, the error over all t (and where), over t >= 5, and the
wall time of the run (warm; the machine may be shared).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.model.attachment import Krylov

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import bench_vs_pyelastica as peer  # noqa: E402  (the reference machinery)

START = (0.2, 0.3)          # head offset along the normal, angle offset [rad]
SETTLED = 5.0               # the window after the start transient
POINT_NAMES = ("tail", "middle", "head")
BASES = {"krylov": "krylov",                                  # the package's: head load fields, order 2
         "krylov+tail": Krylov(points=(1.0, 0.0)),             # Krylov fields of loads at the head and the tail
         "krylov+tail+middle": Krylov(points=(1.0, 0.5, 0.0)),
         "krylov-order3": Krylov(order=3),
         "attachment": "attachment", "free_free": "free_free"}
"""The bases ``--basis`` names (all with ``elastic="exact_strain"``)."""


def large_case(head_ramp: float = 0.0, **changes) -> fb.Scenario:
    """The large-offset scenario (reduced-model fields default to the package's).

    Parameters
    ----------
    head_ramp : float
        The head loads' ramp time (0: the paper's step start).
    **changes
        Further Scenario fields (basis, elastic, n_modes, rtol, atol).

    Returns
    -------
    Scenario
    """
    return fb.paper_scenario(deformation="dynamic", t_end=30.0, output_step=peer.OUTPUT_STEP,
                             head_feedback="section", shape_feedback="nodal", initial_head_offset=(0.0, START[0]),
                             initial_angle_offset=START[1], head_ramp=head_ramp, **changes)


def errors(points: np.ndarray, ref) -> dict:
    """Largest distance to the reference: over all t (with where), and over t >= :data:`SETTLED`.

    Parameters
    ----------
    points : ndarray, shape (T, 3, 2)
    ref : Reference

    Returns
    -------
    dict
    """
    distance = np.linalg.norm(points - ref.points, axis=2)
    i, j = np.unravel_index(np.argmax(distance), distance.shape)
    return {"all": float(distance.max()), "t": float(ref.t[i]), "point": POINT_NAMES[j],
            "settled": float(distance[ref.t >= SETTLED].max())}


def run(ramp: float, basis: str, n: int, rtol: float, atol: float, ref) -> dict:
    """One package run against ``ref`` (warm: a short run first loads the kernels).

    Parameters
    ----------
    ramp : float
    basis : str
    n : int
    rtol, atol : float
    ref : Reference

    Returns
    -------
    dict
    """
    sc = large_case(ramp, basis=BASES[basis], elastic="exact_strain", n_modes=n, rtol=rtol, atol=atol)
    fb.simulate(sc.replace(t_end=1.0))
    start = time.perf_counter()
    sol = fb.simulate(sc)
    wall = time.perf_counter() - start
    points = np.stack([sol.centerline(t, peer.POINTS) for t in ref.t])
    return {"ramp": ramp, "basis": basis, "n": n, "coordinates": sol.body.n_coordinates, "wall": wall,
            **errors(points, ref)}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--ramps", type=float, nargs="+", default=[0.0, 0.5, 1.0, 2.0], help="head_ramp times")
    p.add_argument("--n", type=int, nargs="+", default=[4, 8, 12, 16], help="n_modes")
    p.add_argument("--basis", nargs="+", default=["krylov"], choices=sorted(BASES),
                   help="bases (with elastic='exact_strain'), see BASES")
    p.add_argument("--rtol", type=float, default=1e-6)
    p.add_argument("--atol", type=float, default=1e-8)
    p.add_argument("--cache-dir", type=Path, default=None, help="reference cache (default: the user cache)")
    p.add_argument("--check-reference", action="store_true",
                   help="also print the 64-element mesh's distance to the 128-element reference per ramp")
    args = p.parse_args(argv)
    if any(r < 0.0 for r in args.ramps):
        p.error(f"--ramps must be >= 0, got {args.ramps}")
    cache = args.cache_dir or peer.default_cache_dir()
    print("| head_ramp | model | coordinates | error, all t | where | t >= 5 | wall |")
    print("|---|---|---|---|---|---|---|")
    for ramp in args.ramps:
        ref = peer.reference(large_case(ramp), 128, cache)
        if args.check_reference:
            e = errors(peer.reference(large_case(ramp), 64, cache).points, ref)
            print(f"| {ramp:g} | the 64-element reference | | {e['all']:.2e} | t = {e['t']:g}, {e['point']} | "
                  f"{e['settled']:.2e} | |", flush=True)
        for basis in args.basis:
            for n in args.n:
                r = run(ramp, basis, n, args.rtol, args.atol, ref)
                print(f"| {ramp:g} | {basis}/exact_strain n = {n} | {r['coordinates']} | {r['all']:.2e} | "
                      f"t = {r['t']:g}, {r['point']} | {r['settled']:.2e} | {r['wall']:.1f} s |", flush=True)
    print(f"(rtol {args.rtol:g}, atol {args.atol:g}; the 128-element geometrically exact reference)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
