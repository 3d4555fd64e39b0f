"""Reduced FFRF model vs a fine ObjectBeamGeometricallyExact2D mesh under the same physical loads.

Both models get the loads defined by material points alone (``validation/_lib/mesh_comparison.py``): the head
PD on the head cross-section and springs pulling axis points toward the substrate. Compared: global positions of
the tail, middle and head axis points over t in [0, 30], as the max over all t and over t >= 5.

(a), (b) the paper start and the head 0.02 off the path and 0.03 rad turned: the max error for
    n = 1, 2, 3, 4, 6, 8 and each basis x elastic law (the paper's free_free/linear; attachment; krylov;
    linear or exact_strain), with the coordinates and the cost of each run, next to the mesh's own accuracy
    from a mesh (2x elements) and a time-step (h/2) refinement;
(c) validity map: the same error for starts 0.02/0.03, 0.05/0.075, 0.1/0.15, 0.2/0.3 (offset/angle), for the
    best variant and for the paper's, split into tail, middle and head;
the Exudyn engine's error and cost for the paper's and the best variant at two implicit steps, and the mesh's
free-free bending frequencies against the analytic ones. Figure: error vs n (log axes) and error vs start offset.

    .venv/bin/python -m validation.fine_beam_comparison [--publish] [--jobs 2]   # about 15 min on 2 cores
"""

from __future__ import annotations

import numpy as np

import exu_floatbeam as fb
from validation._lib.mesh_comparison import SETTLED, STARTS, point_errors, reference_differences, scenario, windows
from validation._lib.publish import out_dir, parser, report, write_files
from validation._lib.reference_beam import DEFAULT_STEP, reference_frequencies, simulate_reference

VARIANTS = {                         # label: (basis, elastic)
    "free_free/linear (paper)": ("free_free", "linear"),
    "free_free/exact_strain": ("free_free", "exact_strain"),
    "attachment/linear": ("attachment", "linear"),
    "attachment/exact_strain": ("attachment", "exact_strain"),
    "krylov/linear": ("krylov", "linear"),
    "krylov/exact_strain": ("krylov", "exact_strain"),
}
PAPER, BEST = "free_free/linear (paper)", "krylov/exact_strain"


def _reduced_run(task):
    """One reduced run against its reference: (label, n, start) -> windows, points, cost, coordinates."""
    label, n, start, t_end, settled, ref = task
    basis, elastic = VARIANTS[label]
    sc = scenario(*start, n_modes=n, t_end=t_end).replace(basis=basis, elastic=elastic)
    try:
        sol = fb.simulate(sc)
    except fb.SolverError as err:
        return {"failed": str(err)}
    err = point_errors(sol, ref)
    return {**windows(ref.t, err, settled), "points": err.max(axis=0).tolist(), "cost": sol.wall_time / t_end,
            "coordinates": sol.body.n_coordinates}


def _warm_up() -> None:
    """Load the compiled kernels of every variant once, so that no run's cost includes their compilation."""
    for basis, elastic in set(VARIANTS.values()):
        fb.simulate(scenario(0.0, 0.0, n_modes=1, t_end=0.5).replace(basis=basis, elastic=elastic))


EXUDYN_STEPS = (0.01, 0.0025)   # the Exudyn engine's default implicit step and a quarter of it


def _exudyn_run(task):
    """One Exudyn run (the implicit engine at ``step``) against its reference: error and cost."""
    label, n, start, t_end, step, ref = task
    basis, elastic = VARIANTS[label]
    sc = scenario(*start, n_modes=n, t_end=t_end).replace(basis=basis, elastic=elastic)
    try:
        sol = fb.simulate(sc, "exudyn", implicit_step=step)
    except fb.SolverError as err:
        return {"failed": str(err)}
    return {"all": float(point_errors(sol, ref).max()), "cost": sol.wall_time / t_end}


