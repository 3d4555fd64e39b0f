"""Shape adaptation that conforms (issue 15): the metrics of every controller combination, measured.

``.venv/bin/python -m validation.shape_adaptation`` runs, quasi-static, each
combination of the conforming options (:data:`COMBINATIONS`) for n = 1, 2, 4, 6
on the paper's substrate (t in [0, 500]), a CircularArc and a SplineCurve of
varying curvature (t in [0, 320]), and tabulates at t = 200 and t = 310: the RMS
and max normal gap of the deformed axis to the substrate, the curvature ratio,
the head PD's errors against its commanded pose (peak over t in [50, 330]) and
the material head point's position and tangent errors against the target; on
the paper's substrate also the RMS gap after the curvature change (t = 345 and
the peak over t in [333, 500]). The paper's controller and the best combination
then run dynamic in both engines (t in [0, 345]): their metrics and the engines'
agreement. It writes ``shape_adaptation.md`` and ``shape_adaptation/shape_adaptation.png``
(the paper's controller and the best one side by side at t = 310) to
``results/validation`` (``--out DIR``), or with ``--publish`` to
``validation/out`` and the measured section of ``docs/validation.md``.
``--fast``: n = 1 and short runs only (a smoke test, seconds).
"""

from __future__ import annotations

import math
import re
import time

import numpy as np

import exu_floatbeam as fb
from exu_floatbeam._io import atomic_write_bytes
from exu_floatbeam.analysis import agreement, conformity, shape_adaptation
from validation._lib.publish import ROOT, out_dir, parser, report, write_files

COMBINATIONS = {
    "paper (head_tangent)": {},
    "head_tangent + feedforward + field": dict(curvature_feedforward=1.0, basis="curvature"),
    "head_tangent + reaction": dict(spring_reaction=True),
    "mean_axis": dict(orientation_target="mean_axis"),
    "mean_axis + feedforward": dict(orientation_target="mean_axis", curvature_feedforward=1.0),
    "mean_axis + feedforward + field": dict(orientation_target="mean_axis", curvature_feedforward=1.0,
                                            basis="curvature"),
    "mean_axis + feedforward + field + reaction": dict(orientation_target="mean_axis", curvature_feedforward=1.0,
                                                       basis="curvature", spring_reaction=True),
    # the head PD with the commanded chord motion's rigid inverse dynamics fed forward (fb.conforming_scenario())
    "mean_axis + feedforward + field + reaction + acceleration": dict(
        orientation_target=fb.MeanAxis(acceleration_feedforward=1.0), curvature_feedforward=1.0, basis="curvature",
        spring_reaction=True),
}
PAPER, BEST = "paper (head_tangent)", "mean_axis + feedforward + field + reaction + acceleration"
WINDOW = (50.0, 330.0)
# Exudyn's tolerance is absolute (docs/model.md): 1e-12 keeps the smallest modal peaks (~1e-7) within 1e-5 of
# themselves; at 1e-10 their differences reach 1-2e-5 of the peak while head and angle agree to 1e-10
EXUDYN_TOLERANCE = 1e-12
DOCS_BEGIN, DOCS_END = "<!-- shape_adaptation: begin -->", "<!-- shape_adaptation: end -->"


def substrates() -> dict:
    """The paper's path, a circular arc (radius 3) and a spline of varying curvature (about 0.1 to 0.3).

    Returns
    -------
    dict of str to Curve
    """
    x = np.arange(0.0, 16.0, 1.0)
    return {"paper": fb.PaperPath(),
            "arc R=3": fb.CircularArc(center=(0.0, 3.0), radius=3.0, start_angle=-math.pi / 2.0, sweep=5.0),
            "spline": fb.SplineCurve(np.column_stack([x, 1.2 * np.sin(0.4 * x) + 0.03 * x ** 2]))}


