"""Reduced FFRF model vs a fine ObjectBeamGeometricallyExact2D mesh under the same physical loads.

Both models get the loads defined by material points alone: the head PD on the
head cross-section (``head_feedback="section"``) and springs pulling axis
points toward the substrate (``shape_feedback="nodal"``). Compared: global
positions of the tail, middle and head axis points (X1 = 0, 0.5, 1) over
t in [0, 30], as the max over all t and over t >= 5 (after the start
transient: the target starts moving at t = 0 with the body at rest, a step in
the head force).

(a), (b) the paper start and the head 0.02 off the path and 0.03 rad turned: the max error for
    n = 1, 2, 3, 4, 6, 8 and each basis x elastic law (the paper's free_free/linear; attachment; krylov;
    linear or exact_strain), with the coordinates and the cost of each run, next to the mesh's own accuracy
    from a mesh (2x elements) and a time-step (h/2) refinement;
(c) validity map: the same error for starts 0.02/0.03, 0.05/0.075, 0.1/0.15, 0.2/0.3 (offset/angle), for the
    best variant and for the paper's, split into tail, middle and head;
and the mesh's free-free bending frequencies against the analytic ones. Figures: error vs n (log axes) and
error vs start offset.

    .venv/bin/python -m validation.fine_beam_comparison [--publish] [--jobs 2]   # about 15 min on 2 cores
    .venv/bin/python -m validation.fine_beam_comparison --accuracy   # only the refinement study
    .venv/bin/python -m validation.fine_beam_comparison --diagnose   # the free-free model's error, diagnosed
"""

from __future__ import annotations

import numpy as np

import exu_floatbeam as fb
from validation._common import out_dir, parser, report
from validation._reference_beam import DEFAULT_STEP, reference_frequencies, simulate_reference

STARTS = ((0.02, 0.03), (0.05, 0.075), (0.1, 0.15), (0.2, 0.3))
POINTS = np.array([0.0, 0.5, 1.0])
SETTLED = 5.0  # the start transient is over (the windows of the tables)


def scenario(offset: float, angle: float, n_modes: int = 1, t_end: float = 30.0):
    return fb.paper_scenario(deformation="dynamic", n_modes=n_modes, t_end=t_end, output_step=0.5, head_feedback="section",
                             shape_feedback="nodal", initial_head_offset=(0.0, offset), initial_angle_offset=angle,
                             rtol=1e-9, atol=1e-11)


def axis_errors(points: np.ndarray, ref) -> np.ndarray:
    """Distance of the tail, middle and head axis points, shape (T, 3, 2), to the reference's, shape (T, 3)."""
    return np.linalg.norm(np.asarray(points) - np.stack([ref.tail, ref.middle, ref.head], axis=1), axis=2)


def point_errors(reduced: fb.Solution, ref) -> np.ndarray:
    """Position difference of the tail, middle and head axis points at every output time, shape (T, 3)."""
    return axis_errors([reduced.centerline(t, POINTS) for t in reduced.t], ref)


def reference_differences(a, b) -> np.ndarray:
    """Position difference of the tail, middle and head between two reference runs, shape (T, 3)."""
    return np.column_stack([np.linalg.norm(getattr(a, k) - getattr(b, k), axis=1) for k in ("tail", "middle", "head")])


def windows(t: np.ndarray, errors: np.ndarray, settled: float) -> dict:
    """Max over the points and over all t / over t >= settled."""
    worst = errors.max(axis=1)
    return {"all": float(worst.max()), "settled": float(worst[t >= settled].max())}


def max_error(reduced: fb.Solution, ref) -> float:
    """max over t and over tail/middle/head of the position difference."""
    return float(point_errors(reduced, ref).max())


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


def reference_accuracy(fast: bool = False, n_elements: int = 64) -> dict:
    """Only the refinement study of the reference (``--accuracy``)."""

    t_end = 3.0 if fast else 30.0
    settled = 1.0 if fast else SETTLED
    mesh = 16 if fast else n_elements
    starts = ((0.0, 0.0), STARTS[0])
    refs = {s: simulate_reference(scenario(*s, t_end=t_end), n_elements=mesh) for s in starts}
    return {"t_end": t_end, "settled": settled, "n_elements": mesh, "step": DEFAULT_STEP["implicit"],
            "rows": refinement(refs, starts, t_end, mesh, settled)}


def _accuracy_lines(rows: dict, n_elements: int, step: float, settled: float) -> list:
    lines = [f"| start (offset, angle) | vs {2 * n_elements} elements, all t | t >= {settled:g} | "
             f"vs h = {step / 2:g}, all t | t >= {settled:g} |", "|---|---|---|---|---|"]
    for start, row in rows.items():
        lines.append(f"| {start} | {row['mesh']['all']:.1e} | {row['mesh']['settled']:.1e} | "
                     f"{row['step']['all']:.1e} | {row['step']['settled']:.1e} |")
    return lines