def compute(fast: bool = False, n_elements: int = 64, jobs: int = 1) -> dict:
    """Error tables (fast: t in [0, 3], n = 1, 2, two variants, two starts, 16 elements).

    Parameters
    ----------
    fast : bool
    n_elements : int
        Elements of the reference mesh.
    jobs : int
        Worker processes for the reduced runs.

    Returns
    -------
    dict
    """
    t_end = 3.0 if fast else 30.0
    settled = 1.0 if fast else SETTLED
    ns = (1, 2) if fast else (1, 2, 3, 4, 6, 8)
    mesh = 16 if fast else n_elements
    labels = (PAPER, BEST) if fast else tuple(VARIANTS)
    starts = ((0.0, 0.0), STARTS[0]) if fast else ((0.0, 0.0), *STARTS)
    refs = {s: simulate_reference(scenario(*s, t_end=t_end), n_elements=mesh) for s in starts}
    n_map = ns[-1] if fast else 4
    tasks = [(label, n, s, t_end, settled, refs[s]) for s in starts[:2] for label in labels for n in ns]
    tasks += [(label, n_map, s, t_end, settled, refs[s]) for s in starts[2:] for label in (PAPER, BEST)]
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor
        with ProcessPoolExecutor(jobs, initializer=_warm_up) as pool:
            results = list(pool.map(_reduced_run, tasks))
    else:
        _warm_up()
        results = [_reduced_run(t) for t in tasks]
    runs = {(label, n, s): r for (label, n, s, *_), r in zip(tasks, results)}
    # the Exudyn engine's cost for the paper's and the best variant (0.02/0.03 start), one run at a time
    n_exudyn = ns[-1] if fast else 4
    exudyn = {(label, step): _exudyn_run((label, n_exudyn, starts[1], t_end, step, refs[starts[1]]))
              for label in (PAPER, BEST) for step in EXUDYN_STEPS}
    table = {s: {label: {n: runs[label, n, s] for n in ns} for label in labels} for s in starts[:2]}
    validity = {label: {s: runs[label, n_map, s] for s in starts[1:]} for label in (PAPER, BEST)}
    beam = fb.paper_beam()
    freqs = {"analytic": fb.bending_frequencies(beam, 5),
             "mesh": reference_frequencies(beam, mesh), "mesh_fine": reference_frequencies(beam, 2 * mesh)}
    return {"t_end": t_end, "settled": settled, "n_elements": mesh, "ns": ns, "table": table,
            "accuracy": refinement(refs, starts[:2], t_end, mesh, settled), "validity": validity, "n_map": n_map,
            "frequencies": freqs, "exudyn": exudyn, "n_exudyn": n_exudyn, "exudyn_start": starts[1]}


def refinement(refs: dict, starts, t_end: float, mesh: int, settled: float) -> dict:
    """The mesh's own accuracy: the base runs in ``refs`` against 2x elements and against h/2."""

    h = DEFAULT_STEP["implicit"]
    out = {}
    for start in starts:
        sc = scenario(*start, t_end=t_end)
        base = refs[start]
        finer_mesh = simulate_reference(sc, n_elements=2 * mesh, step=h)
        finer_step = simulate_reference(sc, n_elements=mesh, step=h / 2)
        out[start] = {"mesh": windows(base.t, reference_differences(base, finer_mesh), settled),
                      "step": windows(base.t, reference_differences(base, finer_step), settled)}
    return out


def _accuracy_lines(rows: dict, n_elements: int, step: float, settled: float) -> list:
    lines = [f"| start (offset, angle) | vs {2 * n_elements} elements, all t | t >= {settled:g} | "
             f"vs h = {step / 2:g}, all t | t >= {settled:g} |", "|---|---|---|---|---|"]
    for start, row in rows.items():
        lines.append(f"| {start} | {row['mesh']['all']:.1e} | {row['mesh']['settled']:.1e} | "
                     f"{row['step']['all']:.1e} | {row['step']['settled']:.1e} |")
    return lines


def _cell(run: dict, key: str = "all") -> str:
    return "failed" if "failed" in run else f"{run[key]:.2e}"