def _metrics(sol, times, after_change: bool) -> dict:
    row = {t: conformity(sol, t, window=WINDOW) for t in times}
    if after_change:
        later = [t for t in np.arange(333.0, 500.01, 1.0) if t <= sol.t[-1]]
        gaps = [shape_adaptation(sol, t).rms_gap_deformed for t in later]
        row["after"] = {"t345": shape_adaptation(sol, 345.0).rms_gap_deformed, "peak": float(np.max(gaps)),
                        "t_peak": float(later[int(np.argmax(gaps))])}
    return row


def compute(fast: bool = False) -> dict:
    """The tables (see the module docstring).

    Parameters
    ----------
    fast : bool
        n = 1 only, t in [0, 40] (shape metrics at t = 40), the dynamic runs t in [0, 4].

    Returns
    -------
    dict
    """
    ns = (1,) if fast else (1, 2, 4, 6)
    rows, timings, keep = {}, {}, {}
    for name, curve in substrates().items():
        paper = name == "paper"
        t_end = 20.0 if fast else (500.0 if paper else 320.0)
        times = (20.0,) if fast else (200.0, 310.0)
        for combo, options in COMBINATIONS.items():
            if fast and combo not in (PAPER, BEST):
                continue
            for n in ns:
                sc = fb.paper_scenario(substrate=curve, n_modes=n, t_end=t_end, **options)
                start = time.perf_counter()
                sol = fb.simulate(sc)
                timings[(name, combo, n)] = time.perf_counter() - start
                rows[(name, combo, n)] = _metrics(sol, times, paper and not fast)
                if paper and n == min(2, max(ns)):
                    keep[combo] = sol
    return {"fast": fast, "ns": ns, "rows": rows, "timings": timings, "dynamic": _dynamic(fast),
            "figure_solutions": keep}


def _dynamic(fast: bool) -> dict:
    """The paper's controller and the best one, dynamic, in both engines (n = 2), against the quasi-static runs
    (fast: the best one only, t in [0, 1])."""
    t_end, t_show = (1.0, 1.0) if fast else (345.0, 310.0)
    out = {"combinations": (BEST,) if fast else (PAPER, BEST)}
    for combo in out["combinations"]:
        quasi = fb.paper_scenario(n_modes=2, t_end=t_end, **COMBINATIONS[combo])
        sc = quasi.replace(deformation="dynamic", rtol=1e-10, atol=1e-12)
        runs = {}
        for label, scenario, engine, options in (("quasi_static", quasi, "galerkin", {}),
                                                 ("dynamic", sc, "galerkin", {}),
                                                 ("exudyn", sc, "exudyn", dict(tolerance=EXUDYN_TOLERANCE,
                                                                               closest_points="stage"))):
            start = time.perf_counter()
            runs[label] = (fb.simulate(scenario, engine, **options), time.perf_counter() - start)
        out[combo] = {label: {"metrics": conformity(sol, t_show, window=WINDOW),
                              "t345": shape_adaptation(sol, t_end).rms_gap_deformed, "wall": wall}
                      for label, (sol, wall) in runs.items()}
        out[combo]["agreement"] = agreement(runs["dynamic"][0], runs["exudyn"][0])
        out[combo]["t_show"], out[combo]["t_end"] = t_show, t_end
    return out


def figure(result: dict):
    """The paper's controller and the best one side by side (quasi-static, n = 2, fast: 1) at t = 310 (fast: the end).
    """
    from exu_floatbeam.plotting import plot_conformity_comparison
    sols = result["figure_solutions"]
    t = float(min(310.0, sols[PAPER].t[-1]))
    n = sols[PAPER].scenario.n_modes
    return plot_conformity_comparison([sols[PAPER], sols[BEST]], [f"paper's controller, n = {n}",
                                                                   f"conforming (best), n = {n}+1"], t)


def _fmt(v: float) -> str:
    return "nan" if not np.isfinite(v) else f"{v:.2e}"