def accuracy_markdown(r: dict) -> str:
    lines = [f"# Accuracy of the ObjectBeamGeometricallyExact2D reference ({r['n_elements']} elements, "
             f"generalized-alpha h = {r['step']:g}, t in [0, {r['t_end']:g}])", "",
             "max over the tail/middle/head position difference to a refined run:", ""]
    lines += _accuracy_lines(r["rows"], r["n_elements"], r["step"], r["settled"])
    return "\n".join(lines) + "\n"


CURVATURES = (0.1, 0.05, 0.025)   # PaperPath coefficients: the paper's, half and a quarter of it


def swing_frequency(t: np.ndarray, lateral: np.ndarray, settled: float) -> float:
    """Dominant angular frequency of a lateral displacement signal after ``settled``.

    Peak of the Hann-windowed spectrum (16x zero padding), refined by a parabola through the log magnitudes
    of the peak bin and its neighbours: a fraction of the bin width 2 pi / (16 T).
    """
    late = t >= settled
    y = lateral[late] - lateral[late].mean()
    padded = 16 * len(y)
    spectrum = np.log(np.abs(np.fft.rfft(y * np.hanning(len(y)), padded)) + 1e-300)
    k = 1 + int(np.argmax(spectrum[1:-1]))
    left, mid, right = spectrum[k - 1:k + 2]
    shift = 0.5 * (left - right) / (left - 2.0 * mid + right)
    return float(2.0 * np.pi * (k + shift) / (padded * (t[1] - t[0])))