def markdown(r: dict) -> str:
    """The tables of :func:`compute`'s result ``r`` as markdown."""
    settled, ns = r["settled"], r["ns"]
    lines = ["# Reduced FFRF model vs ObjectBeamGeometricallyExact2D mesh", "",
             f"Loads: head_feedback='section', shape_feedback='nodal' on both; t in [0, {r['t_end']:g}]; "
             f"mesh {r['n_elements']} elements, generalized-alpha h = {DEFAULT_STEP['implicit']:g}; error = max of "
             f"the position difference of the tail, middle and head axis points, over all t (and over "
             f"t >= {settled:g}, after the start transient). Basis: free_free (the paper's), attachment (plus the "
             f"head loads' static responses), krylov (plus a second Krylov field per head load, 2n axial modes and "
             f"the free tail's axial end slope); elastic: linear (-Kbar q) or exact_strain (Reissner strains).", ""]
    for start, rows in r["table"].items():
        lines += [f"## Start {start} (offset, angle): max error over all t", "",
                  "| variant | " + " | ".join(f"n = {n}" for n in ns) + " |", "|---|" + "---|" * len(ns)]
        for label, row in rows.items():
            lines.append(f"| {label} | " + " | ".join(_cell(row[n]) for n in ns) + " |")
        lines += ["", f"After the start transient (t >= {settled:g}), coordinates and cost "
                  f"(wall seconds per simulated unit, standalone solver):", "",
                  "| variant | " + " | ".join(f"n = {n}" for n in ns) + " |", "|---|" + "---|" * len(ns)]
        for label, row in rows.items():
            lines.append(f"| {label} | " + " | ".join(
                "failed" if "failed" in row[n] else
                f"{row[n]['settled']:.1e} ({row[n]['coordinates']}, {row[n]['cost']:.2f})" for n in ns) + " |")
        lines.append("")
    lines += ["The mesh's own accuracy (max difference to a refined reference):", ""]
    lines += _accuracy_lines(r["accuracy"], r["n_elements"], DEFAULT_STEP["implicit"], settled)
    lines += ["", f"## Validity map (n = {r['n_map']}): max error over all t", "",
              "| start (offset, angle) | " + " | ".join(r["validity"]) + " | ratio | best: tail / middle / head |",
              "|---|---|---|---|---|"]
    paper, best = (r["validity"][k] for k in (PAPER, BEST))
    for start in paper:
        ratio = (f"{paper[start]['all'] / best[start]['all']:.0f}x" if "failed" not in paper[start]
                 and "failed" not in best[start] else "")
        points = " / ".join(f"{v:.1e}" for v in best[start].get("points", []))
        lines.append(f"| {start} | {_cell(paper[start])} | {_cell(best[start])} | {ratio} | {points} |")
    paper_start = r["table"][r["exudyn_start"]]
    lines += ["", f"## Cost in the Exudyn engine (n = {r['n_exudyn']}, start {r['exudyn_start']})", "",
              "Generalized-alpha (the engine's choice for the stiff section head) at its default step and at a "
              "quarter of it, one run at a time; wall seconds per simulated unit and the max error against the "
              "mesh, next to the standalone solver's (adaptive Radau, rtol 1e-9):", "",
              "| variant | standalone | " + " | ".join(f"Exudyn, h = {h:g}" for h in EXUDYN_STEPS) + " |",
              "|---|---|" + "---|" * len(EXUDYN_STEPS)]
    for label in (PAPER, BEST):
        run = paper_start[label][r["n_exudyn"]]
        cells = [f"{_cell(run)} ({run.get('cost', float('nan')):.2f} s)"]
        for h in EXUDYN_STEPS:
            e = r["exudyn"][label, h]
            cells.append("failed" if "failed" in e else f"{e['all']:.2e} ({e['cost']:.2f} s)")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    f = r["frequencies"]
    lines += ["", "## free-free bending frequencies of the mesh", "",
              f"| mode | analytic | {r['n_elements']} elements | {2 * r['n_elements']} elements |", "|---|---|---|---|"]
    for k, (a, m1, m2) in enumerate(zip(f["analytic"], f["mesh"], f["mesh_fine"]), start=1):
        lines.append(f"| {k} | {a:.8f} | {m1:.8f} ({m1 / a - 1:+.1e}) | {m2:.8f} ({m2 / a - 1:+.1e}) |")
    return "\n".join(lines) + "\n"


def figure(r: dict):
    """Error vs n (log axes) for each variant and start, and error vs start offset for the paper's and the best."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.0, 4.2), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, (start, rows) in zip(axes[:2], r["table"].items()):
        for label, row in rows.items():
            ok = [n for n in r["ns"] if "failed" not in row[n]]
            ax.loglog(ok, [row[n]["all"] for n in ok], "o-" if "exact" in label else "s--", label=label, ms=4)
        ax.axhline(r["accuracy"][start]["mesh"]["all"], color="0.5", lw=0.8, ls=":", label="mesh's own accuracy")
        ax.set_xlabel("n (free-free modes per field)")
        ax.set_ylabel(r"max position error [$\ell$]")
        ax.set_title(f"start {start} (offset, angle)", fontsize=10)
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    offsets = [s[0] for s in r["validity"][PAPER]]
    for label in (PAPER, BEST):
        values = [v.get("all", np.nan) for v in r["validity"][label].values()]
        axes[2].loglog(offsets, values, "o-", label=label)
    axes[2].set_xlabel(r"start offset [$\ell$] (angle 1.5x it, rad)")
    axes[2].set_ylabel(r"max position error [$\ell$]")
    axes[2].set_title(f"validity map, n = {r['n_map']}", fontsize=10)
    axes[2].legend(fontsize=7)
    axes[2].grid(alpha=0.3, which="both")
    return fig


def main(argv=None) -> None:
    """Command line: ``--fast``, ``--jobs``, ``--n-elements``, ``--out DIR`` or ``--publish``."""
    p = parser(__doc__)
    p.add_argument("--n-elements", type=int, default=64)
    p.add_argument("--jobs", type=int, default=2, help="worker processes for the reduced runs")
    args = p.parse_args(argv)
    folder = out_dir(args)
    result = compute(fast=args.fast, n_elements=args.n_elements, jobs=args.jobs)
    from exu_floatbeam.plotting import figure_bytes
    print("wrote " + ", ".join(map(str, write_files({"fine_beam_comparison.png": figure_bytes(figure(result))},
                                                    folder))))
    report({"fine_beam_comparison.md": markdown(result)}, folder)


if __name__ == "__main__":
    main()