def markdown(result: dict) -> str:
    """The measured section of :func:`compute`'s ``result`` (tables and the goals' verdicts) as markdown."""
    cmd = ".venv/bin/python -m validation.shape_adaptation" + (" --fast" if result["fast"] else "")
    lines = [f"Measured by `{cmd}` (quasi-static unless stated; n = modes per field, the curvature field adds one "
             f"w- and one psi-field: n+1). Gap: distance of the deformed axis to the substrate over X1; PD: peak "
             f"|error| against the commanded pose over t in [{WINDOW[0]:g}, {WINDOW[1]:g}] (e1, e2, angle); head "
             f"point: the material head point X1 = 1 against the target, position and tangent angle.", ""]
    rows = result["rows"]
    for name in substrates():
        some = next(v for k, v in rows.items() if k[0] == name)
        times = [t for t in some if t != "after"]
        after = "after" in some
        lines += [f"**{name}**", "", "| combination | n | t | RMS gap | max gap | curvature ratio | PD e1 | PD e2 | "
                  "PD angle | head point | head tangent [rad] |" + (" RMS gap t = 345 | peak over [333, 500] |"
                                                                    if after else ""),
                  "|---|---|---|---|---|---|---|---|---|---|---|" + ("---|---|" if after else "")]
        for (sub, combo, n), row in rows.items():
            if sub != name:
                continue
            for t in times:
                c = row[t]
                cells = [combo, str(n), f"{t:g}", _fmt(c.rms_gap), _fmt(c.max_gap), f"{c.curvature_ratio:.4f}",
                         *map(_fmt, c.commanded_peak), _fmt(c.head_point_error[0]), _fmt(abs(c.head_point_error[1]))]
                if after:
                    a = row["after"]
                    cells += [_fmt(a["t345"]), f"{_fmt(a['peak'])} (t = {a['t_peak']:g})"] if t == times[-1] \
                        else ["", ""]
                lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    lines += _dynamic_lines(result["dynamic"]) + [""] + _goals(result)
    total = sum(result["timings"].values())
    lines += ["", f"Quasi-static runs: {len(result['timings'])}, {total:.0f} s in all (numpy backend: the compiled "
                  f"kernels do not cover the conforming options; the paper's controller runs compiled)."]
    return "\n".join(lines) + "\n"


