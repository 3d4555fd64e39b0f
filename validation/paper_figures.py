"""Reproduce the paper's Sec. 5 simulation (Figs. 1 and 2) with the standalone solver.

``python validation/paper_figures.py`` writes the figures, the solution and the
summary to ``validation/out/paper/`` (the same as ``exu-floatbeam paper``) and
a convergence-in-n table of the shape adaptation to ``validation/out/paper_n_convergence.md``.
"""

from __future__ import annotations

from exu_floatbeam import paper_scenario
from exu_floatbeam.paper import run_paper, write_paper_outputs
from validation._common import out_dir, parser, report


def compute(fast: bool = False) -> dict:
    """The quasi-static paper run (fast: t in [0, 40]) and its shape adaptation for n = 1, 2, 4, 6."""
    t_end = 40.0 if fast else 500.0
    run = run_paper(paper_scenario(t_end=t_end))
    ns = (1, 2) if fast else (1, 2, 4, 6)
    zoom_end = 40.0 if fast else 320.0
    adaptation = {n: run_paper(paper_scenario(n_modes=n, t_end=zoom_end)).shape for n in ns}
    return {"run": run, "adaptation": adaptation}


def markdown(result: dict) -> str:
    lines = ["# Shape adaptation of the paper scenario vs the number of modes n (quasi-static)", "",
             "| n | t | mean curvature axis | mean curvature substrate | RMS gap deformed | RMS gap undeformed |",
             "|---|---|---|---|---|---|"]
    for n, s in result["adaptation"].items():
        lines.append(f"| {n} | {s.t:g} | {s.axis_curvature:.5f} | {s.substrate_curvature:.5f} | "
                     f"{s.rms_gap_deformed:.4e} | {s.rms_gap_undeformed:.4e} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> None:
    args = parser(__doc__).parse_args(argv)
    folder = out_dir(args)
    result = compute()
    import matplotlib
    matplotlib.use("Agg")
    print(result["run"].summary_text())
    paths = write_paper_outputs(result["run"], folder / "paper")
    print("wrote " + ", ".join(map(str, paths)))
    report({"paper_n_convergence.md": markdown(result)}, folder)


if __name__ == "__main__":
    main()
