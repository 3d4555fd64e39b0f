"""Where the reduced model holds: its error against the fine mesh over start offset x n x basis, by a sweep.

The points are the perturbed starts of the fine-beam comparison (head offset
0.02 to 0.2 off the path, the angle 1.5x it), n = 2, 4, 8 and two variants:
the paper's (``basis="free_free"``, ``elastic="linear"``) and the best of the
comparison (``basis="krylov"``, ``elastic="exact_strain"``). One
:func:`exu_floatbeam.sweep` on the local pool runs them; its metric
:func:`mesh_error` simulates the 64-element ObjectBeamGeometricallyExact2D
reference of each start (once per worker process) and returns the max
position error of the tail, middle and head over t in [0, 30].

    .venv/bin/python -m validation.validity_map [--publish] [--workers N]   # about 10 min on 2 cores

writes ``validity_map/validity_map.csv`` (the CSV export of the sweep; its run records in ``validity_map.runs``),
``validity_map/validity_map.png`` (the two heat maps) and ``validity_map.md``.
"""

from __future__ import annotations

import shutil
import time

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam.sweeps import save_figure
from validation._lib.mesh_comparison import STARTS, point_errors, scenario
from validation._lib.publish import out_dir, parser, report
from validation._lib.reference_beam import simulate_reference

OFFSET, ANGLE, N, BASIS, ELASTIC = ("initial_head_offset.1", "initial_angle_offset", "n_modes", "basis", "elastic")
VARIANTS = {"paper": ("free_free", "linear"), "best": ("krylov", "exact_strain")}
_REFERENCES: dict = {}       # per worker process: the mesh run of each start


def mesh_error(solution: fb.Solution) -> float:
    """Max over t and over the tail, middle and head of the distance to the fine mesh's run of the same start.

    Parameters
    ----------
    solution : Solution
        A run of :func:`base` changed by a point.

    Returns
    -------
    float
    """
    sc = solution.scenario
    key = (sc.initial_head_offset, sc.initial_angle_offset, sc.t_end)
    if key not in _REFERENCES:
        _REFERENCES[key] = simulate_reference(sc.replace(basis="free_free", elastic="linear", n_modes=1),
                                              n_elements=16 if sc.t_end < 10 else 64)
    return float(point_errors(solution, _REFERENCES[key]).max())


def points(fast: bool = False) -> list[dict]:
    """The sweep's points: every start x n x variant.

    Parameters
    ----------
    fast : bool
        Two starts, n = 2, the two variants.

    Returns
    -------
    list of dict
    """
    starts = STARTS[:2] if fast else STARTS
    ns = (2,) if fast else (2, 4, 8)
    return [{OFFSET: offset, ANGLE: angle, N: n, BASIS: basis, ELASTIC: elastic}
            for offset, angle in starts for n in ns for basis, elastic in VARIANTS.values()]


def compute(fast: bool = False, *, out=None, workers: int | None = None) -> dict:
    """Run the validity map.

    Parameters
    ----------
    fast : bool
        The smoke-test version (t in [0, 3], a 16-element mesh).
    out : path, optional
        The sweep's result file (default: kept in memory).
    workers : int, optional
        Local pool size.

    Returns
    -------
    dict
        ``result`` (SweepResult) and ``wall_time`` [s].
    """
    base = scenario(0.0, 0.0, t_end=3.0 if fast else 30.0)
    start = time.perf_counter()
    result = fb.sweep(base, points(fast), [mesh_error, "run_time"], out=out, workers=workers, progress="line")
    return {"result": result, "wall_time": time.perf_counter() - start, "fast": fast}


def _grid(result, variant: str):
    basis, elastic = VARIANTS[variant]
    return result.grid_values(OFFSET, N, "mesh_error", where={BASIS: basis, ELASTIC: elastic})


def markdown(r: dict) -> str:
    """The map of :func:`compute`'s result ``r`` as markdown: error per start and n, each variant, the ratio."""
    res = r["result"]
    offsets, ns, paper = _grid(res, "paper")
    _, _, best = _grid(res, "best")
    lines = ["# Validity map of the reduced model against the fine mesh (one sweep)", "",
             f"{len(res)} runs ({res.counts()['ok']} ok) in {r['wall_time']:.0f} s: max position error of the tail, "
             f"middle and head vs a 64-element ObjectBeamGeometricallyExact2D mesh, t in [0, 30], head_feedback="
             f"'section', shape_feedback='nodal'; start offset along the path's normal (the angle offset is 1.5x "
             f"it, in rad). paper: free_free/linear; best: krylov/exact_strain.", "",
             "| n | " + " | ".join(f"offset {o:g}: paper / best (ratio)" for o in offsets) + " |",
             "|---|" + "---|" * len(offsets)]
    for k, n in enumerate(ns):
        cells = [f"{p:.1e} / {b:.1e} ({p / b:.0f}x)" if np.isfinite(p) and np.isfinite(b) else "failed"
                 for p, b in zip(paper[k], best[k])]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(r: dict):
    """The two heat maps of :func:`compute`'s result ``r``, paper's and best, on one colour scale."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 3.8), layout="constrained")
    for ax, variant in zip(fig.subplots(1, 2), VARIANTS):
        basis, elastic = VARIANTS[variant]
        r["result"].heatmap(OFFSET, N, "mesh_error", where={BASIS: basis, ELASTIC: elastic}, log=True, ax=ax,
                            title=f"{variant}: {basis}/{elastic}")
        ax.set_xlabel("start offset [l] (angle 1.5x, rad)")
        ax.set_ylabel("n (free-free modes per field)")
    return fig


def main(argv=None) -> None:
    p = parser(__doc__)
    p.add_argument("--workers", type=int, default=None, help="local pool size (default: the CPUs)")
    args = p.parse_args(argv)
    root = out_dir(args)
    folder = root / "validity_map"
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / "validity_map.csv"
    shutil.rmtree(fb.sweeps.run_folder(out), ignore_errors=True)   # start over: the run records go
    for old in (out, out.with_suffix(".parquet")):
        old.unlink(missing_ok=True)
    r = compute(fast=args.fast, out=out, workers=args.workers)
    print(f"wrote {out}, {save_figure(figure(r), folder / 'validity_map.png')}")
    report({"validity_map.md": markdown(r)}, root)


if __name__ == "__main__":
    main()