def diagnose(fast: bool = False, n_elements: int = 64, n: int = 4) -> dict:
    """What the reduced model's error vs the mesh is and is not.

    For the perturbed start (0.02, 0.03 rad): tail and head error over time; the same error with 100 stations
    in the reduced model and with trapezoidal spring weights on the mesh (the load discretization?); for the
    paper's arch with half and a quarter of its curvature (geometric nonlinearity grows with the deformation);
    with a tenth of the head angle gains (the stiff head-section PD?). Then, on a straight substrate, the
    frequency of the tail's lateral swing in the mesh and in the reduced model for growing n (truncation?).
    Last, from the paper start, the tail and head error after the transient and the frequency it oscillates at.
    """
    import dataclasses

    t_end = 3.0 if fast else 30.0
    mesh = 16 if fast else n_elements
    settled = 1.0 if fast else SETTLED
    sc = scenario(*STARTS[0], n_modes=n, t_end=t_end)
    ref = simulate_reference(sc, n_elements=mesh)
    ref_trapezoid = simulate_reference(sc, n_elements=mesh, spring_weights="trapezoid")
    base = point_errors(fb.simulate(sc), ref)
    stations = point_errors(fb.simulate(dataclasses.replace(sc, n_stations=100)), ref)
    trapezoid = point_errors(fb.simulate(sc), ref_trapezoid)
    times = [t for t in (1.0, 2.0, 3.0) if fast] or [5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
    rows = {t: base[int(np.argmin(np.abs(ref.t - t)))].tolist() for t in times}

    curvature = {}
    for c in CURVATURES[:2] if fast else CURVATURES:
        for start in ((0.0, 0.0), STARTS[0]):
            variant = dataclasses.replace(scenario(*start, n_modes=n, t_end=t_end), substrate=fb.PaperPath(coefficient=c))
            err = point_errors(fb.simulate(variant), simulate_reference(variant, n_elements=mesh))
            curvature[c, start] = windows(ref.t, err, settled)
    soft_gains = dataclasses.replace(sc.gains, angle_gain=0.1 * sc.gains.angle_gain,
                                     angular_velocity_gain=0.1 * sc.gains.angular_velocity_gain)
    soft = dataclasses.replace(sc, gains=soft_gains)
    soft_error = float(point_errors(fb.simulate(soft), simulate_reference(soft, n_elements=mesh)).max())

    line = dataclasses.replace(sc, substrate=fb.StraightLine((0.0, 0.0), (10.0, 0.0)), output_step=0.05,
                               t_end=6.0 if fast else 60.0)
    line_ref = simulate_reference(line, n_elements=mesh)
    swing = {"mesh": swing_frequency(line_ref.t, line_ref.tail[:, 1], settled)}
    for k in (1, 2) if fast else (2, 4, 8, 12):
        reduced = fb.simulate(dataclasses.replace(line, n_modes=k))
        tail = np.array([reduced.centerline(t, POINTS[:1])[0] for t in reduced.t])
        swing[k] = swing_frequency(reduced.t, tail[:, 1], settled)
    # the paper start after the transient: which frequencies the remaining error carries, at the tail and the head
    fine = dataclasses.replace(scenario(0.0, 0.0, n_modes=n, t_end=t_end), output_step=0.01)
    fine_ref = simulate_reference(fine, n_elements=mesh)
    plateau = {}
    for k in (2, 4) if fast else (6, 12):
        reduced = fb.simulate(dataclasses.replace(fine, n_modes=k))
        err = point_errors(reduced, fine_ref)
        late = reduced.t >= settled
        tail = np.array([reduced.centerline(t, POINTS[:1])[0] for t in reduced.t]) - fine_ref.tail
        lateral = np.array([-np.sin(reduced.theta), np.cos(reduced.theta)]).T   # e2 of the frame
        plateau[k] = {"tail": float(err[late, 0].max()), "head": float(err[late, 2].max()),
                      "tail frequency": swing_frequency(reduced.t, np.sum(tail * lateral, axis=1), settled)}
    default_stations = fb.modal_basis(fb.paper_beam(), n).default_station_count()
    return {"t_end": t_end, "n": n, "n_elements": mesh, "default_stations": default_stations,
            "settled": settled, "over_time": rows, "plateau": plateau,
            "max": {"default": float(base.max()), "100 stations": float(stations.max()),
                    "trapezoid mesh springs": float(trapezoid.max())},
            "curvature": curvature, "soft_angle_gains": soft_error, "line_t_end": line.t_end, "swing": swing}


def diagnosis_markdown(d: dict) -> str:
    lines = [f"# What the reduced model's error vs the mesh is: n = {d['n']}, mesh {d['n_elements']} elements, "
             f"t in [0, {d['t_end']:g}]", "", f"## Perturbed start {STARTS[0]} over time", "",
             "| t | tail | middle | head |", "|---|---|---|---|"]
    for t, (tail, middle, head) in d["over_time"].items():
        lines.append(f"| {t:g} | {tail:.2e} | {middle:.2e} | {head:.2e} |")
    lines += ["", "## Load discretization", "", "| variant | max error |", "|---|---|",
              f"| default ({d['default_stations']} stations, Simpson spring weights on the mesh) | "
              f"{d['max']['default']:.3e} |",
              f"| 100 stations in the reduced model | {d['max']['100 stations']:.3e} |",
              f"| trapezoidal spring weights on the mesh | {d['max']['trapezoid mesh springs']:.3e} |",
              "", "## Substrate curvature (geometric nonlinearity would grow with the deformation)", "",
              f"| PaperPath coefficient | paper start, t >= {d['settled']:g} | {STARTS[0]} start, all t |", "|---|---|---|"]
    for c in sorted({c for c, _ in d["curvature"]}, reverse=True):
        lines.append(f"| {c:g} | {d['curvature'][c, (0.0, 0.0)]['settled']:.3e} | "
                     f"{d['curvature'][c, STARTS[0]]['all']:.3e} |")
    lines += ["", "## Head angle gains (the stiff PD on the head section)", "", "| gains | max error |", "|---|---|",
              f"| paper (3, 4) | {d['max']['default']:.3e} |",
              f"| a tenth (0.3, 0.4) | {d['soft_angle_gains']:.3e} |",
              "", f"## Tail swing frequency, straight substrate, start {STARTS[0]}, t in [0, {d['line_t_end']:g}]",
              "", "| model | dominant tail frequency [rad/t] | minus the mesh's |", "|---|---|---|",
              f"| mesh | {d['swing']['mesh']:.4f} | |"]
    for k, omega in d["swing"].items():
        if k != "mesh":
            lines.append(f"| reduced, n = {k} | {omega:.4f} | {omega - d['swing']['mesh']:+.4f} |")
    lines += ["", f"## Paper start, t >= {d['settled']:g}: the error that remains", "",
              "| n | tail | head | dominant frequency of the tail's lateral error [rad/t] |", "|---|---|---|---|"]
    for k, row in d["plateau"].items():
        lines.append(f"| {k} | {row['tail']:.2e} | {row['head']:.2e} | {row['tail frequency']:.2f} |")
    return "\n".join(lines) + "\n"


def _cell(run: dict, key: str = "all") -> str:
    return "failed" if "failed" in run else f"{run[key]:.2e}"


def markdown(r: dict) -> str:
    """The tables as markdown.

    Parameters
    ----------
    r : dict
        From :func:`compute`.

    Returns
    -------
    str
    """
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
    """Error vs n (log axes) for each variant and start, and error vs start offset for the paper's and the best.

    Parameters
    ----------
    r : dict
        From :func:`compute`.

    Returns
    -------
    matplotlib.figure.Figure
    """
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
    p = parser(__doc__)
    p.add_argument("--n-elements", type=int, default=64)
    p.add_argument("--fast", action="store_true")
    p.add_argument("--accuracy", action="store_true", help="only the reference's mesh/step refinement")
    p.add_argument("--diagnose", action="store_true", help="only the perturbed-start diagnosis")
    p.add_argument("--jobs", type=int, default=2, help="worker processes for the reduced runs")
    args = p.parse_args(argv)
    folder = out_dir(args)
    if args.diagnose:
        tables = {"fine_beam_diagnosis.md": diagnosis_markdown(diagnose(fast=args.fast, n_elements=args.n_elements))}
    elif args.accuracy:
        tables = {"reference_accuracy.md": accuracy_markdown(reference_accuracy(fast=args.fast,
                                                                                n_elements=args.n_elements))}
    else:
        result = compute(fast=args.fast, n_elements=args.n_elements, jobs=args.jobs)
        tables = {"fine_beam_comparison.md": markdown(result)}
        from exu_floatbeam.sweeps import save_figure
        print(f"wrote {save_figure(figure(result), folder / 'fine_beam_comparison.png')}")
    report(tables, folder)


if __name__ == "__main__":
    main()
