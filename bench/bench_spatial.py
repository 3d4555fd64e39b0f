"""The spatial model's cost against the planar model's at the same n, in each engine.

The same problem in both models: the paper scenario (dynamic, frame head, modal springs) and its spatial form on
the paper path in the plane z = 0 (``spatial_from_planar``: the same motion, the spatial model carrying the second
bending plane and torsion besides, 6n elastic coordinates and 13 + 12n states against 3n and 6 + 6n). So both
integrators take about the same steps and the ratio is the cost of the larger model. Each engine runs with its
defaults; the planar Exudyn engine also with the per-stage Python feedback (``closest_points="stage"``,
``head_loads="python"``), the form the spatial engine has (one compiled call per stage, no C++-side feedback),
and both without feedback (the free body: the cost of Exudyn's FFRF terms of the larger body alone).
Interleaved runs, the least wall time of ``--repeat`` each, after a warm-up run (numba compilation). The helix
case (``spatial_scenario``) is timed too, for scale.

It prints one line per engine and n with both times and ``ratio=<spatial/planar>`` (the issue's goal: <= 3), and
the machine load at the start and the end.

    python bench/bench_spatial.py [--n 1 2 4] [--t-end 100] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time

for _name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import exu_floatbeam as fb  # noqa: E402
from exu_floatbeam.spatial_scenario import spatial_from_planar  # noqa: E402

PLANAR_STAGE = dict(closest_points="stage", head_loads="python")


def load_text() -> str:
    one, five, _ = os.getloadavg()
    return f"machine load {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def best_wall(function, repeat: int) -> float:
    """The least wall time of ``repeat`` calls (s)."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def compare(n: int, t_end: float, repeat: int) -> list[str]:
    """The lines of one n: each engine's planar and spatial times and their ratio."""
    planar = fb.paper_scenario(deformation="dynamic", n_modes=n, t_end=t_end)
    spatial = spatial_from_planar(planar)
    helix = fb.spatial_scenario(n_modes=n, t_end=t_end)
    runs = {
        "galerkin": (lambda: fb.simulate(planar), lambda: fb.simulate(spatial)),
        "exudyn": (lambda: fb.simulate(planar, "exudyn"), lambda: fb.simulate(spatial, "exudyn")),
        "exudyn, planar per-stage Python feedback": (lambda: fb.simulate(planar, "exudyn", **PLANAR_STAGE),
                                                     lambda: fb.simulate(spatial, "exudyn")),
        "exudyn, free body (no feedback: Exudyn's FFRF terms alone)": (
            lambda: fb.simulate(planar.replace(path_following=False), "exudyn"),
            lambda: fb.simulate(spatial.replace(path_following=False), "exudyn")),
    }
    lines = []
    for name, (a, b) in runs.items():
        a(), b()                                                   # warm-up (compilation, caches)
        ta, tb = [], []
        for _ in range(repeat):                                   # interleaved
            ta.append(best_wall(a, 1))
            tb.append(best_wall(b, 1))
        lines.append(f"n={n} {name}: planar {min(ta):.3f} s, spatial {min(tb):.3f} s, ratio={min(tb) / min(ta):.2f}")
    for engine in ("galerkin", "exudyn"):
        def run(engine=engine):
            return fb.simulate(helix, engine)
        run()
        lines.append(f"n={n} {engine} helix (spatial_scenario): {best_wall(run, repeat):.3f} s")
    return lines


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, nargs="+", default=[1, 2, 4])
    p.add_argument("--t-end", type=float, default=100.0)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args(argv)
    print(load_text())
    for n in args.n:
        for line in compare(n, args.t_end, args.repeat):
            print(line, flush=True)
    print(load_text())


if __name__ == "__main__":
    main()