def _dynamic_lines(dyn: dict) -> list:
    lines = ["**Dynamic mode and the Exudyn engine** (paper substrate, n = 2, standalone rtol 1e-10, atol 1e-12; "
             f"Exudyn absolute tolerance {EXUDYN_TOLERANCE:g}, closest_points='stage'):", "",
             "| controller | run | RMS gap at t_show | curvature ratio | PD e1 | PD e2 | PD angle | head point | "
             "RMS gap at t_end | wall [s] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for combo in dyn["combinations"]:
        d = dyn[combo]
        for label in ("quasi_static", "dynamic", "exudyn"):
            c = d[label]["metrics"]
            lines.append("| " + " | ".join([combo, label, _fmt(c.rms_gap), f"{c.curvature_ratio:.4f}",
                                            *map(_fmt, c.commanded_peak), _fmt(c.head_point_error[0]),
                                            _fmt(d[label]["t345"]), f"{d[label]['wall']:.1f}"]) + " |")
    lines.append("")
    for combo in dyn["combinations"]:
        a, d = dyn[combo]["agreement"], dyn[combo]
        lines.append(f"* {combo}: t_show = {d['t_show']:g}, t_end = {d['t_end']:g}; Exudyn vs standalone (dynamic) "
                     f"max |d head| {a.head:.2e}, max |d theta| {a.theta:.2e}, modal {a.modal:.2e} of the peak "
                     f"({a.modal_absolute:.2e} absolute; bounds 1e-6, 1e-6, 1e-5: "
                     f"{'within' if a.within() else 'NOT within'})")
    return lines


def _goals(result: dict) -> list:
    rows = result["rows"]
    if result["fast"]:
        return ["(--fast: the goals are judged on the full run only)"]
    paper1, mean1 = rows[("paper", PAPER, 1)], rows[("paper", "mean_axis", 1)]
    best = {n: rows[("paper", BEST, n)] for n in result["ns"] if n <= 3}
    n_best = min(best, key=lambda n: best[n][310.0].rms_gap)
    b = best[n_best]
    checks = [
        (f"mean_axis alone, n = 1, RMS gap at t = 310 <= 1.2e-3: {mean1[310.0].rms_gap:.3e}",
         mean1[310.0].rms_gap <= 1.2e-3),
        (f"best combination (n = {n_best}+1) RMS gap at t = 310 <= 5e-5: {b[310.0].rms_gap:.3e} "
         f"({paper1[310.0].rms_gap / b[310.0].rms_gap:.0f}x below the paper's n = 1), curvature ratio >= 0.99: "
         f"{b[310.0].curvature_ratio:.4f}", b[310.0].rms_gap <= 5e-5 and b[310.0].curvature_ratio >= 0.99),
        (f"PD peaks over [50, 330] no worse than the paper's: best {_vec(b[310.0].commanded_peak)} vs paper "
         f"{_vec(paper1[310.0].commanded_peak)}", bool(np.all(b[310.0].commanded_peak
                                                              <= paper1[310.0].commanded_peak))),
        (f"material head point within 1e-3 of the target at t = 310: {b[310.0].head_point_error[0]:.2e} (peak over "
         f"[50, 330] {b[310.0].head_point_peak[0]:.2e})", b[310.0].head_point_error[0] <= 1e-3),
        (f"after the curvature change, RMS gap at t = 345 >= 20x below the paper's: {b['after']['t345']:.2e} vs "
         f"{paper1['after']['t345']:.2e} ({paper1['after']['t345'] / b['after']['t345']:.0f}x)",
         paper1["after"]["t345"] >= 20.0 * b["after"]["t345"]),
        ("dynamic mode and Exudyn agree to the cross-check bounds (both controllers): " + "; ".join(
            f"modal {result['dynamic'][c]['agreement'].modal:.2e}, head {result['dynamic'][c]['agreement'].head:.2e}"
            for c in result["dynamic"]["combinations"]),
         all(result["dynamic"][c]["agreement"].within() for c in result["dynamic"]["combinations"])),
    ]
    return ["**Goals of issue 15** (measured above):", ""] + [f"* {'met' if ok else 'NOT met'}: {text}"
                                                             for text, ok in checks]


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.2e}" for x in v) + ")"


def update_docs(section: str, path=None):
    """Replace the measured section of ``docs/validation.md`` (between its markers) with ``section``, atomically.

    Parameters
    ----------
    section : str
    path : path, optional
        Default the repository's docs/validation.md.

    Returns
    -------
    pathlib.Path
    """
    path = path or ROOT / "docs" / "validation.md"
    text = path.read_text()
    pattern = re.compile(re.escape(DOCS_BEGIN) + ".*?" + re.escape(DOCS_END), re.S)
    if not pattern.search(text):
        raise ValueError(f"{path} has no {DOCS_BEGIN} ... {DOCS_END} block")
    new = pattern.sub(lambda _: f"{DOCS_BEGIN}\n{section}{DOCS_END}", text)
    return atomic_write_bytes(path, new.encode())


def main(argv=None) -> None:
    """Command line: ``--fast``, ``--out DIR`` or ``--publish`` (also updates docs/validation.md).

    Parameters
    ----------
    argv : list of str, optional
    """
    p = parser(__doc__.split("\n\n")[0])
    args = p.parse_args(argv)
    folder = out_dir(args)
    result = compute(fast=args.fast)
    text = markdown(result)
    from exu_floatbeam.plotting import figure_bytes
    report({"shape_adaptation.md": text}, folder)
    # in a subfolder: the top-level png files of validation/out are not tracked
    paths = write_files({"shape_adaptation/shape_adaptation.png": figure_bytes(figure(result))}, folder)
    if args.publish and not args.fast:
        paths.append(update_docs(text))
    print("wrote " + ", ".join(map(str, paths)))


if __name__ == "__main__":
    main()
