"""What the standalone solver's accuracy choices buy: quadrature sizes, default tolerances, and their cost.

Three parts (all by default; one with its flag):

``--quadrature``
    The station count and the exact-strain quadrature against much finer rules, per basis and n: the largest
    difference of the inertia invariants (M_ff, G, h0, Sbar) to 300 stations, relative to the largest |M_ff|,
    and of the exact-strain forces at 3 % strains to 400 Gauss points, relative to the largest force. The
    defaults (``Basis.default_station_count``, :func:`exu_floatbeam.model.elastic.strain_points`) are the
    fewest that reach the round-off of the fields' evaluation.
``--tolerances``
    The peer benchmark's case (bench/bench_vs_pyelastica.py: section head, nodal springs, start (0, 0.02) and
    0.03 rad, t in [0, 30]) on krylov/exact_strain at n = 2, 4, 8, 12: the model error (a rtol 1e-10 run
    against the 128-element geometrically exact reference), and for each tolerance pair the integration error
    (the run against that tight run, same metric: tail, middle and head positions), the tracking errors'
    distance to the tight run, steps and right-hand sides. Then the paper's runs (t in [0, 500]) at the
    defaults against rtol 1e-12: quasi-static n = 1 and dynamic n = 4 (DOP853), tracking errors and modal
    coordinates (of their peak).
``--cost``
    One right-hand side and one Radau LU pair inside compiled loops (n = 4 and 8), and the issue case's
    warm ``simulate`` at the defaults, interleaved repeats, minimum.

    python bench/bench_accuracy.py [--quadrature] [--tolerances] [--cost]      # ~10 min on 2 busy cores
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

import exu_floatbeam as fb

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_vs_pyelastica as peer  # noqa: E402  (the case and its reference)

ACCURATE = dict(basis="krylov", elastic="exact_strain")
TOLERANCES = ((1e-3, 1e-4), (1e-3, 2e-5), (1e-3, 1e-5), (1e-3, 5e-6), (1e-3, 2.5e-6), (1e-3, 1e-6), (1e-8, 1e-10))


def load() -> str:
    return "load average " + ", ".join(f"{x:.1f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


# ---------------------------------------------------------------------------------------------- quadrature
def quadrature() -> None:
    from exu_floatbeam.model.basis import BasisFamily
    from exu_floatbeam.model.body import _point_cloud, make_body
    from exu_floatbeam.model.elastic import ExactStrainForce, strain_points

    beam = fb.paper_beam()
    rng = np.random.default_rng(0)
    print("stations: inertia invariants against 300 stations (of max |M_ff|); strain points: forces at 3 % "
          "strains against 400 points (of the largest force)")
    print(f"{'basis':11s} {'n':>3s} {'stations':>9s} {'inertia':>9s} {'old':>5s} {'old err':>9s} "
          f"{'points':>7s} {'forces':>9s} {'old':>5s} {'old err':>9s}")
    for family in ("free_free", "krylov", "attachment", "curvature"):
        for n in (1, 2, 4, 8, 12):
            basis = BasisFamily.resolve("basis", family).build(beam, n)
            fine = _point_cloud(beam, basis, 300)
            scale = np.abs(fine.modal_mass).max()

            def inertia(count, basis=basis, fine=fine, scale=scale):
                b = _point_cloud(beam, basis, count)
                return max(np.abs(getattr(b, k) - getattr(fine, k)).max() for k in
                           ("modal_mass", "gyro", "h0", "shape_sum")) / scale

            body = make_body(beam, basis)
            exact = ExactStrainForce(body, 400)

            def forces(count, body=body, exact=exact):
                law, worst = ExactStrainForce(body, count), 0.0
                for _ in range(5):
                    q = rng.standard_normal(body.n_elastic)
                    eps, gam, kap, _, _ = exact.strains(q)
                    q *= 0.03 / max(np.abs(eps).max(), np.abs(gam).max(), 0.03 * np.abs(kap).max())
                    ref = exact.force(q)
                    worst = max(worst, np.abs(law.force(q) - ref).max() / np.abs(ref).max())
                return worst

            stations, points = basis.default_station_count(), strain_points(n)
            old_stations = 10 + 6 * (n + (4 if family == "krylov" else 2 if family == "attachment" else 0))
            print(f"{family:11s} {n:3d} {stations:9d} {inertia(stations):9.1e} {old_stations:5d} "
                  f"{inertia(old_stations):9.1e} {points:7d} {forces(points):9.1e} {64 + 16 * n:5d} "
                  f"{forces(64 + 16 * n):9.1e}", flush=True)


# ---------------------------------------------------------------------------------------------- tolerances
def _points(sol, ref):
    return np.stack([sol.centerline(t, peer.POINTS) for t in ref.t])


def tolerances() -> None:
    ref = peer.reference(peer.case(30.0), 128, peer.default_cache_dir())
    print(f"issue case, krylov/exact_strain; {load()}")
    print(f"{'n':>3s} {'rtol':>6s} {'atol':>7s} {'steps':>6s} {'rhs':>6s} {'integration':>11s} {'total':>9s} "
          f"{'tracking':>9s} {'wall':>7s}")
    for n in (2, 4, 8, 12):
        tight = fb.simulate(peer.case(30.0, n_modes=n, rtol=1e-10, atol=1e-12, **ACCURATE))
        p_tight = _points(tight, ref)
        default = fb.simulate(peer.case(30.0, n_modes=n, **ACCURATE))
        print(f"{n:3d} model error {peer.max_error(p_tight, ref):.2e}; default rtol {default.info.rtol:g}, "
              f"atol {default.info.atol:g}")
        for rtol, atol in TOLERANCES:
            sc = peer.case(30.0, n_modes=n, rtol=rtol, atol=atol, **ACCURATE)
            sol = fb.simulate(sc)
            p = _points(sol, ref)
            mark = " (default)" if (rtol, atol) == (default.info.rtol, default.info.atol) else ""
            d = sol.info.details
            print(f"{n:3d} {rtol:6.0e} {atol:7.1e} {d['steps']:6d} {d['n_rhs']:6d} "
                  f"{np.linalg.norm(p - p_tight, axis=2).max():11.2e} {peer.max_error(p, ref):9.3e} "
                  f"{np.abs(sol.tracking_error - tight.tracking_error).max():9.1e} {sol.wall_time:7.3f}{mark}",
                  flush=True)
    print("paper runs at the defaults against rtol 1e-12, atol 1e-14 (t in [0, 500])")
    for label, kw in (("quasi-static n = 1", dict(n_modes=1)), ("dynamic n = 4", dict(n_modes=4,
                                                                                   deformation="dynamic"))):
        tight = fb.simulate(fb.paper_scenario(rtol=1e-12, atol=1e-14, **kw))
        sol = fb.simulate(fb.paper_scenario(**kw))
        peak = np.abs(tight.modal).max()
        print(f"  {label}: {sol.info.method} rtol {sol.info.rtol:g} atol {sol.info.atol:g}, "
              f"{sol.info.details['n_rhs']} rhs, tracking errors within "
              f"{np.abs(sol.tracking_error - tight.tracking_error).max():.1e}, modal within "
              f"{np.abs(sol.modal - tight.modal).max() / peak:.1e} of the peak", flush=True)


# ---------------------------------------------------------------------------------------------- cost
def cost(repeat: int = 5) -> None:
    from numba import njit

    from exu_floatbeam.galerkin import GalerkinModel, radau
    from exu_floatbeam.kernels import rhs as kernels

    @njit
    def rhs_loop(packed, y, out, work, reps):
        for i in range(reps):
            kernels.rhs(packed, 0.3 + 1e-9 * i, y, out, work)

    @njit
    def lu_loop(jac, eig, lu_r, pr, lu_c, pc, reps):
        for _ in range(reps):
            radau._factors(jac, 0.05, eig, lu_r, pr, lu_c, pc)

    def best(fn, reps):
        fn(1)
        out = np.inf
        for _ in range(repeat):
            start = time.perf_counter()
            fn(reps)
            out = min(out, (time.perf_counter() - start) / reps)
        return out * 1e6

    print(f"cost inside compiled loops, the issue case's model; {load()}")
    for n in (4, 8):
        model = GalerkinModel(peer.case(30.0, n_modes=n, **ACCURATE))
        c, packed = model.compiled, model.compiled.packed
        y = model.initial_state() + 1e-3 * np.random.default_rng(0).standard_normal(c.n_state)
        out, work = np.empty(c.n_state), np.empty(c.work_size)
        half = c.n_state // 2
        jac = np.random.default_rng(1).standard_normal((c.n_state, c.n_state))
        lu_r, lu_c = np.empty((half, half)), np.empty((half, half), complex)
        pr, pc = np.empty(half, np.int64), np.empty(half, np.int64)
        one_rhs = best(lambda r, a=(packed, y, out, work): rhs_loop(*a, r), 2000)
        one_lu = best(lambda r, a=(jac, radau.TABLEAU[4], lu_r, pr, lu_c, pc): lu_loop(*a, r), 200)
        print(f"  n = {n}: {c.n_state} states, {len(packed.body.stations)} stations, "
              f"{len(packed.elastic.weights)} strain points: one rhs {one_rhs:.1f} us, one LU pair (half size "
              f"{half}) {one_lu:.1f} us", flush=True)
    sc = peer.case(30.0, n_modes=4, **ACCURATE)
    fb.simulate(sc.replace(t_end=1.0))
    walls, integration = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        sol = fb.simulate(sc)
        walls.append(time.perf_counter() - start)
        integration.append(sol.wall_time)
    print(f"  issue case n = 4 at the defaults (rtol {sol.info.rtol:g}, atol {sol.info.atol:g}): warm simulate "
          f"{min(walls):.3f} s (integration {min(integration):.3f} s), {sol.info.details}; {load()}")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for name in ("quadrature", "tolerances", "cost"):
        parser.add_argument(f"--{name}", action="store_true")
    args = parser.parse_args(argv)
    everything = not (args.quadrature or args.tolerances or args.cost)
    if everything or args.quadrature:
        quadrature()
    if everything or args.tolerances:
        tolerances()
    if everything or args.cost:
        cost()


if __name__ == "__main__":
    main()
